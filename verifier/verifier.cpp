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

#include "core/linalg.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cmath>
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

// What one constraint needs, computed once.
struct ConstraintModel {
  const Constraint* c = nullptr;
  std::vector<NodeId> cone;        // expr, lo and hi
  std::vector<NodeId> expr_cone;   // expr only (HC4 root)
  std::vector<std::uint32_t> vars; // variables the constraint depends on
  int det_n = 0;                   // expr is det of an n x n matrix (for != 0)
  std::size_t slice_budget = 0;    // boxes one time slice may process
  std::size_t mapping_budget = 0;  // further boxes once the slice holds a witness
};

// Shared by all searches of one run.
struct RunState {
  const Problem& problem;
  const VerifyOptions& options;
  double resolution = 0;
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

struct SliceResult {
  std::vector<TimeRange> violated, unknown;
  std::optional<Witness> witness;
  double excess = -Interval::inf();
  int broken = 0;
  Interval range = Interval::empty();
  std::size_t boxes = 0;
  bool budget_exhausted = false;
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

struct Node_ {
  Box box;
  int uncertain_splits = 0;
  double weight = 1;  // share of the run's (constraint x box) volume, for progress
};

// The search of one constraint over one time slice.
class Search {
 public:
  Search(RunState& run, const ConstraintModel& model, Workspace& ws)
      : run_(run), p_(run.problem), m_(model), c_(*model.c), ws_(ws) {}

  SliceResult run(const Box& root) {
    std::vector<Node_> stack;
    stack.push_back({root, 0, 1.0 / (kTimeSlices * static_cast<double>(p_.constraints.size()))});
    std::size_t budget = m_.slice_budget;
    bool mapping = false;
    while (!stack.empty()) {
      Node_ node = std::move(stack.back());
      stack.pop_back();
      // The box budget is per task (constraint x slice), so that where it
      // runs out never depends on the other threads. Once the slice holds a
      // witness, the verdict is settled and only a bounded effort goes on
      // mapping the violated time ranges.
      const bool over_budget = result_.boxes >= budget;
      if (over_budget) result_.budget_exhausted = true;
      if (over_budget || run_.should_stop()) {
        leave_undecided(node.box, false);
        while (!stack.empty()) {
          leave_undecided(stack.back().box, false);
          stack.pop_back();
        }
        break;
      }
      if (result_.witness && !mapping) {
        mapping = true;
        budget = std::min(budget, result_.boxes + m_.mapping_budget);
      }
      ++result_.boxes;
      run_.total_boxes.fetch_add(1, std::memory_order_relaxed);
      Node_ left, right;
      const Outcome o = decide(node, left, right);
      if (o == Outcome::Split) {
        stack.push_back(std::move(right));  // the earlier half first: depth-first in time order
        stack.push_back(std::move(left));
      } else {
        run_.add_decided(node.weight);
      }
    }
    return std::move(result_);
  }

 private:
  enum class Outcome { Settled, Split };

  const Interval& val(NodeId id) const { return ws_.values[id]; }

  // Bounds of the constraint from the current ws.values.
  bool has_lo() const { return c_.lo != kNoNode; }
  bool has_hi() const { return c_.hi != kNoNode; }

  bool upper_holds(const Interval& e, const Interval& H) const {
    return !has_hi() || (c_.hi_strict ? e.hi() < H.lo() : e.hi() <= H.lo());
  }
  bool lower_holds(const Interval& e, const Interval& L) const {
    return !has_lo() || (c_.lo_strict ? e.lo() > L.hi() : e.lo() >= L.hi());
  }
  bool upper_broken(const Interval& e, const Interval& H) const {
    return has_hi() && (c_.hi_strict ? e.lo() >= H.hi() : e.lo() > H.hi());
  }
  bool lower_broken(const Interval& e, const Interval& L) const {
    return has_lo() && (c_.lo_strict ? e.hi() <= L.lo() : e.hi() < L.lo());
  }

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

  // Certified evaluation at a point. Returns the expression's enclosure and
  // fills the bounds' enclosures.
  Interval eval_at(const Box& w, Interval& L, Interval& H) {
    forward(p_.dag, w, ws_, m_.cone);
    L = has_lo() ? val(c_.lo) : Interval::entire();
    H = has_hi() ? val(c_.hi) : Interval::entire();
    return val(c_.expr);
  }

