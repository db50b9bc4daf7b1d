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
