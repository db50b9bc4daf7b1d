// Lower bounds of the best law (optimizer/lower_bound.hpp) under the band
// with the objective abs(p), where the best law is known: p = max(0, T - 0.6)
// (the band forces p >= T - 0.6), whose worst case is 0 on [0, 0.5] and 0.4
// on [0.5, 1] (at T = 1), and no law does better. Every lower bound must lie
// at or below those, and close to them where the search is meant to reach.
#include "optimizer/certify.hpp"
#include "optimizer/fixture.hpp"
#include "optimizer/lower_bound.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>

using namespace ivm;
using namespace ivm::opt_fixture;

namespace {

Decimal dec(const char* text) { return *decimal_number(text); }

Box at_time(const Question& q, double t) {
  Box b = q.p().domain();
  b[q.p().time_var] = Interval(t);
  return b;
}

}  // namespace

// At T = 1 the band leaves p in [0.4, 1.6]: the smallest |p| is 0.4.
TEST(LowerBound, TheBestValueAtOnePointIsBoundedFromBelow) {
  const Question q(band("abs(p)"));
  Workspace ws(q.p().dag);
  const opt::LowerSearch search{std::numeric_limits<double>::infinity(), 1e-3, 128, false};
  const double at1 = opt::best_lower(q.run(), at_time(q, 1), search, {}, {}, ws);
  EXPECT_LE(at1, 0.4);
  EXPECT_GE(at1, 0.4 - 2e-3);
  // At T = 0.25, p = 0 is admissible: the bound is at most 0.
  EXPECT_LE(opt::best_lower(q.run(), at_time(q, 0.25), search, {}, {}, ws), 0);
  // A target reached ends the search: the bound is then at least it.
  const double to = opt::best_lower(q.run(), at_time(q, 1), {0.2, 1e-9, 128, false}, {}, {}, ws);
  EXPECT_GE(to, 0.2);
  EXPECT_LE(to, 0.4);
  // Without an objective every law is as good: 0.
  const Question none(band());
  Workspace ws2(none.p().dag);
  EXPECT_EQ(opt::best_lower(none.run(), at_time(none, 1), search, {}, {}, ws2), 0);
}

TEST(LowerBound, ThePointOfAStepsBound) {
  const Question q("time T in [0, 1];\nuncertain u in [-0.5, 0.5];\nfree p in [-2, 2];\nconstraints\n"
                   "  band: -0.6 <= p - T + u <= 0.6;\nobjective\n  minimize abs(p);\nend\n");
  const std::size_t u = q.var("u"), p = q.var("p");
  const Box mid = opt::lower_point(q.p(), Interval(0.5, 1), {});
  EXPECT_EQ(mid[q.p().time_var], Interval(0.75));
  EXPECT_EQ(mid[u], Interval(0));
  EXPECT_EQ(mid[p], q.p().vars[p].outer);  // the free variable keeps its domain
  Box at = q.p().domain();
  at[q.p().time_var] = Interval(0.9);
  at[u] = Interval(std::nextafter(0.5, 1.0));  // a rounding beyond the range
  const Box found = opt::lower_point(q.p(), Interval(0.5, 1), at);
  EXPECT_EQ(found[q.p().time_var], Interval(0.9));
  EXPECT_EQ(found[u], Interval(0.5));
  EXPECT_EQ(opt::real_value(q.p(), u, -3), Interval(-0.5));
}

// The phase on two steps whose certified bounds are 0.1 and 0.42 (alpha
// 0.05): the steps' own bounds at their middle instants, then the decision
// reaches 0.37 = 0.42 - 0.05 at T = 1, and nothing goes above 0.4.
TEST(LowerBound, NoBoundAboveTheBestLawAndTheDecisionReachesItsTarget) {
  const Question q(band("abs(p)"));
  std::vector<opt::StepResult> steps{step(0, 0.5, {box1(-0.1, 0.6)}), step(0.5, 1, {box1(0.4, 1.1)})};
  steps[0].objective_upper = 0.1;
  steps[1].objective_upper = 0.42;
  const BoundLaw law = opt::spelled_law(q.p(), q.free_vars(), {dec("0"), dec("0.5"), dec("1")}, {{0}, {0}, {0.42}},
                                        {}, {});
  const opt::LowerBounds b = opt::lower_bounds(q.run(2), steps, {Box{}, Box{}}, 0.05, law);
  ASSERT_TRUE(b.end.goes_on());
  ASSERT_EQ(b.best_lower.size(), 2u);
  EXPECT_LE(b.best_lower[0], 0);
  EXPECT_LE(b.best_lower[1], 0.4);
  EXPECT_GE(b.best_lower[1], 0.37);
  // The decision alone, from bounds already at the target: nothing to do.
  steps[0].best_lower = -1;
  steps[1].best_lower = 0.38;
  EXPECT_EQ(opt::decide_to_alpha(q.run(), 0.05, law, {Box{}, Box{}}, steps), (std::vector<double>{-1, 0.38}));
}

TEST(LowerBound, TheDecisionToAlpha) {
  std::vector<opt::StepResult> steps(3);
  const double upper[] = {1, 3, 2}, lower[] = {0.5, 2.95, 1};
  for (std::size_t k = 0; k < 3; ++k) steps[k].objective_upper = upper[k], steps[k].best_lower = lower[k];
  const opt::PeakDecision d = opt::decide_peak(steps, 0.1);
  EXPECT_EQ(d.peak_law, 3);
  EXPECT_EQ(d.best_peak_lower, 2.95);
  EXPECT_TRUE(d.decided);
  EXPECT_FALSE(opt::decide_peak(steps, 0.01).decided);
  // No bound proven: not decided.
  steps[1].best_lower = -Interval::inf();
  steps[0].best_lower = steps[2].best_lower = -Interval::inf();
  EXPECT_FALSE(opt::decide_peak(steps, 1e300).decided);
}

TEST(LowerBound, AnInterruptStopsThePhase) {
  const Question q(band("abs(p)"));
  const std::atomic<bool> stop{true};
  std::vector<opt::StepResult> steps{step(0, 1, {box1(0.4, 0.6)})};
  steps[0].objective_upper = 0.5;
  const BoundLaw law = opt::spelled_law(q.p(), q.free_vars(), {dec("0"), dec("1")}, {{0.5}, {0.5}}, {}, {});
  const opt::LowerBounds b = opt::lower_bounds(q.run(1, &stop), steps, {Box{}}, 0.01, law);
  EXPECT_EQ(b.end.kind, opt::PhaseEnd::Kind::Interrupted);
  EXPECT_EQ(b.best_lower, std::vector<double>{-Interval::inf()});
}
