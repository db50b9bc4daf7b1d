// `ivmotion optimize` end to end, on small specs whose best laws are known
// in closed form: the table is re-checked outside the optimiser (points at
// and between its rows, `verify --law`), compared with the best fixed value
// on a grid and with the best continuous law of a dense search; then an
// infeasible stroke, --max-rate, two free variables, thread counts and bad
// options. No test depends on timing.
#include "core/dag.hpp"
#include "core/law.hpp"
#include "parser/law.hpp"
#include "parser/spec.hpp"
#include "support/mpfr_real.hpp"
#include "support/test_support.hpp"

#include <fmt/core.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

using ivm::Interval;
using ivm::test::read_file;
using ivm::test::run_ivmotion;
using ivm::test::temp_dir;
using ivm::test::write_temp;
using nlohmann::json;

namespace {

// p must track sin(3T) within 0.6 (for every u); the objective wants p = T.
const char* kTrack =
    "time T in [0, 1];\nuncertain u in [-0.01, 0.01];\nfree p in [-2, 2];\nconstraints\n"
    "  band: -0.6 <= p - sin(3*T) + u <= 0.6;\nobjective\n  minimize abs(p - T + u);\nend\n";

struct Row {
  double t;
  std::vector<double> v;
};

std::vector<Row> read_law(const std::string& path, std::size_t nvars) {
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);  // header
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string cell;
    Row r;
    std::getline(f, cell, ',');
    r.t = std::stod(cell);
    for (std::size_t i = 0; i < nvars; ++i) {
      std::getline(f, cell, ',');
      r.v.push_back(std::stod(cell));
    }
    rows.push_back(r);
  }
  return rows;
}

// The table read as the reals its decimals spell (256 bits): the law as
// certified, for checks that must not lean on a tolerance.
using ivm::test::Real;
struct RealRow {
  Real t;
  std::vector<Real> v;
};

std::vector<RealRow> read_real_law(const std::string& path, std::size_t nvars) {
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);  // header
  std::vector<RealRow> rows;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string cell;
    RealRow r;
    std::getline(f, cell, ',');
    r.t = Real(cell);
    for (std::size_t i = 0; i < nvars; ++i) {
      std::getline(f, cell, ',');
      r.v.push_back(Real(cell));
    }
    rows.push_back(r);
  }
  return rows;
}

Real law_at(const std::vector<RealRow>& rows, const Real& t, std::size_t i = 0) {
  for (std::size_t k = 0; k + 1 < rows.size(); ++k)
    if (!(t > rows[k + 1].t) || k + 2 == rows.size())
      return rows[k].v[i] + (rows[k + 1].v[i] - rows[k].v[i]) * (t - rows[k].t) / (rows[k + 1].t - rows[k].t);
  return rows.back().v[i];
}

double law_at(const std::vector<Row>& rows, double t, std::size_t i = 0) {
  for (std::size_t k = 0; k + 1 < rows.size(); ++k)
    if (t <= rows[k + 1].t || k + 2 == rows.size())
      return rows[k].v[i] + (rows[k + 1].v[i] - rows[k].v[i]) * (t - rows[k].t) / (rows[k + 1].t - rows[k].t);
  return rows.back().v[i];
}

// The best continuous law's peak (dense search): at each instant, the
// distance from T to the band that holds for every u, plus the worst u.
double best_continuous_peak() {
  double best = 0;
  for (int i = 0; i <= 100000; ++i) {
    const double t = i / 100000.0;
    const double lo = std::sin(3 * t) - 0.59, hi = std::sin(3 * t) + 0.59;
    const double d = t < lo ? lo - t : t > hi ? t - hi : 0.0;
    best = std::max(best, d + 0.01);
  }
  return best;
}

}  // namespace

