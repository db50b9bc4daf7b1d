// End-to-end tests of `ivmotion gcode` on whole programs, as a shop runs
// them: a LinuxCNC tool table (--tool-table, in mm or inches), a parameter
// file (--var-file: the G28 position), subroutine files (--subroutine-path),
// and how a motion of a subroutine is reported (its file and line, the
// calling line, its --emit-spec file). The seed machine overruns its legs
// above machine Z of about 215 mm (tool length 100 mm + 115): the tests
// place moves on either side of that.
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

using ivm::test::run_ivmotion;
using ivm::test::source_path;
using ivm::test::temp_dir;
using ivm::test::write_temp;
using nlohmann::json;

namespace {

std::string machine() { return "--machine '" + source_path("robots/seed_gough_machine.ivm") + "'"; }

ivm::test::RunResult gcode(const std::string& program, const std::string& extra = "") {
  return run_ivmotion("gcode '" + program + "' " + machine() + " " + extra);
}

json gcode_json(const std::string& program, const std::string& extra = "") {
  const auto r = gcode(program, "--json - " + extra);
  EXPECT_TRUE(r.exit_code >= 0 && r.exit_code <= 2) << r.out << r.err;
  json j = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out << r.err;
  return j;
}

// A tool change, G43 with that tool, a move to Z10 then Z40 (program
// frame): with a 200 mm tool the second move ends at machine Z 240.
const char* kToolProgram = "G21 G90 G94\nT2 M6\nG43 H2\nG0 X0 Y0 Z10\nG0 Z40\nM2\n";

}  // namespace

TEST(GcodeProgramsE2E, AToolTableGivesTheLengthOfG43AndATableWithoutTheToolIsRefusedAtItsLine) {
  const std::string program = write_temp("tool.ngc", kToolProgram);
  // The machine file's table has tool 1 only: T2 is refused where rs274
  // refuses it, at the tool change.
  const auto none = gcode(program);
  EXPECT_EQ(none.exit_code, 3);
  EXPECT_NE(none.err.find("tool.ngc:2:1: error:"), std::string::npos) << none.err;

  const std::string mm = write_temp("long.tbl", "T2 P2 Z200 D6 ;a long tool\nT3 P3 Z0.5\n");
  const json long_tool = gcode_json(program, "--tool-table '" + mm + "'");
  ASSERT_EQ(long_tool["blocks"].size(), 2u);
  EXPECT_EQ(long_tool["blocks"][0]["verdict"], "safe");
  EXPECT_EQ(long_tool["blocks"][1]["verdict"], "violated");
  EXPECT_EQ(long_tool["blocks"][1]["line"], 5);

  // The same length in inches.
  const std::string in = write_temp("long_in.tbl", "T2 P2 Z7.874015748031496 D0.25\n");
  const json inches = gcode_json(program, "--tool-table '" + in + "' --tool-table-units in");
  EXPECT_EQ(inches["blocks"][1]["verdict"], "violated");
  // Read as mm, 7.87 is a short tool: safe.
  const json as_mm = gcode_json(program, "--tool-table '" + in + "'");
  EXPECT_EQ(as_mm["summary"]["verdict"], "safe");

  const std::string short_tool = write_temp("short.tbl", "T2 P2 Z0\n");
  EXPECT_EQ(gcode_json(program, "--tool-table '" + short_tool + "'")["summary"]["verdict"], "safe");
}

