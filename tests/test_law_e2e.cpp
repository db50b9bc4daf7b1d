// `ivmotion verify --law`: the command on generated laws against an
// independent oracle (exact decimal arithmetic on the knots: a piecewise
// linear law minus a linear function takes its extremes at the knots), on
// upper and lower bounds whose violation lies at the start, inside or at the
// end of the range; then the bundled 5-axis path with phi following a law,
// bad tables, and the plot.
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <random>
#include <string>
#include <vector>

using ivm::test::run_ivmotion;
using ivm::test::write_temp;
using nlohmann::json;

namespace {

// Knot values and bounds are integers / 1000: exact in this arithmetic.
struct Knot {
  long t, v;  // thousandths
};

std::string thousandths(long x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%s%ld.%03ld", x < 0 ? "-" : "", std::labs(x) / 1000, std::labs(x) % 1000);
  return buf;
}

// law(t) - slope * t > bound somewhere? (slope 0 or 1: the constraint p or p - T)
bool exceeds(const std::vector<Knot>& k, long bound, int slope) {
  for (const Knot& x : k)
    if (x.v - slope * x.t > bound) return true;
  return false;
}
bool below(const std::vector<Knot>& k, long bound, int slope) {
  for (const Knot& x : k)
    if (x.v - slope * x.t < bound) return true;
  return false;
}

// The law's value at t (double, for checking a witness's coordinate).
double law_at(const std::vector<Knot>& k, double t) {
  for (std::size_t j = 0; j + 1 < k.size(); ++j) {
    const double a = k[j].t / 1000.0, b = k[j + 1].t / 1000.0;
    if (t <= b || j + 2 == k.size())
      return k[j].v / 1000.0 + (k[j + 1].v - k[j].v) / 1000.0 * (t - a) / (b - a);
  }
  return 0;
}

}  // namespace

TEST(LawE2E, VerdictsAgreeWithTheExactOracle) {
  std::mt19937 rng(20261215);
  const std::string spec_path = write_temp("law_spec.ivm",
                                           "time T in [0, 1];\nfree p in [-10, 10];\nconstraints\n"
                                           "  up: p <= UP;\n  lo: p >= LO;\n  upT: p - T <= UPT;\n  loT: p - T >= LOT;\n");
  int violated_seen = 0, safe_seen = 0;
  for (int q = 0; q < 40; ++q) {
    // 2 to 6 knots from 0 to 1 (ms), values in [-3, 3].
    const int n = 2 + static_cast<int>(rng() % 5);
    std::vector<Knot> k{{0, 0}};
    for (int i = 1; i + 1 < n; ++i) k.push_back({k.back().t + 1 + static_cast<long>(rng() % (900 / n)), 0});
    k.push_back({1000, 0});
    for (Knot& x : k) x.v = static_cast<long>(rng() % 6001) - 3000;
    long hi = -3000, lo = 3000, hiT = -4000, loT = 4000;
    for (const Knot& x : k) {
      hi = std::max(hi, x.v), lo = std::min(lo, x.v);
      hiT = std::max(hiT, x.v - x.t), loT = std::min(loT, x.v - x.t);
    }
    // Bounds 1 ms to 500 ms from the extremes, on either side: violated or safe, never touching.
    auto shift = [&]() { return (rng() % 2 ? 1 : -1) * (1 + static_cast<long>(rng() % 500)); };
    const long UP = hi + shift(), LO = lo + shift(), UPT = hiT + shift(), LOT = loT + shift();
    std::string spec = ivm::test::read_file(spec_path);
    auto put = [&spec](const std::string& name, long v) { spec.replace(spec.find(name + ";"), name.size(), thousandths(v)); };
    put("UPT", UPT);
    put("LOT", LOT);
    put("UP", UP);
    put("LO", LO);
    std::string table = "T,p\n";
    for (const Knot& x : k) table += thousandths(x.t) + "," + thousandths(x.v) + "\n";
    const std::string s = write_temp("law_q.ivm", spec), t = write_temp("law_q.csv", table);
    const auto r = run_ivmotion("verify '" + s + "' --law '" + t + "' --json -");
    const json j = json::parse(r.out, nullptr, false);
    ASSERT_TRUE(j.is_object()) << r.err << "\n" << table << spec;
    const bool truth[4] = {exceeds(k, UP, 0), below(k, LO, 0), exceeds(k, UPT, 1), below(k, LOT, 1)};
    for (int c = 0; c < 4; ++c) {
      const json& jc = j["constraints"][c];
      SCOPED_TRACE(table + spec + jc.dump());
      ASSERT_EQ(jc["verdict"], truth[c] ? "violated" : "safe");
      if (!truth[c]) {
        ++safe_seen;
        continue;
      }
      ++violated_seen;
      // The witness follows the law, and breaks the bound (with a margin
      // far above the rounding of the law's value).
      const double wt = jc["witness"]["T"].get<double>(), wp = jc["witness"]["p"].get<double>();
      EXPECT_NEAR(wp, law_at(k, wt), 1e-9);
      const double bound[4] = {UP / 1000.0, LO / 1000.0, UPT / 1000.0, LOT / 1000.0};
      const double value = c < 2 ? wp : wp - wt;
      if (c % 2 == 0) EXPECT_GT(value, bound[c] - 1e-12);
      else EXPECT_LT(value, bound[c] + 1e-12);
      // Every instant of a proven range breaks it.
      for (const json& range : jc["proven_violated"])
        for (double f : {0.0, 0.5, 1.0}) {
          const double at = range[0].get<double>() * (1 - f) + range[1].get<double>() * f;
          const double v = law_at(k, at) - (c < 2 ? 0.0 : at);
          if (c % 2 == 0) EXPECT_GT(v, bound[c] - 1e-9) << at;
          else EXPECT_LT(v, bound[c] + 1e-9) << at;
        }
    }
    EXPECT_EQ(j["law"]["segments"], n - 1);
  }
  EXPECT_GT(violated_seen, 20);
  EXPECT_GT(safe_seen, 20);
}

