// Branch and bound for the generic motion verifier.
//
// One search per (constraint, time slice): a depth-first walk over boxes of
// time x uncertain x free ranges. Each box is decided with, in order of cost:
//   natural interval evaluation -> mean-value form and monotonicity ->
//   (for det != 0) a centred regularity test -> HC4 on the negated
//   constraint -> witness search at the midpoint and at the worst corner
//   (refined by NLopt at the leaves) -> bisection.
// The slices are fixed in number whatever the thread count, and each search is
// sequential, so every --threads N gives the same verdicts and witnesses.
#include "verifier/verifier.hpp"

#include "verifier/steps.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace ivm {

const char* verdict_name(Verdict v) noexcept {
  switch (v) {
    case Verdict::Safe: return "safe";
    case Verdict::Violated: return "violated";
    case Verdict::Unknown: return "unknown";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kTimeSlices = 16;          // fixed: results must not depend on threads
constexpr int kMaxUncertainSplits = 24;  // per path: beyond that, tolerances stop being split
constexpr double kUncertainMinShare = 1.0 / 4096;  // of the domain width
constexpr double kMappingBoxes = 1000;  // per slice after its first witness, for a leg-sized constraint
constexpr double kDefaultMaxBoxes = 1e6;  // per constraint of about 100 nodes over 10 variables
// Boxes holding a witness are split in time (within the mapping budget) down
// to this share of the time range, to map where the constraint fails.
constexpr double kMappingShare = 1.0 / 8192;

// A constraint's model and the box budgets of its searches.
struct ConstraintPlan {
  steps::ConstraintModel model;
  std::size_t max_boxes = 0;       // boxes the constraint may process, over all its slices
  std::size_t mapping_budget = 0;  // further boxes once a slice holds a witness
  // The share of max_boxes of slice `s` of `n`: every box goes to some slice,
  // none is added.
  std::size_t slice_budget(std::size_t s, std::size_t n) const {
    return max_boxes / n + (s < max_boxes % n ? 1 : 0);
  }
};

// Shared by all searches of one run.
struct RunState {
  const Problem& problem;
  const VerifyOptions& options;
  double resolution = 0;
  double mapping_resolution = 0;  // see kMappingShare
  Clock::time_point start, deadline;
  bool has_deadline = false;
  std::atomic<bool> stop{false};
  std::string stop_reason;
  std::mutex stop_mutex;
  std::atomic<std::size_t> total_boxes{0};
  std::atomic<double> decided{0};  // sum over constraints of decided time share

  RunState(const Problem& p, const VerifyOptions& o) : problem(p), options(o) {}

  void request_stop(const std::string& why) {
    std::lock_guard<std::mutex> lock(stop_mutex);
    if (!stop.exchange(true)) stop_reason = why;
  }
  bool should_stop() {
    if (stop.load(std::memory_order_relaxed)) return true;
    if (options.interrupt && options.interrupt->load(std::memory_order_relaxed)) {
      request_stop("interrupted");
      return true;
    }
    if (has_deadline && Clock::now() > deadline) {
      request_stop("time limit reached");
      return true;
    }
    return false;
  }
  void add_decided(double share) {
    double cur = decided.load(std::memory_order_relaxed);
    while (!decided.compare_exchange_weak(cur, cur + share, std::memory_order_relaxed)) {
    }
  }
};

constexpr double kNoRange = std::numeric_limits<double>::quiet_NaN();

// Which of two witnesses a report keeps: the one farthest beyond its bound;
// among sign changes (excess 0), the one whose two points are closest in
// time (it says best where the zero is).
bool better_witness(const Witness& a, double excess_a, const Witness& b, double excess_b, std::size_t time_var) {
  if (excess_a != excess_b) return excess_a > excess_b;
  auto span = [&](const Witness& w) {
    return w.other ? std::fabs(w.other->at(time_var).mid() - w.point[time_var].mid()) : 0.0;
  };
  return span(a) < span(b);
}

struct SliceResult {
  std::vector<TimeRange> violated, proven_violated, unknown;
  std::optional<Witness> witness;
  double excess = -Interval::inf();
  int broken = 0;
  Interval range = Interval::empty();
  std::size_t boxes = 0;
  bool budget_exhausted = false;
  bool mapping_stopped = false;
};

void add_range(std::vector<TimeRange>& v, double lo, double hi) {
  if (!v.empty() && v.back().hi >= lo && v.back().lo <= hi) {
    v.back().lo = std::min(v.back().lo, lo);
    v.back().hi = std::max(v.back().hi, hi);
  } else {
    v.push_back({lo, hi});
  }
}

void merge_ranges(std::vector<TimeRange>& v) {
  std::sort(v.begin(), v.end(), [](const TimeRange& a, const TimeRange& b) { return a.lo < b.lo; });
  std::vector<TimeRange> out;
  for (const auto& r : v) add_range(out, r.lo, r.hi);
  v = std::move(out);
}

struct Cell {
  Box box;
  int uncertain_splits = 0;
  double weight = 1;  // share of the run's (constraint x box) volume, for progress
};

// The search of one constraint over one time slice.
class Search {
 public:
  Search(RunState& run, const ConstraintPlan& plan, Workspace& ws)
      : run_(run), p_(run.problem), plan_(plan), m_(plan.model), c_(*plan.model.c), ws_(ws) {}

  // The depth-first search of `root`, with at most `budget` boxes; `weight`
  // is the root's share of the run (progress).
  SliceResult run(const Box& root, std::size_t budget, double weight) {
    std::vector<Cell> stack;
    stack.push_back({root, 0, weight});
    bool mapping = false;
    while (!stack.empty()) {
      Cell cell = std::move(stack.back());
      stack.pop_back();
      // The box budget is per task (constraint x slice), so that where it
      // runs out never depends on the other threads. Once the slice holds a
      // witness, the verdict is settled and only a bounded effort goes on
      // mapping the violated time ranges.
      const bool over_budget = result_.boxes >= budget;
      // Past the first witness the verdict is known: what stops then is the
      // mapping of the violated ranges, not the search for a verdict.
      if (over_budget) (mapping ? result_.mapping_stopped : result_.budget_exhausted) = true;
      if (over_budget || run_.should_stop()) {
        leave_unevaluated(cell.box);
        while (!stack.empty()) {
          leave_unevaluated(stack.back().box);
          stack.pop_back();
        }
        break;
      }
      if (result_.witness && !mapping) {
        mapping = true;
        budget = std::min(budget, result_.boxes + plan_.mapping_budget);
      }
      ++result_.boxes;
      run_.total_boxes.fetch_add(1, std::memory_order_relaxed);
      Cell left, right;
      const Outcome o = decide(cell, left, right);
      if (o == Outcome::Split) {
        stack.push_back(std::move(right));  // the earlier half first: depth-first in time order
        stack.push_back(std::move(left));
      } else {
        run_.add_decided(cell.weight);
      }
    }
    return std::move(result_);
  }

  // The root decision alone on the whole domain: a question that its first
  // box settles costs one box, not one per time slice. `settled` is false
  // when the box would be split: the slices then take over (a witness found
  // on the way is kept).
  SliceResult probe(const Box& domain, bool& settled) {
    Cell cell{domain, 0, 1.0}, left, right;
    ++result_.boxes;
    run_.total_boxes.fetch_add(1, std::memory_order_relaxed);
    settled = decide(cell, left, right) == Outcome::Settled;
    return std::move(result_);
  }

  // `!= 0`: a certified sign change between the two ends of the whole time
  // range, on a domain where the expression is proven continuous, proves a
  // zero that every slice may miss (it can sit on a slice boundary, where no
  // sign is certain).
  SliceResult sign_change_over(const Box& domain) {
    if (c_.kind == Constraint::Kind::NotZero && steps::natural(p_, m_, domain, ws_).continuous) {
      const Interval dom = time_domain();
      std::vector<double> xa = steps::midpoint(domain), xb = xa;
      xa[time_var()] = dom.lo();
      xb[time_var()] = dom.hi();
      steps::PointValue va, vb;
      Box wa, wb;
      if (!try_witness(xa, dom.lo(), dom.hi(), &va, &wa) && !try_witness(xb, dom.lo(), dom.hi(), &vb, &wb) &&
          va.sign * vb.sign < 0 && both_inside(wa, wb, domain))
        record_witness(Witness{wa, va.at.expr, false, false, wb, vb.at.expr}, 0, 0.0, dom.lo(), dom.hi());
    }
    return std::move(result_);
  }

 private:
  enum class Outcome { Settled, Split };
  static constexpr int kRounds = 4;  // decide again after a contraction, at most this often

  std::size_t time_var() const { return p_.time_var; }

  // A variable's coordinate in a witness box: the point clamped into the
  // inner domain; the outer enclosure for a single real that is no double.
  Interval witness_coordinate(std::size_t var, double x) const {
    const Variable& v = p_.vars[var];
    if (v.inner.is_empty()) return v.outer;
    return Interval(std::clamp(x, v.inner.lo(), v.inner.hi()));
  }

  Box witness_box(const std::vector<double>& x) const {
    Box w(p_.vars.size());
    for (std::size_t i = 0; i < w.size(); ++i) w[i] = witness_coordinate(i, x[i]);
    return w;
  }

  // Do both points of a sign change lie in `box` (where continuity was
  // proven)? A witness coordinate is clamped into the inner domain, which
  // can move it out of a box thinner than the gap between the inner and
  // outer domains; the segment between the points must stay in the box.
  static bool both_inside(const Box& a, const Box& b, const Box& box) {
    for (std::size_t v = 0; v < box.size(); ++v)
      if (!subset(a[v], box[v]) || !subset(b[v], box[v])) return false;
    return true;
  }

  // The inner time domain (where a witness may be placed).
  Interval time_domain() const {
    const Variable& t = p_.vars[time_var()];
    return t.inner.is_empty() ? t.outer : t.inner;
  }

  // Certifies the point x; a counterexample is recorded at its instant (the
  // caller adds the time range of the box that holds it when it settles the
  // box). For `!= 0`, `out` receives the point's value. [tlo, thi] is unused
  // but documents the box the candidate comes from.
  bool try_witness(const std::vector<double>& x, double /*tlo*/, double /*thi*/, steps::PointValue* out = nullptr,
                   Box* where = nullptr) {
    const Box w = witness_box(x);
    const steps::PointValue v = steps::evaluate_point(p_, m_, w, ws_);
    if (out) *out = v;
    if (where) *where = w;
    if (v.judgement != Judgement::Violated) return false;
    const double tlo = w[time_var()].lo(), thi = w[time_var()].hi();
    last_point_ = w;
    const bool maybe_undefined = !v.undefined && !v.at.defined;
    if (v.undefined) {
      record_witness(Witness{w, v.at.expr, true, false, std::nullopt, Interval()}, 0, Interval::inf(), tlo, thi);
    } else if (c_.kind == Constraint::Kind::NotZero) {
      record_witness(Witness{w, v.at.expr, false, maybe_undefined, std::nullopt, Interval()}, 0, 0.0, tlo, thi);
    } else {
      const Side side = side_fails(c_, Side::Upper, v.at.expr, v.at.hi) ? Side::Upper : Side::Lower;
      const Interval& bound = side == Side::Upper ? v.at.hi : v.at.lo;
      record_witness(Witness{w, v.at.expr, false, maybe_undefined, std::nullopt, Interval()}, static_cast<int>(side),
                     certified_excess(side, v.at.expr, bound), tlo, thi);
    }
    return true;
  }

  // Records a counterexample; [tlo, thi] joins the violated ranges unless it
  // is NaN (the caller adds the range of the box when it settles it).
  void record_witness(Witness w, int broken, double excess, double tlo, double thi) {
    if (run_.options.first_violation) run_.request_stop("first violation found (--first)");
    if (tlo <= thi) add_range(result_.violated, tlo, thi);
    if (!result_.witness || better_witness(w, excess, *result_.witness, result_.excess, time_var())) {
      result_.witness = std::move(w);
      result_.excess = excess;
      result_.broken = broken;
    }
  }

  void leave_unevaluated(const Box& box) {
    const steps::Enclosure e = steps::natural(p_, m_, box, ws_);
    result_.range = hull(result_.range, e.expr);
    add_range(result_.unknown, box[time_var()].lo(), box[time_var()].hi());
  }

  // The corner of `box` where the expression is largest (Upper) or smallest
  // (Lower) to first order; time stays at the midpoint unless `move_time`
  // (an end of the time range can be the only violating instant).
  std::vector<double> corner(const Box& box, const std::vector<Interval>& g, Side side, bool move_time) const {
    std::vector<double> x = steps::midpoint(box);
    const double dir = side == Side::Upper ? 1.0 : -1.0;
    for (std::size_t j = 0; j < m_.vars.size() && j < g.size(); ++j) {
      const std::uint32_t v = m_.vars[j];
      if (v == time_var() && !move_time) continue;
      const double s = g[j].is_empty() || !g[j].is_bounded() ? 0.0 : g[j].mid() * dir;
      if (s > 0) x[v] = box[v].hi();
      else if (s < 0) x[v] = box[v].lo();
    }
    return x;
  }

  // A box where some sub-expression has no value at any point violates the
  // constraint at each of its points: certify one, and the whole time range
  // of the box is proven violated.
  bool witness_nowhere_defined(const Box& box) {
    const double tlo = box[time_var()].lo(), thi = box[time_var()].hi();
    if (!try_witness(steps::midpoint(box), tlo, thi)) return false;
    add_range(result_.violated, tlo, thi);
    add_range(result_.proven_violated, tlo, thi);
    return true;
  }

  // Is the constraint violated at every instant of the box's time range, with
  // the uncertain values of the last witness? Then the time range is proven
  // violated (for every T there, that uncertain value breaks it).
  bool proven_on_slab(const Box& box) {
    if (c_.kind != Constraint::Kind::Bounds || last_point_.empty()) return false;
    Box slab = last_point_;
    slab[time_var()] = box[time_var()];
    const steps::Enclosure nat = steps::natural(p_, m_, slab, ws_);
    if (nat.undefined || judge(c_, nat.expr, nat.lo, nat.hi) == Judgement::Violated) return true;
    if (!nat.continuous) return false;
    std::vector<Interval> g;
    steps::Enclosure en = steps::natural_with_gradient(p_, m_, slab, ws_, g);
    en.expr = steps::mean_value(p_, m_, slab, steps::midpoint(slab), g, en.expr, ws_);
    return judge(c_, en.expr, en.lo, en.hi) == Judgement::Violated;
  }

  // A witness was found in the cell: the time range where it fails is proven
  // when it fails all along it; else the cell is split in time, down to the
  // mapping resolution, to map the violated time ranges (the budget of the
  // search bounds that effort).
  Outcome on_witness(Cell& cell, Cell& left, Cell& right) {
    const Box& box = cell.box;
    const double tlo = box[time_var()].lo(), thi = box[time_var()].hi();
    if (c_.kind == Constraint::Kind::Bounds && proven_on_slab(box)) {
      add_range(result_.violated, tlo, thi);
      add_range(result_.proven_violated, tlo, thi);
      return Outcome::Settled;
    }
    const Interval t = box[time_var()];
    const double cut = t.mid();
    if (t.width() > run_.mapping_resolution && t.lo() < cut && cut < t.hi()) {
      left = cell;
      right = cell;
      left.weight = right.weight = cell.weight / 2;
      left.box[time_var()] = Interval(t.lo(), cut);
      right.box[time_var()] = Interval(cut, t.hi());
      return Outcome::Split;
    }
    add_range(result_.violated, tlo, thi);
    return Outcome::Settled;
  }

  // The values of the expression where HC4 removed points: those points
  // satisfy the constraint, so their values lie outside the negated target.
  static Interval outside(const Interval& target) {
    if (std::isfinite(target.lo()) && !std::isfinite(target.hi())) return Interval(-Interval::inf(), target.lo());
    if (!std::isfinite(target.lo()) && std::isfinite(target.hi())) return Interval(target.hi(), Interval::inf());
    return Interval::entire();
  }

  Outcome decide(Cell& cell, Cell& left, Cell& right) {
    // The reported range is the hull, over the cells that end here, of the
    // best enclosure of each (`current`), and of the values at the points
    // that contractions removed from it (`removed`); a split leaves the rest
    // to its children.
    Interval removed = Interval::empty(), current = Interval::empty();
    auto finish = [&](Outcome o) {
      result_.range = hull(result_.range, removed);
      if (o == Outcome::Settled) result_.range = hull(result_.range, current);
      return o;
    };
    for (int round = 0; round < kRounds; ++round) {
      Box& box = cell.box;
      // 1. Natural enclosure: the cheapest proof, tried first.
      const steps::Enclosure nat = steps::natural(p_, m_, box, ws_);
      current = nat.expr;
      if (nat.undefined && witness_nowhere_defined(box)) return finish(Outcome::Settled);
      if (nat.defined && judge(c_, nat.expr, nat.lo, nat.hi) == Judgement::Satisfied) return finish(Outcome::Settled);

      // 2. Derivatives: mean-value form, centred determinant and
      // regularity, monotonicity.
      std::vector<Interval> g;
      steps::Enclosure en = steps::natural_with_gradient(p_, m_, box, ws_, g);
      const std::vector<double> mid = steps::midpoint(box);
      if (en.continuous) {
        en.expr = steps::mean_value(p_, m_, box, mid, g, en.expr, ws_);
        current = en.expr;
        if (m_.det != kNoNode) {
          const Interval sharp = intersect(en.expr, steps::centred_det(p_, m_, box, ws_));
          if (!sharp.is_empty()) en.expr = current = sharp;
          if (judge(c_, en.expr, en.lo, en.hi) == Judgement::Satisfied) return finish(Outcome::Settled);
          if (steps::centred_regular(p_, m_, box, ws_)) return finish(Outcome::Settled);
        }
        if (judge(c_, en.expr, en.lo, en.hi) == Judgement::Satisfied) return finish(Outcome::Settled);
        if (c_.kind == Constraint::Kind::Bounds) {
          for (Side side : {Side::Upper, Side::Lower}) {
            const Interval& bound = side == Side::Upper ? en.hi : en.lo;
            if (side_holds(c_, side, en.expr, bound)) continue;
            const Interval sharp = intersect(en.expr, steps::monotone(p_, m_, box, g, side, ws_));
            if (!sharp.is_empty()) en.expr = current = sharp;
          }
          if (judge(c_, en.expr, en.lo, en.hi) == Judgement::Satisfied) return finish(Outcome::Settled);
        }
      }

      // 3. Witness search at the midpoint, the worst corners, the time ends.
      if (search_witness(box, mid, g, en)) return finish(on_witness(cell, left, right));
      // A constant that may be undefined forbids every proof; where the
      // defined part satisfies the constraint no split can find a witness by
      // value either: the box stays undecided as it is.
      if (m_.maybe_undefined_constant && judge(c_, en.expr, en.lo, en.hi) == Judgement::Satisfied) {
        add_range(result_.unknown, box[time_var()].lo(), box[time_var()].hi());
        return finish(Outcome::Settled);
      }

      // 4. HC4 on the negated constraint: what it removes is proven to hold.
      // Only on a box where every operation is defined: an undefined point
      // violates the constraint, and the projections would drop it.
      if (en.defined) {
        const Interval target = negated_target(c_, en.expr, en.lo, en.hi);
        if (std::isfinite(target.lo()) || std::isfinite(target.hi())) {
          Box reduced = box;
          const bool left_over = contract(p_.dag, c_.expr, target, reduced, ws_, m_.expr_cone);
          if (!left_over || shrunk(box, reduced)) removed = hull(removed, intersect(current, outside(target)));
          if (!left_over) {
            current = Interval::empty();
            return finish(Outcome::Settled);
          }
          if (shrunk(box, reduced)) {
            box = std::move(reduced);
            continue;  // decide again on what is left
          }
        }
      }
      // 5. Bisect, or leave undecided at the resolution.
      return finish(split_or_leave(cell, g, left, right));
    }
    std::vector<Interval> g;
    current = steps::natural_with_gradient(p_, m_, cell.box, ws_, g).expr;
    return finish(split_or_leave(cell, g, left, right));
  }

  static bool shrunk(const Box& before, const Box& after) {
    for (std::size_t i = 0; i < before.size(); ++i) {
      const double wb = before[i].width(), wa = after[i].width();
      if (wa < 0.9 * wb) return true;
    }
    return false;
  }

  bool search_witness(const Box& box, const std::vector<double>& mid, const std::vector<Interval>& g,
                      const steps::Enclosure& en) {
    const double tlo = box[time_var()].lo(), thi = box[time_var()].hi();
    std::vector<double> t_lo = mid, t_hi = mid;
    t_lo[time_var()] = tlo;
    t_hi[time_var()] = thi;
    if (c_.kind == Constraint::Kind::NotZero) {
      // Candidates: the midpoint, both ends of the time range, and the
      // first-order extreme corners.
      const std::vector<std::vector<double>> candidates{mid, t_lo, t_hi, corner(box, g, Side::Upper, true),
                                                        corner(box, g, Side::Lower, true)};
      std::vector<steps::PointValue> value(candidates.size());
      std::vector<Box> where(candidates.size());
      for (std::size_t i = 0; i < candidates.size(); ++i)
        if (try_witness(candidates[i], tlo, thi, &value[i], &where[i])) return true;
      // A certified sign change on a box where the expression is continuous
      // proves a zero (intermediate value theorem on the segment).
      if (!en.continuous) return false;
      for (std::size_t i = 0; i < candidates.size(); ++i)
        for (std::size_t j = i + 1; j < candidates.size(); ++j)
          if (value[i].sign * value[j].sign < 0 && both_inside(where[i], where[j], box)) {
            record_witness(Witness{where[i], value[i].at.expr, false, false, where[j], value[j].at.expr}, 0, 0.0,
                           kNoRange, kNoRange);
            return true;
          }
      return false;
    }
    const bool upper_open = !side_holds(c_, Side::Upper, en.expr, en.hi);
    const bool lower_open = !side_holds(c_, Side::Lower, en.expr, en.lo);
    // Where some operation may be undefined, an undefined point is a
    // counterexample too: the ends of the box are where poles and domain
    // edges usually sit (log(T) at T = 0).
    if (!en.defined) {
      std::vector<double> all_lo = mid, all_hi = mid;
      for (std::uint32_t v : m_.vars) {
        all_lo[v] = box[v].lo();
        all_hi[v] = box[v].hi();
      }
      for (const std::vector<double>* x : std::initializer_list<const std::vector<double>*>{&mid, &t_lo, &t_hi, &all_lo, &all_hi})
        if (try_witness(*x, tlo, thi)) return true;
    }
    if (!upper_open && !lower_open) return false;
    if (try_witness(mid, tlo, thi)) return true;
    if (upper_open && try_witness(corner(box, g, Side::Upper, false), tlo, thi)) return true;
    if (lower_open && try_witness(corner(box, g, Side::Lower, false), tlo, thi)) return true;
    if (upper_open && try_witness(corner(box, g, Side::Upper, true), tlo, thi)) return true;
    if (lower_open && try_witness(corner(box, g, Side::Lower, true), tlo, thi)) return true;
    return false;
  }

  // `!= 0` on a box left at the resolution: its zero may sit exactly on one
  // of its time ends (a bisection point, a slice boundary), where no sign can
  // be certified. Widen the box in time beyond both ends; a sign change
  // between the ends of the widened box, on which the expression is proven
  // continuous, proves a zero inside it.
  bool sign_change_across(const Box& box) {
    if (c_.kind != Constraint::Kind::NotZero) return false;
    const Interval dom = time_domain();
    const Interval t = box[time_var()];
    double w = t.width();
    if (!(w > 0)) w = run_.resolution;
    const std::vector<double> mid = steps::midpoint(box);
    for (double k : {1.0, 4.0}) {
      const double a = std::max(dom.lo(), t.lo() - k * w), b = std::min(dom.hi(), t.hi() + k * w);
      if (!(a < b)) continue;
      Box wide = box;
      wide[time_var()] = Interval(a, b);
      if (!steps::natural(p_, m_, wide, ws_).continuous) continue;
      std::vector<double> xa = mid, xb = mid;
      xa[time_var()] = a;
      xb[time_var()] = b;
      steps::PointValue va, vb;
      Box wa, wb;
      if (try_witness(xa, a, b, &va, &wa) || try_witness(xb, a, b, &vb, &wb)) return true;
      if (va.sign * vb.sign < 0 && both_inside(wa, wb, wide)) {
        record_witness(Witness{wa, va.at.expr, false, false, wb, vb.at.expr}, 0, 0.0, a, b);
        return true;
      }
    }
    return false;
  }

  // NLopt refinement (point refinement only) of the worst point of a leaf
  // box, then certification by interval evaluation at that point.
  bool refine_witness(const Box& box, const std::vector<Interval>& g) {
    if (c_.kind == Constraint::Kind::NotZero) return false;
    for (Side side : {Side::Upper, Side::Lower}) {
      if (!has_side(c_, side)) continue;
      std::vector<double> full = corner(box, g, side, false);
      // Only the variables with room to move are optimised: COBYLA is not
      // dependable on zero-width bounds.
      std::vector<std::uint32_t> moving;
      std::vector<double> lb, ub, z, step;
      for (std::uint32_t v : m_.vars) {
        const Interval dom = p_.vars[v].inner.is_empty() ? p_.vars[v].outer : p_.vars[v].inner;
        const Interval b = intersect(box[v], dom);
        if (b.is_empty()) return false;
        full[v] = std::clamp(full[v], b.lo(), b.hi());
        if (!(b.lo() < b.hi())) continue;
        moving.push_back(v);
        lb.push_back(b.lo());
        ub.push_back(b.hi());
        z.push_back(full[v]);
        step.push_back(0.25 * (b.hi() - b.lo()));
      }
      if (moving.empty()) continue;
      const NodeId bound_node = side == Side::Upper ? c_.hi : c_.lo;
      // How far the point lies beyond the bound (positive: violated), in
      // doubles: only a guide for the search.
      auto objective = [&](const double* y) {
        for (std::size_t j = 0; j < moving.size(); ++j) full[moving[j]] = y[j];
        forward_point(p_.dag, full, ws_, m_.cone);
        const double e = ws_.point[c_.expr];
        const double bound = ws_.point[bound_node];
        const double r = side == Side::Upper ? e - bound : bound - e;
        return std::isfinite(r) ? r : -1e300;
      };
      run_cobyla(objective, lb, ub, step, z);
      for (std::size_t j = 0; j < moving.size(); ++j) full[moving[j]] = z[j];
      const double tlo = box[time_var()].lo(), thi = box[time_var()].hi();
      if (try_witness(full, tlo, thi)) return true;
    }
    return false;
  }

  // NLopt's COBYLA (derivative-free, bounded), maximising f from z, with a
  // small evaluation budget (no time budget: results must not depend on the
  // machine load); z ends at its best point. Failures are
  // harmless: whatever point comes out is certified (or not) afterwards.
  template <class F>
  static void run_cobyla(F& f, const std::vector<double>& lb, const std::vector<double>& ub,
                         const std::vector<double>& step, std::vector<double>& z) {
    try {
      nlopt::opt opt(nlopt::LN_COBYLA, static_cast<unsigned>(z.size()));
      opt.set_lower_bounds(lb);
      opt.set_upper_bounds(ub);
      opt.set_initial_step(step);
      opt.set_maxeval(static_cast<int>(40 + 8 * z.size()));
      opt.set_xtol_rel(1e-15);
      opt.set_max_objective(
          [](unsigned, const double* y, double*, void* data) -> double { return (*static_cast<F*>(data))(y); },
          &f);
      double best = 0;
      opt.optimize(z, best);
    } catch (const std::exception&) {
    }
  }

  Outcome split_or_leave(Cell& cell, const std::vector<Interval>& g, Cell& left, Cell& right) {
    const Box& box = cell.box;
    // Choose the variable whose contribution to the enclosure (smear:
    // |derivative| x width) is largest; tolerances are eligible down to a
    // share of their domain. When that variable is time and time is at the
    // resolution, the box is left undecided as it is: splitting the
    // tolerances instead would not help much and would cost far more, so a
    // coarser resolution is never slower.
    int best = -1;
    double best_score = -1;
    bool time_at_resolution = false;
    for (std::size_t j = 0; j < m_.vars.size(); ++j) {
      const std::uint32_t v = m_.vars[j];
      const double w = box[v].width();
      const double dom = p_.vars[v].outer.width();
      // A range of two adjacent doubles cannot be split.
      const double cut = box[v].mid();
      if (w <= 0 || !(box[v].lo() < cut && cut < box[v].hi())) continue;
      if (v != time_var() && (cell.uncertain_splits >= kMaxUncertainSplits || w <= dom * kUncertainMinShare)) continue;
      // Without a derivative, time goes first (along it the constraint
      // changes most; tolerances are small perturbations), then the
      // relatively widest range.
      double score = g.size() == m_.vars.size() && g[j].is_bounded() ? g[j].mag() * w : Interval::inf();
      if (!std::isfinite(score)) score = v == time_var() ? 1e307 : 1e300 * (dom > 0 && std::isfinite(dom) ? w / dom : 1.0);
      if (score > best_score) {
        best_score = score;
        best = static_cast<int>(v);
        time_at_resolution = v == time_var() && w <= run_.resolution;
      }
    }
    if (time_at_resolution) best = -1;
    if (best < 0) {
      if (refine_witness(box, g)) {
        add_range(result_.violated, box[time_var()].lo(), box[time_var()].hi());
        if (proven_on_slab(box)) add_range(result_.proven_violated, box[time_var()].lo(), box[time_var()].hi());
      } else if (!sign_change_across(box)) {
        add_range(result_.unknown, box[time_var()].lo(), box[time_var()].hi());
      }
      return Outcome::Settled;
    }
    const Interval b = box[best];
    const double cut = b.mid();
    left = cell;
    right = cell;
    left.weight = right.weight = cell.weight / 2;
    left.box[best] = Interval(b.lo(), cut);
    right.box[best] = Interval(cut, b.hi());
    if (static_cast<std::size_t>(best) != time_var()) {
      ++left.uncertain_splits;
      ++right.uncertain_splits;
    }
    return Outcome::Split;
  }

  RunState& run_;
  const Problem& p_;
  const ConstraintPlan& plan_;
  const steps::ConstraintModel& m_;
  const Constraint& c_;
  Workspace& ws_;
  SliceResult result_;
  Box last_point_;  // the last certified witness point (for proven_on_slab)
};

// A constraint's model and its box budgets. The budget is set in boxes for a
// leg-sized constraint (about 100 nodes, 10 variables) and shrinks with the
// cost of a box: a 6x6 determinant over 40 tolerances costs fifty times more
// per box.
ConstraintPlan make_plan(const Problem& p, const Constraint& c, const VerifyOptions& o) {
  ConstraintPlan plan;
  plan.model = steps::make_model(p, c);
  const steps::ConstraintModel& m = plan.model;
  const double per_box = static_cast<double>(m.cone.size()) * static_cast<double>(m.vars.size() + 1);
  const double scale = std::min(1.0, 1000.0 / std::max(per_box, 1.0));
  // An explicit --max-boxes is the budget as given; the default is scaled by
  // the cost of a box, with a floor of 1000 boxes per time slice.
  plan.max_boxes = o.max_boxes_per_constraint > 0
                       ? o.max_boxes_per_constraint
                       : std::max<std::size_t>(1000 * kTimeSlices, static_cast<std::size_t>(kDefaultMaxBoxes * scale));
  plan.mapping_budget = std::max<std::size_t>(64, static_cast<std::size_t>(kMappingBoxes * scale));
  return plan;
}

}  // namespace

namespace {

// The fixed time slices of [lo, hi]: interpolated as lo (1 - f) + hi f, which
// cannot overflow however wide the range, kept inside it and increasing.
std::vector<Interval> time_slices(const Interval& time) {
  std::vector<double> cuts{time.lo()};
  for (int s = 1; s < kTimeSlices; ++s) {
    const double f = static_cast<double>(s) / kTimeSlices;
    const double x = std::clamp(time.lo() * (1 - f) + time.hi() * f, time.lo(), time.hi());
    if (x > cuts.back() && x < time.hi()) cuts.push_back(x);
  }
  cuts.push_back(time.hi());
  std::vector<Interval> slices;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) slices.emplace_back(cuts[i], cuts[i + 1]);
  return slices;
}

// Joins a thread when the scope ends, however it ends (an exception must
// not destroy a joinable std::thread: that aborts the process).
class JoinGuard {
 public:
  explicit JoinGuard(std::vector<std::thread>& threads) : threads_(threads) {}
  ~JoinGuard() {
    for (auto& t : threads_)
      if (t.joinable()) t.join();
  }
  JoinGuard(const JoinGuard&) = delete;
  JoinGuard& operator=(const JoinGuard&) = delete;

 private:
  std::vector<std::thread>& threads_;
};

}  // namespace