TEST(GcodeProgramsE2E, ABadToolTableOrParameterFileIsExit3WithItsLineAndWritesNothing) {
  const std::string program = write_temp("tool_bad.ngc", kToolProgram);
  const std::string out = temp_dir() + "/bad_files.json";
  std::filesystem::remove(out);
  struct Case {
    const char* option;
    const char* name;
    const char* text;
    const char* said;
  };
  const Case cases[] = {
      {"--tool-table", "bad1.tbl", "T2 P2 Z200\nT3 P3 Q\n", "bad1.tbl:2:7: error:"},
      {"--tool-table", "bad2.tbl", "P2 Z200\n", "bad2.tbl:1:1: error:"},
      {"--tool-table", "bad3.tbl", "T2 Z1\nT2 Z2\n", "bad3.tbl:2:1: error:"},
      {"--var-file", "bad1.var", "5161 0\n5162 x\n", "bad1.var:2:6: error:"},
      {"--var-file", "bad2.var", "99999 1\n", "bad2.var:1:1: error:"},
  };
  for (const Case& c : cases) {
    const std::string file = write_temp(c.name, c.text);
    const auto r = gcode(program, std::string(c.option) + " '" + file + "' --json '" + out + "'");
    EXPECT_EQ(r.exit_code, 3) << c.name << r.out << r.err;
    EXPECT_NE(r.err.find(c.said), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.name;
  }
  const auto missing = gcode(program, "--tool-table '" + temp_dir() + "/no_such.tbl'");
  EXPECT_EQ(missing.exit_code, 3);
  EXPECT_NE(missing.err.find("no_such.tbl"), std::string::npos) << missing.err;
}

TEST(GcodeProgramsE2E, AParameterFileGivesTheG28Position) {
  const std::string program = write_temp("home.ngc", "G21 G90 G94\nG0 X0 Y0 Z10\nG28\nM2\n");
  // Without a parameter file G28 returns to the machine's machine_g28_*
  // (none in the seed machine: its origin, Z 0).
  EXPECT_EQ(gcode_json(program)["summary"]["verdict"], "safe");
  const std::string park = write_temp("park.var", "5161 0.0\n5162 0.0\n5163 240.0\n5164 0\n5165 0\n5166 0\n");
  const json parked = gcode_json(program, "--var-file '" + park + "'");
  ASSERT_EQ(parked["blocks"].size(), 3u);
  // G28 makes two moves, both reported under its line.
  EXPECT_EQ(parked["blocks"][1]["line"], 3);
  EXPECT_EQ(parked["blocks"][2]["line"], 3);
  EXPECT_EQ(parked["blocks"][2]["index_in_line"], 2);
  EXPECT_EQ(parked["blocks"][2]["verdict"], "violated");
  // In inches: 9.448818897637795 in is 240 mm.
  const std::string park_in = write_temp("park_in.var", "5163 9.448818897637795\n");
  EXPECT_EQ(gcode_json(program, "--var-file '" + park_in + "' --var-file-units in")["summary"]["verdict"], "violated");
}

TEST(GcodeProgramsE2E, AMotionOfASubroutineIsReportedUnderItsFileAndLineWithTheCallingLine) {
  const std::string dir = temp_dir() + "/subroutines";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/retract.ngc") << "o<retract> sub\nG0    Z#1   (to Z #1)\no<retract> endsub\nM2\n";
  const std::string program = write_temp(
      "callsub.ngc", "G21 G90 G94\nG0 X0 Y0 Z10\no<retract> call [240]\no<retract> call [20]\nM2\n");

  // Not on the search path (and not beside the program): refused at the call.
  const auto lost = gcode(program);
  EXPECT_EQ(lost.exit_code, 3);
  EXPECT_NE(lost.err.find("callsub.ngc:3:1: error: subroutine o<retract> not found"), std::string::npos) << lost.err;
  const auto not_dir = gcode(program, "--subroutine-path '" + program + "'");
  EXPECT_EQ(not_dir.exit_code, 3);

  const auto text = gcode(program, "--subroutine-path '" + dir + "'");
  EXPECT_EQ(text.exit_code, 1) << text.err;
  // Runs of blanks are one outside comments, kept inside them.
  EXPECT_NE(text.out.find("retract.ngc:2 (G0 Z#1 (to Z #1)) called from line 3: leg1, "), std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("retract.ngc:2 (G0 Z#1 (to Z #1)) called from line 4: leg1, "), std::string::npos)
      << text.out;

  const std::string emitted = temp_dir() + "/sub_specs";
  std::filesystem::remove_all(emitted);
  const json report = gcode_json(program, "--subroutine-path '" + dir + "' --emit-spec '" + emitted + "'");
  ASSERT_EQ(report["blocks"].size(), 3u);
  const json& main_move = report["blocks"][0];
  EXPECT_FALSE(main_move.contains("file"));
  EXPECT_FALSE(main_move.contains("called_from"));
  for (int k : {1, 2}) {
    const json& b = report["blocks"][k];
    EXPECT_EQ(b["line"], 2);
    EXPECT_EQ(std::filesystem::path(b["file"].get<std::string>()).filename(), "retract.ngc");
    ASSERT_EQ(b["called_from"].size(), 1u);
    EXPECT_TRUE(b["called_from"][0]["file"].is_null());
    EXPECT_EQ(b["called_from"][0]["line"], 2 + k);
    EXPECT_EQ(b["verdict"], "violated");
  }
  // One spec per block: the subroutine's named after its file, the second
  // run of its line numbered.
  EXPECT_EQ(report["blocks"][0]["spec"], emitted + "/line_00002.ivm");
  EXPECT_EQ(report["blocks"][1]["spec"], emitted + "/retract_line_00002.ivm");
  EXPECT_EQ(report["blocks"][2]["spec"], emitted + "/retract_line_00002_2.ivm");
  for (const json& b : report["blocks"]) {
    const std::string spec = b["spec"];
    EXPECT_TRUE(std::filesystem::exists(spec)) << spec;
    const auto rerun = run_ivmotion("verify '" + spec + "'");
    EXPECT_EQ(rerun.exit_code, b["verdict"] == "safe" ? 0 : 1) << spec << rerun.out << rerun.err;
  }
}

// --optimize --emit writes the program back line for line: a program with
// O-words is refused before the optimisation, at its line, nothing written.
TEST(GcodeProgramsE2E, OptimizeRefusesAProgramItCannotWriteBackBeforeItRuns) {
  const std::string program =
      write_temp("loop.ngc", "G21 G90 G94\nG0 X0 Y0 Z10\no100 repeat [2]\nG1 X5 F300\nG1 X0\no100 endrepeat\nM2\n");
  const std::string table = temp_dir() + "/loop.csv", emitted = temp_dir() + "/loop_out.ngc";
  std::filesystem::remove(table);
  std::filesystem::remove(emitted);
  const auto r = gcode(program, "--optimize --table '" + table + "' --emit '" + emitted + "'");
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("loop.ngc:3:1: error:"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(table));
  EXPECT_FALSE(std::filesystem::exists(emitted));
}
