// Phase 3 of optimize: the plan. A bottleneck shortest path over the rows'
// candidates chooses one value per row: an edge between consecutive rows
// must stay inside one admissible box of its step and honour the largest
// rate; its cost is the objective's estimated worst case along the edge; the
// path minimises the largest edge cost, then their sum. The chosen rows are
// then moved one at a time wherever that lowers the densely sampled cost of
// the segments they join (the best law's peak lies between the candidates).
// Estimates only (doubles, the uncertain values at their midpoints): the law
// is certified afterwards (optimizer/certify.hpp).
// Unit tests: tests/optimizer/test_planner.cpp.
#pragma once

#include "optimizer/free_boxes.hpp"
#include "optimizer/optimizer.hpp"
#include "optimizer/run.hpp"

#include <cstddef>
#include <optional>
#include <set>
#include <tuple>
#include <vector>

namespace ivm::opt {

// The estimated objective at instant t with the free values x (the
// uncertain values at their midpoints; +inf where it is NaN; 0 without an
// objective).
double point_cost(const Run& run, double t, const FreeValues& x, Workspace& ws);

// The estimated worst case of the objective along the linear law from a to
// b over `step` (at both ends and halfway, the uncertain values at their
// midpoints; +inf where it is NaN; 0 without an objective): the edge's cost.
double edge_cost(const Run& run, const Interval& step, const FreeValues& a, const FreeValues& b, Workspace& ws);

// The edges between consecutive rows' candidates, per step k, and their
// costs. The ends' values are computed once per candidate (edge_costs, on
// the threads); the halfway value only for the edges the path search could
// still use, once, whatever the replanning (plan_path fills `cost` in).
struct EdgeCosts {
  std::vector<std::vector<double>> start, end;  // per step: per candidate of its first / last row
  std::vector<std::vector<double>> cost;        // per step: [i * n + j]; NaN: not computed yet
  std::vector<std::vector<char>> usable;        // per step: inside an admissible box, within the rate
};
EdgeCosts edge_costs(const Run& run, const std::vector<StepResult>& steps,
                     const std::vector<std::vector<FreeValues>>& cand, double max_rate);

// Edges no path may take: (step k, candidate i of row k, candidate j of row k + 1).
using BannedEdges = std::set<std::tuple<std::size_t, std::size_t, std::size_t>>;

// The bottleneck shortest path over the rows' candidates (smallest largest
// edge cost, then smallest sum): the candidate chosen per row; nullopt when
// no path exists. An edge's halfway value is computed (into `costs`) only
// when the edge could still improve the best path into its end (the ends'
// values alone bound its cost from below).
std::optional<std::vector<std::size_t>> plan_path(const Run& run, const std::vector<StepResult>& steps,
                                                  const std::vector<std::vector<FreeValues>>& cand, EdgeCosts& costs,
                                                  const BannedEdges& banned);

// The rows of a planned path moved, one at a time (steps from 1/64 of each
// free range down to 1e-6 of it), to lower the largest sampled cost of the
// two segments they join, then the sum of their means, while every segment
// stays inside one admissible box of its step, within the largest rate, and
// every row inside the free domains; pinned rows stay. The same result for
// any thread count. Without an objective, the rows as given.
struct RowsToRefine {
  double max_rate = 0;
  bool first_pinned = false, last_pinned = false;
};
std::vector<FreeValues> refine_rows(const Run& run, const std::vector<StepResult>& steps, const RowsToRefine& how,
                                    std::vector<FreeValues> rows);

}  // namespace ivm::opt