TEST(OptimizeE2E, TheLawIsSafeGoodAndCertified) {
  const std::string spec = write_temp("track.ivm", kTrack);
  const std::string table = temp_dir() + "/track.csv";
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' --dt 0.05 --json -");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["outcome"], "law");
  const std::vector<Row> rows = read_law(table, 1);
  ASSERT_EQ(rows.size(), 21u);
  EXPECT_EQ(rows.front().t, 0.0);
  EXPECT_EQ(rows.back().t, 1.0);
  // Each time written as the shortest decimal that reads back as its double
  // (0.15, not 0.15000000000000002 or 0.14999999999999999).
  {
    std::istringstream in(read_file(table));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      const std::string t = line.substr(0, line.find(','));
      EXPECT_EQ(t, fmt::format("{}", std::stod(t))) << line;
    }
  }
  // Outside the optimiser: the band holds at the rows and between them, for
  // the extreme u, in 256-bit arithmetic on the table's decimals (no slack).
  const std::vector<RealRow> exact = read_real_law(table, 1);
  const Real band("0.6"), edge("0.01");
  Real peak_exact(0.0);
  double peak = 0;
  for (int i = 0; i <= 10000; ++i) {
    const Real t(i / 10000.0);
    const Real p = law_at(exact, t);
    for (const Real& u : {-edge, Real(0.0), edge}) {
      const Real e = p - sin(Real(3.0) * t) + u;
      ASSERT_FALSE(fabs(e) > band) << "t " << t.nearest();
      const Real o = fabs(p - t + u);
      if (o > peak_exact) peak_exact = o;
    }
  }
  peak = peak_exact.nearest();
  // The certified peak bounds the dense one, and is near the best continuous law's.
  const double certified = j["peak_objective"].get<double>();
  EXPECT_FALSE(peak_exact > Real(certified)) << certified << " < " << peak;
  const double best = best_continuous_peak();
  EXPECT_LE(peak, best + 0.05) << "best continuous " << best;
  // No admissible fixed value does better (grid over the fixed values that keep the band).
  for (int i = 0; i <= 4000; ++i) {
    const double p = -2 + 4.0 * i / 4000;
    bool ok = true;
    double worst = 0;
    for (int k = 0; k <= 1000 && ok; ++k) {
      const double t = k / 1000.0;
      ok = std::fabs(p - std::sin(3 * t)) <= 0.59;
      worst = std::max(worst, std::fabs(p - t) + 0.01);
    }
    if (ok) {
      EXPECT_LE(peak, worst + 1e-12) << "fixed p = " << p;
    }
  }
  ASSERT_TRUE(j.contains("peak_objective_fixed"));
  EXPECT_LT(certified, j["peak_objective_fixed"].get<double>());
  // The seed's decision to alpha: no law peaks below the proven bound, so it
  // lies below the best continuous law's peak (known in closed form here),
  // and the law is within the stated gap of it.
  const double proven = j["best_peak_lower"].get<double>();
  EXPECT_LE(proven, best + 1e-12) << "best continuous " << best;
  EXPECT_GT(proven, best - 0.05) << "best continuous " << best;
  EXPECT_EQ(j["decided_to_alpha"].get<bool>(), certified - proven <= j["alpha"].get<double>());
  // Each row's step: its proven lower bound is below its certified bound.
  for (const json& row : j["law"])
    if (row.contains("objective_bound")) {
      EXPECT_LE(row["best_lower_bound"].get<double>(), row["objective_bound"].get<double>());
    }
  // verify --law proves the table safe.
  const auto v = run_ivmotion("verify '" + spec + "' --law '" + table + "'");
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
}

TEST(OptimizeE2E, ARowMovedOutOfTheBandIsViolatedInItsStep) {
  const std::string spec = write_temp("track2.ivm", kTrack);
  const std::string table = temp_dir() + "/track2.csv";
  ASSERT_EQ(run_ivmotion("optimize '" + spec + "' --table '" + table + "' --dt 0.05").exit_code, 0);
  // Row 11 (T = 0.5) moved to p = -1: sin(1.5) - (-1) > 0.6.
  std::istringstream in(read_file(table));
  std::string line, edited;
  for (int n = 0; std::getline(in, line); ++n) {
    if (n == 11) line = line.substr(0, line.find(',')) + ",-1" + line.substr(line.find(',', line.find(',') + 1));
    edited += line + "\n";
  }
  const std::string bad = write_temp("track_bad.csv", edited);
  const auto v = run_ivmotion("verify '" + spec + "' --law '" + bad + "' --json -");
  EXPECT_EQ(v.exit_code, 1) << v.out << v.err;
  const json j = json::parse(v.out);
  const double t = j["constraints"][0]["witness"]["T"].get<double>();
  EXPECT_GT(t, 0.45 - 1e-9);
  EXPECT_LT(t, 0.55 + 1e-9);
}

