// End-to-end tests of `ivmotion gcode`: per-line verdicts against a dense
// point evaluation of the legs done here (tests/support/gcode_machines.hpp:
// the machine in closed form, double arithmetic, the program's path from the
// reader's position_at), the emitted specs rerun with `verify`, bad input,
// threads, leg speeds, the plot.
#include "gcode/reader.hpp"
#include "support/gcode_machines.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using ivm::test::MachineModel;
using ivm::test::run_ivmotion;
using ivm::test::source_path;
using ivm::test::write_temp;
using nlohmann::json;

namespace {

constexpr int kSamples = 400;  // per block, for the dense evaluation

json gcode_json(const std::string& program, const MachineModel& m, const std::string& extra = "",
                int* exit_code = nullptr) {
  const auto r = run_ivmotion("gcode '" + program + "' --machine '" + source_path(m.file) + "' --json - " + extra);
  EXPECT_TRUE(r.exit_code >= 0 && r.exit_code <= 2) << r.err;
  if (exit_code) *exit_code = r.exit_code;
  json j = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out << r.err;
  return j;
}

std::vector<ivm::gcode::Piece> pieces_of(const std::string& program, const MachineModel& m) {
  ivm::gcode::Options o;
  o.rapid_feed = m.rapid_feed;
  o.rapid_rotary_feed = m.rapid_rotary_feed;
  if (m.tool_1 > 0) o.tool_lengths[1] = m.tool_1;
  o.work_offsets[1].linear.z = m.g55_z;
  return ivm::gcode::read_file(program, o);
}

std::array<double, 6> legs_at(const MachineModel& m, const ivm::gcode::Piece& p, double s) {
  const ivm::gcode::Point3 q = ivm::gcode::position_at(p, s);
  const ivm::gcode::Rotary r = ivm::gcode::rotary_at(p, s);
  return ivm::test::machine_legs(m, {q.x, q.y, q.z}, {r.a, r.b, r.c});
}

// How far the nominal legs go beyond the strokes over a block (> 0: beyond),
// and at which fraction s that is largest.
struct DenseResult {
  double worst = -INFINITY;
  double at = 0;
};
DenseResult dense_excess(const MachineModel& m, const ivm::gcode::Piece& p) {
  DenseResult d;
  for (int k = 0; k <= kSamples; ++k) {
    const double s = static_cast<double>(k) / kSamples;
    for (const double rho : legs_at(m, p, s)) {
      const double e = std::max(rho - m.rho_max, m.rho_min - rho);
      if (e > d.worst) d.worst = e, d.at = s;
    }
  }
  return d;
}

// Every block's verdict against the dense evaluation: a block called safe has
// no sample beyond a stroke; a block with a sample beyond a stroke by more
// than the tolerances can reach is violated; inside a time range reported
// violated at every instant, the nominal legs are within the tolerances'
// reach of the broken bound.
void check_against_dense(const std::string& program, const MachineModel& m, const json& report) {
  const std::vector<ivm::gcode::Piece> pieces = pieces_of(program, m);
  ASSERT_EQ(report["blocks"].size(), pieces.size());
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const json& b = report["blocks"][k];
    const ivm::gcode::Piece& p = pieces[k];
    SCOPED_TRACE("line " + std::to_string(p.line) + ": " + p.source);
    ASSERT_EQ(b["line"], p.line);
    const DenseResult d = dense_excess(m, p);
    if (b["verdict"] == "safe") {
      EXPECT_LE(d.worst, 0) << "a sample beyond a stroke at s = " << d.at;
    }
    if (d.worst > m.tolerance_reach) {
      EXPECT_EQ(b["verdict"], "violated");
    }
    const double t0 = b["time"][0], t1 = b["time"][1];
    if (!(t1 > t0)) continue;
    for (const json& c : b["constraints"]) {
      if (!c.contains("proven_violated")) continue;
      const int leg = std::stoi(c["name"].get<std::string>().substr(3)) - 1;
      const bool upper = c["bound"] == "upper";
      for (const json& range : c["proven_violated"]) {
        const double s = ((range[0].get<double>() + range[1].get<double>()) / 2 - t0) / (t1 - t0);
        const double rho = legs_at(m, p, s)[leg];
        if (upper) {
          EXPECT_GT(rho, m.rho_max - m.tolerance_reach) << c["name"] << " at s = " << s;
        } else {
          EXPECT_LT(rho, m.rho_min + m.tolerance_reach) << c["name"] << " at s = " << s;
        }
      }
    }
  }
}

