#include "optimizer/rate_plan.hpp"

#include "optimizer/planner.hpp"
#include "verifier/scheduler.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace ivm::opt {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Joins overlapping or touching intervals of a sorted list.
IntervalSet normalised(IntervalSet s) {
  std::sort(s.begin(), s.end());
  IntervalSet out;
  for (const auto& [lo, hi] : s) {
    if (!(lo <= hi)) continue;
    if (!out.empty() && lo <= out.back().second)
      out.back().second = std::max(out.back().second, hi);
    else
      out.emplace_back(lo, hi);
  }
  return out;
}

// The value of `s` nearest to x.
double nearest(const IntervalSet& s, double x) {
  double best = s.front().first, dist = kInf;
  for (const auto& [lo, hi] : s) {
    const double y = std::clamp(x, lo, hi);
    if (std::fabs(y - x) < dist) dist = std::fabs(y - x), best = y;
  }
  return best;
}

// The free variable's interval of a box of free values (one variable).
std::pair<double, double> range_of(const Box& b) { return {b[0].lo(), b[0].hi()}; }

}  // namespace

IntervalSet dilate(const IntervalSet& s, double r) {
  IntervalSet out;
  for (const auto& [lo, hi] : s) out.emplace_back(lo - r, hi + r);
  return normalised(std::move(out));
}

IntervalSet clip(const IntervalSet& s, double lo, double hi) {
  IntervalSet out;
  for (const auto& [a, b] : s)
    if (std::max(a, lo) <= std::min(b, hi)) out.emplace_back(std::max(a, lo), std::min(b, hi));
  return out;
}

IntervalSet intersect(const IntervalSet& a, const IntervalSet& b) {
  IntervalSet out;
  for (const auto& [lo, hi] : b) {
    const IntervalSet part = clip(a, lo, hi);
    out.insert(out.end(), part.begin(), part.end());
  }
  return normalised(std::move(out));
}

IntervalSet unite(IntervalSet a, const IntervalSet& b) {
  a.insert(a.end(), b.begin(), b.end());
  return normalised(std::move(a));
}

IntervalSet sublevel(const std::vector<double>& grid, const std::vector<double>& cost, double bound) {
  IntervalSet out;
  auto ok = [&](std::size_t j) { return std::isfinite(cost[j]) && cost[j] <= bound; };
  if (grid.size() == 1) {
    if (ok(0)) out.emplace_back(grid[0], grid[0]);
    return out;
  }
  for (std::size_t j = 0; j + 1 < grid.size(); ++j) {
    const double x0 = grid[j], x1 = grid[j + 1], c0 = cost[j], c1 = cost[j + 1];
    const bool in0 = ok(j), in1 = ok(j + 1);
    if (in0 && in1) {
      out.emplace_back(x0, x1);
    } else if (in0 || in1) {
      // The crossing of the interpolated cost with the bound, when the
      // other end is finite; the sample alone otherwise.
      const bool finite = std::isfinite(c0) && std::isfinite(c1);
      const double cross = finite ? x0 + (x1 - x0) * (bound - c0) / (c1 - c0) : (in0 ? x0 : x1);
      if (in0) out.emplace_back(x0, std::clamp(cross, x0, x1));
      else out.emplace_back(std::clamp(cross, x0, x1), x1);
    }
  }
  return normalised(std::move(out));
}

SampledCosts sample_costs(const Run& run, const std::vector<StepResult>& steps, std::size_t points) {
  SampledCosts out;
  double lo = kInf, hi = -kInf;
  for (const StepResult& s : steps)
    for (const Box& b : s.admissible) lo = std::min(lo, b[0].lo()), hi = std::max(hi, b[0].hi());
  if (!(lo <= hi)) return out;
  const std::size_t n = hi > lo ? std::max<std::size_t>(points, 2) : 1;
  for (std::size_t j = 0; j < n; ++j) out.grid.push_back(n == 1 ? lo : lo + (hi - lo) * static_cast<double>(j) / (n - 1));
  const std::size_t subrows = 2 * steps.size() + 1;
  out.cost.assign(subrows, std::vector<double>(n, kInf));
  steps::run_tasks(
      run.problem.dag, subrows, run.threads, std::chrono::milliseconds(0),
      [&](std::size_t i, Workspace& ws) {
        const std::size_t k = std::min(i / 2, steps.size() - 1);
        const Interval& t = steps[k].time;
        const double at = i == subrows - 1 ? t.hi() : i % 2 == 0 ? t.lo() : t.mid();
        for (std::size_t j = 0; j < n; ++j) out.cost[i][j] = point_cost(run, at, {out.grid[j]}, ws);
      },
      [] {});
  return out;
}

