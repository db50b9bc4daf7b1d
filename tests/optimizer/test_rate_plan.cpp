// The rate-limited plan (optimizer/rate_plan.hpp): the interval-set
// operations it propagates with, the bottleneck law on costs whose best law
// under a rate is known by hand (a target that jumps), the best constant
// (rate 0), pinned rows and admissible boxes, and, on random costs, a
// bottleneck never above that of any law through the grid values (found by
// exhaustive search), with rows inside the rate and the boxes.
#include "optimizer/fixture.hpp"
#include "optimizer/rate_plan.hpp"
#include "support/mpfr_reference.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace ivm;
using namespace ivm::opt_fixture;

namespace {

// Costs (x - target(i))^2 on a grid of [-2, 2], per sub-row i (rows at even i).
opt::SampledCosts squares(std::size_t subrows, const std::function<double(std::size_t)>& target, std::size_t n = 401) {
  opt::SampledCosts c;
  for (std::size_t j = 0; j < n; ++j) c.grid.push_back(-2 + 4.0 * static_cast<double>(j) / (n - 1));
  c.cost.resize(subrows);
  for (std::size_t i = 0; i < subrows; ++i)
    for (double x : c.grid) c.cost[i].push_back((x - target(i)) * (x - target(i)));
  return c;
}

std::vector<opt::StepResult> uniform_steps(std::size_t n, std::vector<Box> boxes = {box1(-2, 2)}) {
  std::vector<opt::StepResult> steps;
  for (std::size_t k = 0; k < n; ++k) steps.push_back(step(static_cast<double>(k) / n, static_cast<double>(k + 1) / n, boxes));
  return steps;
}

double interpolated(const opt::SampledCosts& c, std::size_t i, double x) {
  const auto& g = c.grid;
  if (x <= g.front()) return c.cost[i].front();
  for (std::size_t j = 0; j + 1 < g.size(); ++j)
    if (x <= g[j + 1]) return c.cost[i][j] + (c.cost[i][j + 1] - c.cost[i][j]) * (x - g[j]) / (g[j + 1] - g[j]);
  return c.cost[i].back();
}

}  // namespace

TEST(RatePlan, IntervalSets) {
  using S = opt::IntervalSet;
  EXPECT_EQ(opt::dilate(S{{0, 1}, {1.5, 2}}, 0.25), (S{{-0.25, 2.25}}));
  EXPECT_EQ(opt::clip(S{{0, 1}, {2, 3}}, 0.5, 2.5), (S{{0.5, 1}, {2, 2.5}}));
  EXPECT_EQ(opt::intersect(S{{0, 1}, {2, 3}}, S{{0.5, 2.5}}), (S{{0.5, 1}, {2, 2.5}}));
  EXPECT_EQ(opt::unite(S{{0, 1}}, S{{0.5, 2}, {3, 4}}), (S{{0, 2}, {3, 4}}));
  EXPECT_TRUE(opt::clip(S{{0, 1}}, 2, 3).empty());
  // Linear interpolation between samples finds the crossings: x^2 <= 0.25.
  const std::vector<double> grid{-1, 0, 1};
  EXPECT_EQ(opt::sublevel(grid, {1, 0, 1}, 0.25), (S{{-0.25, 0.25}}));
  // A sample with no value excludes its cells.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(opt::sublevel(grid, {0, inf, 0}, 1), (S{{-1, -1}, {1, 1}}));
}

// The target jumps from 0 to 1 between rows 5 and 6 of 10 steps of 0.1: a
// law moving at most w = 0.999 * 0.1 R per step best sits (1 - w) / 2 away
// from each side at the jump, for a bottleneck ((1 - w) / 2)^2; with rate 0,
// the best constant is 1/2, bottleneck 1/4.
TEST(RatePlan, AJumpIsMetHalfWayWithinTheRate) {
  const auto steps = uniform_steps(10);
  const opt::SampledCosts c = squares(21, [](std::size_t i) { return i <= 10 ? 0.0 : 1.0; }, 4001);
  for (double rate : {0.0, 1.0, 4.0}) {
    SCOPED_TRACE(rate);
    const auto plan = opt::rate_limited_plan(steps, c, {rate, {}, {}});
    ASSERT_TRUE(plan);
    // Sub-row 11 (the middle of step 5) already wants 1: the law meets the
    // jump over half a step less.
    const double w = 0.999 * 0.1 * rate;
    const double d = std::max(0.0, (1 - w / 2) / 2);
    EXPECT_NEAR(plan->bottleneck, d * d, 2e-3);
    ASSERT_EQ(plan->rows.size(), 11u);
    for (std::size_t k = 0; k + 1 < plan->rows.size(); ++k)
      EXPECT_LE(std::fabs(plan->rows[k + 1][0] - plan->rows[k][0]), 0.1 * rate + 1e-12) << k;
    if (rate == 0) {
      for (const auto& r : plan->rows) EXPECT_NEAR(r[0], 0.5, 1e-3);
    }
  }
}