  // Tries a candidate point; records a witness if it is certified. For
  // `!= 0`, reports the sign of a certified non-zero value via `sign`.
  bool try_witness(const std::vector<double>& x, const Box& box, int* sign = nullptr,
                   Box* where = nullptr, Interval* value = nullptr) {
    const Box w = witness_box(x);
    Interval L, H;
    const Interval e = eval_at(w, L, H);
    const double tlo = box[p_.time_var].lo(), thi = box[p_.time_var].hi();
    if (e.is_empty()) {  // certainly undefined at a real point of the domain
      record_witness(w, e, true, 0, Interval::inf(), tlo, thi);
      return true;
    }
    if (c_.kind == Constraint::Kind::NotZero) {
      if (e.lo() == 0.0 && e.hi() == 0.0) {
        record_witness(w, e, false, 0, 0.0, tlo, thi);
        return true;
      }
      if (sign) *sign = e.lo() > 0 ? 1 : e.hi() < 0 ? -1 : 0;
      if (where) *where = w;
      if (value) *value = e;
      return false;
    }
    if (upper_broken(e, H)) {
      record_witness(w, e, false, +1, e.lo() - H.hi(), tlo, thi);
      return true;
    }
    if (lower_broken(e, L)) {
      record_witness(w, e, false, -1, L.lo() - e.hi(), tlo, thi);
      return true;
    }
    return false;
  }

  void record_witness(const Box& w, const Interval& e, bool undefined, int broken, double excess,
                      double tlo, double thi) {
    add_range(result_.violated, tlo, thi);
    if (!result_.witness || excess > result_.excess) {
      result_.witness = Witness{w, e, undefined, std::nullopt, Interval()};
      result_.excess = excess;
      result_.broken = broken;
    }
  }

  void leave_undecided(const Box& box, bool evaluated) {
    if (!evaluated) {
      forward(p_.dag, box, ws_, m_.cone);
      result_.range = hull(result_.range, val(c_.expr));
    }
    add_range(result_.unknown, box[p_.time_var].lo(), box[p_.time_var].hi());
  }

  std::vector<double> midpoint(const Box& box) const {
    std::vector<double> x(box.size());
    for (std::size_t i = 0; i < box.size(); ++i) x[i] = box[i].mid();
    return x;
  }

  // The corner of `box` where the expression is largest (dir = +1) or
  // smallest (dir = -1) to first order; time stays at the midpoint unless
  // `move_time` (an end of the time range can be the only violating instant).
  std::vector<double> corner(const Box& box, const std::vector<Interval>& g, int dir,
                             bool move_time = false) const {
    std::vector<double> x = midpoint(box);
    for (std::size_t j = 0; j < m_.vars.size(); ++j) {
      const std::uint32_t v = m_.vars[j];
      if (v == p_.time_var && !move_time) continue;
      const double s = g[j].is_empty() || !g[j].is_bounded() ? 0.0 : g[j].mid() * dir;
      if (s > 0) x[v] = box[v].hi();
      else if (s < 0) x[v] = box[v].lo();
    }
    return x;
  }

  // Mean-value enclosure f(m) + g . (box - m), intersected with `natural`.
  Interval mean_value(const Box& box, const std::vector<double>& m, const std::vector<Interval>& g,
                      const Interval& natural) {
    Interval L, H;
    const Interval fm = eval_at(witness_box_exact(m), L, H);
    if (fm.is_empty()) return natural;
    RoundingUpward up;
    Interval acc = fm;
    for (std::size_t j = 0; j < m_.vars.size(); ++j) {
      const std::uint32_t v = m_.vars[j];
      acc += g[j] * (box[v] - Interval(m[v]));
    }
    const Interval r = intersect(acc, natural);
    return r.is_empty() ? natural : r;
  }

  // The degenerate box at m (no clamping: m is inside the current box).
  static Box witness_box_exact(const std::vector<double>& m) {
    Box b(m.size());
    for (std::size_t i = 0; i < m.size(); ++i) b[i] = Interval(m[i]);
    return b;
  }