namespace {

// The reachable values of a bottleneck `bound`: per step and admissible box
// of the step, the values at its middle and at its end that a law within
// the rate reaches from the first row inside that box.
struct Reach {
  std::vector<IntervalSet> start;                 // per row: reachable at the row
  std::vector<std::vector<IntervalSet>> middle, end;  // per step, per box
};

std::optional<Reach> reach(const std::vector<StepResult>& steps, const SampledCosts& c, const RatePlanOptions& o,
                           double bound) {
  Reach r;
  const std::size_t n = steps.size();
  auto level = [&](std::size_t i) { return sublevel(c.grid, c.cost[i], bound); };
  IntervalSet at = level(0);
  if (o.first) at = clip(at, *o.first, *o.first);
  r.start.push_back(at);
  r.middle.resize(n);
  r.end.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double half = o.max_rate * (steps[k].time.hi() - steps[k].time.lo()) * 0.999 / 2;
    const IntervalSet mid_level = level(2 * k + 1), end_level = level(2 * k + 2);
    IntervalSet next;
    for (const Box& b : steps[k].admissible) {
      const auto [lo, hi] = range_of(b);
      IntervalSet m = intersect(clip(dilate(clip(at, lo, hi), half), lo, hi), mid_level);
      IntervalSet e = intersect(clip(dilate(m, half), lo, hi), end_level);
      if (k + 1 == n && o.last) e = clip(e, *o.last, *o.last);
      next = unite(std::move(next), e);
      r.middle[k].push_back(std::move(m));
      r.end[k].push_back(std::move(e));
    }
    if (next.empty()) return std::nullopt;
    r.start.push_back(next);
    at = std::move(next);
  }
  return r;
}

// A law through the reachable sets, from the last row back: each value
// the nearest to the one after it that reaches it (the least motion), the
// last row's value the best one at its instant.
// The value of `set` nearest to x among those within `half` of it; when a
// rounding has left none there, the nearest of the whole set (the set was
// reached from x, so it is at most a rounding away).
double nearest_within(const IntervalSet& set, double x, double half) {
  const IntervalSet near = clip(set, x - half, x + half);
  return nearest(near.empty() ? set : near, x);
}

std::vector<FreeValues> trace_back(const std::vector<StepResult>& steps, const SampledCosts& c,
                                   const RatePlanOptions& o, const Reach& r) {
  const std::size_t n = steps.size();
  std::vector<FreeValues> rows(n + 1);
  // The last row: the reachable value of least cost at its instant.
  double x = r.start[n].front().first, best = kInf;
  for (std::size_t j = 0; j < c.grid.size(); ++j) {
    const double y = nearest(r.start[n], c.grid[j]);
    if (std::fabs(y - c.grid[j]) == 0 && c.cost[2 * n][j] < best) best = c.cost[2 * n][j], x = y;
  }
  rows[n] = {x};
  for (std::size_t k = n; k-- > 0;) {
    const double half = o.max_rate * (steps[k].time.hi() - steps[k].time.lo()) * 0.999 / 2;
    // A box of step k whose end set holds x (there is one: x was reached).
    std::size_t bi = 0;
    double gap = kInf;
    for (std::size_t i = 0; i < r.end[k].size(); ++i)
      if (!r.end[k][i].empty()) {
        const double d = std::fabs(nearest(r.end[k][i], x) - x);
        if (d < gap) gap = d, bi = i;
      }
    const auto [lo, hi] = range_of(steps[k].admissible[bi]);
    const double mid = nearest_within(r.middle[k][bi], x, half);
    x = nearest_within(clip(r.start[k], lo, hi), mid, half);
    rows[k] = {x};
  }
  return rows;
}

}  // namespace

std::optional<RatePlan> rate_limited_plan(const std::vector<StepResult>& steps, const SampledCosts& c,
                                          const RatePlanOptions& o) {
  if (steps.empty() || c.grid.empty()) return std::nullopt;
  // The bottleneck lies between the largest of the sub-rows' least costs
  // (no law does better) and the largest finite cost.
  double lo = -kInf, hi = -kInf;
  for (const auto& row : c.cost) {
    double least = kInf;
    for (double v : row)
      if (std::isfinite(v)) least = std::min(least, v), hi = std::max(hi, v);
    lo = std::max(lo, least);
  }
  if (!std::isfinite(lo) || !std::isfinite(hi)) return std::nullopt;
  std::optional<Reach> best = reach(steps, c, o, hi);
  if (!best) return std::nullopt;
  double feasible = hi;
  if (std::optional<Reach> r = reach(steps, c, o, lo)) {
    best = std::move(r);
    feasible = lo;
  } else {
    for (int i = 0; i < 60 && hi - lo > 1e-9 * std::max(1.0, std::fabs(hi)); ++i) {
      const double m = lo + (hi - lo) / 2;
      if (std::optional<Reach> r = reach(steps, c, o, m)) {
        best = std::move(r);
        feasible = hi = m;
      } else {
        lo = m;
      }
    }
  }
  RatePlan plan;
  plan.rows = trace_back(steps, c, o, *best);
  plan.bottleneck = feasible;
  return plan;
}

}  // namespace ivm::opt
