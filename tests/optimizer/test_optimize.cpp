// The orchestrator (optimizer/optimizer.cpp): the phases in order, the
// report built from them, and the run stopped by the first phase that does
// not go on (infeasible, undecided, interrupted), on the band with the
// objective abs(p), whose best law peaks at 0.4 and best fixed value is 0.4.
#include "optimizer/fixture.hpp"
#include "optimizer/optimizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>

using namespace ivm;
using namespace ivm::opt_fixture;

TEST(Optimize, TheReportOfACertifiedLaw) {
  const Question q(band("abs(p)"));
  opt::OptimizeOptions o;
  o.dt = 0.25;
  o.threads = 2;
  const opt::OptimizeReport r = opt::optimize(q.p(), o);
  ASSERT_EQ(r.outcome, opt::OptimizeReport::Outcome::Law) << r.reason;
  EXPECT_EQ(r.free_vars, q.free_vars());
  ASSERT_EQ(r.steps.size(), 4u);
  EXPECT_EQ(r.law.rows(), 5u);
  EXPECT_EQ(r.steps_halved, 0u);
  EXPECT_TRUE(r.reason.empty());
  EXPECT_TRUE(r.where.is_empty());
  // No law peaks below 0.4: the law's certified peak is above, the proven
  // bound below.
  EXPECT_GE(r.peak_law, 0.4);
  EXPECT_LE(r.peak_law, 0.45);
  EXPECT_LE(r.best_peak_lower, 0.4);
  EXPECT_GT(r.alpha, 0);
  double peak = -Interval::inf(), lower = -Interval::inf();
  for (const opt::StepResult& s : r.steps) {
    EXPECT_LE(s.best_lower, s.objective_upper);
    peak = std::max(peak, s.objective_upper);
    lower = std::max(lower, s.best_lower);
  }
  EXPECT_EQ(r.peak_law, peak);
  EXPECT_EQ(r.best_peak_lower, lower);
  EXPECT_EQ(r.decided, (Interval(peak) - Interval(lower)).hi() <= r.alpha);
  ASSERT_TRUE(r.best_fixed);
  EXPECT_NEAR((*r.best_fixed)[0], 0.4, 0.02);
  EXPECT_GE(r.peak_fixed, (*r.best_fixed)[0]);
  EXPECT_GT(r.boxes, 0u);
}

TEST(Optimize, TheFirstPhaseThatDoesNotGoOnEndsTheRun) {
  // Infeasible: every p fails at T < 0.5; no steps reported.
  const Question stroke("time T in [0, 1];\nfree p in [-1, 1];\nconstraints\n  stroke: p*p <= T - 0.5;\nend\n");
  opt::OptimizeOptions o;
  o.dt = 0.1;
  o.min_dt = 0.1;
  const opt::OptimizeReport inf = opt::optimize(stroke.p(), o);
  EXPECT_EQ(inf.outcome, opt::OptimizeReport::Outcome::Infeasible);
  EXPECT_EQ(inf.excluded_by, std::vector<std::string>{"stroke"});
  EXPECT_TRUE(inf.steps.empty());
  EXPECT_EQ(inf.law.rows(), 0u);
  // Undecided at the candidates: a start outside the first step's set; the
  // steps are reported.
  const Question q(band("abs(p)"));
  o = {};
  o.dt = 0.5;
  o.start = {"0.7"};
  const opt::OptimizeReport pin = opt::optimize(q.p(), o);
  EXPECT_EQ(pin.outcome, opt::OptimizeReport::Outcome::Undecided);
  EXPECT_EQ(pin.reason, "the law's start value is not admissible on the first step");
  EXPECT_EQ(pin.where, Interval(0, 0.5));
  EXPECT_EQ(pin.steps.size(), 2u);
  // Interrupted: undecided, "interrupted", no time range, no steps.
  const std::atomic<bool> stop{true};
  o = {};
  o.interrupt = &stop;
  const opt::OptimizeReport cut = opt::optimize(q.p(), o);
  EXPECT_EQ(cut.outcome, opt::OptimizeReport::Outcome::Undecided);
  EXPECT_EQ(cut.reason, "interrupted");
  EXPECT_TRUE(cut.where.is_empty());
  EXPECT_TRUE(cut.steps.empty());
}
