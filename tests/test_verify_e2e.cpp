// End-to-end tests of `ivmotion verify`, on spec files whose answers are
// computed here independently of the tool (closed forms in long double or
// MPFR, dense searches).
//
// The SVG reader and the model of the seed platform are in tests/support
// (gnuplot_svg.hpp, seed_gough_model.hpp).
#include "support/gnuplot_svg.hpp"
#include "support/seed_gough_model.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

using ivm::test::gough::SeedGough;
using ivm::test::run_ivmotion;
using ivm::test::svg::read_svg_panel;
using ivm::test::svg::SvgPanel;
using ivm::test::svg::through_ticks;
using ivm::test::write_temp;
using nlohmann::json;

namespace {

json verify_json(const std::string& spec_path, const std::string& extra = "") {
  const auto r = run_ivmotion("verify '" + spec_path + "' --json - " + extra);
  EXPECT_TRUE(r.exit_code >= 0 && r.exit_code <= 2) << r.err;
  json j = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out << r.err;
  j["exit_code"] = r.exit_code;
  return j;
}

std::string fmt17(long double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17Lg", x);
  return buf;
}

// One leg of a platform on the seed circle: rho^2 = (R cos 2piT + dx - ax)^2
// + (R sin 2piT + dy - ay)^2 + zc^2. Over T its maximum is (R + |a - d|)^2 +
// zc^2 (the farthest point of the circle from a - d), and over the control
// errors d in [-e, e]^2, |a - d| is largest at the corner opposite a.
struct Leg {
  long double R = 0.1L, zc = 0.7L, ax = 0.48L, ay = -0.13L, e = 1e-4L;
  long double max_sq(bool with_errors) const {
    const long double dx = with_errors ? (ax > 0 ? -e : e) : 0, dy = with_errors ? (ay > 0 ? -e : e) : 0;
    const long double d = std::hypot(ax - dx, ay - dy);
    return (R + d) * (R + d) + zc * zc;
  }
  // The smallest value: the nearest point of the circle to a - d, with d at
  // the corner towards a (|a - d| > R here).
  long double min_sq() const {
    const long double dx = ax > 0 ? e : -e, dy = ay > 0 ? e : -e;
    const long double d = std::hypot(ax - dx, ay - dy);
    return (d - R) * (d - R) + zc * zc;
  }
  std::string spec(const std::string& bound, double err) const {
    return "constants R = 0.1; zc = 0.7; ax = 0.48; ay = -0.13;\n"
           "uncertain dx = 0 +- " + fmt17(err) + "; dy = 0 +- " + fmt17(err) + ";\n"
           "time T in [0, 1];\n"
           "let rho_sq = sqr(R*cos(2*pi*T) + dx - ax) + sqr(R*sin(2*pi*T) + dy - ay) + sqr(zc);\n"
           "constraints\n  leg: rho_sq <= " + bound + ";\nend\n";
  }
};

}  // namespace

TEST(VerifyE2E, LimitJustAboveTheTrueMaximumIsSafe) {
  const Leg leg;
  const long double m = leg.max_sq(true);
  const std::string path = write_temp("above.ivm", leg.spec(fmt17(m * (1 + 1e-6L)), 1e-4));
  const json j = verify_json(path);
  EXPECT_EQ(j["verdict"], "safe") << j.dump(1);
  EXPECT_EQ(j["exit_code"], 0);
  // The reported range encloses the true maximum.
  EXPECT_GE(j["constraints"][0]["range"][1].get<double>(), static_cast<double>(m) * (1 - 1e-15));
}

