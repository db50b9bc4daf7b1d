// The planner's law under a rate limit, for one free variable: the
// bottleneck law (the smallest largest estimated cost) among the laws that
// stay in the admissible sets and move at most `max_rate` per unit of time,
// found exactly on sampled costs by propagating the reachable sets of
// values row by row (a union of intervals, dilated by the rate) and
// bisecting on the bottleneck. With rate 0 it is the best constant value.
// Its rows join the rows' candidates (optimizer/candidates.hpp): the path
// search then always has a law at least as good as the best constant one,
// which a lattice of candidates out of each other's reach had missed.
// Estimates only (doubles, the uncertain values at their midpoints), as the
// rest of the plan. Unit tests: tests/optimizer/test_rate_plan.cpp.
#pragma once

#include "optimizer/free_boxes.hpp"
#include "optimizer/optimizer.hpp"
#include "optimizer/run.hpp"

#include <optional>
#include <utility>
#include <vector>

namespace ivm::opt {

// A union of disjoint closed intervals, in increasing order.
using IntervalSet = std::vector<std::pair<double, double>>;

// The points within r of the set.
IntervalSet dilate(const IntervalSet& s, double r);
// The set's points in [lo, hi].
IntervalSet clip(const IntervalSet& s, double lo, double hi);
IntervalSet intersect(const IntervalSet& a, const IntervalSet& b);
IntervalSet unite(IntervalSet a, const IntervalSet& b);
// Where the piecewise-linear interpolation of the samples (grid[j], cost[j])
// is at most `bound` (a NaN or infinite sample excludes its cells).
IntervalSet sublevel(const std::vector<double>& grid, const std::vector<double>& cost, double bound);

// The estimated costs of one free value at the instants of the plan: the
// rows (the steps' ends) and the steps' middles, sub-row i at
// i / 2 of the steps, on a grid of the free variable over the admissible
// values.
struct SampledCosts {
  std::vector<double> grid;
  std::vector<std::vector<double>> cost;  // per sub-row (2 steps + 1), per grid value
};
SampledCosts sample_costs(const Run& run, const std::vector<StepResult>& steps, std::size_t points);

struct RatePlanOptions {
  double max_rate = 0;                    // |d free / d T| at most; 0: constant
  std::optional<double> first, last;      // pinned rows
};

// The bottleneck law over the samples (its rows, one per step end, and its
// largest sampled cost): nullopt when no law within the rate stays in the
// admissible sets, or without an objective.
struct RatePlan {
  std::vector<FreeValues> rows;
  double bottleneck = 0;
};
std::optional<RatePlan> rate_limited_plan(const std::vector<StepResult>& steps, const SampledCosts& costs,
                                          const RatePlanOptions& options);

}  // namespace ivm::opt
