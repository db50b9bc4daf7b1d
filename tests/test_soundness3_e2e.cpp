// Soundness, round 3: the bookkeeping around the core, end to end. Each
// test is the smallest program, law or spec that gave a false or broken
// result before its fix (docs/verifier.md, docs/gcode.md):
//  - a G-code block's time is its own, [0, d], its duration enclosed from
//    its own numbers, whatever the program's clock says before it;
//  - a rotary-only move after a frame change keeps X, Y, Z exactly;
//  - --emit-spec names one file per block, and the JSON names it.
#include "gcode/block_spec.hpp"
#include "gcode/reader.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <sstream>
#include <string>

using ivm::test::run_ivmotion;
using ivm::test::source_path;
using ivm::test::write_temp;
using nlohmann::json;

namespace {

json run_json(const std::string& args, int expected_exit) {
  const auto r = run_ivmotion(args + " --json -");
  EXPECT_EQ(r.exit_code, expected_exit) << args << "\n" << r.out << r.err;
  json j = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out << r.err;
  return j;
}

std::string machine_with(const std::string& name, const std::string& base, const std::string& extra) {
  return write_temp(name, "include \"" + source_path(base) + "\";\n" + extra);
}

// The verdict of the program's last block.
std::string last_verdict(const json& report) { return report["blocks"].back()["verdict"].get<std::string>(); }

}  // namespace

// G1 X0.0018310546875 F4500 lasts 2.44140625e-5 s. Its leg speed on the
// LinuxCNC hexapod is about 2.18 in/s, over the 2 in/s limit. After a dwell
// of 68719476736 s the program's clock cannot hold that duration (its ulp is
// 7.6e-6 s): the block was checked over 3.05e-5 s and called safe. Now it is
// violated by the same certified excess as alone.
TEST(BlockLocalTime, AShortBlockAfterALongDwellKeepsItsOwnDuration) {
  const std::string machine = source_path("robots/linuxcnc_hexapod_machine.ivm");
  const std::string alone = write_temp("alone.ngc", "G1 X0.0018310546875 F4500\nM2\n");
  const std::string late = write_temp("late.ngc", "G4 P68719476736\nG1 X0.0018310546875 F4500\nM2\n");
  const json a = run_json("gcode '" + alone + "' --machine '" + machine + "'", 1);
  const json b = run_json("gcode '" + late + "' --machine '" + machine + "'", 1);
  ASSERT_EQ(a["blocks"].size(), 1u);
  ASSERT_EQ(b["blocks"].size(), 2u);
  EXPECT_EQ(last_verdict(a), "violated");
  EXPECT_EQ(last_verdict(b), "violated");
  const json& ca = a["blocks"][0]["constraints"];
  const json& cb = b["blocks"][1]["constraints"];
  ASSERT_EQ(ca.size(), cb.size());
  for (std::size_t i = 0; i < ca.size(); ++i) {
    EXPECT_EQ(ca[i]["verdict"], cb[i]["verdict"]) << ca[i]["name"];
    if (ca[i].contains("excess")) {
      EXPECT_EQ(ca[i]["excess"], cb[i]["excess"]) << ca[i]["name"];
    }
  }
  // The program's clock in the report: the block starts after the dwell.
  EXPECT_EQ(b["blocks"][1]["time"][0].get<double>(), 68719476736.0);
}