TEST(VerifyE2E, LimitJustBelowTheTrueMaximumIsViolatedWithAWitness) {
  const Leg leg;
  const long double m = leg.max_sq(true);
  const std::string path = write_temp("below.ivm", leg.spec(fmt17(m * (1 - 1e-6L)), 1e-4));
  const json j = verify_json(path);
  ASSERT_EQ(j["verdict"], "violated") << j.dump(1);
  EXPECT_EQ(j["exit_code"], 1);
  const json& w = j["constraints"][0]["witness"];
  // Check the witness independently, in long double: it must break the bound.
  const long double T = w["T"].get<double>(), dx = w["dx"].get<double>(), dy = w["dy"].get<double>();
  const long double pi = 3.141592653589793238462643383279503L;
  const long double v = std::pow(leg.R * std::cos(2 * pi * T) + dx - leg.ax, 2.0L) +
                        std::pow(leg.R * std::sin(2 * pi * T) + dy - leg.ay, 2.0L) + leg.zc * leg.zc;
  EXPECT_GT(v, m * (1 - 1e-6L));
  EXPECT_LE(std::fabs(dx), 1e-4L);
  EXPECT_LE(std::fabs(dy), 1e-4L);
}

TEST(VerifyE2E, OnlyTheTolerancesMakeItUnsafe) {
  const Leg leg;
  const long double nominal = leg.max_sq(false), worst = leg.max_sq(true);
  ASSERT_LT(nominal, worst);
  const long double bound = (nominal + worst) / 2;
  // Without errors: safe.
  const json safe = verify_json(write_temp("tol_safe.ivm", leg.spec(fmt17(bound), 0)));
  EXPECT_EQ(safe["verdict"], "safe") << safe.dump(1);
  // With errors: violated, and the witness uses them (a corner).
  const json j = verify_json(write_temp("tol_bad.ivm", leg.spec(fmt17(bound), 1e-4)));
  ASSERT_EQ(j["verdict"], "violated") << j.dump(1);
  const json& w = j["constraints"][0]["witness"];
  EXPECT_GT(std::fabs(w["dx"].get<double>()) + std::fabs(w["dy"].get<double>()), 1e-4);
}

TEST(VerifyE2E, SingularityCrossingIsViolatedAndNearMissIsSafe) {
  const std::string crossing =
      "time T in [0, 1];\n"
      "constraints\n  regular: det([[T - 0.3, 1], [0, 2]]) != 0;\n";
  const json a = verify_json(write_temp("crossing.ivm", crossing));
  ASSERT_EQ(a["verdict"], "violated") << a.dump(1);
  const json& c = a["constraints"][0];
  // A certified zero: a point where it is zero or a sign change around 0.3.
  const double t1 = c["witness"]["T"].get<double>();
  if (c.contains("witness_other")) {
    const double t2 = c["witness_other"]["T"].get<double>();
    EXPECT_LE(std::min(t1, t2), 0.3);
    EXPECT_GE(std::max(t1, t2), 0.3);
  } else {
    EXPECT_DOUBLE_EQ(t1, 0.3);
  }
  const std::string near_miss =
      "time T in [0, 1];\n"
      "constraints\n  regular: det([[T - 0.3, 0.01], [-0.01, T - 0.3]]) != 0;\n";
  const json b = verify_json(write_temp("near_miss.ivm", near_miss));
  EXPECT_EQ(b["verdict"], "safe") << b.dump(1);
}

TEST(VerifyE2E, ALiteralJustUnderATranscendentalValueIsNeverSafe) {
  // sin(1) = 0.84147098480789650665...; the literal is below it, and only
  // T = 1 (the end of the time range) violates.
  const json j = verify_json(write_temp("sin1.ivm", "time T in [0, 1];\nconstraints\n  s: sin(T) <= 0.8414709848078965;\n"));
  EXPECT_NE(j["verdict"], "safe") << j.dump(1);
  // And one tenth is not the double 0.1: 3 * 0.1 <= 0.3 (true for reals) may
  // not be proven false, and 3 * 0.1 > 0.3 must not be proven true.
  const json k = verify_json(write_temp("tenth.ivm", "time T in [0, 1];\nconstraints\n  t: 3*0.1 + 0*T > 0.3;\n"));
  EXPECT_NE(k["verdict"], "safe") << k.dump(1);
}

