// End-to-end tests of what `ivmotion verify` reports: time ranges where a
// violation is proven against the true ones computed here, budgets that do
// what they say (box counts, never times), the floor of a question that its
// first box settles, and the summary's wording.
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

using ivm::test::run_ivmotion;
using ivm::test::write_temp;
using nlohmann::json;

namespace {

struct Outcome {
  int exit_code = -1;
  json j;
  std::string text;  // the summary of the same run without --json -
};

Outcome verify(const std::string& name, const std::string& spec, const std::string& extra = "") {
  const std::string path = write_temp(name, spec);
  Outcome r;
  const auto a = run_ivmotion("verify '" + path + "' --json - " + extra);
  r.exit_code = a.exit_code;
  r.j = json::parse(a.out, nullptr, false);
  const auto b = run_ivmotion("verify '" + path + "' " + extra);
  r.text = b.out + b.err;
  return r;
}

const json& constraint(const Outcome& r, const std::string& name) {
  static const json none;
  for (const auto& c : r.j["constraints"])
    if (c["name"] == name) return c;
  ADD_FAILURE() << "no constraint " << name << " in " << r.j.dump(2);
  return none;
}

double total_length(const json& ranges) {
  double s = 0;
  for (const auto& r : ranges) s += r[1].get<double>() - r[0].get<double>();
  return s;
}

}  // namespace