// A pure X move at F4500 runs at exactly 75 mm/s. A bound on diff(gx, T)
// just below that is violated, just above it safe, at 75 itself never
// violated, as a lower bound the other way round; the same after a long
// dwell and after a dwell whose clock rounds (G4 P0.1 ten times).
TEST(BlockLocalTime, FeedSpeedBoundsAreDecidedByTheExactDuration) {
  struct Case {
    std::string bound;
    const char* verdict;  // expected; "not violated" for the bound the speed touches
  };
  const std::vector<Case> cases = {
      {"abs(diff(gx, T)) <= 74.9999999", "violated"}, {"abs(diff(gx, T)) <= 75.0000001", "safe"},
      {"abs(diff(gx, T)) <= 75", "not violated"},     {"abs(diff(gx, T)) >= 75.0000001", "violated"},
      {"abs(diff(gx, T)) >= 74.9999999", "safe"},     {"abs(diff(gx, T)) >= 75", "not violated"},
  };
  std::string dwells;
  for (int k = 0; k < 10; ++k) dwells += "G4 P0.1\n";
  const std::vector<std::string> before = {"", "G4 P68719476736\n", "G4 P1000000.3\n", dwells};
  for (const Case& c : cases) {
    const std::string machine =
        machine_with("speed_machine.ivm", "robots/seed_gough_machine.ivm", "constraints\n  feed: " + c.bound + ";\n");
    for (const std::string& pre : before) {
      const std::string program = write_temp("feed.ngc", pre + "G1 X0.0018310546875 F4500\nG1 X-7.5 F4500\nM2\n");
      // A bound the speed touches cannot be decided: a small budget ends it.
      const auto r =
          run_ivmotion("gcode '" + program + "' --machine '" + machine + "' --only feed --max-boxes 2000 --json -");
      const json j = json::parse(r.out, nullptr, false);
      ASSERT_FALSE(j.is_discarded()) << r.out << r.err;
      const std::size_t n = j["blocks"].size();
      ASSERT_GE(n, 2u);
      for (std::size_t k = n - 2; k < n; ++k) {
        const std::string v = j["blocks"][k]["verdict"];
        SCOPED_TRACE(c.bound + " after '" + pre.substr(0, 20) + "' block " + std::to_string(k));
        if (std::string(c.verdict) == "not violated") {
          EXPECT_NE(v, "violated");
        } else {
          EXPECT_EQ(v, c.verdict);
        }
      }
    }
  }
}

// After a million seconds of dwell, a move of 0.5 nm at the home pose was
// "undefined" (violated) and its --emit-spec file was refused by verify (a
// time range of width 0 in decimals). Now it is safe, and so is its spec.
TEST(BlockLocalTime, ATinyMoveAfterALongDwellIsSafeAndItsSpecRuns) {
  const std::string machine = source_path("robots/seed_gough_machine.ivm");
  const std::string program = write_temp("nano.ngc", "G4 P1000000\nG1 X0.0000005 F100\nM2\n");
  const std::string dir = ivm::test::temp_dir() + "/nano_specs";
  const json j = run_json("gcode '" + program + "' --machine '" + machine + "' --emit-spec '" + dir + "'", 0);
  ASSERT_EQ(j["blocks"].size(), 2u);
  EXPECT_EQ(last_verdict(j), "safe");
  const auto r = run_ivmotion("verify '" + dir + "/line_00002.ivm'");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}

// The duration's enclosure holds the block's real duration and is a
// rounding wide, never the program's clock's.
TEST(BlockLocalTime, TheDurationEnclosesTheBlocksOwnNumbers) {
  ivm::gcode::Options o;
  o.rapid_feed = 3000;
  o.rapid_rotary_feed = 1800;
  std::istringstream in("G1 X0.0018310546875 F4500\nG20 G1 X0.1 F7\nG93 G1 X1 F3\nG94 G1 C10 F7\nG0 X-1\nG4 P0.1\n"
                        "G21 G0 X0 Y0 Z0\nG3 X10 Y0 I5 J0 Z3 F300\n");
  const std::vector<ivm::gcode::Piece> pieces = ivm::gcode::read_all(in, "t.ngc", o);
  ASSERT_EQ(pieces.size(), 8u);
  // Exact values: 0.0018310546875 mm at 75 mm/s; to X 0.1 in at 7 in/min;
  // G93: 1/3 min; 10 deg at 7 deg/min; the rapid from X 1 in to -1 in at
  // 3000 mm/min; P; the rapid back to 0; a half circle of radius 5 rising
  // 3 mm at 300 mm/min.
  const double pi = 3.14159265358979323846;
  const double exact[] = {0.0018310546875 / 75, 60 * (2.54 - 0.0018310546875) / (7 * 25.4), 20.0, 600.0 / 7,
                          60 * 50.8 / 3000, 0.1, 60 * 25.4 / 3000, 60 * std::sqrt(25 * pi * pi + 9) / 300};
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const ivm::Interval d = ivm::gcode::block_duration(pieces[k]);
    SCOPED_TRACE("block " + std::to_string(k + 1));
    EXPECT_GT(d.lo(), 0);
    EXPECT_LE(d.lo(), pieces[k].duration);
    EXPECT_GE(d.hi(), pieces[k].duration);
    EXPECT_LT(d.hi() - d.lo(), 1e-14 * d.hi());
    EXPECT_NEAR(d.mid(), exact[k], 1e-12 * exact[k]);
  }
}