  // Upper (dir = +1) or lower (dir = -1) bound of the expression over `box`,
  // using monotonicity: each variable whose partial derivative has a constant
  // sign is pinned to the end where the expression is largest (smallest).
  Interval monotone_bound(const Box& box, const std::vector<Interval>& g, int dir) {
    Box reduced = box;
    bool pinned = false;
    for (std::size_t j = 0; j < m_.vars.size(); ++j) {
      const std::uint32_t v = m_.vars[j];
      if (g[j].is_empty() || box[v].is_degenerate()) continue;
      if (g[j].lo() * dir >= 0) { reduced[v] = Interval(dir > 0 ? box[v].hi() : box[v].lo()); pinned = true; }
      else if (g[j].hi() * dir <= 0) { reduced[v] = Interval(dir > 0 ? box[v].lo() : box[v].hi()); pinned = true; }
    }
    if (!pinned) return Interval::entire();
    Interval L, H;
    const Interval natural = eval_at(reduced, L, H);
    if (!ws_.domain_ok) return Interval::entire();
    return mean_value(reduced, midpoint(reduced), g, natural);
  }

  // Gradient of the expression w.r.t. m_.vars over `box` (reverse mode: one
  // sweep whatever the number of tolerances), and the values.
  std::vector<Interval> gradient(const Box& box) {
    std::vector<Interval> g;
    reverse_gradient(p_.dag, box, ws_, m_.cone, c_.expr, m_.vars, g);
    return g;
  }

  Outcome decide(Node_& node, Node_& left, Node_& right) {
    for (int round = 0; round < 4; ++round) {
      Box& box = node.box;
      // 1. Natural enclosure: the cheapest proof, tried first.
      forward(p_.dag, box, ws_, m_.cone);
      if (ws_.domain_ok) {
        const Interval L0 = has_lo() ? val(c_.lo) : Interval::entire();
        const Interval H0 = has_hi() ? val(c_.hi) : Interval::entire();
        if (settled_by(val(c_.expr), L0, H0, box)) return Outcome::Settled;
      }
      // Then the derivatives (their pass recomputes the same values).
      const std::vector<Interval> g = gradient(box);
      const bool defined = ws_.domain_ok;
      const bool continuous = ws_.continuous;
      Interval e = val(c_.expr);
      const Interval L = has_lo() ? val(c_.lo) : Interval::entire();
      const Interval H = has_hi() ? val(c_.hi) : Interval::entire();

      // 2. Mean-value form (needs continuity), then monotonicity.
      const std::vector<double> mid = midpoint(box);
      if (defined && continuous) {
        e = mean_value(box, mid, g, e);
        if (m_.det_n > 0 && centred_regular(box, mid, g)) {
          result_.range = hull(result_.range, e);
          return Outcome::Settled;
        }
        if (settled_by(e, L, H, box)) return Outcome::Settled;
        if (c_.kind == Constraint::Kind::Bounds) {
          Interval e2 = e;
          if (has_hi() && !upper_holds(e2, H)) e2 = Interval(e2.lo(), std::min(e2.hi(), monotone_bound(box, g, +1).hi()));
          if (has_lo() && !lower_holds(e2, L)) e2 = Interval(std::max(e2.lo(), monotone_bound(box, g, -1).lo()), e2.hi());
          e = e2;
          if (settled_by(e, L, H, box)) return Outcome::Settled;
        }
      }
      result_.range = hull(result_.range, e);

      // 3. Witness search at the midpoint and the worst corners.
      if (search_witness(box, mid, g, defined && continuous, e, L, H)) return Outcome::Settled;

      // 4. HC4 on the negated constraint: what it removes is proven to hold.
      if (defined) {
        Interval target = Interval::entire();
        const bool hi_open = has_hi() && !upper_holds(e, H);
        const bool lo_open = has_lo() && !lower_holds(e, L);
        if (c_.kind == Constraint::Kind::NotZero) target = Interval(0.0);
        else if (hi_open && !lo_open) target = Interval(H.lo(), Interval::inf());
        else if (lo_open && !hi_open) target = Interval(-Interval::inf(), L.hi());
        if (target.lo() != -Interval::inf() || target.hi() != Interval::inf()) {
          Box contracted = box;
          if (!contract(p_.dag, c_.expr, target, contracted, ws_, m_.expr_cone)) return Outcome::Settled;
          if (shrunk(box, contracted)) {
            box = std::move(contracted);
            continue;  // decide again on what is left
          }
        }
      }

      // 5. Bisect, or leave undecided at the resolution.
      return split_or_leave(node, g, left, right);
    }
    std::vector<Interval> g = gradient(node.box);
    result_.range = hull(result_.range, val(c_.expr));
    return split_or_leave(node, g, left, right);
  }

