// `ivmotion optimize`: the quality of its laws against optima the tests
// compute themselves (issue 19), in two parts.
//
// Part 1, under a rate limit (`--max-rate`): a free value that should
// follow 0.5 sin(2 pi T) but may move at most R per unit of time.
// The best law of rate R has the peak d*(R) = max over T1, T2 of
// (|s(T1) - s(T2)| - R |T2 - T1|) / 2 (a function of slope at most R fits in
// the band [s - d, s + d] exactly when every two instants allow it), which
// the test computes densely itself. The certified peak must be within 0.3 %
// of it, never above the best constant's (the planner once gave laws worse
// than doing nothing, or none at all for small rates), and the table's rows
// must respect the rate on their decimals.
//
// Part 2, without one, near the pointwise limit: L = max over T of (min
// over admissible x of the worst case of the objective over the uncertain
// values) bounds every law's peak from below, and the certified law must
// come within 0.3 % of it. Each question
// has L in closed form, and fails a way the optimiser once did:
//  - the worst case and the nominal case have their best values apart (a
//    kink that a tolerance moves): a plan on the nominal objective peaks
//    twice the limit;
//  - the best value lies on a constraint's border that moves with time (a
//    leg at its stroke): the admissible boxes of a step stop short of it,
//    by the box resolution and by the border's motion within the step.
// Each law is also verified (`verify --law`), and the proven lower bound
// must lie below L (it is a bound for every law, the best one included).
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>
#include <string>

using ivm::test::run_ivmotion;
using ivm::test::temp_dir;
using ivm::test::write_temp;
using nlohmann::json;

namespace {

const char* kFollow =
    "time T in [0, 1];\nfree phi in [-2, 2];\nconstraints\n  c: phi <= 1.5;\n"
    "objective\n  minimize abs(phi - 0.5*sin(2*pi*T));\nend\n";

double target(double t) { return 0.5 * std::sin(2 * std::numbers::pi * t); }

// d*(R) on a grid of 2001 instants (the true value lies within 1e-6 of it).
double best_peak(double rate) {
  const int n = 2000;
  double best = 0;
  for (int i = 0; i <= n; ++i)
    for (int j = i; j <= n; ++j) {
      const double t1 = static_cast<double>(i) / n, t2 = static_cast<double>(j) / n;
      best = std::max(best, (std::fabs(target(t1) - target(t2)) - rate * (t2 - t1)) / 2);
    }
  return best;
}

}  // namespace

TEST(OptimizeRateE2E, TheLawIsNearTheBestOfItsRateAndNeverWorseThanAConstant) {
  const std::string spec = write_temp("follow.ivm", kFollow);
  const std::string dir = temp_dir();
  for (const char* rate : {"0.01", "0.5", "2"}) {
    SCOPED_TRACE(rate);
    const auto r = run_ivmotion("optimize '" + spec + "' --table '" + dir + "/law.csv' --max-rate " + rate + " --json -");
    ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
    const json j = json::parse(r.out);
    const double peak = j["peak_objective"].get<double>();
    const double best = best_peak(std::stod(rate));
    EXPECT_GE(peak, best - 1e-6);  // certified: no law of the rate does better
    EXPECT_LE(peak, best * 1.003 + 1e-6) << "best law of rate " << rate << ": " << best;
    EXPECT_LE(peak, j["peak_objective_fixed"].get<double>() + 1e-12);
    const json& rows = j["law"];
    for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
      const double dt = std::stod(rows[k + 1]["T"].get<std::string>()) - std::stod(rows[k]["T"].get<std::string>());
      const double dphi = std::stod(rows[k + 1]["phi"].get<std::string>()) - std::stod(rows[k]["phi"].get<std::string>());
      EXPECT_LE(std::fabs(dphi), std::stod(rate) * dt * (1 + 1e-9)) << "row " << k;
    }
  }
}

// The plan ranks laws on estimates; where they mislead, the certified law
// must still be no worse than the best fixed value. Here the estimate sees
// nothing of 10 p u^2 (its gradient in u is 0 at the middle u = 0, so no
// corner is tried): it prefers a law that follows 0.5 sin(2 pi T) within the
// rate 0.01 (estimated peak 0.4975), whose true peak is 0.4975 + 10 x
// 0.0025 = 0.52; the fixed value 0 peaks at 0.5.
TEST(OptimizeRateE2E, NeverWorseThanTheBestFixedValueWhereTheEstimatesMislead) {
  const std::string spec = write_temp(
      "mislead.ivm",
      "time T in [0, 1];\nuncertain u in [-1, 1];\nfree phi in [-2, 2];\nconstraints\n  c: phi <= 1.5;\n"
      "objective\n  minimize abs(phi - 0.5*sin(2*pi*T)) + 10*phi*u^2;\nend\n");
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + temp_dir() + "/mislead.csv' --max-rate 0.01 --json -");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  const json j = json::parse(r.out);
  EXPECT_LE(j["peak_objective"].get<double>(), j["peak_objective_fixed"].get<double>()) << r.out;
  EXPECT_LE(j["peak_objective"].get<double>(), 0.5 * 1.003);
}