// A rotary-only move after a change of frame (G55, G43, G20) moved X, Y, Z
// by a rounding ((0.1 - 100) + 100 != 0.1) and was timed along that: 1e-16 s
// instead of seconds, every leg over its speed limit by 9.8e13 in/s. The axes
// without a word keep their machine value exactly; the move lasts its rotary
// travel over F.
TEST(RotaryOnlyMoves, AxesWithoutAWordKeepTheirMachineValueAcrossFrameChanges) {
  ivm::gcode::Options o;
  o.rapid_feed = 3000;
  o.rapid_rotary_feed = 1800;
  o.tool_lengths[1] = 25.4;
  o.work_offsets[1].linear = {-100.1, 33.3, 100};
  o.work_offsets[1].rotary = {0, 0, 0.7};
  const std::string program =
      "G21 G90 G0 X0.1 Y0.7 Z0.3\nG55 G1 C30 F600\nG43 H1\nG1 A4\nG20\nG1 B3\nG91 G1 C-3\nG54 G0 A0\nM2\n";
  std::istringstream in(program);
  const std::vector<ivm::gcode::Piece> pieces = ivm::gcode::read_all(in, "rotary.ngc", o);
  ASSERT_EQ(pieces.size(), 6u);
  // Degrees of the rotary-only blocks (C 30 under G55 is C 30.7 on the
  // machine); G54 G0 A0 in G91 moves nothing.
  const double travel[] = {30.7, 4, 3, 3};
  for (std::size_t k = 1; k < pieces.size(); ++k) {
    const ivm::gcode::Piece& p = pieces[k];
    SCOPED_TRACE("line " + std::to_string(p.line));
    EXPECT_EQ(p.start.x, pieces[0].end.x);
    EXPECT_EQ(p.start.y, pieces[0].end.y);
    EXPECT_EQ(p.start.z, pieces[0].end.z);
    EXPECT_EQ(p.end.x, p.start.x);
    EXPECT_EQ(p.end.y, p.start.y);
    EXPECT_EQ(p.end.z, p.start.z);
    if (k < 5) {
      EXPECT_TRUE(p.path_in_degrees);
      EXPECT_NEAR(p.duration, 60 * travel[k - 1] / 600, 1e-12);
    }
  }
  // End to end on the LinuxCNC hexapod with that G55: slow rotations, safe.
  const std::string machine = machine_with(
      "rotary_machine.ivm", "robots/linuxcnc_hexapod_machine.ivm",
      "constants\n  machine_g55_x = -100.1;\n  machine_g55_y = 33.3;\n  machine_g55_z = 100;\n  machine_g55_c = 0.7;\n");
  const std::string file = write_temp("rotary.ngc", "G21 G90 G0 X0.1 Y0.7 Z0.3\nG55 G1 C30 F600\nG43 H1\nG1 A4\nG20\n"
                                                    "G1 B3\nG91 G1 C-3\nM2\n");
  const json j = run_json("gcode '" + file + "' --machine '" + machine + "'", 0);
  for (const json& b : j["blocks"]) EXPECT_EQ(b["verdict"], "safe") << b.dump();
}

