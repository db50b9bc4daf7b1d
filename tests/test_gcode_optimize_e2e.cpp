// End to end: `ivmotion gcode --optimize` on the seed machine. A program
// tilted by B 25 whose legs overrun their stroke with the spin 0 gets a law of
// the spin (--table) and is written back with it (--emit, docs/gcode.md,
// "The spin law back into the program"): the same path, proven safe by plain
// `ivmotion gcode`; one step back where a block cannot start where the last
// ended; never infeasible for a step where each spin fails somewhere; and
// nothing written when undecided or on bad input.
//
// Split from test_gcode_emit.cpp, which tests the emitter itself
// (gcode/emit.hpp); both check paths with tests/support/gcode_timeline.hpp.
#include "gcode/reader.hpp"
#include "support/gcode_timeline.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using namespace ivm::gcode;
using ivm::test::timeline::expect_same_path;
using ivm::test::timeline::Timeline;

namespace {

// On the seed machine, tilted by B 25 at Z 127: with the spin 0 the legs
// overrun their upper stroke along Y40 and the arc; a law of the spin keeps
// them in (docs/gcode.md, "The spin law back into the program").
const char* kTilted = "G21 G90 G94\nG0 X40 Y0 Z127 A0 B25 C0\nG1 Y40 F3000 (along Y)\nG2 X0 Y40 I-20 J0\nM30\n";

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// The seed machine's rapid feeds (robots/seed_gough_machine.ivm).
ivm::gcode::Options seed_reader_options() {
  ivm::gcode::Options o;
  o.rapid_feed = 3000;
  o.rapid_rotary_feed = 1800;
  return o;
}

}  // namespace

TEST(GcodeOptimizeE2E, TheLawMakesAViolatedProgramSafe) {
  const std::string program = ivm::test::write_temp("tilted.ngc", kTilted);
  const std::string machine = ivm::test::source_path("robots/seed_gough_machine.ivm");
  const std::string dir = ivm::test::temp_dir();
  auto r = ivm::test::run_ivmotion("gcode " + quoted(program) + " --machine " + quoted(machine));
  ASSERT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("line 3 (G1 Y40 F3000 (along Y)): leg"), std::string::npos) << r.out;

  const std::string table = dir + "/tilted_law.csv", out = dir + "/tilted_out.ngc";
  r = ivm::test::run_ivmotion("gcode " + quoted(program) + " --machine " + quoted(machine) +
                              " --optimize --table " + quoted(table) + " --emit " + quoted(out) +
                              " --dt 0.5 --threads 2 --json " + quoted(dir + "/tilted.json"));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("every block's law certified"), std::string::npos) << r.out;
  // The table: the law over the whole program time, rows increasing.
  std::istringstream csv(ivm::test::read_file(table));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("T,gspin,objective_bound,best_lower_bound", 0), 0u) << line;
  std::vector<double> t;
  std::string first_row;
  while (std::getline(csv, line)) {
    if (first_row.empty()) first_row = line;
    t.push_back(std::strtod(line.c_str(), nullptr));
  }
  // The law starts where the machine is: the program's orientation, spin 0.
  EXPECT_EQ(first_row.rfind("0,0,", 0), 0u) << first_row;
  const Timeline in(read_file(program, seed_reader_options()));
  ASSERT_GE(t.size(), 6u);
  EXPECT_EQ(t.front(), 0);
  EXPECT_NEAR(t.back(), in.total, 1e-9 * in.total);
  for (std::size_t k = 1; k < t.size(); ++k) EXPECT_GT(t[k], t[k - 1]);
  // The emitted program: the same path, and proven safe by plain gcode.
  const Timeline emitted(read_file(out, seed_reader_options()));
  expect_same_path(in, emitted);
  EXPECT_NE(ivm::test::read_file(out).find("(along Y)"), std::string::npos);
  r = ivm::test::run_ivmotion("gcode " + quoted(out) + " --machine " + quoted(machine));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("verdict: safe"), std::string::npos) << r.out;
}

