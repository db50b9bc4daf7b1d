#include "optimizer/lower_bound.hpp"

#include "search/box_search.hpp"
#include "verifier/bounders.hpp"
#include "verifier/scheduler.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

namespace ivm::opt {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
// Boxes of free values per step, and per instant when deciding to alpha,
// and the instants per step then.
constexpr std::size_t kLowerBoxes = 128;
constexpr std::size_t kDecideBoxes = 2048;
constexpr int kDecideInstants = 8;
// The terms of the objective within this share of the largest at a point,
// whose worst corners the decision bounds.
constexpr double kNearShare = 0.05;
}  // namespace

std::vector<ConstraintCorner> constraint_corners(const Problem& p,
                                                 const std::vector<steps::ConstraintModel>& constraints,
                                                 const Box& point, Workspace& ws) {
  std::vector<ConstraintCorner> out;
  std::vector<Interval> g;
  for (const steps::ConstraintModel& m : constraints) {
    if (m.c->kind != Constraint::Kind::Bounds) continue;
    const steps::Enclosure e = steps::natural_with_gradient(p, m, point, ws, g);
    if (!e.defined || g.size() != m.vars.size()) continue;
    for (const Side side : {Side::Upper, Side::Lower}) {
      if (!has_side(*m.c, side)) continue;
      const double towards = direction(side);
      ConstraintCorner x{&m, point};
      bool moved = false;
      for (std::size_t j = 0; j < m.vars.size(); ++j) {
        const Variable& var = p.vars[m.vars[j]];
        if (var.kind != VarKind::Uncertain || var.inner.is_empty()) continue;
        const double slope = towards * g[j].mid();
        if (slope == 0) continue;
        x.at[m.vars[j]] = Interval(slope > 0 ? var.inner.hi() : var.inner.lo());
        moved = true;
      }
      if (moved) out.push_back(std::move(x));
    }
  }
  return out;
}

namespace {

// A box of free values with the lower bound of the objective over it.
struct Bounded {
  double lower = 0;
  Box q;
};
struct LowerBoundFirst {
  bool operator()(const Bounded& a, const Bounded& b) const { return a.lower < b.lower; }
};

// Decides boxes of free values for best_lower, smallest bound first: the
// box with the smallest bound is split until that bound reaches the target,
// comes within the tolerance of the values seen, or the budget is spent;
// that bound is then the result (`bound`).
class LowerDecider {
 public:
  LowerDecider(const Run& run, const Box& point, const LowerSearch& search, const std::vector<TermCorner>& corners,
               const std::vector<ConstraintCorner>& exclusions, Workspace& ws)
      : run_(run), p_(run.problem), free_vars_(run.free_vars), point_(point), search_(search), corners_(corners),
        exclusions_(exclusions), ws_(ws) {}

  // The box with its lower bound (+inf when excluded); the value seen at
  // its midpoint lowers best_seen.
  Bounded bounded(Box q) {
    const auto [lo, seen] = value(q);
    best_seen_ = std::min(best_seen_, seen);
    ++boxes_;
    return {lo, std::move(q)};
  }

  bool goal_reached(const Bounded& next) {
    const double lo = next.lower;
    // A value seen below the target: no bound can reach it here, and the
    // bound is then wanted (`until_target`) only to a quarter of the gap.
    const double target = search_.target;
    const double tol = search_.until_target && best_seen_ < target
                           ? std::max(search_.tolerance, (target - best_seen_) / 4)
                           : search_.tolerance;
    if (lo >= target || lo >= best_seen_ - tol || boxes_ >= search_.max_boxes) {
      bound = lo;
      return true;
    }
    return false;
  }

  search::Step<Bounded> decide(Bounded cell) {
    const Box& q = cell.q;
    // A box where the objective may be undefined (the interval solve fails
    // on wide boxes; near a singularity, where the constraints exclude it)
    // is split first, down to a resolution.
    const bool undefined = cell.lower == -kInf;
    int widest = -1;
    double w = 0;
    for (std::size_t j = 0; j < free_vars_.size(); ++j) {
      const double s = q[j].width() / std::max(p_.vars[free_vars_[j]].outer.width(), 1e-300);
      if (s > w && (!undefined || s > 1.0 / 8192) && q[j].lo() < q[j].mid() && q[j].mid() < q[j].hi())
        w = s, widest = static_cast<int>(j);
    }
    if (widest < 0) {  // at the resolution: its bound stands
      if (undefined && excluded_near_singularity(q)) return search::Step<Bounded>::settled();
      bound = cell.lower;
      return search::Step<Bounded>::finish();
    }
    Box l = q, r = q;
    l[widest] = Interval(q[widest].lo(), q[widest].mid());
    r[widest] = Interval(q[widest].mid(), q[widest].hi());
    Bounded first = bounded(std::move(l));
    Bounded second = bounded(std::move(r));
    return search::Step<Bounded>::split(std::move(first), std::move(second));
  }