// Part 2: near the pointwise limit.

namespace {

struct Optimised {
  double peak = NAN, proven = NAN;
  bool decided = false;
};

// optimize, then verify --law on the table it wrote.
Optimised optimise(const std::string& name, const std::string& spec_text, const std::string& options = "") {
  const std::string spec = write_temp(name + ".ivm", spec_text);
  const std::string table = temp_dir() + "/" + name + ".csv";
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' --json - " + options);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  if (r.exit_code != 0) return {};
  const json j = json::parse(r.out);
  const auto v = run_ivmotion("verify '" + spec + "' --law '" + table + "'");
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  return {j["peak_objective"].get<double>(), j["best_peak_lower"].get<double>(), j["decided_to_alpha"].get<bool>()};
}

void expect_near_limit(const Optimised& o, double limit) {
  EXPECT_LE(o.peak, 1.003 * limit) << "the pointwise limit is " << limit;
  EXPECT_GE(o.peak, limit - 1e-9) << "a law below the pointwise limit: the certificate is wrong";
  EXPECT_LE(o.proven, limit) << "the proven lower bound is above the best law's peak";
}

}  // namespace

// max(x - s + u, s - x) with u in [-c, c] and s = sin(3T): the worst case
// max(x - s + c, s - x) is least at x = s - c/2, where it is c/2, for every
// T: L = c/2. At the nominal best x = s, the worst case is c.
TEST(OptimizeLimitE2E, TheLawFollowsTheWorstCaseNotTheNominalOne) {
  const Optimised o = optimise("kink",
                               "time T in [0, 1];\nuncertain u in [-0.2, 0.2];\nfree x in [-2, 2];\n"
                               "constraints\n  band: -1 <= x - sin(3*T) <= 1;\n"
                               "objective\n  minimize max(x - sin(3*T) + u, sin(3*T) - x);\nend\n");
  expect_near_limit(o, 0.1);
  EXPECT_TRUE(o.decided);
}

// Terms in abs, the uncertain value in one: |x - s| and |2 (s - x) + u|
// with s = cos(2T), u in [-c, c]. With d = s - x the worst case is
// max(|d|, 2 |d| + c), least at d = 0: L = c. At d = 0 the second term is
// 0 at the nominal u, so the sign of its gradient alone would pick one
// corner, u = +c; on that corner alone the plan sees max(|d|, |2d + c|),
// least at d = -c/2, where the true worst case is 2c.
TEST(OptimizeLimitE2E, BothCornersOfATermInAbsAreTried) {
  const Optimised o = optimise("abs_kink",
                               "time T in [0, 1];\nuncertain u in [-0.05, 0.05];\nfree x in [-2, 2];\n"
                               "constraints\n  band: -1 <= x - cos(2*T) <= 1;\n"
                               "objective\n  minimize max(abs(x - cos(2*T)), abs(2*(cos(2*T) - x) + u));\nend\n");
  expect_near_limit(o, 0.05);
}

// |x - 1| + T with the stroke x + u <= T/2 (u in [-0.01, 0.01], the border
// at its worst corner x <= T/2 - 0.01): the best x is on the border, where
// the worst case is 1.01 + T/2: L = 1.51 at T = 1. A step's admissible box
// ends where the border is lowest in the step, and the boxes stop a
// resolution (4/256 here) short of it unless the border is contracted.
TEST(OptimizeLimitE2E, TheLawRunsAlongAMovingStrokeLimit) {
  const Optimised o = optimise("stroke",
                               "time T in [0, 1];\nuncertain u in [-0.01, 0.01];\nfree x in [-2, 2];\n"
                               "constraints\n  stroke: x + u <= T/2;\n"
                               "objective\n  minimize abs(x - 1) + T;\nend\n");
  expect_near_limit(o, 1.51);
  EXPECT_TRUE(o.decided);
}

// The same border in the middle of the range, with the peak there: the
// objective (x - 1)^2 is least on the border, the peak at T = 0.5 where the
// border x <= |T - 0.5| - 0.01 is lowest: L = 1.01^2.
TEST(OptimizeLimitE2E, ThePeakOnABorderInsideTheRange) {
  const Optimised o = optimise("stroke_inside",
                               "time T in [0, 1];\nuncertain u in [-0.01, 0.01];\nfree x in [-2, 2];\n"
                               "constraints\n  stroke: x + u <= abs(T - 0.5);\n"
                               "objective\n  minimize (x - 1)^2;\nend\n");
  expect_near_limit(o, 1.01 * 1.01);
}