TEST(VerifyE2E, CatastrophicCancellationIsNeverSafe) {
  // In doubles (1e16 + T) - 1e16 is 0 for T near 1, which a sampler would
  // call <= 0.5; for reals it is T > 0.9.
  const json j = verify_json(write_temp("cancel.ivm", "time T in [0.9, 1];\nconstraints\n  c: (1e16 + T) - 1e16 <= 0.5;\n"), "--resolution 1e-3");
  EXPECT_NE(j["verdict"], "safe") << j.dump(1);
}

TEST(VerifyE2E, APoleIsHandledWithoutACrash) {
  const json j = verify_json(write_temp("pole.ivm", "time T in [0, 1];\nconstraints\n  p: 1/(T - 0.5) <= 10;\n"));
  EXPECT_EQ(j["verdict"], "violated") << j.dump(1);
  const json k = verify_json(write_temp("pole2.ivm", "time T in [0, 1];\nconstraints\n  q: abs(1/(T - 0.5)) >= 0.1;\n"));
  EXPECT_NE(k["verdict"], "safe") << k.dump(1);
}

TEST(VerifyE2E, AHardQuestionEndsUnknownWithTheUndecidedRange) {
  // -(T - 0.3)^2 written as a product touches 0 at T = 0.3 (no double):
  // neither provable nor refutable there. (T (1 - T) <= 0.25 would be
  // proven: the bisection lands exactly on its maximum.)
  const json j = verify_json(write_temp("touch.ivm", "time T in [0, 1];\nconstraints\n  h: (T - 0.3)*(0.3 - T) <= 0;\n"));
  ASSERT_EQ(j["verdict"], "unknown") << j.dump(1);
  const json& u = j["constraints"][0]["unknown"];
  ASSERT_GE(u.size(), 1u);
  bool covers_half = false;
  for (const auto& r : u) covers_half |= r[0].get<double>() <= 0.3 && 0.3 <= r[1].get<double>();
  EXPECT_TRUE(covers_half);
  EXPECT_EQ(j["exit_code"], 2);
}

TEST(VerifyE2E, SameVerdictsAndWitnessesForEveryThreadCount) {
  const Leg leg;
  const std::string path = write_temp("threads.ivm", leg.spec(fmt17(leg.max_sq(true) * (1 - 1e-5L)), 1e-4));
  json a = verify_json(path, "--threads 1");
  json b = verify_json(path, "--threads 2");
  json c = verify_json(path, "--threads 3");
  for (json* x : {&a, &b, &c}) (*x)["stats"].erase("seconds");
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
}

TEST(VerifyE2E, BadOptionsExitWith3) {
  const std::string path = write_temp("ok.ivm", "time T in [0, 1];\nfree phi in [-1, 1];\nconstraints\n  c: T + phi <= 3;\n");
  for (const std::string opt : {"--resolution -1", "--resolution 0", "--resolution nan", "--threads 0",
                                "--threads x", "--fix nosuch=1", "--fix phi=abc", "--fix phi", "--fix T=0.5",
                                "--fix phi=7", "--plot out.pdf", "--time-limit -2", "--bogus"}) {
    const auto r = run_ivmotion("verify '" + path + "' " + opt);
    EXPECT_EQ(r.exit_code, 3) << opt << "\n" << r.err;
    EXPECT_FALSE(r.err.empty()) << opt;
  }
  const auto r = run_ivmotion("verify '" + path + "' --json /nonexistent_dir/x.json");
  EXPECT_EQ(r.exit_code, 3) << r.err;
}

TEST(VerifyE2E, FixMakesAFreeVariableAPoint) {
  const std::string path = write_temp("fix.ivm", "time T in [0, 1];\nfree phi in [-1, 1];\nconstraints\n  c: T + phi <= 1.5;\n");
  EXPECT_EQ(run_ivmotion("verify '" + path + "'").exit_code, 1);  // phi = 1, T = 1 breaks it
  EXPECT_EQ(run_ivmotion("verify '" + path + "' --fix phi=0.25").exit_code, 0);
}