  static bool shrunk(const Box& before, const Box& after) {
    for (std::size_t i = 0; i < before.size(); ++i) {
      const double wb = before[i].width(), wa = after[i].width();
      if (wa < 0.9 * wb) return true;
    }
    return false;
  }

  // Does the enclosure `e` prove the constraint over the box?
  bool settled_by(const Interval& e, const Interval& L, const Interval& H, const Box& box) {
    bool proven = false;
    if (c_.kind == Constraint::Kind::NotZero) proven = !e.contains_zero() && !e.is_empty();
    else proven = upper_holds(e, H) && lower_holds(e, L);
    if (proven) result_.range = hull(result_.range, e);
    return proven;
  }

  // det(K(p)) != 0 over the box by the regularity of the centred,
  // preconditioned parametric matrix (seed paper, section 5).
  bool centred_regular(const Box& box, const std::vector<double>& mid, const std::vector<Interval>&) {
    const Node& n = p_.dag.node(c_.expr);
    const int k = n.k;
    const auto args = p_.dag.args(n);
    const std::size_t nv = m_.vars.size();
    // The entries' own gradients over the box: forward mode.
    forward_gradient(p_.dag, box, ws_, m_.cone, m_.vars);
    std::vector<IMatrix> dK(nv, IMatrix(k, k));
    for (std::size_t j = 0; j < nv; ++j)
      for (int r = 0; r < k; ++r)
        for (int s = 0; s < k; ++s) dK[j](r, s) = ws_.grad[static_cast<std::size_t>(args[r * k + s]) * nv + j];
    Interval L, H;
    eval_at(witness_box_exact(mid), L, H);
    IMatrix Km(k, k);
    for (int r = 0; r < k; ++r)
      for (int s = 0; s < k; ++s) Km(r, s) = val(args[r * k + s]);
    std::vector<Interval> dev(nv);
    {
      RoundingUpward up;
      for (std::size_t j = 0; j < nv; ++j) dev[j] = box[m_.vars[j]] - Interval(mid[m_.vars[j]]);
      return is_regular_centered(Km, dK, dev);
    }
  }

  bool search_witness(const Box& box, const std::vector<double>& mid, const std::vector<Interval>& g,
                      bool continuous, const Interval& e, const Interval& L, const Interval& H) {
    if (c_.kind == Constraint::Kind::NotZero) {
      // Candidates: the midpoint, both ends of the time range, and the
      // first-order extreme corners.
      std::vector<std::vector<double>> candidates{mid};
      std::vector<double> t_lo = mid, t_hi = mid;
      t_lo[p_.time_var] = box[p_.time_var].lo();
      t_hi[p_.time_var] = box[p_.time_var].hi();
      candidates.push_back(t_lo);
      candidates.push_back(t_hi);
      candidates.push_back(corner(box, g, +1, true));
      candidates.push_back(corner(box, g, -1, true));
      std::vector<int> signs(candidates.size(), 0);
      std::vector<Box> where(candidates.size());
      std::vector<Interval> value(candidates.size());
      for (std::size_t i = 0; i < candidates.size(); ++i)
        if (try_witness(candidates[i], box, &signs[i], &where[i], &value[i])) return true;
      // A certified sign change on a box where the expression is continuous
      // proves a zero (intermediate value theorem on the segment).
      if (!continuous) return false;
      for (std::size_t i = 0; i < candidates.size(); ++i)
        for (std::size_t j = i + 1; j < candidates.size(); ++j)
          if (signs[i] * signs[j] < 0) {
            const double tlo = box[p_.time_var].lo(), thi = box[p_.time_var].hi();
            add_range(result_.violated, tlo, thi);
            if (!result_.witness) {
              result_.witness = Witness{where[i], value[i], false, where[j], value[j]};
              result_.excess = 0;
              result_.broken = 0;
            }
            return true;
          }
      return false;
    }
    const bool up_possible = has_hi() && !upper_holds(e, H);
    const bool lo_possible = has_lo() && !lower_holds(e, L);
    if (!up_possible && !lo_possible) return false;
    if (try_witness(mid, box)) return true;
    if (up_possible && try_witness(corner(box, g, +1), box)) return true;
    if (lo_possible && try_witness(corner(box, g, -1), box)) return true;
    if (up_possible && try_witness(corner(box, g, +1, true), box)) return true;
    if (lo_possible && try_witness(corner(box, g, -1, true), box)) return true;
    return false;
  }