// A dwell and a motion on one line are two blocks: two spec files,
// line_NNNNN.ivm and line_NNNNN_2.ivm, each named in its block's JSON.
TEST(EmitSpec, OneFilePerBlockNamedInTheJson) {
  const std::string machine = source_path("robots/seed_gough_machine.ivm");
  const std::string program = write_temp("two.ngc", "G21 G90 G0 X0 Y0 Z0\nG4 P0.5 G1 X10 F600\nG0 Z250\nM2\n");
  const std::string dir = ivm::test::temp_dir() + "/two_specs";
  const json j = run_json("gcode '" + program + "' --machine '" + machine + "' --emit-spec '" + dir + "'", 1);
  ASSERT_EQ(j["blocks"].size(), 4u);
  const std::vector<std::string> names = {"line_00001.ivm", "line_00002.ivm", "line_00002_2.ivm", "line_00003.ivm"};
  for (std::size_t k = 0; k < names.size(); ++k) {
    const json& b = j["blocks"][k];
    ASSERT_TRUE(b.contains("spec")) << b.dump();
    EXPECT_EQ(std::filesystem::path(b["spec"].get<std::string>()).filename().string(), names[k]);
    ASSERT_TRUE(std::filesystem::exists(b["spec"].get<std::string>()));
    const auto r = run_ivmotion("verify '" + b["spec"].get<std::string>() + "'");
    EXPECT_EQ(r.exit_code, b["verdict"] == "safe" ? 0 : 1) << names[k] << r.out;
  }
  EXPECT_EQ(j["blocks"][1]["kind"], "dwell");
  EXPECT_EQ(j["blocks"][2]["kind"], "feed_line");
  // Without --emit-spec no block names a file.
  const json plain = run_json("gcode '" + program + "' --machine '" + machine + "'", 1);
  for (const json& b : plain["blocks"]) EXPECT_FALSE(b.contains("spec"));
}

// ---- laws with decimal rows --------------------------------------------------------

namespace {

json verify_json(const std::string& spec_text, const std::string& table_text, const std::string& extra, int expected) {
  const std::string spec = write_temp("law_spec.ivm", spec_text);
  const std::string table = write_temp("law_table.csv", table_text);
  return run_json("verify '" + spec + "' --law '" + table + "' " + extra, expected);
}

const json& constraint(const json& report, const std::string& name) {
  for (const json& c : report["constraints"])
    if (c["name"] == name) return c;
  throw std::runtime_error("no constraint " + name);
}

}  // namespace

// Rows 0, 0.1, 0.2 at T = 0, 0.5, 1 are phi = T/5 exactly: no kink at 0.5,
// so the acceleration is 0 everywhere and its bound is safe (it was
// violated, "undefined at T = 0.5", because the two slopes' enclosures
// overlap without being equal). Rows that really bend (0.3 at T = 1) make
// the speed jump at 0.5: violated there, certainly. Collinearity is decided
// on the decimals exactly, also for rows that are no doubles.
TEST(LawRows, CollinearDecimalRowsMakeNoKinkARealBendDoes) {
  const std::string spec = "free phi in [-1, 1];\nconstraints\n  acc: abs(diff(diff(phi, T), T)) <= 1;\nend\n";
  EXPECT_EQ(constraint(verify_json(spec, "T,phi\n0,0\n0.5,0.1\n1,0.2\n", "", 0), "acc")["verdict"], "safe");
  EXPECT_EQ(constraint(verify_json(spec, "T,phi\n0,0\n0.1,0.02\n0.3,0.06\n1,0.2\n", "", 0), "acc")["verdict"], "safe");
  EXPECT_EQ(constraint(verify_json(spec, "T,phi\n0,0.7\n0.3,0.4\n0.7,0\n1,-0.3\n", "", 0), "acc")["verdict"], "safe");
  const json bent = constraint(verify_json(spec, "T,phi\n0,0\n0.5,0.1\n1,0.3\n", "", 1), "acc");
  EXPECT_EQ(bent["verdict"], "violated");
  EXPECT_EQ(bent["witness"]["T"].get<double>(), 0.5);
  // A bend by one unit of the 17th digit is a bend.
  EXPECT_EQ(constraint(verify_json(spec, "T,phi\n0,0\n0.5,0.1\n1,0.20000000000000001\n", "", 1), "acc")["verdict"],
            "violated");
  // The speed of the straight law: its bound holds, in both directions.
  const std::string speed = "free phi in [-1, 1];\nconstraints\n  fast: diff(phi, T) <= 0.21;\n"
                            "  slow: diff(phi, T) >= 0.19;\nend\n";
  const json r = verify_json(speed, "T,phi\n0,0\n0.5,0.1\n1,0.2\n", "", 0);
  EXPECT_EQ(constraint(r, "fast")["verdict"], "safe");
  EXPECT_EQ(constraint(r, "slow")["verdict"], "safe");
}