TEST(OptimizeE2E, AnInfeasibleStrokeExitsOneNamingTimeAndConstraint) {
  // p^2 <= T - 0.5 has no solution for T < 0.5.
  const std::string spec = write_temp("stroke.ivm",
                                      "time T in [0, 1];\nfree p in [-1, 1];\nconstraints\n  stroke: p*p <= T - 0.5;\n"
                                      "  other: p <= 5;\nend\n");
  const std::string table = temp_dir() + "/stroke.csv";
  std::remove(table.c_str());
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' --dt 0.1");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  // Named at an instant where every value is excluded (a long step where
  // each value fails somewhere is not yet an instant without any), before
  // 0.5, where p^2 <= T - 0.5 has no solution.
  const std::string said = "infeasible: no admissible p at T = ";
  const std::size_t at = r.out.find(said);
  ASSERT_NE(at, std::string::npos) << r.out;
  double t = -1;
  ASSERT_EQ(std::sscanf(r.out.c_str() + at + said.size(), "%lf", &t), 1) << r.out;
  EXPECT_GE(t, 0);
  EXPECT_LT(t, 0.5);
  EXPECT_NE(r.out.find("stroke"), std::string::npos);
  EXPECT_EQ(r.out.find("other"), std::string::npos);
  EXPECT_FALSE(std::ifstream(table).good()) << "no table is left behind";
}

// "infeasible" is a claim about real values: one below a rounding is no
// claim. u = 0.1 +- 0 is the real 0.1, below the double 0.1 that bounds c:
// phi = 0 holds everywhere (the midpoint of u's enclosure, a double beside
// 0.1, is no value u takes). And the time range [0, 0.1] ends at the real
// 0.1, before the double in c: the steps' last end, the outer enclosure's,
// is no instant of the range.
TEST(OptimizeE2E, NoInfeasibleClaimFromAValueOrAnInstantBeyondTheRealRange) {
  const std::string double_near_tenth = "0.1000000000000000055511151231257827021181583404541015625";
  const std::string below_a_rounding =
      write_temp("below_rounding.ivm", "time T in [0, 1];\nuncertain u = 0.1 +- 0;\nfree phi in [-1, 1];\n"
                                       "constraints\n  c: u + abs(phi) < " + double_near_tenth + ";\nend\n");
  const std::string past_the_end =
      write_temp("past_end.ivm", "time T in [0, 0.1];\nfree phi in [-1, 1];\nconstraints\n  c: sqr(T - " +
                                     double_near_tenth + ") > 0*phi;\nend\n");
  for (const auto& [spec, dt] : {std::pair{below_a_rounding, "0.25"}, std::pair{past_the_end, "0.025"}}) {
    const std::string table = temp_dir() + "/beyond.csv";
    std::remove(table.c_str());
    const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' --dt " + dt + " --json -");
    EXPECT_NE(r.exit_code, 1) << spec << "\n" << r.out << r.err;
    EXPECT_EQ(r.out.find("\"infeasible\""), std::string::npos) << r.out;
  }
}

TEST(OptimizeE2E, MaxRateIsHonoured) {
  const std::string spec = write_temp("track_rate.ivm", kTrack);
  const std::string table = temp_dir() + "/track_rate.csv";
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' --dt 0.05 --max-rate 0.4");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::vector<Row> rows = read_law(table, 1);
  for (std::size_t k = 0; k + 1 < rows.size(); ++k)
    EXPECT_LE(std::fabs(rows[k + 1].v[0] - rows[k].v[0]) / (rows[k + 1].t - rows[k].t), 0.4 + 1e-9) << k;
  const auto v = run_ivmotion("verify '" + spec + "' --law '" + table + "'");
  EXPECT_EQ(v.exit_code, 0);
}

