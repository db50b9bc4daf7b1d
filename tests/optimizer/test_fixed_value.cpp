// The best fixed value (optimizer/fixed_value.hpp) under the band with the
// objective abs(p): a fixed p holds for every T of [0, 1] only in
// [0.4, 0.6], so the best one is 0.4, peaking at 0.4.
#include "optimizer/fixed_value.hpp"
#include "optimizer/fixture.hpp"

#include <gtest/gtest.h>

#include <atomic>

using namespace ivm;
using namespace ivm::opt_fixture;

namespace {

std::vector<opt::StepResult> band_steps() {
  return {step(0, 0.5, {box1(-0.1, 0.6)}), step(0.5, 1, {box1(0.4, 1.1)})};
}

}  // namespace

TEST(FixedValue, TheBestValueAdmissibleOnEveryStepAndItsCertifiedPeak) {
  const Question q(band("abs(p)"));
  const opt::FixedValue f = opt::best_fixed_value(q.run(2), band_steps(), 0);
  ASSERT_TRUE(f.end.goes_on());
  ASSERT_TRUE(f.value);
  const double x = (*f.value)[0];
  EXPECT_GE(x, 0.4);
  EXPECT_LE(x, 0.4 + 1e-4);
  // Certified: at least |x|, within alpha (1e-3 of the peak) of it.
  EXPECT_GE(f.peak, x);
  EXPECT_LE(f.peak, x + 1e-3 * x);
  EXPECT_GT(f.boxes, 0u);
  // Chosen by estimates alone: the same value, with its estimated peak.
  const opt::FixedChoice c = opt::choose_fixed_value(q.run(), band_steps(), {box1(0.4, 0.6)});
  EXPECT_EQ(c.value, *f.value);
  EXPECT_DOUBLE_EQ(c.estimate, x);
  // An alpha given is the tolerance of the peak.
  const opt::FixedValue coarse = opt::best_fixed_value(q.run(1), band_steps(), 0.05);
  EXPECT_GE(coarse.peak, x);
  EXPECT_LE(coarse.peak, x + 0.05);
}

TEST(FixedValue, NoneWhenNoValueIsAdmissibleThroughoutOrNothingIsMinimised) {
  const Question q(band("abs(p)"));
  const opt::FixedValue apart =
      opt::best_fixed_value(q.run(), {step(0, 0.5, {box1(-0.1, 0.3)}), step(0.5, 1, {box1(0.4, 1.1)})}, 0);
  EXPECT_TRUE(apart.end.goes_on());
  EXPECT_FALSE(apart.value);
  const Question none(band());
  EXPECT_FALSE(opt::best_fixed_value(none.run(), band_steps(), 0).value);
  EXPECT_TRUE(opt::choose_fixed_value(q.run(), band_steps(), {}).value.empty());
}

TEST(FixedValue, AnInterruptStopsThePhase) {
  const Question q(band("abs(p)"));
  const std::atomic<bool> stop{true};
  const opt::FixedValue f = opt::best_fixed_value(q.run(1, &stop), band_steps(), 0);
  EXPECT_EQ(f.end.kind, opt::PhaseEnd::Kind::Interrupted);
  EXPECT_FALSE(f.value);
}

// The worst case over u in [0, 1] of (p - 0.3)^2 + u p is (p - 0.3)^2 +
// max(0, p): smallest at p = 0, 0.09. Estimates at u's midpoint prefer p =
// 0.05, whose worst case is 0.1125: the branch and bound on the fixed value
// must find 0 and prove that no fixed value does better than alpha below.
TEST(FixedValue, TheBestValueIsTheWorstCasesNotTheEstimates) {
  const Question q(
      "time T in [0, 1];\nuncertain u in [0, 1];\nfree p in [-1, 1];\nconstraints\n  c: p <= 2;\n"
      "objective\n  minimize (p - 0.3)^2 + u*p;\nend\n");
  const std::vector<opt::StepResult> steps{step(0, 0.5, {box1(-1, 1)}), step(0.5, 1, {box1(-1, 1)})};
  const opt::FixedChoice estimate = opt::choose_fixed_value(q.run(), steps, {box1(-1, 1)});
  EXPECT_NEAR(estimate.value[0], 0.05, 1e-3);  // what the estimates alone choose
  const double alpha = 1e-3;
  const opt::FixedValue f = opt::best_fixed_value(q.run(2), steps, alpha);
  ASSERT_TRUE(f.value);
  const double p = (*f.value)[0];
  const double worst = (p - 0.3) * (p - 0.3) + std::max(0.0, p);
  EXPECT_LE(worst, 0.09 + alpha);
  EXPECT_GE(f.peak, worst - 1e-12);  // certified
  EXPECT_LE(f.peak, 0.09 + alpha);
  EXPECT_LE(f.lower, 0.09);          // proven: no fixed value below it
  EXPECT_GE(f.lower, f.peak - alpha);
}
