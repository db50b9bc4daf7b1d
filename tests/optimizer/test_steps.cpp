// The steps (optimizer/steps.hpp): uniform steps, the admissible sets of a
// band at each step (known in closed form), halving down to the width where
// a fast band has admissible values, an infeasible instant, what becomes of
// one step, and the interrupt.
#include "optimizer/steps.hpp"
#include "optimizer/fixture.hpp"

#include <gtest/gtest.h>

#include <atomic>

using namespace ivm;
using namespace ivm::opt_fixture;

namespace {

// Is every box of `boxes` inside [lo, hi] (sound), and is every point of
// [lo + margin, hi - margin] in one of them (tight)?
void expect_set(const std::vector<Box>& boxes, double lo, double hi, double margin) {
  ASSERT_FALSE(boxes.empty());
  for (const Box& b : boxes) {
    EXPECT_GE(b[0].lo(), lo) << format_interval(b[0]);
    EXPECT_LE(b[0].hi(), hi) << format_interval(b[0]);
  }
  for (int i = 0; i <= 100; ++i) {
    const double x = lo + margin + (hi - lo - 2 * margin) * i / 100;
    bool in = false;
    for (const Box& b : boxes) in |= b[0].lo() <= x && x <= b[0].hi();
    EXPECT_TRUE(in) << x;
  }
}

}  // namespace

TEST(Steps, UniformStepsCoverTheRangeInEqualParts) {
  const std::vector<Interval> s = opt::uniform_steps(Interval(0, 1), 0.25);
  ASSERT_EQ(s.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(s[k], Interval(0.25 * k, 0.25 * (k + 1))) << k;
  EXPECT_EQ(opt::uniform_steps(Interval(0, 1), 0.3).size(), 4u);  // ceil(1 / 0.3)
  EXPECT_EQ(opt::uniform_steps(Interval(0, 1), 0.1).size(), 10u);
  const std::vector<Interval> one = opt::uniform_steps(Interval(2, 3), 5);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0], Interval(2, 3));
  const std::vector<Interval> odd = opt::uniform_steps(Interval(-1, 2), 1);
  ASSERT_EQ(odd.size(), 3u);
  EXPECT_EQ(odd[0].lo(), -1);
  EXPECT_EQ(odd[2].hi(), 2);
  for (std::size_t k = 1; k < odd.size(); ++k) EXPECT_EQ(odd[k].lo(), odd[k - 1].hi());
}

// -0.6 <= p - T <= 0.6 for every T of [t0, t1]: p in [t1 - 0.6, t0 + 0.6].
TEST(Steps, TheAdmissibleSetsOfABandAtEachStep) {
  const Question q(band());
  const opt::StepsPhase s = opt::admissible_steps(q.run(), q.p().vars[q.p().time_var].outer, 0.5, 0.5 / 64, {});
  ASSERT_TRUE(s.end.goes_on()) << s.end.reason;
  ASSERT_EQ(s.steps.size(), 2u);
  EXPECT_EQ(s.halved, 0u);
  EXPECT_GT(s.boxes, 0u);
  EXPECT_EQ(s.steps[0].time, Interval(0, 0.5));
  EXPECT_EQ(s.steps[1].time, Interval(0.5, 1));
  // The resolution: 1/256 of p's range, 4.
  expect_set(s.steps[0].admissible, -0.1, 0.6, 0.04);
  expect_set(s.steps[1].admissible, 0.4, 1.1, 0.04);
  for (const opt::StepResult& r : s.steps) EXPECT_FALSE(r.halved);
}