// `--WHICH p=1.5` (WHICH: start or end) is outside the admissible values of
// the kTrack spec at its end of the time range: undecided (exit 2), no
// table; malformed pins are bad input (exit 3).
static void expect_pin_refused(const std::string& spec, const std::string& which) {
  const std::string none = temp_dir() + "/track_" + which + "_none.csv";
  const std::string flag = "--" + which;
  const auto bad = run_ivmotion("optimize '" + spec + "' --table '" + none + "' --dt 0.05 " + flag + " p=1.5");
  EXPECT_EQ(bad.exit_code, 2) << bad.out << bad.err;
  EXPECT_NE(bad.out.find(which + " value is not admissible"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::ifstream(none).good());
  for (const std::string& opt : {flag + " q=1", flag + " p=abc", flag + " p=3", flag + " p=0.1 " + flag + " p=0.2", flag + " p"}) {
    const auto e = run_ivmotion("optimize '" + spec + "' --table '" + none + "' " + opt);
    EXPECT_EQ(e.exit_code, 3) << opt << "\n" << e.err;
    EXPECT_EQ(e.err.rfind("ivmotion: error: ", 0), 0u) << e.err;
  }
}

// --start pins the law's first row (a law that continues an earlier one):
// the table starts at that decimal, the law is certified from there, and a
// start outside the admissible values leaves no table.
TEST(OptimizeE2E, StartPinsTheFirstRow) {
  const std::string spec = write_temp("track_start.ivm", kTrack);
  const std::string table = temp_dir() + "/track_start.csv";
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' --dt 0.05 --start p=0.3");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  std::istringstream in(read_file(table));
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(first.rfind("0,0.3,", 0), 0u) << first;
  const std::vector<Row> rows = read_law(table, 1);
  // The objective wants p = T: the law leaves 0.3 towards it.
  EXPECT_LT(std::fabs(rows[2].v[0] - rows[2].t), 0.05);
  EXPECT_EQ(run_ivmotion("verify '" + spec + "' --law '" + table + "'").exit_code, 0);
  // sin(0) + 0.59 < 1.5: not admissible at T = 0.
  expect_pin_refused(spec, "start");
}

// --end pins the law's last row (a law that must end where a later one can
// start): the table ends at that decimal, the law is certified up to it, and
// an end outside the last step's admissible values leaves no table.
TEST(OptimizeE2E, EndPinsTheLastRow) {
  const std::string spec = write_temp("track_end.ivm", kTrack);
  const std::string table = temp_dir() + "/track_end.csv";
  // Over the last step T in [0.95, 1] the band admits p in about
  // [sin(2.85) - 0.59, sin(3) + 0.59] = [-0.303, 0.731]; the objective wants
  // p = 1 there, so -0.2 is a real pin, far from the optimum.
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' --dt 0.05 --end p=-0.2 --start p=0.1");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string text = read_file(table);
  const std::size_t last = text.find_last_of('\n', text.size() - 2);
  EXPECT_EQ(text.compare(last + 1, 7, "1,-0.2,"), 0) << text.substr(last + 1);
  const std::vector<Row> rows = read_law(table, 1);
  EXPECT_EQ(rows.front().v[0], 0.1);
  EXPECT_EQ(rows.back().v[0], -0.2);
  EXPECT_EQ(run_ivmotion("verify '" + spec + "' --law '" + table + "'").exit_code, 0);
  // sin(3) + 0.59 < 1.5: not admissible at T = 1.
  expect_pin_refused(spec, "end");
}

// A tiny --max-rate from a pinned start: the law must stay (nearly)
// constant, and 0.5 is admissible all along (p in [0.41, 0.59] for every
// T). The rows' lattices are out of each other's reach at this rate; the
// chain carried from the start must not be crowded out of the candidates.
TEST(OptimizeE2E, ATinyMaxRateKeepsTheChainFromThePinnedStart) {
  const std::string spec = write_temp("track_slow.ivm", kTrack);
  const std::string table = temp_dir() + "/track_slow.csv";
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' --dt 0.05 --start p=0.5 --max-rate 1e-6");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::vector<Row> rows = read_law(table, 1);
  ASSERT_EQ(rows.size(), 21u);
  for (const Row& row : rows) EXPECT_NEAR(row.v[0], 0.5, 1e-6 + 1e-12) << row.t;
  EXPECT_EQ(run_ivmotion("verify '" + spec + "' --law '" + table + "'").exit_code, 0);
}

TEST(OptimizeE2E, TwoFreeVariables) {
  const std::string spec = write_temp(
      "two.ivm",
      "time T in [0, 1];\nfree p in [-2, 2];\nfree q in [-2, 2];\nconstraints\n"
      "  a: -0.5 <= p - T <= 0.5;\n  b: -0.5 <= q + T <= 0.5;\n  c: p - q <= 1.8;\n"
      "objective\n  minimize abs(p - 0.8*T) + abs(q + 0.8*T);\nend\n");
  const std::string table = temp_dir() + "/two.csv";
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' --dt 0.1");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  // The constraints at and between the rows, exactly (256 bits).
  const std::vector<RealRow> rows = read_real_law(table, 2);
  const Real half(0.5), most("1.8");
  for (int i = 0; i <= 1000; ++i) {
    const Real t(i / 1000.0), p = law_at(rows, t, 0), q = law_at(rows, t, 1);
    ASSERT_FALSE(fabs(p - t) > half) << t.nearest();
    ASSERT_FALSE(fabs(q + t) > half) << t.nearest();
    ASSERT_FALSE(p - q > most) << t.nearest();
  }
  EXPECT_EQ(run_ivmotion("verify '" + spec + "' --law '" + table + "'").exit_code, 0);
}

TEST(OptimizeE2E, ThreadCountsGiveTheSameTable) {
  const std::string spec = write_temp("track_threads.ivm", kTrack);
  const std::string a = temp_dir() + "/t1.csv", b = temp_dir() + "/t2.csv";
  ASSERT_EQ(run_ivmotion("optimize '" + spec + "' --table '" + a + "' --threads 1").exit_code, 0);
  ASSERT_EQ(run_ivmotion("optimize '" + spec + "' --table '" + b + "' --threads 2").exit_code, 0);
  EXPECT_EQ(read_file(a), read_file(b));
}

TEST(OptimizeE2E, BadOptionsExitThree) {
  const std::string spec = write_temp("track_bad_opts.ivm", kTrack);
  const std::string table = temp_dir() + "/bad.csv";
  for (const std::string& opts : {std::string("--dt 0"), std::string("--dt -1"), std::string("--dt nan"),
                                   std::string("--dt 2"), std::string("--alpha 0"), std::string("--max-rate inf"),
                                   std::string("--dt 0.1 --min-dt 0.2"), std::string("--threads 0"),
                                   std::string("--fix p=0 --fix p=1"), std::string("--dt 1e-9"),
                                   std::string("--min-dt 1e-12")}) {
    const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' " + opts);
    EXPECT_EQ(r.exit_code, 3) << opts << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("ivmotion: error: ", 0), 0u) << r.err;
  }
  EXPECT_EQ(run_ivmotion("optimize '" + spec + "'").exit_code, 3);  // --table is required
  EXPECT_EQ(run_ivmotion("optimize '" + spec + "' --table /nonexistent/dir/t.csv").exit_code, 3);
  const std::string nofree = write_temp("nofree.ivm", "time T in [0, 1];\nconstraints\n  c: T <= 2;\nend\n");
  const auto r = run_ivmotion("optimize '" + nofree + "' --table '" + table + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("no free variable"), std::string::npos) << r.err;
}