const json* block_at_line(const json& report, std::size_t line) {
  for (const json& b : report["blocks"])
    if (b["line"] == line) return &b;
  return nullptr;
}

// A program whose verdicts depend on the arcs' directions and planes: the
// G18 half circles join the same points, over the top (Z 260: the legs
// overrun 0.95 m) or underneath (Z -140: safe) depending on G2 / G3 (seen
// from the positive normal axis); likewise in G19. And a plunge under the
// lower stroke, a rapid over the upper one, a dwell, a block that moves
// nothing.
std::string arcs_program() {
  return "G21 G90 G94\n"
         "G0 X-200 Y0 Z60\n"
         "G18 G2 X200 Z60 I200 K0 F3000\n"   // Z-X plane, clockwise from Z to X: underneath
         "G18 G2 X-200 Z60 I-200 K0\n"       // and back over the top
         "G18 G3 X200 Z60 I200 K0\n"         // over the top
         "G18 G3 X-200 Z60 I-200 K0\n"       // underneath
         "G0 X0 Y-200 Z60\n"
         "G19 G3 Y200 Z60 J200 K0\n"         // Y-Z plane, counterclockwise from Y to Z: underneath
         "G19 G3 Y-200 Z60 J-200 K0\n"       // over the top
         "G0 X0 Y0 Z0\n"
         "G17 G2 X0 Y0 I50 J0 Z-2\n"         // a helix turn, safe
         "G1 Z-200 F500\n"                   // under the lower stroke
         "G1 Z0\n"
         "G0 Z240\n"                         // over the upper stroke
         "G0 Z0\n"
         "G4 P0.5\n"
         "G1 X0 Y0 Z0\n"                     // moves nothing: an instant
         "M2\n";
}

TEST(GcodeE2E, PocketVerdictsAgreeWithDenseEvaluationAndTheNamedLineIsViolated) {
  const MachineModel m = ivm::test::seed_machine();
  const std::string pocket = source_path("trajectories/gcode/pocket.ngc");
  int code = -1;
  const json report = gcode_json(pocket, m, "", &code);
  EXPECT_EQ(code, 1);
  EXPECT_EQ(report["summary"]["verdict"], "violated");
  EXPECT_EQ(report["summary"]["blocks"], 344);
  // The tool check retract, line 138 (trajectories/gcode/make_pocket.py).
  const json* retract = block_at_line(report, 138);
  ASSERT_NE(retract, nullptr);
  EXPECT_EQ((*retract)["source"], "N1340 G0 Z240.0 (tool check: retract)");
  EXPECT_EQ((*retract)["verdict"], "violated");
  for (const json& c : (*retract)["constraints"]) EXPECT_EQ(c["bound"], "upper") << c["name"];
  check_against_dense(pocket, m, report);

  const std::string safe = source_path("trajectories/gcode/pocket_safe.ngc");
  const json safe_report = gcode_json(safe, m, "", &code);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(safe_report["summary"]["safe"], 344);
  check_against_dense(safe, m, safe_report);
}

TEST(GcodeE2E, ArcDirectionsPlanesAndBothStrokeBoundsAgreeWithDenseEvaluation) {
  const MachineModel m = ivm::test::seed_machine();
  const std::string program = write_temp("arcs.ngc", arcs_program());
  const json report = gcode_json(program, m);
  check_against_dense(program, m, report);
  auto verdict_at = [&](std::size_t line) { return (*block_at_line(report, line))["verdict"].get<std::string>(); };
  EXPECT_EQ(verdict_at(3), "safe");
  EXPECT_EQ(verdict_at(4), "violated");
  EXPECT_EQ(verdict_at(5), "violated");
  EXPECT_EQ(verdict_at(6), "safe");
  EXPECT_EQ(verdict_at(8), "safe");
  EXPECT_EQ(verdict_at(9), "violated");
  EXPECT_EQ(verdict_at(11), "safe");
  bool lower = false, upper = false;
  for (const json& c : (*block_at_line(report, 12))["constraints"]) lower |= c.value("bound", "") == "lower";
  for (const json& c : (*block_at_line(report, 14))["constraints"]) upper |= c.value("bound", "") == "upper";
  EXPECT_TRUE(lower);
  EXPECT_TRUE(upper);
  EXPECT_EQ(verdict_at(16), "safe");  // the dwell
  const json& instant = *block_at_line(report, 17);
  EXPECT_EQ(instant["verdict"], "safe");
  EXPECT_EQ(instant["instant"], true);
  EXPECT_EQ(instant["time"][0], instant["time"][1]);
}