// -0.1 <= p - 4 T <= 0.1 over a step of width w: p in [4 (t0 + w) - 0.1,
// 4 t0 + 0.1], empty for w >= 0.05. From steps of 0.125: halved twice, to
// eight steps of 1/32, where the set is 0.075 wide.
TEST(Steps, AStepWithoutAdmissibleValuesIsHalved) {
  const Question q("time T in [0, 0.25];\nfree p in [-1, 1];\nconstraints\n  fast: -0.1 <= p - 4*T <= 0.1;\nend\n");
  const opt::StepsPhase s = opt::admissible_steps(q.run(2), Interval(0, 0.25), 0.125, 0.125 / 64, {});
  ASSERT_TRUE(s.end.goes_on()) << s.end.reason;
  ASSERT_EQ(s.steps.size(), 8u);
  EXPECT_EQ(s.halved, 2u + 4u);
  for (std::size_t k = 0; k < 8; ++k) {
    const opt::StepResult& r = s.steps[k];
    EXPECT_TRUE(r.halved);
    EXPECT_EQ(r.time, Interval(k / 32.0, (k + 1) / 32.0));
    expect_set(r.admissible, 4 * r.time.hi() - 0.1, 4 * r.time.lo() + 0.1, 0.01);
  }
}

// p * p <= T - 0.5 excludes every p at every T < 0.5.
TEST(Steps, AnInstantThatExcludesEveryValueIsInfeasible) {
  const Question q("time T in [0, 1];\nfree p in [-1, 1];\nconstraints\n  stroke: p*p <= T - 0.5;\n"
                   "  other: p <= 5;\nend\n");
  const opt::StepsPhase s = opt::admissible_steps(q.run(), Interval(0, 1), 0.1, 0.1, {});
  ASSERT_EQ(s.end.kind, opt::PhaseEnd::Kind::Infeasible) << s.end.reason;
  ASSERT_TRUE(s.end.where.is_degenerate());
  EXPECT_LT(s.end.where.lo(), 0.5);
  EXPECT_GE(s.end.where.lo(), 0);
  EXPECT_EQ(s.end.excluded_by, std::vector<std::string>{"stroke"});
}

TEST(Steps, TheFateOfOneStep) {
  const Question q(band());
  const opt::AdmissibleOptions o;
  opt::StepSet with;
  with.admissible = {box1(0, 0.25), box1(0.25, 0.5)};
  const opt::StepFate kept = opt::step_fate(q.p(), Interval(0, 0.5), with, 0.01, 2, o);
  EXPECT_EQ(kept.kind, opt::StepFate::Kind::Kept);
  EXPECT_EQ(kept.admissible, std::vector<Box>{box1(0, 0.5)});  // merged
  // None admissible, some undecided: halved while the halves are wide
  // enough, else undecided over the step (so it is with too many steps).
  opt::StepSet none;
  none.undecided = {box1(0, 1)};
  EXPECT_EQ(opt::step_fate(q.p(), Interval(0, 0.5), none, 0.25, 2, o).kind, opt::StepFate::Kind::Halved);
  const opt::StepFate narrow = opt::step_fate(q.p(), Interval(0, 0.5), none, 0.3, 2, o);
  EXPECT_EQ(narrow.kind, opt::StepFate::Kind::Undecided);
  EXPECT_EQ(narrow.end.where, Interval(0, 0.5));
  EXPECT_EQ(narrow.end.reason, "no admissible value proven, down to the smallest step");
  EXPECT_EQ(opt::step_fate(q.p(), Interval(0, 0.5), none, 0.01, 200001, o).kind, opt::StepFate::Kind::Undecided);
  // Every value excluded, each box at an instant of its own, none at every
  // instant tried (the band admits values at each): undecided.
  opt::StepSet excluded;
  excluded.excluded = {box1(-2, 2)};
  excluded.excluded_by = {"band"};
  excluded.excluded_at = {0.25};
  const opt::StepFate moving = opt::step_fate(q.p(), Interval(0, 0.5), excluded, 0.3, 2, o);
  EXPECT_EQ(moving.kind, opt::StepFate::Kind::Undecided);
  EXPECT_NE(moving.end.reason.find("no instant excludes them all"), std::string::npos) << moving.end.reason;
  EXPECT_GT(moving.boxes, 0u);
}

TEST(Steps, AnInterruptStopsThePhase) {
  const Question q(band());
  const std::atomic<bool> stop{true};
  const opt::StepsPhase s = opt::admissible_steps(q.run(1, &stop), Interval(0, 1), 0.25, 0.25 / 64, {});
  EXPECT_EQ(s.end.kind, opt::PhaseEnd::Kind::Interrupted);
  EXPECT_EQ(s.end.reason, "interrupted");
  EXPECT_EQ(s.boxes, 0u);
}