// The milling example (a machine-tool geometry, 39 tolerances, the leg-force
// objective), on 10 steps to keep the suite quick: a certified law that
// beats the best fixed phi, re-certified by verify --law, and its figure.
TEST(OptimizeE2E, TheMillingExampleGainsOnTheBestFixedPhiAndPlots) {
  const std::string spec = ivm::test::source_path("trajectories/milling_nategh_free.ivm");
  const std::string table = temp_dir() + "/milling.csv";
  const std::string plot = temp_dir() + "/milling.svg";
  // No refinement rounds and alpha 2 N: 10 steps are not decided to the
  // default alpha (0.2 N), and the rounds (tested in
  // test_optimize_quality_e2e) and the decision's larger searches would
  // triple the run (38 s under the sanitizers) for nothing this test checks.
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table +
                              "' --dt 0.1 --refine-rounds 0 --alpha 2 --threads 2 --plot '" + plot + "' --json -");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["outcome"], "law");
  ASSERT_TRUE(j.contains("peak_objective_fixed")) << r.out;
  const double law = j["peak_objective"].get<double>(), fixed = j["peak_objective_fixed"].get<double>();
  EXPECT_LT(law, fixed);
  // No law does better than the proven bound (10 rows are too few for the
  // law to come within alpha of it: the 100-step run is, below).
  EXPECT_LE(j["best_peak_lower"].get<double>(), law);
  EXPECT_GT(j["best_peak_lower"].get<double>(), 0.95 * law);
  const auto v = run_ivmotion("verify '" + spec + "' --law '" + table + "'");
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
  // The figure: both panels, the law, a fixed value, the certified bound, units.
  const std::string svg = read_file(plot);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  for (const char* s : {"optimised law", "best fixed", "certified bound (law)", "admissible (certified per step)",
                        "max(abs(tau)) [N]", "phi [rad]"})
    EXPECT_NE(svg.find(s), std::string::npos) << s;
}