TEST(LawE2E, TheFiveAxisPathWithPhiFollowingALaw) {
  const std::string spec = ivm::test::source_path("trajectories/tilted_5axis_free.ivm");
  // phi = -psi = pi (1 - 2T): the zero-twist law, safe (see the spec's notes).
  const std::string good = write_temp("twist.csv", "T,phi\n0,3.14159265358979\n0.5,0\n1,-3.14159265358979\n");
  const auto a = run_ivmotion("verify '" + spec + "' --law '" + good + "' --json -");
  EXPECT_EQ(a.exit_code, 0) << a.out << a.err;
  // phi = 0 all along: violated, like --fix phi=0, with the witnesses at phi = 0.
  const std::string zero = write_temp("zero.csv", "T,phi\n0,0\n1,0\n");
  const auto b = run_ivmotion("verify '" + spec + "' --law '" + zero + "' --only leg1,leg2 --json -");
  const auto c = run_ivmotion("verify '" + spec + "' --fix phi=0 --only leg1,leg2 --json -");
  EXPECT_EQ(b.exit_code, 1);
  const json jb = json::parse(b.out), jc = json::parse(c.out);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(jb["constraints"][i]["verdict"], jc["constraints"][i]["verdict"]);
    EXPECT_EQ(jb["constraints"][i]["witness"]["phi"], 0.0);
  }
  // The text names the law.
  const auto t = run_ivmotion("verify '" + spec + "' --law '" + zero + "' --only leg1");
  EXPECT_NE(t.out.find("phi follows the law of"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("phi = 0 rad"), std::string::npos) << t.out;
}