// A block whose law cannot start where the last one ended: one step back
// (its law with a free start, then the previous block's law again with its
// end pinned there) finds the law through both blocks. At Z 128 B 25 with
// --dt 0.5 the rapid's own optimum ended where the feed along Y could not
// start when each block was compiled from its spec text (chained greedily
// the run was undecided at line 3); on the templates, whose numbers are the
// block's exact doubles, the rapid's law now ends where the feed starts. At
// Z 130 B 24 with --dt 1 (6 steps: one stretch) the feed needs the step back.
TEST(GcodeOptimizeE2E, OneStepBackWhenABlockCannotStartWhereTheLastEnded) {
  const std::string machine = ivm::test::source_path("robots/seed_gough_machine.ivm");
  const std::string dir = ivm::test::temp_dir();
  const std::vector<std::pair<std::string, std::string>> cases = {{"Z128 A0 B25", "0.5"}, {"Z130 A0 B24", "1"}};
  for (const auto& [pose, dt] : cases) {
    SCOPED_TRACE(pose);
    std::string text = kTilted;
    text.replace(text.find("Z127 A0 B25"), 11, pose);
    const std::string name = "higher" + pose.substr(1, 3);
    const std::string program = ivm::test::write_temp(name + ".ngc", text);
    const std::string table = dir + "/" + name + "_law.csv", out = dir + "/" + name + "_out.ngc";
    auto r = ivm::test::run_ivmotion("gcode " + quoted(program) + " --machine " + quoted(machine));
    EXPECT_EQ(r.exit_code, 1) << r.out << r.err;  // the spin 0 overruns a leg
    r = ivm::test::run_ivmotion("gcode " + quoted(program) + " --machine " + quoted(machine) + " --optimize --dt " + dt +
                                " --table " + quoted(table) + " --emit " + quoted(out));
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    // The table is one law: the spin continuous across the blocks, rows increasing.
    std::istringstream csv(ivm::test::read_file(table));
    std::string line;
    std::getline(csv, line);
    std::vector<double> t;
    while (std::getline(csv, line)) t.push_back(std::strtod(line.c_str(), nullptr));
    for (std::size_t k = 1; k < t.size(); ++k) EXPECT_GT(t[k], t[k - 1]);
    const Timeline in(read_file(program, seed_reader_options()));
    const Timeline emitted(read_file(out, seed_reader_options()));
    expect_same_path(in, emitted);
    r = ivm::test::run_ivmotion("gcode " + quoted(out) + " --machine " + quoted(machine));
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  }
}

// A step of 2 s in which every spin is excluded at some instant, each at
// another one: not an instant without any spin (with 0.5 s steps a law is
// certified). It was reported infeasible (exit 1); the step is halved now,
// and what the planner cannot join is undecided (exit 2), never infeasible.
TEST(GcodeOptimizeE2E, ALongStepWhereEachSpinFailsSomewhereIsNotInfeasible) {
  const std::string machine = ivm::test::source_path("robots/seed_gough_machine.ivm");
  const std::string dir = ivm::test::temp_dir();
  const std::string program = ivm::test::write_temp(
      "turning.ngc", "G21 G90 G94\nG0 X30 Y0 Z120 A10 B20 C30\nG1 Y30 A-15 B10 C-40 F1500\nM30\n");
  const std::string outputs = " --table " + quoted(dir + "/turning.csv") + " --emit " + quoted(dir + "/turning_out.ngc");
  auto r = ivm::test::run_ivmotion("gcode " + quoted(program) + " --machine " + quoted(machine) +
                                   " --optimize --dt 2" + outputs);
  EXPECT_NE(r.exit_code, 1) << r.out << r.err;
  EXPECT_EQ(r.out.find("infeasible"), std::string::npos) << r.out;
  r = ivm::test::run_ivmotion("gcode " + quoted(program) + " --machine " + quoted(machine) + " --optimize --dt 0.5" +
                              outputs);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  r = ivm::test::run_ivmotion("gcode " + quoted(dir + "/turning_out.ngc") + " --machine " + quoted(machine));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}