TEST(OptimizeE2E, APlotPathThatCannotBeWrittenIsRefusedBeforeTheRun) {
  const std::string spec = write_temp("track_plot.ivm", kTrack);
  const std::string table = temp_dir() + "/track_plot.csv";
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' --plot '" + temp_dir() + "/x.pdf'");
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("must end in .svg or .png"), std::string::npos) << r.err;
  std::ifstream none(table);
  EXPECT_FALSE(none.good());
}

// The quality goal on the milling example without tolerances (every error
// fixed at 0): the law's peak force, evaluated densely along the
// interpolated law, is within 0.5% of the best continuous law's peak that a
// dense search finds here: a grid of instants x values of phi (constraints
// and objective evaluated at points), and the bottleneck path through it
// that moves at most four grid values of phi per instant; and no worse
// than any admissible fixed phi of the grid.
TEST(OptimizeE2E, TheMillingLawIsWithinHalfAPercentOfTheBestContinuousLaw) {
  // A measure of quality (55 s under AddressSanitizer): the Release build's.
  // The same command runs under the sanitizers in TheMillingExample... above.
  if (ivm::test::kSanitized) GTEST_SKIP() << "a quality measure: run by the Release build";
  const std::string spec = ivm::test::source_path("trajectories/milling_nategh_free.ivm");
  ivm::Problem p = ivm::compile_spec_file(spec);
  ASSERT_TRUE(p.objective);
  std::string fixes;
  std::vector<double> point(p.vars.size(), 0.0);
  std::size_t phi = p.vars.size();
  for (std::size_t v = 0; v < p.vars.size(); ++v) {
    if (p.vars[v].kind == ivm::VarKind::Uncertain && !p.vars[v].hidden()) fixes += " --fix " + p.vars[v].name + "=0";
    if (p.vars[v].kind == ivm::VarKind::Free) phi = v;
  }
  ASSERT_LT(phi, p.vars.size());
  const std::string table = temp_dir() + "/milling_nominal.csv";
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' --threads 2 --json -" + fixes);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["outcome"], "law");

  ivm::Workspace ws(p.dag);
  // The objective at (t, phi) with every error 0; +inf where a constraint fails.
  constexpr double kNever = std::numeric_limits<double>::infinity();
  auto value = [&](double t, double x) -> double {
    point[p.time_var] = t;
    point[phi] = x;
    ivm::forward_point(p.dag, point, ws);
    for (const ivm::Constraint& c : p.constraints) {
      const double e = ws.point[c.expr];
      if (!std::isfinite(e)) return kNever;
      if (c.kind == ivm::Constraint::Kind::NotZero) {
        if (e == 0) return kNever;
        continue;
      }
      if (c.lo != ivm::kNoNode && !(ws.point[c.lo] <= e)) return kNever;
      if (c.hi != ivm::kNoNode && !(e <= ws.point[c.hi])) return kNever;
    }
    const double f = ws.point[p.objective->expr];
    return std::isfinite(f) ? f : kNever;
  };
  // The law, densely.
  const std::vector<Row> rows = read_law(table, 1);
  double law_peak = 0;
  for (int i = 0; i <= 10000; ++i) {
    const double t = i / 10000.0, v = value(t, law_at(rows, t));
    ASSERT_TRUE(std::isfinite(v)) << "the law breaks a constraint at T = " << t;
    law_peak = std::max(law_peak, v);
  }
  // The best continuous law on the grid.
  constexpr int kT = 500, kPhi = 1440, kMove = 4;  // up to 8.7 rad per unit of T
  const double lo = p.vars[phi].outer.lo(), width = p.vars[phi].outer.width();
  std::vector<double> best(kPhi + 1), next(kPhi + 1), fixed(kPhi + 1, 0.0);
  for (int i = 0; i <= kT; ++i) {
    const double t = static_cast<double>(i) / kT;
    for (int k = 0; k <= kPhi; ++k) {
      const double f = value(t, lo + width * k / kPhi);
      fixed[k] = std::max(fixed[k], f);  // the peak of phi held at this value
      double before = 0;
      if (i > 0) {
        before = kNever;
        for (int d = -kMove; d <= kMove; ++d)
          if (k + d >= 0 && k + d <= kPhi) before = std::min(before, best[k + d]);
      }
      next[k] = std::max(f, before);
    }
    best.swap(next);
  }
  const double best_peak = *std::min_element(best.begin(), best.end());
  ASSERT_TRUE(std::isfinite(best_peak));
  RecordProperty("law_peak", std::to_string(law_peak));
  RecordProperty("best_continuous_peak", std::to_string(best_peak));
  std::printf("law peak %.6f, best continuous %.6f (%.3f%%)\n", law_peak, best_peak,
              100.0 * (law_peak - best_peak) / best_peak);
  EXPECT_LE(law_peak, 1.005 * best_peak) << "best continuous " << best_peak;
  // No admissible fixed phi of the grid does better.
  const double best_fixed = *std::min_element(fixed.begin(), fixed.end());
  ASSERT_TRUE(std::isfinite(best_fixed));
  EXPECT_LE(law_peak, best_fixed) << "best fixed " << best_fixed;
  // And the certified peak bounds the law's value at every dense instant:
  // the objective enclosed by interval evaluation at T and the law's
  // enclosure there (errors 0), so its lower end is below the true value.
  {
    const ivm::BoundLaw laws = ivm::bind_law(p, ivm::read_law_table(table));
    ASSERT_EQ(laws.vars.size(), 1u);
    ivm::Box box(p.vars.size(), Interval(0.0));
    ivm::Workspace iws(p.dag);
    const double certified = j["peak_objective"].get<double>();
    for (int i = 0; i <= 10000; ++i) {
      box[p.time_var] = Interval(i / 10000.0);
      box[phi] = laws.law.enclose(0, box[p.time_var]);
      ivm::forward(p.dag, box, iws);
      const Interval f = iws.values[p.objective->expr];
      ASSERT_FALSE(f.is_empty());
      EXPECT_LE(f.lo(), certified) << "T = " << i / 10000.0;
    }
  }
  // The seed's decision to alpha: the proven lower bound of every admissible
  // law's peak lies below this law's (dense, up to what 10 000 instants can
  // miss of its peak) and the grid's best law's, and is within alpha of the
  // certified peak.
  const double proven = j["best_peak_lower"].get<double>();
  EXPECT_LE(proven, law_peak + 1e-3) << "dense law peak " << law_peak;
  EXPECT_LE(proven, best_peak + 1e-3) << "best continuous " << best_peak;
  EXPECT_TRUE(j["decided_to_alpha"].get<bool>()) << r.out;
  EXPECT_LE(j["peak_objective"].get<double>() - proven, j["alpha"].get<double>());
}

// A law at the end of its domain (the objective pushes phi to -pi): the
// table's text must read back inside the domain (-pi to 12 digits,
// -3.14159265359, lies outside it), and verify --law proves it.
TEST(OptimizeE2E, ALawAtTheEndOfItsDomainIsPrintedInsideIt) {
  const std::string spec = write_temp("edge.ivm",
                                      "time T in [0, 1];\nfree phi in [-pi, pi];\nconstraints\n"
                                      "  c: -4 <= phi + T <= 5;\nobjective\n  minimize phi;\nend\n");
  const std::string table = temp_dir() + "/edge.csv";
  const auto r = run_ivmotion("optimize '" + spec + "' --table '" + table + "' --dt 0.25");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::vector<Row> rows = read_law(table, 1);
  ASSERT_FALSE(rows.empty());
  for (const Row& row : rows) {
    EXPECT_GE(row.v[0], -M_PI) << "row at T = " << row.t;
    EXPECT_LT(row.v[0], -3.14) << "the objective wants phi at -pi";
  }
  const auto v = run_ivmotion("verify '" + spec + "' --law '" + table + "'");
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
}