VerifyReport verify(const Problem& problem, const VerifyOptions& options) {
  RunState run(problem, options);
  run.start = Clock::now();
  if (options.time_limit > 0) {
    run.has_deadline = true;
    run.deadline = run.start + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(options.time_limit));
  }
  const Interval time = problem.vars[problem.time_var].outer;
  // 1e-6 of the width, computed without overflow for the widest ranges.
  run.resolution = options.resolution > 0 ? options.resolution : 1e-6 * time.hi() - 1e-6 * time.lo();
  run.mapping_resolution = std::max(run.resolution, kMappingShare * time.hi() - kMappingShare * time.lo());

  std::vector<ConstraintPlan> plans;
  plans.reserve(problem.constraints.size());
  for (const auto& c : problem.constraints) plans.push_back(make_plan(problem, c, options));

  // Fixed time slices: the same tasks whatever the thread count.
  const std::vector<Interval> slices = time_slices(time);
  const std::size_t n_tasks = plans.size() * slices.size();
  std::vector<SliceResult> results(n_tasks);
  const Box domain = problem.domain();

  // The whole domain first: a constraint that its first box settles costs
  // one box; only the others are sliced (in the calling thread, in the
  // spec's order, so the result never depends on the threads).
  std::vector<SliceResult> probed(plans.size());
  std::vector<char> sliced(plans.size(), 1);
  {
    Workspace ws(problem.dag);
    const double weight = 1.0 / static_cast<double>(std::max<std::size_t>(1, plans.size()));
    for (std::size_t ci = 0; ci < plans.size() && !run.should_stop(); ++ci) {
      bool settled = false;
      probed[ci] = Search(run, plans[ci], ws).probe(domain, settled);
      if (settled) {
        sliced[ci] = 0;
        run.add_decided(weight);
      }
    }
  }

  unsigned threads = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());

  // The first exception of any worker stops the run and is rethrown once
  // every thread has been joined.
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto fail = [&](std::exception_ptr e) {
    {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = e;
    }
    run.request_stop("internal error");
  };

  // The monitor sleeps on a condition variable, so that a short run does not
  // wait for its next tick to end.
  bool monitoring = true;
  std::mutex monitor_mutex;
  std::condition_variable monitor_wake;
  std::vector<std::thread> monitor;
  auto stop_monitor = [&] {
    {
      std::lock_guard<std::mutex> lock(monitor_mutex);
      monitoring = false;
    }
    monitor_wake.notify_all();
  };
  {
    JoinGuard join_monitor(monitor);
    // No thread at all when the probes decided everything (an easy question
    // pays no thread start-up).
    const bool any_sliced = std::find(sliced.begin(), sliced.end(), 1) != sliced.end();
    if (options.progress && any_sliced) {
      monitor.emplace_back([&] {
        try {
          std::unique_lock<std::mutex> lock(monitor_mutex);
          while (monitoring) {
            monitor_wake.wait_for(lock, std::chrono::milliseconds(200));
            if (!monitoring) break;
            VerifyProgress pr;
            pr.fraction_done = run.decided.load();
            pr.boxes = run.total_boxes.load();
            pr.seconds = std::chrono::duration<double>(Clock::now() - run.start).count();
            options.progress(pr);
          }
        } catch (...) {
          fail(std::current_exception());
        }
      });
    }

    // Tasks are claimed from a shared counter in the order of the spec file
    // (an interrupted run has proven the first constraints). The calling
    // thread starts at once; the other workers are started only if the run
    // outlasts 1 ms, so a small question pays no thread start-up. Which
    // thread runs a task, and when, never changes its result.
    std::atomic<std::size_t> next_task{0};
    const double slice_weight =
        1.0 / (static_cast<double>(slices.size()) * static_cast<double>(std::max<std::size_t>(1, plans.size())));
    auto run_task = [&](std::size_t t, Workspace& ws) {
      const std::size_t ci = t / slices.size(), si = t % slices.size();
      if (!sliced[ci]) return;
      Box root = domain;
      root[problem.time_var] = slices[si];
      Search search(run, plans[ci], ws);
      // The probe's box is counted against the first slice's share.
      std::size_t budget = plans[ci].slice_budget(si, slices.size());
      if (si == 0 && budget > 0) --budget;
      results[t] = search.run(root, budget, slice_weight);
    };
    auto drain = [&](Workspace& ws) {
      for (std::size_t k; (k = next_task.fetch_add(1)) < n_tasks;) run_task(k, ws);
    };
    {
    std::vector<std::thread> workers;
    JoinGuard join_workers(workers);  // after the catch below has stopped the run
    try {
      Workspace ws(problem.dag);
      for (std::size_t k; (k = next_task.load()) < n_tasks;) {
        if (threads > 1 && workers.empty() && Clock::now() - run.start > std::chrono::milliseconds(1)) {
          for (unsigned w = 1; w < threads; ++w)
            workers.emplace_back([&] {
              try {
                Workspace mine(problem.dag);
                drain(mine);
              } catch (...) {
                fail(std::current_exception());
                next_task.store(n_tasks);
              }
            });
        }
        if (!workers.empty()) {
          drain(ws);
        } else if (next_task.compare_exchange_strong(k, k + 1)) {
          run_task(k, ws);  // one task at a time until the workers exist
        }
      }
    } catch (...) {
      next_task.store(n_tasks);
      fail(std::current_exception());
    }
    }  // joins the workers
    stop_monitor();
  }  // joins the monitor
  if (failure) std::rethrow_exception(failure);

  // Sign changes over the whole time range, for the `!=` constraints whose
  // slices found no witness.
  std::vector<SliceResult> whole(plans.size());
  {
    Workspace ws(problem.dag);
    for (std::size_t ci = 0; ci < plans.size(); ++ci) {
      bool found = probed[ci].witness.has_value();
      for (std::size_t si = 0; si < slices.size(); ++si) found |= results[ci * slices.size() + si].witness.has_value();
      if (!found) whole[ci] = Search(run, plans[ci], ws).sign_change_over(domain);
    }
  }

  VerifyReport report;
  bool any_violated = false, any_unknown = false;
  for (std::size_t ci = 0; ci < plans.size(); ++ci) {
    ConstraintReport cr;
    cr.name = problem.constraints[ci].name;
    cr.vars = plans[ci].model.vars;
    cr.max_boxes = plans[ci].max_boxes;
    double best = -Interval::inf();
    // The constraint's results: its probe, and its slices when the probe did
    // not settle it.
    std::vector<SliceResult*> parts;
    if (sliced[ci])
      for (std::size_t si = 0; si < slices.size(); ++si) parts.push_back(&results[ci * slices.size() + si]);
    parts.push_back(&probed[ci]);
    for (SliceResult* part : parts) {
      SliceResult& r = *part;
      cr.boxes += r.boxes;
      cr.budget_exhausted |= r.budget_exhausted;
      cr.mapping_stopped |= r.mapping_stopped;
      cr.range = hull(cr.range, r.range);
      cr.violated.insert(cr.violated.end(), r.violated.begin(), r.violated.end());
      cr.proven_violated.insert(cr.proven_violated.end(), r.proven_violated.begin(), r.proven_violated.end());
      cr.unknown.insert(cr.unknown.end(), r.unknown.begin(), r.unknown.end());
      if (r.witness && (!cr.witness || better_witness(*r.witness, r.excess, *cr.witness, best, problem.time_var))) {
        cr.witness = r.witness;
        best = r.excess;
        cr.excess = r.excess;
        cr.broken_bound = r.broken;
      }
    }
    if (!cr.witness && whole[ci].witness) {
      cr.witness = whole[ci].witness;
      cr.violated.insert(cr.violated.end(), whole[ci].violated.begin(), whole[ci].violated.end());
    }
    // A witness whose box was split for mapping, when no part of it settled
    // with a counterexample: its own instants (a sign change: the instants
    // between which the zero lies).
    if (cr.witness && cr.violated.empty()) {
      const double t = cr.witness->point[problem.time_var].mid();
      const double u = cr.witness->other ? cr.witness->other->at(problem.time_var).mid() : t;
      cr.violated.push_back({std::min(t, u), std::max(t, u)});
    }
    merge_ranges(cr.violated);
    merge_ranges(cr.proven_violated);
    merge_ranges(cr.unknown);
    if (cr.witness) cr.verdict = Verdict::Violated;
    else if (!cr.unknown.empty()) cr.verdict = Verdict::Unknown;
    else cr.verdict = Verdict::Safe;
    any_violated |= cr.verdict == Verdict::Violated;
    any_unknown |= cr.verdict == Verdict::Unknown;
    report.boxes += cr.boxes;
    report.constraints.push_back(std::move(cr));
  }
  report.verdict = any_violated ? Verdict::Violated : any_unknown ? Verdict::Unknown : Verdict::Safe;
  report.stopped = run.stop.load();
  report.stop_reason = run.stop_reason;
  report.seconds = std::chrono::duration<double>(Clock::now() - run.start).count();
  return report;
}

}  // namespace ivm