// sin(2 pi T) <= 0.5 fails exactly for T in (1/12, 5/12). Every instant of a
// proven range must truly fail; each "violated somewhere" range must hold a
// failing instant; and the proven ranges must map most of the true set (the
// mapping splits boxes with a witness down to 1/8192 of the time range).
TEST(ReportsE2E, ProvenViolationRangesLieInsideTheTrueOnes) {
  const Outcome r = verify("sin.ivm", "time T in [0, 1];\nconstraints\n  c: sin(2*pi*T) <= 0.5;\n");
  ASSERT_EQ(r.exit_code, 1) << r.j.dump(2);
  const json& c = constraint(r, "c");
  const double a = 1.0 / 12, b = 5.0 / 12;
  ASSERT_TRUE(c.contains("proven_violated")) << c.dump(2);
  ASSERT_FALSE(c["proven_violated"].empty()) << c.dump(2);
  for (const auto& p : c["proven_violated"]) {
    EXPECT_GE(p[0].get<double>(), a) << c.dump(2);
    EXPECT_LE(p[1].get<double>(), b) << c.dump(2);
  }
  for (const auto& v : c["violated"]) {
    EXPECT_LT(v[0].get<double>(), b) << c.dump(2);
    EXPECT_GT(v[1].get<double>(), a) << c.dump(2);
  }
  EXPECT_GT(total_length(c["proven_violated"]), 0.95 * (b - a)) << c.dump(2);
  // The text says which is which.
  EXPECT_NE(r.text.find("violated at every instant of T in"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("violated somewhere in T in"), std::string::npos) << r.text;
}

// With an uncertain offset u in [0, 0.1], sin(2 pi T) + u <= 0.5 fails at T
// for some u exactly when sin(2 pi T) > 0.4: T in (asin(0.4)/2pi, 1/2 -
// asin(0.4)/2pi). A limit broken from t = 26.25 s of a 30 s run is reported
// from 26.25 s on, in the spec's own time name.
TEST(ReportsE2E, ProvenRangesWithAnUncertainValueAndALateBreak) {
  {
    const Outcome r = verify("sinu.ivm",
                         "uncertain u in [0, 0.1];\ntime T in [0, 1];\nconstraints\n  c: sin(2*pi*T) + u <= 0.5;\n");
    ASSERT_EQ(r.exit_code, 1) << r.j.dump(2);
    const json& c = constraint(r, "c");
    const double a = std::asin(0.4L) / (2 * M_PI), b = 0.5 - a;
    ASSERT_FALSE(c["proven_violated"].empty()) << c.dump(2);
    for (const auto& p : c["proven_violated"]) {
      EXPECT_GE(p[0].get<double>(), a - 1e-12) << c.dump(2);
      EXPECT_LE(p[1].get<double>(), b + 1e-12) << c.dump(2);
    }
    EXPECT_GT(total_length(c["proven_violated"]), 0.9 * (b - a)) << c.dump(2);
  }
  {
    const Outcome r = verify("late.ivm", "time t in [0, 30] unit \"s\";\nconstraints\n  reach: t <= 26.25 unit \"s\";\n");
    ASSERT_EQ(r.exit_code, 1) << r.j.dump(2);
    const json& c = constraint(r, "reach");
    for (const auto& v : c["violated"]) EXPECT_GE(v[1].get<double>(), 26.25) << c.dump(2);
    ASSERT_FALSE(c["proven_violated"].empty()) << c.dump(2);
    for (const auto& p : c["proven_violated"]) EXPECT_GE(p[0].get<double>(), 26.25) << c.dump(2);
    EXPECT_GT(total_length(c["proven_violated"]), 0.95 * 3.75) << c.dump(2);
    // No slice-wide range starting before the break ([24.375, 30] once).
    for (const auto& v : c["violated"]) EXPECT_GT(v[0].get<double>(), 26.0) << c.dump(2);
    EXPECT_NE(r.text.find("at t = "), std::string::npos) << r.text;
    EXPECT_NE(r.text.find(" t in ["), std::string::npos) << r.text;
    EXPECT_EQ(r.text.find(" T in "), std::string::npos) << r.text;
    EXPECT_EQ(r.text.find(" T = "), std::string::npos) << r.text;
  }
}

// A coarser resolution never costs more boxes than the default on the same
// question (the seed circle 1e-6 above its true maximum).
TEST(ReportsE2E, CoarserResolutionIsNeverMoreBoxes) {
  const std::string spec = ivm::test::source_path("trajectories/seed_circle_tight.ivm");
  auto boxes = [&](const std::string& extra) {
    const auto r = run_ivmotion("verify '" + spec + "' --json - --threads 1 " + extra);
    const json j = json::parse(r.out, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << r.err;
    return j["stats"]["boxes"].get<std::size_t>();
  };
  const std::size_t fine = boxes("");
  for (const char* res : {"0.001", "0.01", "0.05", "0.5", "1"}) EXPECT_LE(boxes(std::string("--resolution ") + res), fine) << res;
}

// --max-boxes is the budget as given, never raised (it used to become at
// least 1000 per time slice).
TEST(ReportsE2E, MaxBoxesIsNeverRaised) {
  const std::string spec = "uncertain a in [0, 1];\ntime T in [0, 1];\nconstraints\n  touch: (T - a)*(a - T) <= 0;\n";
  for (int n : {1, 7, 100, 5000}) {
    const Outcome r = verify("touch.ivm", spec, "--threads 1 --max-boxes " + std::to_string(n));
    ASSERT_EQ(r.exit_code, 2) << r.j.dump(2);
    const json& c = constraint(r, "touch");
    EXPECT_EQ(c["max_boxes"].get<int>(), n);
    EXPECT_LE(c["boxes"].get<int>(), n) << c.dump(2);
    EXPECT_TRUE(c.value("budget_exhausted", false)) << c.dump(2);
    EXPECT_NE(r.text.find("box budget of " + std::to_string(n) + " exhausted"), std::string::npos) << r.text;
  }
}

// --first stops at the first certified violation: the second constraint,
// which alone would exhaust its budget, is left unknown untouched.
TEST(ReportsE2E, FirstStopsAtTheFirstViolation) {
  const std::string spec =
      "uncertain a in [0, 1];\ntime T in [0, 1];\nconstraints\n  quick: T <= 0.5;\n"
      "  touch: (T - a)*(a - T) <= 0;\n";
  const Outcome all = verify("first.ivm", spec, "--threads 1 --max-boxes 20000");
  const Outcome first = verify("first.ivm", spec, "--threads 1 --max-boxes 20000 --first");
  ASSERT_EQ(all.exit_code, 1);
  ASSERT_EQ(first.exit_code, 1) << first.j.dump(2);
  EXPECT_EQ(constraint(first, "quick")["verdict"], "violated");
  EXPECT_NE(first.j.value("stopped", std::string()).find("first"), std::string::npos) << first.j.dump(2);
  EXPECT_LT(first.j["stats"]["boxes"].get<int>(), all.j["stats"]["boxes"].get<int>() / 10);
}

// A question that its first box settles costs one box per constraint (the
// whole domain is tried before it is sliced).
TEST(ReportsE2E, FirstBoxSettlesWholeQuestion) {
  const std::string spec = ivm::test::source_path("trajectories/seed_circle.ivm");
  const auto a = run_ivmotion("verify '" + spec + "' --json -");
  const json j = json::parse(a.out, nullptr, false);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(j["stats"]["boxes"].get<std::size_t>(), j["constraints"].size());
}

// A bound 1e-6 m above the true largest leg length over the tolerance box
// (trajectories/seed_circle_tight.ivm, the maximum from the closed form in
// its header): the first box of each leg settles it, its time range shaved
// from both ends (it took 562 boxes before). The same circle 1e-6 m below
// the maximum of legs 4 and 5 is still violated on exactly those legs.
TEST(ReportsE2E, FirstBoxSettlesABoundJustAboveTheTrueMaximum) {
  const auto a = run_ivmotion("verify '" + ivm::test::source_path("trajectories/seed_circle_tight.ivm") +
                              "' --json - --threads 1");
  const json j = json::parse(a.out, nullptr, false);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(j["verdict"], "safe");
  EXPECT_EQ(j["stats"]["boxes"].get<std::size_t>(), j["constraints"].size());
  for (const auto& c : j["constraints"]) EXPECT_GE(c["range"][1].get<double>(), 0.7629845353) << c.dump();

  const auto b = run_ivmotion("verify '" + ivm::test::source_path("trajectories/seed_circle_tight_violated.ivm") +
                              "' --json - --threads 1");
  const json k = json::parse(b.out, nullptr, false);
  ASSERT_EQ(b.exit_code, 1) << b.err;
  std::vector<std::string> violated;
  for (const auto& c : k["constraints"])
    if (c["verdict"] == "violated") violated.push_back(c["name"]);
  EXPECT_EQ(violated, (std::vector<std::string>{"leg4", "leg5"}));
}

// Safe constraints say their limits and a certified margin: the margin is
// at most the distance from the true extremes to the limits.
TEST(ReportsE2E, SafeConstraintsPrintLimitAndMargin) {
  const Outcome r = verify("margin.ivm", "time T in [0, 1];\nconstraints\n  c: 0.1 <= 1 + T*T <= 2.5 unit \"m\";\n");
  ASSERT_EQ(r.exit_code, 0) << r.j.dump(2);
  const json& c = constraint(r, "c");
  ASSERT_TRUE(c.contains("margin")) << c.dump(2);
  const double m = c["margin"].get<double>();
  EXPECT_GT(m, 0.0);
  EXPECT_LE(m, 0.5);  // 2.5 - max(1 + T^2) = 0.5; 1 - 0.1 = 0.9
  EXPECT_NE(r.text.find("limits 0.1 <= .. <= 2.5 m"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("margin "), std::string::npos) << r.text;
}

// The undecided ranges and the exhausted budget of a violated constraint
// are in the text, not only in the JSON.
TEST(ReportsE2E, ViolatedConstraintsShowWhatIsUndecided) {
  const std::string spec =
      "uncertain a in [0, 1];\ntime T in [0, 1];\nconstraints\n  mixed: (T - a)*(a - T) + max(0, T - 0.9) <= 0;\n";
  const Outcome r = verify("mixed.ivm", spec, "--threads 1 --max-boxes 3000");
  ASSERT_EQ(r.exit_code, 1) << r.j.dump(2);
  const json& c = constraint(r, "mixed");
  ASSERT_TRUE(c.contains("unknown")) << c.dump(2);
  EXPECT_NE(r.text.find("undecided for T in"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("box budget of 3000 exhausted"), std::string::npos) << r.text;
}

// Long names keep the columns: every verdict starts in the same column.
TEST(ReportsE2E, LongNamesKeepTheColumns) {
  const Outcome r = verify("names.ivm",
                       "time T in [0, 1];\nconstraints\n  a_rather_long_constraint_name_indeed: T <= 2;\n  b: T >= -1;\n");
  ASSERT_EQ(r.exit_code, 0);
  const auto p1 = r.text.find("a_rather_long_constraint_name_indeed");
  const auto p2 = r.text.find("\n  b ");
  ASSERT_NE(p1, std::string::npos);
  ASSERT_NE(p2, std::string::npos);
  const auto col = [&](std::size_t from) {
    const std::size_t line = r.text.rfind('\n', from) + 1;
    return r.text.find("safe", from) - line;
  };
  EXPECT_EQ(col(p1), col(p2 + 1)) << r.text;
}