TEST(RatePlan, PinnedRowsAndBoxesAreKept) {
  // The admissible values are [0.5, 2]: the best constant is 0.5 (target 0).
  const auto steps = uniform_steps(4, {box1(0.5, 2)});
  const opt::SampledCosts c = squares(9, [](std::size_t) { return 0.0; });
  const auto flat = opt::rate_limited_plan(steps, c, {0.0, {}, {}});
  ASSERT_TRUE(flat);
  for (const auto& r : flat->rows) EXPECT_NEAR(r[0], 0.5, 1e-9);
  // Pinned at 1.5 and 1.0 with rate 2 (0.5 per step of 0.25): it comes down
  // to 0.5 and back as far as the rate allows.
  const auto pinned = opt::rate_limited_plan(steps, c, {2.0, 1.5, 1.0});
  ASSERT_TRUE(pinned);
  EXPECT_EQ(pinned->rows.front()[0], 1.5);
  EXPECT_EQ(pinned->rows.back()[0], 1.0);
  for (const auto& r : pinned->rows) {
    EXPECT_GE(r[0], 0.5);
    EXPECT_LE(r[0], 2.0);
  }
  // Pinned 1.5 apart with a rate that covers 1 in four steps: no law.
  EXPECT_FALSE(opt::rate_limited_plan(steps, c, {1.0, 0.5, 2.0}));
}

// Random costs on a coarse grid: the plan's bottleneck is at most that of
// the best law through grid values within the rate (exhaustive search), at
// least the largest of the sub-rows' least costs, and its rows have costs
// within the bottleneck, steps within the rate and values inside the boxes.
TEST(RatePlan, NeverAboveTheBestLawThroughTheGrid) {
  test::Random rnd(19);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 2 + trial % 3, points = 5 + trial % 4;
    const double lo = rnd.uniform(-2, 0), hi = rnd.uniform(0.5, 2);
    const auto steps = uniform_steps(n, {box1(lo, hi)});
    opt::SampledCosts c;
    for (std::size_t j = 0; j < points; ++j) c.grid.push_back(lo + (hi - lo) * static_cast<double>(j) / (points - 1));
    c.cost.assign(2 * n + 1, {});
    for (auto& row : c.cost)
      for (std::size_t j = 0; j < points; ++j) row.push_back(rnd.uniform(0, 10));
    const double rate = rnd.uniform(0, 3 * (hi - lo));
    const double w = 0.999 * rate / static_cast<double>(n);
    // Exhaustive: every grid path over the sub-rows with half-steps <= w/2.
    double brute = std::numeric_limits<double>::infinity();
    std::vector<std::size_t> path(2 * n + 1);
    std::function<void(std::size_t, double)> go = [&](std::size_t i, double worst) {
      if (worst >= brute) return;
      if (i == path.size()) {
        brute = worst;
        return;
      }
      for (std::size_t j = 0; j < points; ++j) {
        if (i > 0 && std::fabs(c.grid[j] - c.grid[path[i - 1]]) > w / 2) continue;
        path[i] = j;
        go(i + 1, std::max(worst, c.cost[i][j]));
      }
    };
    go(0, -std::numeric_limits<double>::infinity());
    const auto plan = opt::rate_limited_plan(steps, c, {rate, {}, {}});
    ASSERT_TRUE(plan) << trial;  // a constant grid path always exists
    EXPECT_LE(plan->bottleneck, brute * (1 + 1e-9)) << trial;
    double floor = 0;
    for (const auto& row : c.cost) floor = std::max(floor, *std::min_element(row.begin(), row.end()));
    EXPECT_GE(plan->bottleneck, floor * (1 - 1e-9)) << trial;
    for (std::size_t k = 0; k <= n; ++k) {
      const double x = plan->rows[k][0];
      EXPECT_GE(x, lo);
      EXPECT_LE(x, hi);
      EXPECT_LE(interpolated(c, 2 * k, x), plan->bottleneck * (1 + 1e-6) + 1e-9) << trial << " row " << k;
      if (k < n) {
        EXPECT_LE(std::fabs(plan->rows[k + 1][0] - x), rate / static_cast<double>(n) + 1e-12) << trial;
      }
    }
  }
}
