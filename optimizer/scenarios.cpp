#include "optimizer/scenarios.hpp"

#include "optimizer/planner.hpp"
#include "optimizer/run.hpp"
#include "verifier/bounders.hpp"
#include "verifier/scheduler.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

namespace ivm::opt {

namespace {
// The terms within this share of the largest get their worst corner.
constexpr double kNearShare = 0.05;
// Lattice values per admissible box where the nominal best is looked for.
constexpr int kReferenceValues = 32;
// Golden-section steps refining it (the bracket shrinks 0.618 per step).
constexpr int kGoldenSteps = 30;
}  // namespace

Scenarios::Scenarios(std::vector<Interval> times, std::vector<std::vector<Point>> per_step)
    : times_(std::move(times)), per_step_(std::move(per_step)) {}

std::vector<std::span<const Scenarios::Point>> Scenarios::at(double t) const {
  std::vector<std::span<const Point>> out;
  // The first step whose end is not before t, and the next one when t is
  // their common end.
  auto it = std::lower_bound(times_.begin(), times_.end(), t, [](const Interval& s, double x) { return s.hi() < x; });
  for (; it != times_.end() && it->lo() <= t; ++it) out.emplace_back(per_step_[it - times_.begin()]);
  return out;
}

namespace {

// The corners of the uncertain ranges where each term of the objective
// grows most at `point` by its gradient's signs, each with the term's value
// there; for a term in abs whose range there straddles zero, also the corner
// where it falls most (its negative the worst then). The corners of the
// terms within kNearShare of the largest are added to `out` (once).
void add_corners(const Run& run, const Box& point, const Scenarios::Point& middle, std::vector<Scenarios::Point>& out,
                 Workspace& ws) {
  const Problem& p = run.problem;
  struct Corner {
    double value;  // the term's magnitude there, signed the way it grows
    Scenarios::Point at;
  };
  // Per term: the corner where it grows, and where it falls (abs terms).
  std::vector<std::vector<Corner>> terms;
  std::vector<Interval> g;
  for (const auto& term : run.objective.terms) {
    const steps::Enclosure e = steps::natural_with_gradient(p, term->model, point, ws, g);
    if (!e.defined || g.size() != term->model.vars.size()) continue;
    std::vector<Corner> both;
    for (const double sign : {1.0, -1.0}) {
      if (sign < 0 && !term->abs) break;
      Scenarios::Point at = steps::midpoint(point);
      for (std::size_t j = 0; j < term->model.vars.size(); ++j) {
        const Variable& var = p.vars[term->model.vars[j]];
        if (var.kind != VarKind::Uncertain || var.inner.is_empty()) continue;
        const double slope = sign * g[j].mid();
        at[term->model.vars[j]] = slope > 0 ? var.inner.hi() : slope < 0 ? var.inner.lo() : var.inner.mid();
      }
      const steps::Enclosure v = steps::natural(p, term->model, Box(at.begin(), at.end()), ws);
      if (v.defined && !v.expr.is_empty()) both.push_back({sign * v.expr.mid(), std::move(at)});
    }
    // Time and free values as in the middles: a cost overwrites them, and
    // two corners that differ only there are one scenario.
    for (Corner& c : both) {
      c.at[p.time_var] = middle[p.time_var];
      for (std::size_t v : run.free_vars) c.at[v] = middle[v];
    }
    if (!both.empty()) terms.push_back(std::move(both));
  }
  double top = -Interval::inf();
  for (const auto& both : terms)
    for (const Corner& c : both) top = std::max(top, c.value);
  for (auto& both : terms) {
    double magnitude = -Interval::inf();
    for (const Corner& c : both) magnitude = std::max(magnitude, c.value);
    if (magnitude < top - kNearShare * std::fabs(top)) continue;
    // The corner where the magnitude grows (of a negative term, where it
    // falls), and the other one too when the term changes sign.
    const bool straddles = both.size() == 2 && both[0].value > 0 && both[1].value > 0;
    if (both.size() == 2 && both[1].value > both[0].value) std::swap(both[0], both[1]);
    for (std::size_t i = 0; i < both.size() && (i == 0 || straddles); ++i)
      if (std::find(out.begin(), out.end(), both[i].at) == out.end()) out.push_back(std::move(both[i].at));
  }
}

// The value near `x` (within `half` of it in each free variable, inside
// `box`) best for the objective at its middles at instant t: a golden
// section along each free variable in turn.
FreeValues nominal_best(const Run& run, double t, const Box& box, FreeValues x, double half, Workspace& ws) {
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (std::size_t j = 0; j < x.size(); ++j) {
    const double h = half * box[j].width();
    double lo = std::max(box[j].lo(), x[j] - h), hi = std::min(box[j].hi(), x[j] + h);
    auto cost = [&](double v) {
      FreeValues y = x;
      y[j] = v;
      return point_cost(run, t, y, ws);
    };
    double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    double fa = cost(a), fb = cost(b);
    for (int k = 0; k < kGoldenSteps; ++k) {
      if (fa < fb) hi = b, b = a, fb = fa, a = hi - g * (hi - lo), fa = cost(a);
      else lo = a, a = b, fa = fb, b = lo + g * (hi - lo), fb = cost(b);
    }
    const double best = fa < fb ? a : b;
    if (std::min(fa, fb) < cost(x[j])) x[j] = best;
  }
  return x;
}

// The scenarios of one step: the middles, then the corners.
std::vector<Scenarios::Point> step_scenarios(const Run& run, const StepResult& step, Workspace& ws) {
  const Problem& p = run.problem;
  const Scenarios::Point middle = steps::midpoint(p.domain());
  std::vector<Scenarios::Point> out{middle};
  bool uncertain = false;  // some uncertain range is more than a point
  for (const Variable& v : p.vars) uncertain |= v.kind == VarKind::Uncertain && v.inner.lo() < v.inner.hi();
  if (!p.objective || !uncertain) return out;
  const double t = step.time.mid();
  for (const Box& b : step.admissible) {
    // The nominal best value in the box, at the step's middle instant.
    double best = Interval::inf();
    FreeValues ref;
    for (const FreeValues& x : lattice({b}, kReferenceValues, kReferenceValues)) {
      const double c = point_cost(run, t, x, ws);
      if (c < best) best = c, ref = x;
    }
    if (ref.empty()) continue;
    ref = nominal_best(run, t, b, std::move(ref), 1.0 / kReferenceValues, ws);
    Box point(middle.begin(), middle.end());
    point[p.time_var] = Interval(t);
    for (std::size_t j = 0; j < run.free_vars.size(); ++j) point[run.free_vars[j]] = Interval(ref[j]);
    add_corners(run, point, middle, out, ws);
  }
  return out;
}

}  // namespace

Scenarios worst_scenarios(const Run& run, const std::vector<StepResult>& steps) {
  std::vector<Interval> times;
  for (const StepResult& s : steps) times.push_back(s.time);
  std::vector<std::vector<Scenarios::Point>> per_step(steps.size());
  steps::run_tasks(
      run.problem.dag, steps.size(), run.threads, std::chrono::milliseconds(0),
      [&](std::size_t k, Workspace& ws) { per_step[k] = step_scenarios(run, steps[k], ws); }, [] {});
  return Scenarios(std::move(times), std::move(per_step));
}

}  // namespace ivm::opt