  // The result: +inf when every box is excluded.
  double bound = kInf;

 private:
  // `point` with the free variables over q.
  Box at_point(const Box& base, const Box& q) const {
    Box at = base;
    for (std::size_t j = 0; j < free_vars_.size(); ++j) at[free_vars_[j]] = q[j];
    return at;
  }

  // Does some constraint fail for every free value of q, at `point` or at
  // one of the exclusion corners?
  bool excluded(const Box& q) {
    const Box at = at_point(point_, q);
    for (const steps::ConstraintModel& m : run_.constraints) {
      const steps::Enclosure ce = steps::natural(p_, m, at, ws_);
      if (ce.undefined || judge(*m.c, ce.expr, ce.lo, ce.hi) == Judgement::Violated) return true;
    }
    for (const ConstraintCorner& x : exclusions_) {
      const steps::Enclosure ce = steps::natural(p_, *x.model, at_point(x.at, q), ws_);
      if (ce.undefined || judge(*x.model->c, ce.expr, ce.lo, ce.hi) == Judgement::Violated) return true;
    }
    return false;
  }

  // (lower bound over q, value seen at q's midpoint).
  std::pair<double, double> value(const Box& q) {
    const ObjectiveModel& om = run_.objective;
    Box at = at_point(point_, q);
    const Interval e = enclose_objective(p_, om, at, ws_);
    const double lower = e.is_empty() ? kInf : std::max(e.lo(), corner_lower(p_, om, corners_, free_vars_, q, ws_));
    // Whether the constraints exclude the box matters only below the target.
    if (lower < search_.target && excluded(q)) return {kInf, kInf};
    Box mid(free_vars_.size());
    for (std::size_t j = 0; j < free_vars_.size(); ++j) at[free_vars_[j]] = mid[j] = Interval(q[j].mid());
    const steps::Enclosure m = steps::natural(p_, om.model, at, ws_);
    // A value seen bounds the best law's from above only where the
    // constraints may hold.
    if (!m.defined || m.expr.is_empty() || excluded(mid)) return {lower, kInf};
    return {lower, std::max(m.expr.hi(), corner_lower(p_, om, corners_, free_vars_, mid, ws_))};
  }

  // A narrow box where the objective may be undefined: is it excluded by a
  // determinant bound, enclosed by the centred form (sharper than the
  // natural one that `value` tried, and dearer)?
  bool excluded_near_singularity(const Box& q) {
    const Box at = at_point(point_, q);
    for (const steps::ConstraintModel& m : run_.constraints) {
      if (m.det == kNoNode) continue;
      const steps::Enclosure e = steps::natural(p_, m, at, ws_);
      const Interval d = intersect(e.expr, steps::centred_det(p_, m, at, ws_));
      if (d.is_empty() || judge(*m.c, d, e.lo, e.hi) == Judgement::Violated) return true;
    }
    return false;
  }

  const Run& run_;
  const Problem& p_;
  const std::vector<std::size_t>& free_vars_;
  const Box& point_;
  const LowerSearch& search_;
  const std::vector<TermCorner>& corners_;
  const std::vector<ConstraintCorner>& exclusions_;
  Workspace& ws_;
  double best_seen_ = kInf;
  std::size_t boxes_ = 0;
};

}  // namespace

double best_lower(const Run& run, const Box& point, const LowerSearch& search, const std::vector<TermCorner>& corners,
                  const std::vector<ConstraintCorner>& exclusions, Workspace& ws) {
  const Problem& p = run.problem;
  if (!p.objective) return 0;
  LowerDecider decider(run, point, search, corners, exclusions, ws);
  Box root(run.free_vars.size());
  for (std::size_t j = 0; j < run.free_vars.size(); ++j) root[j] = p.vars[run.free_vars[j]].outer;
  search::BestFirst<Bounded, LowerBoundFirst> open;
  open.push(decider.bounded(std::move(root)));
  search::Limits limits;  // the decider's own goal and budget end it
  search::explore(open, decider, limits);
  return decider.bound;
}

Interval real_value(const Problem& p, std::size_t v, double x) {
  const Interval& real = p.vars[v].inner;
  if (real.is_empty()) return Interval(x);
  return Interval(x < real.lo() ? real.lo() : x > real.hi() ? real.hi() : x);
}

Box lower_point(const Problem& p, const Interval& step, const Box& at) {
  Box point = p.domain();
  const std::vector<double> c = steps::midpoint(point);
  for (std::size_t v = 0; v < point.size(); ++v)
    if (p.vars[v].kind != VarKind::Free) point[v] = real_value(p, v, at.empty() ? c[v] : at[v].mid());
  if (at.empty()) point[p.time_var] = real_value(p, p.time_var, step.mid());
  return point;
}