TEST(GcodeE2E, TextReportNamesTheLineTheLegTheBoundAndTheShareOfTheBlock) {
  const auto r = run_ivmotion("gcode '" + source_path("trajectories/gcode/pocket.ngc") + "' --machine '" +
                              source_path("robots/seed_gough_machine.ivm") + "'");
  EXPECT_EQ(r.exit_code, 1);
  // The legs that fail alike share one line, told by the one that fails most.
  EXPECT_NE(r.out.find("line 138 (N1340 G0 Z240.0 (tool check: retract)): leg1, leg2, leg3, leg4, leg5, leg6 over "
                       "their upper bound 0.95 m by at least 0.0215 m (leg4)"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("line 138 (N1340 G0 Z240.0 (tool check: retract)): leg4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("of the block\n"), std::string::npos);
  // The margin is the witness's (the retract overruns most at its end), the
  // share the range proven violated.
  EXPECT_NE(r.out.find("m (leg4) at 100% of the block; violated at every instant of "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("verdict: violated (344 blocks: 341 safe, 3 violated, 0 unknown)"), std::string::npos) << r.out;
}

TEST(GcodeE2E, EmittedSpecsRerunWithVerifyGiveTheSameVerdicts) {
  const MachineModel m = ivm::test::seed_machine();
  const std::string program = write_temp("emit.ngc", arcs_program());
  const std::string dir = ivm::test::temp_dir() + "/emitted";
  const json report = gcode_json(program, m, "--emit-spec '" + dir + "'");
  std::size_t rerun = 0;
  for (const json& b : report["blocks"]) {
    const std::size_t line = b["line"];
    char name[32];
    std::snprintf(name, sizeof name, "/line_%05zu.ivm", line);
    const auto v = run_ivmotion("verify '" + dir + name + "' --json -");
    const json j = json::parse(v.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << v.err;
    EXPECT_EQ(j["verdict"], b["verdict"]) << "line " << line;
    EXPECT_EQ(v.exit_code, b["verdict"] == "safe" ? 0 : b["verdict"] == "violated" ? 1 : 2);
    ++rerun;
  }
  EXPECT_EQ(rerun, report["blocks"].size());
}

TEST(GcodeE2E, MalformedProgramsExit3WithTheirLineAndWriteNothing) {
  struct Bad {
    std::string name, text, where, what;
  };
  const std::vector<Bad> cases = {
      {"unknown_word.ngc", "G21\nG0 X0 Y0 Z0\nG1 X1 E5 F100\n", ":3:7: error: ", "unknown word"},
      {"radius.ngc", "G21\nG0 X0 Y0 Z0\nG1 X1 F100\nG2 X10 Y0 I3 J0\n", ":4:1: error: ", "radius"},
      {"g93.ngc", "G21\nG0 X0 Y0 Z0\nG93\nG1 X5 Y0\n", ":4:1: error: ", "F"},
      {"binary.ngc", std::string("G21\nG0 X0 Y0 Z0\nG1 X1 F100\n\x01\x02\xff\xfe\n"), ":4:1: error: ", ""},
      {"overflow.ngc", "G21\nG0 X0 Y0 Z0\nG0 X1" + std::string(240, '0') + "\n", ":3:1: error: ", "too large"},
      {"long_line.ngc", "G21\nG0 X0 Y0 Z0\nG0 X1" + std::string(300, '0') + "\n", ":3:253: error: ", "LinuxCNC reads at most 252"},
  };
  for (const Bad& b : cases) {
    SCOPED_TRACE(b.name);
    const std::string program = write_temp(b.name, b.text);
    const std::string json_path = ivm::test::temp_dir() + "/" + b.name + ".json";
    const std::string dir = ivm::test::temp_dir() + "/" + b.name + ".emit";
    const auto r = run_ivmotion("gcode '" + program + "' --machine '" + source_path("robots/seed_gough_machine.ivm") +
                                "' --json '" + json_path + "' --emit-spec '" + dir + "'");
    EXPECT_EQ(r.exit_code, 3);
    EXPECT_NE(r.err.find(program + b.where), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(b.what), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(std::filesystem::exists(json_path));
    EXPECT_FALSE(std::filesystem::exists(dir));
  }
}

// A comment may hold any byte above 0x7F (LinuxCNC reads it): the JSON
// report still parses.
TEST(GcodeE2E, CommentsThatAreNotUtf8GiveAValidJsonReport) {
  const MachineModel m = ivm::test::seed_machine();
  const std::string program = write_temp("latin1.ngc", "G21 G90\nG0 X0 Y0 Z0 (caf\xe9 \xff)\nG1 X5 F600\nM2\n");
  int code = -1;
  const json report = gcode_json(program, m, "", &code);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(report["summary"]["blocks"], 2);
}

TEST(GcodeE2E, AProgramThatCannotBeReadExits3) {
  for (const std::string& program : {ivm::test::temp_dir(), ivm::test::temp_dir() + "/no_such_program.ngc"}) {
    const auto r = run_ivmotion("gcode '" + program + "' --machine '" + source_path("robots/seed_gough_machine.ivm") + "'");
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_NE(r.err.find(program + ": error: "), std::string::npos) << r.err;
  }
}

TEST(GcodeE2E, BadMachineFilesAndOutputsExit3) {
  const std::string program = source_path("trajectories/gcode/fiveaxis.ngc");
  const std::string machine = write_temp("bad_machine.ivm", "constants\n  machine_rapid_feed = 3000;\n  x = ;\n");
  auto r = run_ivmotion("gcode '" + program + "' --machine '" + machine + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find(machine + ":3:7: error: "), std::string::npos) << r.err;
  r = run_ivmotion("gcode '" + program + "' --machine '" + ivm::test::temp_dir() + "/no_such_machine.ivm'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("no_such_machine.ivm"), std::string::npos) << r.err;
  // A machine without the rapid feeds the reader needs.
  std::string text = ivm::test::read_file(source_path("robots/seed_gough_machine.ivm"));
  text.replace(text.find("machine_rapid_feed = 3000"), 25, "machine_slow_feed = 3000");
  const std::string common = "include \"seed_gough_common.ivm\"";
  text.replace(text.find(common), common.size(), "include \"" + source_path("robots/seed_gough_common.ivm") + "\"");
  r = run_ivmotion("gcode '" + program + "' --machine '" + write_temp("without_rapid_machine.ivm", text) + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("machine_rapid_feed"), std::string::npos) << r.err;
  // Outputs that cannot be written: found before the run.
  r = run_ivmotion("gcode '" + program + "' --machine '" + source_path("robots/seed_gough_machine.ivm") +
                   "' --json /nonexistent_dir/report.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("cannot write '/nonexistent_dir/report.json'"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  r = run_ivmotion("gcode '" + program + "' --machine '" + source_path("robots/seed_gough_machine.ivm") +
                   "' --plot '" + ivm::test::temp_dir() + "/x.pdf'");
  EXPECT_EQ(r.exit_code, 3);
}

// --json FILE (spooled during the run, written whole at its end) holds the
// report --json - prints, and the text still goes to stdout.
TEST(GcodeE2E, JsonFileIsTheReportOfJsonStdout) {
  const MachineModel m = ivm::test::seed_machine();
  const std::string pocket = source_path("trajectories/gcode/pocket.ngc");
  const std::string path = ivm::test::temp_dir() + "/pocket.json";
  const auto r = run_ivmotion("gcode '" + pocket + "' --machine '" + source_path(m.file) + "' --json '" + path + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("verdict: violated"), std::string::npos);
  json from_file = json::parse(ivm::test::read_file(path), nullptr, false);
  ASSERT_FALSE(from_file.is_discarded());
  json from_stdout = gcode_json(pocket, m);
  from_file["summary"].erase("seconds");
  from_stdout["summary"].erase("seconds");
  EXPECT_EQ(from_file, from_stdout);
}

TEST(GcodeE2E, OneThreadAndTwoThreadsGiveTheSameReport) {
  const MachineModel m = ivm::test::seed_machine();
  const std::string pocket = source_path("trajectories/gcode/pocket.ngc");
  json one = gcode_json(pocket, m, "--threads 1"), two = gcode_json(pocket, m, "--threads 2");
  one["summary"].erase("seconds");
  two["summary"].erase("seconds");
  EXPECT_EQ(one, two);
}

// Leg speeds (robots/linuxcnc_hexapod_machine.ivm: |d rho_i / dT| <= 2 in/s):
// a rotary move at 20 deg/min is far below, one at 20000 deg/min far above,
// as finite differences of the closed form say.
TEST(GcodeE2E, LegSpeedLimitsAgreeWithFiniteDifferences) {
  const MachineModel m = ivm::test::linuxcnc_machine();
  const std::string program =
      write_temp("speed.ngc", "G21 G90 G94\nG0 X0 Y0 Z0\nG1 A20 F20\nG1 A0 F20000\nG1 X10 Y10 F600\nM2\n");
  const json report = gcode_json(program, m);
  const std::vector<ivm::gcode::Piece> pieces = pieces_of(program, m);
  ASSERT_EQ(report["blocks"].size(), pieces.size());
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const ivm::gcode::Piece& p = pieces[k];
    double fastest = 0;
    const double h = 1e-4;
    for (int i = 0; i < kSamples; ++i) {
      const double s = (i + 0.5) / kSamples;
      const auto a = legs_at(m, p, s - h / 2), b = legs_at(m, p, s + h / 2);
      for (int leg = 0; leg < 6; ++leg) fastest = std::max(fastest, std::abs(b[leg] - a[leg]) / (h * p.duration));
    }
    bool speed_violated = false, speed_safe = true;
    for (const json& c : report["blocks"][k]["constraints"])
      if (c["name"].get<std::string>().rfind("leg_speed", 0) == 0) {
        speed_violated |= c["verdict"] == "violated";
        speed_safe &= c["verdict"] == "safe";
      }
    SCOPED_TRACE("line " + std::to_string(p.line) + " fastest leg " + std::to_string(fastest) + " in/s");
    if (fastest > 2.1) {
      EXPECT_TRUE(speed_violated);
    }
    if (speed_safe) {
      EXPECT_LT(fastest, 2.0);
    }
  }
  EXPECT_EQ(report["blocks"][1]["verdict"], "safe");      // line 3, slow
  EXPECT_EQ(report["blocks"][2]["verdict"], "violated");  // line 4, fast
}

// The machine's tool table (machine_tool_table_1 = 50 mm) and work offsets
// (machine_g55_z = 100 mm) reach the reader: Z150 is safe under G54 without
// a tool length, over the upper stroke (Z above 228 mm in the machine
// frame) with G43 H1 or under G55.
TEST(GcodeE2E, TheMachinesToolTableAndWorkOffsetsReachTheReader) {
  const MachineModel m = ivm::test::seed_machine();
  const std::string program = write_temp("offsets.ngc",
                                         "G21 G90\nG0 X0 Y0 Z150\nG43 H1\nG0 Z180.5\nG49\nG0 Z150\n"
                                         "G55 G0 Z150.5\nG54 G0 Z150\nG0 Z180.5\nM2\n");
  const json report = gcode_json(program, m);
  ASSERT_EQ(report["blocks"].size(), 6u);
  EXPECT_EQ(report["blocks"][0]["verdict"], "safe");
  EXPECT_EQ(report["blocks"][1]["verdict"], "violated");  // Z 230.5 in the machine frame
  EXPECT_EQ(report["blocks"][2]["verdict"], "violated");  // back down from there
  EXPECT_EQ(report["blocks"][3]["verdict"], "violated");  // Z 250.5
  EXPECT_EQ(report["blocks"][4]["verdict"], "violated");  // back down from there
  EXPECT_EQ(report["blocks"][5]["verdict"], "safe");      // Z 180.5 without the tool length
  check_against_dense(program, m, report);
}

// A constraint that touches its bound inside a block (gx (20 - gx) = 100 at
// X10) cannot be proven with a small box budget: unknown, exit 2, with the
// undecided share of the block; never safe, never violated.
TEST(GcodeE2E, AnUndecidedBlockIsUnknownWithItsShareOfTheBlock) {
  const std::string machine = write_temp("touch_machine.ivm", "include \"" + source_path("robots/seed_gough_machine.ivm") +
                                                                  "\";\nconstraints\n  touch: gx*(20 - gx) <= 100;\n");
  const std::string program = write_temp("touch.ngc", "G21 G90\nG0 X0 Y0 Z0\nG1 X20 F600\nG1 X5\nM2\n");
  const auto r = run_ivmotion("gcode '" + program + "' --machine '" + machine + "' --max-boxes 200");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.out.find("line 4 (G1 X5): touch undecided for "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("verdict: unknown (3 blocks: 2 safe, 0 violated, 1 unknown)"), std::string::npos) << r.out;
}

TEST(GcodeE2E, PlotDrawsTheToolPathByVerdict) {
  const std::string svg = ivm::test::temp_dir() + "/pocket.svg";
  const auto r = run_ivmotion("gcode '" + source_path("trajectories/gcode/pocket.ngc") + "' --machine '" +
                              source_path("robots/seed_gough_machine.ivm") + "' --plot '" + svg + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const std::string picture = ivm::test::read_file(svg);
  EXPECT_NE(picture.find("<svg"), std::string::npos);
  EXPECT_NE(picture.find("violated rapids (G0)"), std::string::npos);
  EXPECT_NE(picture.find("safe feeds (G1 G2 G3)"), std::string::npos);
  EXPECT_NE(picture.find("lines 138-140"), std::string::npos);
  EXPECT_NE(picture.find("XZ view"), std::string::npos);
}

}  // namespace