TEST(VerifyE2E, TimeLimitReportsWhatIsProvenSoFar) {
  // -(T - a)^2 written as a product touches 0 along the whole diagonal T = a
  // of the (T, a) box: it is never violated, and no box that meets the
  // diagonal can be proven, so the boxes along it never run out before the
  // resolution (1e-300: the spacing of the doubles) does. Without a limit
  // this runs for years; only the time limit can end it.
  const std::string path = write_temp("limit.ivm",
      "time T in [0, 1];\nuncertain a in [0, 1];\nconstraints\n  easy: T <= 2;\n  touch: (T - a)*(a - T) <= 0;\n");
  // No timing in this first check: 20000 boxes are not enough to decide it.
  const json budget = verify_json(path, "--max-boxes 20000");
  ASSERT_EQ(budget["exit_code"], 2) << budget.dump(1);
  EXPECT_EQ(budget["constraints"][1]["verdict"], "unknown");
  EXPECT_EQ(budget["constraints"][1].value("budget_exhausted", false), true) << budget.dump(1);
  EXPECT_FALSE(budget.contains("stopped")) << budget.dump(1);

  // With --time-limit 0.5 it stops, says why, and exits 2. (The watchdog,
  // 120 times the limit, only keeps a broken limit from hanging the test: it
  // sends SIGINT, which reports "interrupted", not the time limit.)
  const std::string out = ivm::test::temp_dir() + "/limit.json", text = ivm::test::temp_dir() + "/limit.txt";
  const std::string cmd = "timeout -s INT 60 '" + std::string(IVM_BINARY) + "' verify '" + path +
                          "' --resolution 1e-300 --max-boxes 1000000000000 --time-limit 0.5 --json '" + out + "' >'" +
                          text + "' 2>/dev/null";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const json j = json::parse(ivm::test::read_file(out), nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << ivm::test::read_file(out);
  EXPECT_EQ(j["stopped"], "time limit reached") << j.dump(1);
  EXPECT_EQ(j["verdict"], "unknown");
  // What is reported is what was proven so far: never a violation (there is
  // none), and the touching constraint undecided around the diagonal, not
  // for lack of boxes.
  ASSERT_EQ(j["constraints"].size(), 2u);
  EXPECT_NE(j["constraints"][0]["verdict"], "violated");
  const json& touch = j["constraints"][1];
  EXPECT_EQ(touch["verdict"], "unknown");
  EXPECT_FALSE(touch.value("budget_exhausted", false)) << touch.dump(1);
  ASSERT_TRUE(touch.contains("unknown"));
  EXPECT_GE(touch["unknown"].size(), 1u);
  // The text summary says so too.
  const std::string summary = ivm::test::read_file(text);
  EXPECT_NE(summary.find("verdict: unknown"), std::string::npos) << summary;
  EXPECT_NE(summary.find("(stopped: time limit reached)"), std::string::npos) << summary;
}

TEST(VerifyE2E, OutputFilesAreWrittenWhole) {
  const Leg leg;
  const std::string path = write_temp("files.ivm", leg.spec("1", 1e-4));
  const std::string out = ivm::test::temp_dir() + "/report.json";
  const auto r = run_ivmotion("verify '" + path + "' --json '" + out + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(ivm::test::read_file(out), nullptr, false);
  ASSERT_FALSE(j.is_discarded());
  EXPECT_EQ(j["verdict"], "safe");

  // A write that fails (the file size limit is 0, even for root; SIGXFSZ
  // ignored so that the write returns EFBIG) must leave the previous file as
  // it was, and no temporary file beside it.
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(ivm::test::temp_dir()) / "failed_writes";
  fs::create_directories(dir);
  const std::string old_text = "the previous content, which must survive\n";
  for (const std::string name : {"old.json", "old.svg", "old.png"}) {
    const fs::path target = dir / name;
    {
      std::FILE* f = std::fopen(target.c_str(), "wb");
      ASSERT_NE(f, nullptr);
      std::fputs(old_text.c_str(), f);
      std::fclose(f);
    }
    const std::string opt = name == "old.json" ? "--json" : "--plot";
    // stderr and the exit code through a pipe: a file would be under the
    // size limit too (the limit is set inside the inner shell only).
    const std::string cmd = "{ sh -c \"trap '' XFSZ; ulimit -f 0; exec '" + std::string(IVM_BINARY) + "' verify '" +
                            path + "' " + opt + " '" + target.string() + "'\" 2>&1 >/dev/null; echo \"exit=$?\"; }";
    std::FILE* pipe = popen(cmd.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string err;
    char buf[256];
    while (std::fgets(buf, sizeof buf, pipe)) err += buf;
    pclose(pipe);
    const std::size_t at = err.rfind("exit=");
    ASSERT_NE(at, std::string::npos) << err;
    const int code = std::stoi(err.substr(at + 5));
    err.resize(at);
    // A failed write is an error, never a verdict.
    if (name == "old.json") {
      EXPECT_EQ(code, 3) << err;
      EXPECT_NE(err.find("cannot write"), std::string::npos) << err;
    } else {
      EXPECT_TRUE(code == 3 || code == 4) << name << ": exit " << code << "\n" << err;
    }
    EXPECT_FALSE(err.empty()) << name;
    EXPECT_EQ(ivm::test::read_file(target.string()), old_text) << name;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string file = e.path().filename().string();
      EXPECT_EQ(file.find(".tmp."), std::string::npos) << "left behind: " << file;
    }
  }
}

TEST(VerifyE2E, PlotIsDrawnByGnuplot) {
  const Leg leg;
  const std::string bound = fmt17(leg.max_sq(true) * (1 - 1e-3L));
  const std::string path = write_temp("plot.ivm", leg.spec(bound, 1e-4));
  const json j = verify_json(path);
  ASSERT_EQ(j["verdict"], "violated") << j.dump(1);
  const json& violated = j["constraints"][0]["violated"];
  ASSERT_GE(violated.size(), 1u);
  const std::string svg = ivm::test::temp_dir() + "/plot.svg";
  const auto r = run_ivmotion("verify '" + path + "' --plot '" + svg + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const std::string text = ivm::test::read_file(svg);
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("</svg>"), std::string::npos);
  // The panel is the constraint's: its name, text and verdict in the title,
  // the axes labelled with the time variable and the expression, a legend.
  EXPECT_NE(text.find(">leg: rho_sq &lt;= " + bound + "  [violated]<"), std::string::npos) << text.substr(0, 3000);
  EXPECT_NE(text.find(">T (trajectory parameter)<"), std::string::npos);
  EXPECT_NE(text.find(">value of rho_sq<"), std::string::npos);
  EXPECT_NE(text.find(">upper bound<"), std::string::npos);

  // The data: the enclosure boxes along T, read back in the axes' units.
  SvgPanel p;
  ivm::test::with_large_stack([&] { p = read_svg_panel(text); });
  ASSERT_TRUE(p.ok) << "x ticks " << p.xticks.size() << ", y ticks " << p.yticks.size() << ", bands " << p.bands.size();
  // The band is one polygon per run of slices in the same state, a step per
  // slice: at least one step per time slice of the verifier (16 slices, 17
  // edges).
  EXPECT_GE(p.step_x.size(), 17u);
  // The SVG gives pixels to 2 decimals: 0.05 pixel is the reading slack
  // (in T, about 6e-5; in value, about 9e-5, a tenth of the distance
  // between the bound and the true maximum).
  const double slack_t = 0.05 * std::fabs(through_ticks(p.xticks, 1) - through_ticks(p.xticks, 0));
  const double slack_v = 0.05 * std::fabs(through_ticks(p.yticks, 1) - through_ticks(p.yticks, 0));
  double t_lo = 1e300, t_hi = -1e300, v_lo = 1e300, v_hi = -1e300, red_top = -1e300;
  const auto in_violated = [&](double a, double b) {  // does [a, b] overlap a violated range?
    for (const auto& v : violated)
      if (a < v[1].get<double>() && v[0].get<double>() < b) return true;
    return false;
  };
  int red = 0, blue = 0;
  for (const auto& b : p.bands) {
    const double t0 = through_ticks(p.xticks, b.x0), t1 = through_ticks(p.xticks, b.x1);
    const double top = through_ticks(p.yticks, b.y0), bottom = through_ticks(p.yticks, b.y1);
    t_lo = std::min(t_lo, t0), t_hi = std::max(t_hi, t1), v_lo = std::min(v_lo, bottom), v_hi = std::max(v_hi, top);
    // Red: a certified violation; dark red: one proven at every instant
    // (a part of the violated ranges).
    if (b.fill == "rgb(214,  39,  40)" || b.fill == "rgb(139,   0,   0)") {
      ++red;
      red_top = std::max(red_top, top);
      // red only where a violation is certified (edges may touch it)
      EXPECT_TRUE(in_violated(t0 - slack_t, t1 + slack_t)) << "red box over T in [" << t0 << ", " << t1 << "]";
    } else {
      EXPECT_EQ(b.fill, "rgb( 76, 120, 168)") << "a box neither proven nor violated";
      ++blue;
      EXPECT_FALSE(in_violated(t0 + slack_t, t1 - slack_t)) << "blue box over T in [" << t0 << ", " << t1 << "]";
    }
  }
  EXPECT_GT(red, 0);
  EXPECT_GT(blue, 0);
  // Every violated time range is drawn red.
  for (const auto& v : violated) {
    const double mid = (v[0].get<double>() + v[1].get<double>()) / 2;
    bool covered = false;
    for (const auto& b : p.bands)
      covered |= (b.fill == "rgb(214,  39,  40)" || b.fill == "rgb(139,   0,   0)") &&
                 through_ticks(p.xticks, b.x0) <= mid && mid <= through_ticks(p.xticks, b.x1);
    EXPECT_TRUE(covered) << "violated range around T = " << mid << " not drawn red";
  }
  // The boxes span the whole time range, and enclose the true values: down
  // to the true minimum and up to the true maximum.
  EXPECT_LE(t_lo, 0 + slack_t);
  EXPECT_GE(t_hi, 1 - slack_t);
  EXPECT_LE(v_lo, static_cast<double>(leg.min_sq()) + slack_v) << v_lo << " vs true minimum " << fmt17(leg.min_sq());
  EXPECT_GE(v_hi, static_cast<double>(leg.max_sq(true)) - slack_v) << v_hi << " vs true maximum " << fmt17(leg.max_sq(true));
  // The bound is drawn where it is, and the red boxes reach above it.
  ASSERT_FALSE(std::isnan(p.bound_y));
  EXPECT_NEAR(through_ticks(p.yticks, p.bound_y), std::stod(bound), slack_v);
  EXPECT_GT(red_top, std::stod(bound));

  const std::string png = ivm::test::temp_dir() + "/plot.png";
  EXPECT_EQ(run_ivmotion("verify '" + path + "' --plot '" + png + "'").exit_code, 1);
  const std::string bytes = ivm::test::read_file(png);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST(VerifyE2E, InterruptReportsWhatIsProvenSoFar) {
  // A question that never ends at this resolution: intervals cannot see
  // below the spacing of doubles near 1e16, so every box stays undecided.
  const std::string path = write_temp("interrupt.ivm",
      "time T in [0, 1];\nconstraints\n  easy: T <= 2;\n  hard: (1e16 + T) - 1e16 <= 1.5;\n");
  const std::string out = ivm::test::temp_dir() + "/interrupt.json";
  const std::string cmd = "timeout --preserve-status -s INT 1 '" + std::string(IVM_BINARY) + "' verify '" + path +
                          "' --resolution 1e-300 --max-boxes 1000000000000 --json '" + out + "' >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  const int code = WEXITSTATUS(status);
  EXPECT_EQ(code, 2);
  const json j = json::parse(ivm::test::read_file(out), nullptr, false);
  ASSERT_FALSE(j.is_discarded());
  EXPECT_EQ(j["stopped"], "interrupted");
  EXPECT_EQ(j["verdict"], "unknown");
  EXPECT_EQ(j["constraints"][0]["verdict"], "safe");  // proven before the interrupt
  EXPECT_NE(j["constraints"][1]["verdict"], "safe");
}

// The bundled trajectories: each file states its verdict and why, computed
// independently (bench/tools/reference_extremes.py); the command must agree.
// Every witness is checked here, in long double on the SeedGough model: it
// lies in the domain and really breaks its constraint.
TEST(VerifyE2E, BundledTrajectoriesHaveTheirDocumentedVerdicts) {
  enum class Pose { None, SeedCircle, SingularTwist, Descent };
  struct Case {
    const char* file;
    const char* verdict;
    std::vector<std::string> not_safe;  // the constraints that are not safe
    Pose pose = Pose::None;             // how to re-evaluate a witness
    long double rho_max = 0;            // the file's leg stroke
  };
  const std::vector<Case> cases = {
      {"trajectories/seed_circle.ivm", "safe", {}},
      {"trajectories/seed_circle_tight.ivm", "safe", {}},
      {"trajectories/seed_circle_tight_violated.ivm", "violated", {"leg4", "leg5"}, Pose::SeedCircle, 0.763006783L},
      {"trajectories/seed_circle_tolerance.ivm", "violated", {"leg1", "leg2", "leg3", "leg4", "leg5", "leg6"},
       Pose::SeedCircle, 0.76285L},
      {"trajectories/seed_helix.ivm", "safe", {}},
      {"trajectories/seed_line_twist.ivm", "safe", {}},
      {"trajectories/seed_near_singular_twist.ivm", "safe", {}},
      {"trajectories/seed_singular_twist.ivm", "violated", {"regular", "det_margin"}, Pose::SingularTwist, 0.95L},
      {"trajectories/tilted_5axis.ivm", "safe", {}},
      {"trajectories/linuxcnc_circle.ivm", "safe", {}},
      {"trajectories/nategh_circle_tilt.ivm", "safe", {}},
      // Under the LOWER stroke near the end of the range (once called safe).
      {"trajectories/seed_descent.ivm", "violated", {"leg1", "leg2", "leg3", "leg4", "leg5", "leg6"}, Pose::Descent,
       0.95L},
  };
  const long double pi = SeedGough::kPi, rho_min = 0.55L, det_eps = 1e-5L;
  // The robot at a witness point, as the file describes it.
  const auto robot = [&](Pose pose, const json& w) {
    EXPECT_TRUE(w.contains("T") && w.contains("dx") && w.contains("dy") && w.contains("dz")) << w.dump();
    const long double T = w.value("T", 0.0), dx = w.value("dx", 0.0), dy = w.value("dy", 0.0), dz = w.value("dz", 0.0);
    // In the domain: T in [0, 1], control errors within 1e-5, joint errors within 1e-4.
    EXPECT_TRUE(0 <= T && T <= 1) << T;
    for (const auto& [name, v] : w.items()) {
      if (name == "T") continue;
      const long double tol = name[0] == 'd' ? 1e-5L : 1e-4L;
      EXPECT_LE(std::fabs(static_cast<long double>(v.get<double>())), tol) << name << " = " << v;
    }
    EXPECT_EQ(w.size(), 40u) << "T, 3 control and 36 joint errors";
    if (pose == Pose::SeedCircle)
      return SeedGough({0.1L * std::cos(2 * pi * T) + dx, 0.1L * std::sin(2 * pi * T) + dy, 0.7L + dz}, 0, 0, 0, w);
    if (pose == Pose::Descent) return SeedGough({dx, dy, 0.70L - 0.19L * T + dz}, 0, 0, 0, w);
    return SeedGough({dx, dy, 0.7L + dz}, 95 * pi / 180 * T, 0, 0, w);
  };
  // Does the enclosure the tool reports at the witness hold our value?
  const auto near_reported = [](const json& range, long double v) {
    if (!range.is_array() || range.size() != 2 || !range[0].is_number() || !range[1].is_number()) return false;
    const long double lo = range[0].get<double>(), hi = range[1].get<double>();
    return lo - 1e-15L <= v && v <= hi + 1e-15L;
  };
  int witnesses = 0;
  for (const Case& c : cases) {
    const json j = verify_json(ivm::test::source_path(c.file));
    EXPECT_EQ(j["verdict"], c.verdict) << c.file;
    std::vector<std::string> not_safe;
    for (const auto& k : j["constraints"])
      if (k["verdict"] != "safe") not_safe.push_back(k["name"].get<std::string>());
    EXPECT_EQ(not_safe, c.not_safe) << c.file;
    for (const auto& k : j["constraints"]) {
      if (k["verdict"] != "violated") continue;
      const std::string name = k["name"].get<std::string>();
      ASSERT_TRUE(k.contains("witness")) << c.file << " " << name;
      ASSERT_NE(c.pose, Pose::None) << c.file << ": no model to check " << name;
      const json& w = k["witness"];
      const SeedGough g = robot(c.pose, w);
      ++witnesses;
      if (name.rfind("leg", 0) == 0 && name.size() == 4) {
        const int i = name[3] - '1';
        const long double rho = g.length(i);
        EXPECT_TRUE(rho < rho_min || rho > c.rho_max)
            << c.file << " " << name << ": rho = " << fmt17(rho) << " at the witness is within the stroke";
        EXPECT_TRUE(near_reported(k["witness_value"], rho)) << c.file << " " << name << " " << fmt17(rho);
      } else if (name == "regular") {  // det(Jinv) != 0
        const long double d = g.det_jinv();
        EXPECT_TRUE(near_reported(k["witness_value"], d)) << c.file << " " << name << " " << fmt17(d);
        if (k.contains("witness_other")) {  // a sign change between two points
          const long double d2 = robot(c.pose, k["witness_other"]).det_jinv();
          EXPECT_TRUE((d < 0 && d2 > 0) || (d > 0 && d2 < 0))
              << c.file << ": det(Jinv) = " << fmt17(d) << " and " << fmt17(d2) << " have the same sign";
          EXPECT_GT(std::fabs(d), 1e-15L);  // far beyond the rounding of this evaluation
          EXPECT_GT(std::fabs(d2), 1e-15L);
          EXPECT_TRUE(near_reported(k["witness_other_value"], d2)) << c.file << " " << fmt17(d2);
        } else {  // a zero at a point (long double can only see that it is tiny)
          EXPECT_LE(std::fabs(d), 1e-15L) << c.file << ": det(Jinv) = " << fmt17(d) << " at the witness";
        }
      } else if (name == "det_margin") {  // |det(Jinv)| >= det_eps
        const long double d = std::fabs(g.det_jinv());
        EXPECT_LT(d, det_eps) << c.file << ": |det(Jinv)| = " << fmt17(d) << " at the witness";
        EXPECT_TRUE(near_reported(k["witness_value"], d)) << c.file << " " << name << " " << fmt17(d);
      } else {
        ADD_FAILURE() << c.file << ": no independent check for the constraint " << name;
      }
    }
  }
  EXPECT_EQ(witnesses, 2 + 6 + 2 + 6);
}