// ---- kinks -------------------------------------------------------------------------

namespace {

json verify_spec(const std::string& text, int expected, const std::string& extra = "") {
  return run_json("verify '" + write_temp("kink.ivm", text) + "' " + extra, expected);
}

}  // namespace

// abs(T - 0.5) has the one-sided derivatives -1 and 1 at 0.5: a bound that
// both satisfy holds (|d| >= 0.5 was violated at 0.5 "with value 0", the
// mean of the two); a bound that one of them breaks is violated by a real
// one-sided value, on the side where it breaks. The same for min and max,
// and at a kink in the middle of a range (T = 0.3).
TEST(Kinks, ABoundOnAFirstDerivativeHoldsIffBothOneSidedValuesSatisfyIt) {
  struct Case {
    std::string constraint;
    const char* verdict;
  };
  const std::vector<Case> cases = {
      {"abs(diff(abs(T - 0.5), T)) >= 0.5", "safe"},   {"abs(diff(abs(T - 0.5), T)) <= 1", "safe"},
      {"abs(diff(abs(T - 0.3), T)) >= 0.999", "safe"}, {"diff(abs(T - 0.5), T) >= -1", "safe"},
      {"diff(abs(T - 0.5), T) <= 0.5", "violated"},    {"diff(abs(T - 0.5), T) >= -0.5", "violated"},
      {"diff(max(T, 1 - T), T) >= -1", "safe"},        {"abs(diff(max(T, 1 - T), T)) >= 0.9", "safe"},
      {"diff(min(T, 1 - T), T) <= 0.5", "violated"},   {"abs(diff(min(2*T, 1.5 - 2*T), T)) >= 1", "safe"},
      {"abs(diff(min(2*T, 1 - T), T)) >= 1.5", "violated"},
      // The kink at T = 1/3 is no double: no box ends there, the boxes
      // around it see both slopes' hull [-1, 2]: unknown, never violated.
      {"abs(diff(min(2*T, 1 - T), T)) >= 1", "unknown"},
  };
  for (const Case& c : cases) {
    const std::string v = c.verdict;
    const json j = verify_spec("constraints\n  k: " + c.constraint + ";\nend\n", v == "safe" ? 0 : v == "violated" ? 1 : 2);
    EXPECT_EQ(j["constraints"][0]["verdict"], c.verdict) << c.constraint;
  }
  // Where a one-sided value breaks the bound, the witness is on that side:
  // diff(abs(T - 0.5), T) = 1 only for T >= 0.5.
  const json w = verify_spec("constraints\n  k: diff(abs(T - 0.5), T) <= 0.5;\nend\n", 1);
  EXPECT_GE(w["constraints"][0]["witness"]["T"].get<double>(), 0.5);
  EXPECT_GE(w["constraints"][0]["witness_value"][0].get<double>(), 1.0);
}

// A kink makes the speed jump: the second derivative there is no number,
// and a bound on it is violated at the kink (certified where the kink is a
// double, as 0.5), whatever the box boundaries; where the argument merely
// touches 0 (abs((T - 0.5)^2) = (T - 0.5)^2 is smooth) it is never violated.
TEST(Kinks, ASecondDerivativeIsUndefinedWhereTheSpeedJumpsOnly) {
  const json j = verify_spec("constraints\n  a: abs(diff(diff(abs(T - 0.5), T), T)) <= 1;\nend\n", 1);
  EXPECT_EQ(j["constraints"][0]["verdict"], "violated");
  EXPECT_EQ(j["constraints"][0]["witness"]["T"].get<double>(), 0.5);
  const auto r = run_ivmotion("verify '" + write_temp("touch.ivm",
                                                      "constraints\n  a: abs(diff(diff(abs(sqr(T - 0.5)), T), T)) <= 3;\n"
                                                      "  b: diff(diff(abs(sqr(T - 0.5)), T), T) >= 1;\nend\n") +
                              "' --json -");
  const json t = json::parse(r.out);
  for (const json& c : t["constraints"]) EXPECT_NE(c["verdict"], "violated") << c.dump();
}

