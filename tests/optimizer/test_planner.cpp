// The planner (optimizer/planner.hpp) on three rows whose best path is known
// by hand (objective abs(p): an edge's cost is the larger |p| at its ends):
// the bottleneck, the sum as the tie-break, banned edges, the rate, edges
// across two boxes; and the refinement of rows towards the best law p = T.
#include "optimizer/planner.hpp"
#include "optimizer/fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace ivm;
using namespace ivm::opt_fixture;

namespace {

const char* kAbs = "time T in [0, 1];\nfree p in [-4, 4];\nconstraints\n  c: p <= 10;\nobjective\n  minimize abs(p);\nend\n";

std::vector<opt::StepResult> two_steps(std::vector<Box> first = {box1(-4, 4)}) {
  return {step(0, 0.5, std::move(first)), step(0.5, 1, {box1(-4, 4)})};
}

using Rows = std::vector<std::vector<opt::FreeValues>>;

// The candidate chosen per row; empty when there is no path.
std::vector<std::size_t> plan(const Question& q, const std::vector<opt::StepResult>& steps, const Rows& cand,
                              double max_rate = 0, const opt::BannedEdges& banned = {}) {
  opt::EdgeCosts costs = opt::edge_costs(q.run(), steps, cand, max_rate);
  return opt::plan_path(q.run(), steps, cand, costs, banned).value_or(std::vector<std::size_t>{});
}

}  // namespace

TEST(Planner, AnEdgeCostsItsWorstEstimatedValue) {
  const Question q(kAbs);
  Workspace ws(q.p().dag);
  // |p| at 0.2, at -0.05 halfway and at -0.3.
  EXPECT_DOUBLE_EQ(opt::edge_cost(q.run(), Interval(0, 0.5), {0.2}, {-0.3}, ws), 0.3);
  EXPECT_DOUBLE_EQ(opt::edge_cost(q.run(), Interval(0, 0.5), {-1}, {1}, ws), 1);
  const Question none(band());
  Workspace ws2(none.p().dag);
  EXPECT_EQ(opt::edge_cost(none.run(), Interval(0, 0.5), {-1}, {1}, ws2), 0);  // no objective
}

// Paths over {-1, 0.2} x {0.5, -0.3} x {0.4, 3}: the best, 0.2 -> -0.3 ->
// 0.4, peaks at 0.4; through 0.5 it would peak at 0.5.
TEST(Planner, TheBottleneckPathAndTheEdgesItMayNotTake) {
  const Question q(kAbs);
  const Rows cand{{{-1}, {0.2}}, {{0.5}, {-0.3}}, {{0.4}, {3}}};
  EXPECT_EQ(plan(q, two_steps(), cand), (std::vector<std::size_t>{1, 1, 0}));
  // Without the edge 0.2 -> -0.3: through 0.5.
  EXPECT_EQ(plan(q, two_steps(), cand, 0, {{0, 1, 1}}), (std::vector<std::size_t>{1, 0, 0}));
  // 0.2 -> -0.3 crosses from one admissible box to another.
  EXPECT_EQ(plan(q, two_steps({box1(-4, 0), box1(0.1, 4)}), cand), (std::vector<std::size_t>{1, 0, 0}));
  // Every edge out of the first row banned: no path.
  EXPECT_TRUE(plan(q, two_steps(), cand, 0, {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}, {0, 1, 1}}).empty());
}

// Through 0.35 or -0.3 the path peaks at 0.4 (its last edge) either way;
// through -0.3 the costs sum to 0.3 + 0.4, through 0.35 to 0.35 + 0.4.
TEST(Planner, TheSumBreaksTiesAndTheRateIsHonoured) {
  const Question q(kAbs);
  const Rows cand{{{0.2}}, {{0.35}, {-0.3}}, {{0.4}}};
  EXPECT_EQ(plan(q, two_steps(), cand), (std::vector<std::size_t>{0, 1, 0}));
  // At most 0.5 per unit of time: 0.2 -> -0.3 moves 0.5 in 0.5.
  EXPECT_EQ(plan(q, two_steps(), cand, 0.5), (std::vector<std::size_t>{0, 0, 0}));
  EXPECT_TRUE(plan(q, two_steps(), cand, 0.05).empty());
}

// Two chains kept apart by the boxes of the first four steps: 0, 0, 0, 0,
// -0.2 (edges 0, 0, 0, 0.2: peak 0.2, sum 0.2) and 0.1 five times (peak
// 0.1, sum 0.4), both then to 0.3 at a cost of 0.3: the same bottleneck,
// 0.3, and the first chain's sum, 0.5 against 0.7, is the smaller, though
// the second chain is the better one into the fifth row.
TEST(Planner, TheSumDecidesBetweenPathsOfTheSameBottleneck) {
  const Question q(kAbs);
  std::vector<opt::StepResult> steps;
  for (int k = 0; k < 5; ++k)
    steps.push_back(step(0.2 * k, 0.2 * (k + 1), k < 4 ? std::vector<Box>{box1(-1, 0.05), box1(0.08, 1)}
                                                       : std::vector<Box>{box1(-1, 1)}));
  const Rows cand{{{0}, {0.1}}, {{0}, {0.1}}, {{0}, {0.1}}, {{0}, {0.1}}, {{-0.2}, {0.1}}, {{0.3}}};
  EXPECT_EQ(plan(q, steps, cand), (std::vector<std::size_t>{0, 0, 0, 0, 0, 0}));
}

// abs(p - T) is smallest on the law p = T: the rows move there.
TEST(Planner, RowsAreRefinedTowardsTheBestLaw) {
  const Question q("time T in [0, 1];\nfree p in [-4, 4];\nconstraints\n  c: p <= 10;\nobjective\n  minimize abs(p - T);\nend\n");
  const std::vector<opt::FreeValues> start{{0.1}, {0.4}, {0.9}};
  const std::vector<opt::FreeValues> rows = opt::refine_rows(q.run(2), two_steps(), {}, start);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_NEAR(rows[0][0], 0, 1e-3);
  EXPECT_NEAR(rows[1][0], 0.5, 1e-3);
  EXPECT_NEAR(rows[2][0], 1, 1e-3);
  // The same on one thread.
  EXPECT_EQ(opt::refine_rows(q.run(1), two_steps(), {}, start), rows);
  // A pinned first row stays.
  const std::vector<opt::FreeValues> pinned = opt::refine_rows(q.run(), two_steps(), {0, true, false}, start);
  EXPECT_EQ(pinned[0][0], 0.1);
  EXPECT_NEAR(pinned[2][0], 1, 1e-3);
  // Within the rate (0.5 per unit of time, steps of 0.5) and the boxes.
  const std::vector<opt::FreeValues> slow =
      opt::refine_rows(q.run(), {step(0, 0.5, {box1(-4, 0.2)}), step(0.5, 1, {box1(-4, 4)})}, {0.5, false, false},
                       {{0}, {0}, {0}});
  EXPECT_LE(slow[1][0], 0.2);
  for (std::size_t k = 0; k < 2; ++k) EXPECT_LE(std::fabs(slow[k + 1][0] - slow[k][0]), 0.25 * 0.999) << k;
  EXPECT_GT(slow[2][0], 0.2);  // it did move towards p = T
}