  // NLopt refinement (point refinement only) of the worst point of a leaf
  // box, then certification by interval evaluation at that point.
  bool refine_witness(const Box& box, const std::vector<Interval>& g) {
    if (c_.kind == Constraint::Kind::NotZero) return false;
    for (int dir : {+1, -1}) {
      if (dir > 0 && !has_hi()) continue;
      if (dir < 0 && !has_lo()) continue;
      std::vector<double> full = corner(box, g, dir);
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
      auto objective = [&](const double* y) {
        for (std::size_t j = 0; j < moving.size(); ++j) full[moving[j]] = y[j];
        forward_point(p_.dag, full, ws_, m_.cone);
        const double e = ws_.point[c_.expr];
        const double bound = dir > 0 ? ws_.point[c_.hi] : ws_.point[c_.lo];
        const double r = dir > 0 ? e - bound : bound - e;
        return std::isfinite(r) ? r : -1e300;
      };
      run_cobyla(objective, lb, ub, step, z);
      for (std::size_t j = 0; j < moving.size(); ++j) full[moving[j]] = z[j];
      if (try_witness(full, box)) return true;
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

  Outcome split_or_leave(Node_& node, const std::vector<Interval>& g, Node_& left, Node_& right) {
    const Box& box = node.box;
    // Choose the variable whose contribution to the enclosure (smear:
    // |derivative| x width) is largest; time is eligible down to the
    // resolution, tolerances down to a share of their domain.
    int best = -1;
    double best_score = -1;
    for (std::size_t j = 0; j < m_.vars.size(); ++j) {
      const std::uint32_t v = m_.vars[j];
      const double w = box[v].width();
      const double dom = p_.vars[v].outer.width();
      // A range of two adjacent doubles cannot be split.
      const double cut = box[v].mid();
      if (w <= 0 || !(box[v].lo() < cut && cut < box[v].hi())) continue;
      if (v == p_.time_var) {
        if (w <= run_.resolution) continue;
      } else {
        if (node.uncertain_splits >= kMaxUncertainSplits || w <= dom * kUncertainMinShare) continue;
      }
      // Without a derivative, time goes first (along it the constraint
      // changes most; tolerances are small perturbations), then the
      // relatively widest range.
      double score = g.size() == m_.vars.size() && g[j].is_bounded() ? g[j].mag() * w : Interval::inf();
      if (!std::isfinite(score)) score = v == p_.time_var ? 1e307 : 1e300 * (dom > 0 ? w / dom : 1.0);
      if (score > best_score) {
        best_score = score;
        best = static_cast<int>(v);
      }
    }
    if (best < 0) {
      if (!refine_witness(box, g)) leave_undecided(box, true);
      return Outcome::Settled;
    }
    const Interval b = box[best];
    const double cut = b.mid();
    left = node;
    right = node;
    left.weight = right.weight = node.weight / 2;
    left.box[best] = Interval(b.lo(), cut);
    right.box[best] = Interval(cut, b.hi());
    if (static_cast<std::size_t>(best) != p_.time_var) {
      ++left.uncertain_splits;
      ++right.uncertain_splits;
    }
    return Outcome::Split;
  }

  RunState& run_;
  const Problem& p_;
  const ConstraintModel& m_;
  const Constraint& c_;
  Workspace& ws_;
  SliceResult result_;
};

ConstraintModel make_model(const Problem& p, const Constraint& c, const VerifyOptions& o) {
  ConstraintModel m;
  m.c = &c;
  std::vector<NodeId> roots{c.expr};
  if (c.lo != kNoNode) roots.push_back(c.lo);
  if (c.hi != kNoNode) roots.push_back(c.hi);
  m.cone = cone(p.dag, roots);
  m.expr_cone = cone(p.dag, std::span<const NodeId>(&c.expr, 1));
  for (NodeId id : m.cone)
    if (p.dag.node(id).op == Op::Var) m.vars.push_back(static_cast<std::uint32_t>(p.dag.node(id).k));
  std::sort(m.vars.begin(), m.vars.end());
  if (c.kind == Constraint::Kind::NotZero && p.dag.node(c.expr).op == Op::Det) m.det_n = p.dag.node(c.expr).k;
  // The budget is set in boxes for a leg-sized constraint (about 100 nodes,
  // 10 variables) and shrinks with the cost of a box: a 6x6 determinant over
  // 40 tolerances costs fifty times more per box.
  const double per_box = static_cast<double>(m.cone.size()) * static_cast<double>(m.vars.size() + 1);
  const double scale = std::min(1.0, 1000.0 / std::max(per_box, 1.0));
  m.slice_budget = std::max<std::size_t>(
      1000, static_cast<std::size_t>(static_cast<double>(o.max_boxes_per_constraint) * scale / kTimeSlices));
  m.mapping_budget = std::max<std::size_t>(64, static_cast<std::size_t>(kMappingBoxes * scale));
  return m;
}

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
  run.resolution = options.resolution > 0 ? options.resolution : 1e-6 * time.width();

  std::vector<ConstraintModel> models;
  models.reserve(problem.constraints.size());
  for (const auto& c : problem.constraints) models.push_back(make_model(problem, c, options));

  // Fixed time slices: the same tasks whatever the thread count.
  std::vector<Interval> slices;
  for (int s = 0; s < kTimeSlices; ++s) {
    const double lo = s == 0 ? time.lo() : time.lo() + time.width() * s / kTimeSlices;
    const double hi = s == kTimeSlices - 1 ? time.hi() : time.lo() + time.width() * (s + 1) / kTimeSlices;
    slices.emplace_back(lo, hi);
  }
  const std::size_t n_tasks = models.size() * slices.size();
  std::vector<SliceResult> results(n_tasks);
  const Box domain = problem.domain();

  unsigned threads = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  // The monitor sleeps on a condition variable, so that a short run does not
  // wait for its next tick to end.
  bool monitoring = true;
  std::mutex monitor_mutex;
  std::condition_variable monitor_wake;
  std::thread monitor;
  if (options.progress) {
    monitor = std::thread([&] {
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
    });
  }

  // Tasks are claimed from a shared counter in the order of the spec file
  // (an interrupted run has proven the first constraints). The calling
  // thread starts at once; the other workers are started only if the run
  // outlasts 1 ms, so a small question pays no thread start-up. Which thread
  // runs a task, and when, never changes its result.
  std::atomic<std::size_t> next_task{0};
  auto run_task = [&](std::size_t t, Workspace& ws) {
    const std::size_t ci = t / slices.size(), si = t % slices.size();
    Box root = domain;
    root[problem.time_var] = slices[si];
    Search search(run, models[ci], ws);
    results[t] = search.run(root);
  };
  auto drain = [&](Workspace& ws) {
    for (std::size_t k; (k = next_task.fetch_add(1)) < n_tasks;) run_task(k, ws);
  };
  {
    Workspace ws(problem.dag);
    std::vector<std::thread> workers;
    for (std::size_t k; (k = next_task.load()) < n_tasks;) {
      if (threads > 1 && workers.empty() && Clock::now() - run.start > std::chrono::milliseconds(1)) {
        for (unsigned w = 1; w < threads; ++w)
          workers.emplace_back([&] {
            Workspace mine(problem.dag);
            drain(mine);
          });
      }
      if (!workers.empty()) {
        drain(ws);
      } else if (next_task.compare_exchange_strong(k, k + 1)) {
        run_task(k, ws);  // one task at a time until the workers exist
      }
    }
    for (auto& w : workers) w.join();
  }
  {
    std::lock_guard<std::mutex> lock(monitor_mutex);
    monitoring = false;
  }
  monitor_wake.notify_all();
  if (monitor.joinable()) monitor.join();

  VerifyReport report;
  bool any_violated = false, any_unknown = false;
  for (std::size_t ci = 0; ci < models.size(); ++ci) {
    ConstraintReport cr;
    cr.name = problem.constraints[ci].name;
    cr.vars = models[ci].vars;
    double best = -Interval::inf();
    for (std::size_t si = 0; si < slices.size(); ++si) {
      SliceResult& r = results[ci * slices.size() + si];
      cr.boxes += r.boxes;
      cr.budget_exhausted |= r.budget_exhausted;
      cr.range = hull(cr.range, r.range);
      cr.violated.insert(cr.violated.end(), r.violated.begin(), r.violated.end());
      cr.unknown.insert(cr.unknown.end(), r.unknown.begin(), r.unknown.end());
      if (r.witness && (!cr.witness || r.excess > best)) {
        cr.witness = r.witness;
        best = r.excess;
        cr.excess = r.excess;
        cr.broken_bound = r.broken;
      }
    }
    merge_ranges(cr.violated);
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