// ---- infeasible is a proof -----------------------------------------------------------

// phi must follow a band 0.002 wide that moves fast (up to 45/s): every
// value is excluded at some instant of the smallest steps, never all at one
// instant. It was "infeasible"
// (exit 1); a table that follows the band's centre, with rows at the
// optimiser's smallest step, is proven safe by verify --law, so a law exists:
// now undecided (exit 2), never infeasible. A constraint that excludes
// every value at an instant is still infeasible, named at that instant.
TEST(Infeasible, OnlyWhereOneInstantExcludesEveryValue) {
  const std::string band = write_temp(
      "band.ivm", "free phi in [-1, 1];\nconstraints\n  band: abs(phi - 0.9*sin(50*T)) <= 0.001;\nend\n");
  for (const std::string extra : {"", " --min-dt 2e-5"}) {
    const auto r = run_ivmotion("optimize '" + band + "' --table '" + ivm::test::temp_dir() + "/band.csv'" + extra);
    EXPECT_EQ(r.exit_code, 2) << extra << "\n" << r.out << r.err;
    EXPECT_EQ(r.out.find("infeasible"), std::string::npos) << r.out;
  }
  std::string rows = "T,phi\n";
  const int n = 6400;  // the default smallest step: dt / 64 = 1/6400
  for (int k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / n;
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.17g,%.17g\n", t, 0.9 * std::sin(50 * t));
    rows += buf;
  }
  const auto v = run_ivmotion("verify '" + band + "' --law '" + write_temp("band_law.csv", rows) + "'");
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;

  const std::string wall = write_temp(
      "wall.ivm", "free phi in [-1, 1];\nconstraints\n  wall: sqr(T - 0.3) >= 0.01 + 1e-6*phi;\nend\n");
  const json j = run_json("optimize '" + wall + "' --table '" + ivm::test::temp_dir() + "/wall.csv'", 1);
  EXPECT_EQ(j["outcome"], "infeasible");
  const double t = j["where"][0].get<double>();
  EXPECT_EQ(j["where"][1].get<double>(), t);
  // At that instant no phi in [-1, 1] satisfies (T - 0.3)^2 >= 0.01 + 1e-6 phi.
  EXPECT_LT((t - 0.3) * (t - 0.3), 0.01 - 1e-6);
}

// ---- budgets of --law ------------------------------------------------------------------

// A constraint that touches its bound all along (phi = 0.1 <= 0.1, the
// decimals enclosed) is undecided on every box, so it spends its whole box
// budget. Over a 50-segment law that budget is the constraint's, not each
// segment's: --max-boxes 1000 processes 1000 boxes (it processed 50 000),
// and the default 1e6 (it ran 5e7).
TEST(LawBudgets, TheBoxBudgetIsPerConstraintWhateverTheSegments) {
  std::string rows = "T,phi\n";
  for (int k = 0; k <= 50; ++k) rows += std::to_string(k / 50.0) + ",0.1\n";
  const std::string spec = "free phi in [-1, 1];\nconstraints\n  top: phi <= 0.1;\n  low: phi >= 0.1;\nend\n";
  for (const std::size_t budget : {1000, 20000}) {
    const json j = verify_json(spec, rows, "--max-boxes " + std::to_string(budget), 2);
    for (const json& c : j["constraints"]) {
      EXPECT_EQ(c["verdict"], "unknown");
      EXPECT_LE(c["boxes"].get<std::size_t>(), budget) << c.dump();
      EXPECT_GE(c["boxes"].get<std::size_t>(), budget * 9 / 10) << c.dump();
      EXPECT_EQ(c["max_boxes"].get<std::size_t>(), budget);
      EXPECT_TRUE(c.contains("budget_exhausted"));
    }
  }
}