TEST(LawE2E, BadTablesAreBadInputAtTheirPlace) {
  const std::string spec = ivm::test::source_path("trajectories/tilted_5axis_free.ivm");
  const std::vector<std::pair<std::string, std::string>> cases{
      {"T,psi\n0,0\n1,0\n", ":1:3: error: no column for the free variable 'phi'"},
      {"T,phi\n0,0\n0.6,0\n0.5,0\n1,0\n", ":4:1: error: times must increase strictly"},
      {"T,phi\n0,0\n0.9,0\n", ":3:1: error: the table ends at 0.9, before the end of the time range"},
      {"T,phi\n0,nan\n1,0\n", ":2:3: error: 'nan' is not a finite decimal number"},
      {"", ":1:1: error: empty table"},
  };
  for (const auto& [table, message] : cases) {
    const std::string path = write_temp("bad_law.csv", table);
    const auto r = run_ivmotion("verify '" + spec + "' --law '" + path + "'");
    EXPECT_EQ(r.exit_code, 3) << table;
    EXPECT_NE(r.err.find(path + message), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  const auto missing = run_ivmotion("verify '" + spec + "' --law /nonexistent/law.csv");
  EXPECT_EQ(missing.exit_code, 3);
  EXPECT_NE(missing.err.find("/nonexistent/law.csv: error: cannot open file"), std::string::npos);
  // A spec without a free variable left.
  const std::string law = write_temp("law.csv", "T,phi\n0,0\n1,0\n");
  const auto none = run_ivmotion("verify '" + spec + "' --fix phi=0 --law '" + law + "'");
  EXPECT_EQ(none.exit_code, 3);
  EXPECT_NE(none.err.find("no free variable left"), std::string::npos) << none.err;
}

TEST(LawE2E, ThePlotFollowsTheLaw) {
  const std::string spec = ivm::test::source_path("trajectories/tilted_5axis_free.ivm");
  const std::string law = write_temp("twist_plot.csv", "T,phi\n0,3.14159265358979\n1,-3.14159265358979\n");
  const std::string out = ivm::test::temp_dir() + "/law_plot.svg";
  const auto r = run_ivmotion("verify '" + spec + "' --law '" + law + "' --only leg1 --plot '" + out + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = ivm::test::read_file(out);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
}

// diff() through a free variable that follows a law: the chain rule takes
// the law's slope (d(p^2)/dT = 2 p p'). With p = k T the speed is 2 k^2 T,
// largest at T = 1: 8 for k = 2 (over the limit 1 from T = 1/8 on), 0.02
// for k = 0.1. Before, a free variable's derivative was 0 and the fast law
// was called safe. The second derivative, 2 p'^2 = 2 k^2 inside a segment,
// and a law with a row at T = 0.5 where the slope changes from 0 to 2.
TEST(LawE2E, DerivativesFollowTheLawsSlope) {
  const std::string spec = write_temp(
      "law_speed.ivm",
      "time T in [0, 1];\nfree p in [-3, 3];\nconstraints\n  speed: abs(diff(p^2, T)) <= 1;\n"
      "  accel: diff(diff(p^2, T), T) <= 1;\n");
  const std::string fast = write_temp("law_speed_fast.csv", "T,p\n0,0\n1,2\n");
  auto r = run_ivmotion("verify '" + spec + "' --law '" + fast + "' --json -");
  ASSERT_EQ(r.exit_code, 1) << r.out << r.err;
  json j = json::parse(r.out);
  EXPECT_EQ(j["constraints"][0]["verdict"], "violated");
  EXPECT_EQ(j["constraints"][1]["verdict"], "violated");  // 2 k^2 = 8
  // The speed is over 1 exactly for T > 1/8: the proven ranges lie there.
  ASSERT_FALSE(j["constraints"][0]["proven_violated"].empty());
  for (const auto& range : j["constraints"][0]["proven_violated"]) EXPECT_GE(range[0].get<double>(), 0.125 - 1e-9);
  const std::string slow = write_temp("law_speed_slow.csv", "T,p\n0,0\n1,0.1\n");
  r = run_ivmotion("verify '" + spec + "' --law '" + slow + "'");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  // Constant until 0.5, then p = 2 (T - 0.5): speed 2 p p' = 8 (T - 0.5),
  // over 1 from T = 0.625; fixed at a constant, the derivative is 0.
  const std::string bent = write_temp("law_speed_bent.csv", "T,p\n0,0\n0.5,0\n1,1\n");
  r = run_ivmotion("verify '" + spec + "' --law '" + bent + "' --only speed --json -");
  ASSERT_EQ(r.exit_code, 1) << r.out << r.err;
  j = json::parse(r.out);
  ASSERT_FALSE(j["constraints"][0]["proven_violated"].empty());
  for (const auto& range : j["constraints"][0]["proven_violated"]) EXPECT_GE(range[0].get<double>(), 0.625 - 1e-9);
  r = run_ivmotion("verify '" + spec + "' --fix p=2.5");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  // The hidden derivatives are not variables a user sees or fixes.
  r = run_ivmotion("check '" + spec + "'");
  EXPECT_EQ(r.out.find("p'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 variables"), std::string::npos) << r.out;
  EXPECT_EQ(run_ivmotion("verify '" + spec + "' --fix \"p'=1\"").exit_code, 3);
}