TEST(GcodeOptimizeE2E, UndecidedAndBadInputWriteNothing) {
  const std::string machine = ivm::test::source_path("robots/seed_gough_machine.ivm");
  const std::string dir = ivm::test::temp_dir();
  const std::string table = dir + "/none_law.csv", out = dir + "/none_out.ngc";
  const std::string outputs = " --table " + quoted(table) + " --emit " + quoted(out);
  // Higher still: no spin keeps the legs in along the rapid (undecided at line 2).
  std::string text = kTilted;
  text.replace(text.find("Z127"), 4, "Z133");
  auto r = ivm::test::run_ivmotion("gcode " + quoted(ivm::test::write_temp("higher.ngc", text)) + " --machine " +
                                   quoted(machine) + " --optimize --dt 0.5" + outputs);
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.out.find("line 2 (G0 X40 Y0 Z133 A0 B25 C0): undecided"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(table));
  EXPECT_FALSE(std::filesystem::exists(out));
  // Bad G-code: its line, exit 3.
  r = ivm::test::run_ivmotion("gcode " + quoted(ivm::test::write_temp("bad.ngc", "G21\nG1 X1 E5 F100\n")) +
                              " --machine " + quoted(machine) + " --optimize" + outputs);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("bad.ngc:2:7: error:"), std::string::npos) << r.err;
  // A --dt that makes too many steps is refused before the run (it would
  // exhaust the memory), and nothing is written.
  r = ivm::test::run_ivmotion("gcode " + quoted(ivm::test::write_temp("ok.ngc", kTilted)) + " --machine " +
                              quoted(machine) + " --optimize --dt 1e-9" + outputs);
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_EQ(r.err.rfind("ivmotion: error: --dt 1e-09 makes", 0), 0u) << r.err;
  // Two outputs onto one file, or the program written onto itself.
  const std::string ok = ivm::test::write_temp("ok.ngc", kTilted);
  for (const std::string& o : {" --table " + quoted(table) + " --emit " + quoted(table),
                               outputs + " --json " + quoted(out), " --table " + quoted(table) + " --emit " + quoted(ok)}) {
    r = ivm::test::run_ivmotion("gcode " + quoted(ok) + " --machine " + quoted(machine) + " --optimize" + o);
    EXPECT_EQ(r.exit_code, 3) << o << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find("ivmotion: error: --"), std::string::npos) << r.err;
    EXPECT_EQ(ivm::test::read_file(ok), kTilted);
  }
  // The options of --optimize without it, and an output onto a file the
  // machine includes.
  for (const std::string& o : {std::string(" --table ") + quoted(table), std::string(" --dt 1"), std::string(" --max-rate 1")}) {
    r = ivm::test::run_ivmotion("gcode " + quoted(ok) + " --machine " + quoted(machine) + o);
    EXPECT_EQ(r.exit_code, 3) << o << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find("--optimize"), std::string::npos) << r.err;
  }
  const std::string common = ivm::test::source_path("robots/seed_gough_common.ivm");
  const std::string common_text = ivm::test::read_file(common);
  for (const std::string& o : {" --json " + quoted(common), " --optimize --table " + quoted(common) + " --emit " + quoted(out)}) {
    r = ivm::test::run_ivmotion("gcode " + quoted(ok) + " --machine " + quoted(machine) + o);
    EXPECT_EQ(r.exit_code, 3) << o << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find("a file that the machine file includes"), std::string::npos) << r.err;
    ASSERT_EQ(ivm::test::read_file(common), common_text) << "the machine's include was overwritten";
  }
  // A program in which nothing lasts any time: both outputs, the spin 0 and
  // the program unchanged.
  const std::string still = ivm::test::write_temp("still.ngc", "G21\nM30\n");
  r = ivm::test::run_ivmotion("gcode " + quoted(still) + " --machine " + quoted(machine) + " --optimize" + outputs);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(ivm::test::read_file(table), "T,gspin,objective_bound,best_lower_bound,admissible\n0,0,,,\n");
  EXPECT_EQ(ivm::test::read_file(out), "G21\nM30\n");
  std::filesystem::remove(table);
  std::filesystem::remove(out);
  // --optimize without --emit.
  r = ivm::test::run_ivmotion("gcode " + quoted(ivm::test::write_temp("ok.ngc", kTilted)) + " --machine " +
                              quoted(machine) + " --optimize --table " + quoted(table));
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("--emit"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(table));
  EXPECT_FALSE(std::filesystem::exists(out));
}
