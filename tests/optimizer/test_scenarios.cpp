// The planner's scenarios (optimizer/scenarios.hpp): which steps' scenarios
// hold at an instant, and the corners chosen, on objectives whose worst case
// over the uncertain values is known in closed form: the planner's cost
// with the scenarios must equal it where the corners are right, and never
// exceed it anywhere (each scenario is a real point).
#include "optimizer/scenarios.hpp"
#include "optimizer/fixture.hpp"
#include "optimizer/planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace ivm;
using namespace ivm::opt_fixture;

namespace {

// Steps [0, 0.5] and [0.5, 1] with the admissible boxes given.
std::vector<opt::StepResult> two_steps(double lo, double hi) {
  return {step(0, 0.5, {box1(lo, hi)}), step(0.5, 1, {box1(lo, hi)})};
}

// The planner's cost at (t, x) with the scenarios of `steps`.
double cost_with(const Question& q, const opt::Scenarios& s, double t, double x) {
  opt::Run run = q.run();
  run.scenarios = &s;
  Workspace ws(q.p().dag);
  return opt::point_cost(run, t, {x}, ws);
}

}  // namespace

TEST(Scenarios, AnInstantTakesTheScenariosOfTheStepsThatHoldIt) {
  const opt::Scenarios s({Interval(0, 0.5), Interval(0.5, 1)}, {{{1.0}}, {{2.0}, {3.0}}});
  ASSERT_EQ(s.at(0.25).size(), 1u);
  EXPECT_EQ(s.at(0.25)[0].size(), 1u);
  EXPECT_EQ(s.at(0.5).size(), 2u);  // a row between two steps: both
  ASSERT_EQ(s.at(0.75).size(), 1u);
  EXPECT_EQ(s.at(0.75)[0].size(), 2u);
  EXPECT_TRUE(s.at(1.5).empty());
  EXPECT_TRUE(s.at(-1).empty());
}

// |x - T + u| with u in [-0.1, 0.1]: worst case |x - T| + 0.1. The nominal
// best is x = T, where the term is 0 and changes sign over u: both corners.
TEST(Scenarios, BothCornersOfATermThatChangesSign) {
  const Question q("time T in [0, 1];\nuncertain u in [-0.1, 0.1];\nfree p in [-2, 2];\nconstraints\n  c: p <= 5;\n"
                   "objective\n  minimize abs(p - T + u);\nend\n");
  const opt::Scenarios s = opt::worst_scenarios(q.run(), two_steps(-2, 2));
  ASSERT_EQ(s.steps(), 2u);
  EXPECT_EQ(s.of_step(0).size(), 3u);  // the middle and u = -0.1, +0.1
  for (double t : {0.1, 0.25, 0.5, 0.8})
    for (double x : {-1.0, t - 0.05, t, t + 0.2, 1.5})
      EXPECT_NEAR(cost_with(q, s, t, x), std::fabs(x - t) + 0.1, 1e-12) << t << " " << x;
}

// -(p - T) + 0.1 u - 5 in abs, u in [-1, 1]: the term is about -5 near the
// nominal best, so its magnitude grows where it falls: u = -1 (a corner by
// the signed term would take u = +1 and see 0.2 less than the worst case).
TEST(Scenarios, TheCornerOfANegativeTermIsWhereItFalls) {
  const Question q("time T in [0, 1];\nuncertain u in [-1, 1];\nfree p in [-2, 2];\nconstraints\n  c: p <= 5;\n"
                   "objective\n  minimize max(abs(T - p + 0.1*u - 5), abs(p - T));\nend\n");
  const opt::Scenarios s = opt::worst_scenarios(q.run(), two_steps(-2, 2));
  for (double t : {0.2, 0.7})
    for (double x : {t - 0.5, t, t + 0.5}) {
      const double worst = std::max(std::fabs(t - x - 0.1 - 5), std::fabs(x - t));
      EXPECT_NEAR(cost_with(q, s, t, x), worst, 1e-12) << t << " " << x;
    }
}

// Far from where the corners were chosen a cost may fall short of the worst
// case, never exceed it: the largest of |p u + T| over u in [-1, 1] is
// |p| + |T|, and every cost lies at or below it.
TEST(Scenarios, ACostNeverExceedsTheWorstCase) {
  const Question q("time T in [0, 1];\nuncertain u in [-1, 1];\nfree p in [-2, 2];\nconstraints\n  c: p <= 5;\n"
                   "objective\n  minimize abs(p*u + T) + p^2;\nend\n");
  const opt::Scenarios s = opt::worst_scenarios(q.run(), two_steps(-2, 2));
  for (int i = 0; i <= 20; ++i)
    for (int k = 0; k <= 40; ++k) {
      const double t = i / 20.0, x = -2 + k / 10.0;
      EXPECT_LE(cost_with(q, s, t, x), std::fabs(x) + t + x * x + 1e-12) << t << " " << x;
    }
}

// Without uncertain values, or without an objective, the middle alone.
TEST(Scenarios, WithoutUncertainValuesTheMiddleAlone) {
  const Question q(band("abs(p - T)"));
  const opt::Scenarios s = opt::worst_scenarios(q.run(), two_steps(-0.1, 0.6));
  EXPECT_EQ(s.of_step(0).size(), 1u);
  EXPECT_EQ(s.of_step(1).size(), 1u);
  EXPECT_NEAR(cost_with(q, s, 0.3, 0.5), 0.2, 1e-15);
}
