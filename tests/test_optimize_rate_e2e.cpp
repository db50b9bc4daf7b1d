// `ivmotion optimize --max-rate` end to end (issue 19): a free value that
// should follow 0.5 sin(2 pi T) but may move at most R per unit of time.
// The best law of rate R has the peak d*(R) = max over T1, T2 of
// (|s(T1) - s(T2)| - R |T2 - T1|) / 2 (a function of slope at most R fits in
// the band [s - d, s + d] exactly when every two instants allow it), which
// the test computes densely itself. The certified peak must be within 0.3 %
// of it, never above the best constant's (the planner once gave laws worse
// than doing nothing, or none at all for small rates), and the table's rows
// must respect the rate on their decimals.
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