namespace {

// best_lower at `point` (an instant and real uncertain values) with each
// term of the objective at its worst corner, and each constraint also at its
// critical corner, both chosen for the law's value at that instant; wanted
// only as far as `target`, or to a share of the gap to it.
double law_lower(const Run& run, const BoundLaw& laws, Box point, double target, double tolerance, Workspace& ws) {
  const Problem& p = run.problem;
  for (std::size_t c = 0; c < laws.vars.size(); ++c)
    point[laws.vars[c]] = Interval(laws.law.enclose(c, point[p.time_var]).mid());
  const std::vector<TermCorner> corners = worst_corners(p, run.objective, point, kNearShare, ws);
  const std::vector<ConstraintCorner> exclusions = constraint_corners(p, run.constraints, point, ws);
  return best_lower(run, point, {target, tolerance, kDecideBoxes, true}, corners, exclusions, ws);
}

}  // namespace

std::vector<double> decide_to_alpha(const Run& run, double alpha, const BoundLaw& law,
                                    const std::vector<Box>& peak_at, const std::vector<StepResult>& steps) {
  const Problem& p = run.problem;
  std::vector<double> lower(steps.size());
  for (std::size_t k = 0; k < steps.size(); ++k) lower[k] = steps[k].best_lower;
  if (!p.objective || steps.empty()) return lower;
  double peak = -kInf, reached = -kInf;
  for (const StepResult& s : steps) {
    peak = std::max(peak, s.objective_upper);
    reached = std::max(reached, s.best_lower);
  }
  if (!std::isfinite(peak)) return lower;
  const double target = (Interval(peak) - Interval(alpha)).lo();
  if (reached >= target) return lower;
  std::vector<std::size_t> candidates;
  for (std::size_t k = 0; k < steps.size(); ++k)
    if (steps[k].objective_upper >= target) candidates.push_back(k);
  // The highest bounds first: there the law is most likely at its best.
  std::sort(candidates.begin(), candidates.end(),
            [&](std::size_t a, std::size_t b) { return steps[a].objective_upper > steps[b].objective_upper; });
  std::atomic<bool> done{false};
  steps::run_tasks(
      p.dag, candidates.size(), run.threads, std::chrono::milliseconds(0),
      [&](std::size_t i, Workspace& ws) {
        const std::size_t k = candidates[i];
        if (done || run.stopped()) return;
        const Box base = lower_point(p, steps[k].time, peak_at[k]);
        std::vector<double> instants{base[p.time_var].mid()};
        for (int j = 0; j <= kDecideInstants; ++j)
          instants.push_back(steps[k].time.lo() + steps[k].time.width() * j / kDecideInstants);
        double best = steps[k].best_lower;
        for (double t : instants) {
          if (done || run.stopped()) break;
          Box point = base;
          point[p.time_var] = real_value(p, p.time_var, t);
          best = std::max(best, law_lower(run, law, point, target, alpha / 8, ws));
          if (best >= target) done = true;
        }
        lower[k] = best;
      },
      [] {});
  return lower;
}

LowerBounds lower_bounds(const Run& run, const std::vector<StepResult>& steps, const std::vector<Box>& peak_at,
                         double alpha, const BoundLaw& law) {
  LowerBounds out;
  // Per step: no law does better than this there.
  std::vector<StepResult> bounded = steps;
  run.phase("lower bounds", steps.size());
  steps::run_tasks(
      run.problem.dag, steps.size(), run.threads, std::chrono::milliseconds(0),
      [&](std::size_t k, Workspace& ws) {
        if (run.stopped()) return;
        const LowerSearch search{steps[k].objective_upper - alpha, alpha / 4, kLowerBoxes, false};
        bounded[k].best_lower = best_lower(run, lower_point(run.problem, steps[k].time, peak_at[k]), search, {}, {}, ws);
        run.done_one();
      },
      [] {});
  out.best_lower = decide_to_alpha(run, alpha, law, peak_at, bounded);
  if (run.stopped()) out.end = PhaseEnd::interrupted();
  return out;
}

bool decided_to_alpha(double peak, double lower, double alpha) {
  return (Interval(peak) - Interval(lower)).hi() <= alpha;
}

PeakDecision decide_peak(const std::vector<StepResult>& steps, double alpha) {
  PeakDecision d;
  for (const StepResult& s : steps) {
    d.peak_law = std::max(d.peak_law, s.objective_upper);
    d.best_peak_lower = std::max(d.best_peak_lower, s.best_lower);
  }
  d.decided = decided_to_alpha(d.peak_law, d.best_peak_lower, alpha);
  return d;
}

}  // namespace ivm::opt
