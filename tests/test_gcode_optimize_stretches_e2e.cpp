// End to end: `ivmotion gcode --optimize` cuts the program into stretches
// that are optimised in parallel (cli/gcode_stretches.hpp, docs/gcode.md
// "Stretches"), each block on its shape's template bound to the block. The
// law is the same for any thread count; the blocks' laws join where the
// stretches meet; every block's part of the table is certified again by
// `ivmotion verify --law` on that block's own spec text (not the template
// the optimisation ran on); the emitted program is proven safe; and a join
// that cannot be made makes the two stretches one.
#include "gcode/block_spec.hpp"
#include "gcode/reader.hpp"
#include "support/gcode_timeline.hpp"
#include "support/test_support.hpp"

#include <fmt/core.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using ivm::test::read_file;
using ivm::test::run_ivmotion;
using ivm::test::source_path;
using ivm::test::temp_dir;
using ivm::test::write_temp;
using json = nlohmann::json;

namespace {

// On the seed machine, tilted by B 25 at Z 127 (as in
// test_gcode_optimize_e2e.cpp): with the spin 0 the legs overrun their stroke
// at the end of line 3 and the start of line 4. Inverse time, so that every
// block lasts a whole number of seconds and every row of the table falls on
// a double: a block's part of the table is then its own law exactly. With
// --dt 0.5 its 20 steps make three stretches: lines 2 and 3, 4 and 5, 6; the
// second stretch starts on the violated instant.
const char* kTilted93 =
    "G21 G90 G93\nG1 X40 Y0 Z127 A0 B25 C0 F20\nG1 Y40 F60 (along Y)\nG2 X0 Y40 I-20 J0 F30\n"
    "G1 X0 Y0 F30\nG1 X40 Y0 F30\nM30\n";

std::string in_quotes(const std::string& s) { return "'" + s + "'"; }

std::string machine() { return source_path("robots/seed_gough_machine.ivm"); }

ivm::gcode::Options seed_reader_options() {
  ivm::gcode::Options o;
  o.rapid_feed = 3000;
  o.rapid_rotary_feed = 1800;
  return o;
}

struct Row {
  double t = 0;
  std::string t_text, gspin;
};

// The table's T and gspin columns.
std::vector<Row> table_rows(const std::string& path) {
  std::istringstream csv(read_file(path));
  std::string line;
  std::getline(csv, line);
  std::vector<Row> rows;
  while (std::getline(csv, line)) {
    std::istringstream fields(line);
    Row r;
    std::getline(fields, r.t_text, ',');
    std::getline(fields, r.gspin, ',');
    r.t = std::strtod(r.t_text.c_str(), nullptr);
    rows.push_back(std::move(r));
  }
  return rows;
}

struct Optimized {
  int exit_code = -1;
  std::string out, table, emitted;
  json report;
};

Optimized optimize(const std::string& program, const std::string& name, const std::string& options) {
  Optimized o;
  const std::string dir = temp_dir();
  o.table = dir + "/" + name + "_law.csv";
  o.emitted = dir + "/" + name + "_out.ngc";
  const std::string json_path = dir + "/" + name + "_report.json";
  const auto r = run_ivmotion("gcode " + in_quotes(program) + " --machine " + in_quotes(machine()) +
                              " --optimize --table " + in_quotes(o.table) + " --emit " + in_quotes(o.emitted) +
                              " --json " + in_quotes(json_path) + " " + options);
  o.exit_code = r.exit_code;
  o.out = r.out + r.err;
  if (r.exit_code == 0) o.report = json::parse(read_file(json_path));
  return o;
}

// Each block's law starts where the previous one ends (the first at 0), as
// the decimal texts of the laws, and the table has that value at the block's
// start.
void expect_one_continuous_law(const Optimized& o) {
  const std::vector<Row> rows = table_rows(o.table);
  std::string end = "0";
  for (const json& b : o.report["blocks"]) {
    SCOPED_TRACE(b.dump());
    const std::string start = b["spin"][0];
    EXPECT_EQ(start, end);
    const double t0 = b["time"][0];
    bool found = false;
    for (const Row& r : rows)
      if (r.t == t0) {
        EXPECT_EQ(r.gspin, start);
        found = true;
      }
    EXPECT_TRUE(found) << "no row at the block's start";
    end = b["spin"][1];
  }
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.back().gspin, end);
}

}  // namespace

TEST(GcodeOptimizeStretchesE2E, TheLawIsTheSameForAnyThreadCount) {
  const std::string program = write_temp("stretches.ngc", kTilted93);
  const Optimized one = optimize(program, "stretches_t1", "--dt 0.5 --threads 1");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  EXPECT_EQ(one.report["stretches"], 3) << one.out;  // or the threads have nothing to share
  // Under the sanitizers (11 times slower) one other count: the Release
  // build compares all three.
  const std::vector<const char*> counts =
      ivm::test::kSanitized ? std::vector<const char*>{"2"} : std::vector<const char*>{"2", "3"};
  for (const char* threads : counts) {
    SCOPED_TRACE(threads);
    const Optimized more =
        optimize(program, std::string("stretches_t") + threads, std::string("--dt 0.5 --threads ") + threads);
    ASSERT_EQ(more.exit_code, 0) << more.out;
    EXPECT_EQ(read_file(more.table), read_file(one.table));
    EXPECT_EQ(read_file(more.emitted), read_file(one.emitted));
    EXPECT_EQ(more.report["stretches"], one.report["stretches"]);
    EXPECT_EQ(more.report["blocks"].size(), one.report["blocks"].size());
  }
}

TEST(GcodeOptimizeStretchesE2E, TheStretchesJoinIntoOneCertifiedLaw) {
  const std::string program = write_temp("joined.ngc", kTilted93);
  auto r = run_ivmotion("gcode " + in_quotes(program) + " --machine " + in_quotes(machine()));
  ASSERT_EQ(r.exit_code, 1) << r.out;  // the spin 0 overruns a leg
  const Optimized o = optimize(program, "joined", "--dt 0.5 --threads 2");
  ASSERT_EQ(o.exit_code, 0) << o.out;
  ASSERT_EQ(o.report["stretches"], 3) << o.out;
  expect_one_continuous_law(o);
  // Each block's rows of the table, on the block's own time, verified on
  // the block's spec text with gspin free: what the optimiser certified on
  // the bound template holds for the block as `ivmotion verify` reads it.
  const std::vector<ivm::gcode::Piece> pieces = ivm::gcode::read_file(program, seed_reader_options());
  const std::vector<Row> rows = table_rows(o.table);
  ASSERT_EQ(o.report["blocks"].size(), pieces.size());
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const json& b = o.report["blocks"][k];
    SCOPED_TRACE(b.dump());
    ASSERT_EQ(b["line"], pieces[k].line);
    const double t0 = b["time"][0], t1 = b["time"][1];
    std::string law = "T,gspin\n";
    std::size_t n = 0;
    for (const Row& row : rows)
      if (t0 <= row.t && row.t <= t1) {
        law += fmt::format("{},{}\n", row.t - t0, row.gspin);  // exact: the times are whole or halves
        ++n;
      }
    ASSERT_GE(n, 2u);
    const std::string name = fmt::format("joined_line{}", pieces[k].line);
    const std::string spec =
        write_temp(name + ".ivm", ivm::gcode::block_spec(pieces[k], machine(), ivm::gcode::Spin::free));
    r = run_ivmotion("verify " + in_quotes(spec) + " --law " + in_quotes(write_temp(name + ".csv", law)));
    EXPECT_EQ(r.exit_code, 0) << law << r.out << r.err;
  }
  // The program written back: the same path, proven safe.
  const ivm::test::timeline::Timeline in(ivm::gcode::read_file(program, seed_reader_options()));
  const ivm::test::timeline::Timeline emitted(ivm::gcode::read_file(o.emitted, seed_reader_options()));
  ivm::test::timeline::expect_same_path(in, emitted);
  r = run_ivmotion("gcode " + in_quotes(o.emitted) + " --machine " + in_quotes(machine()));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("verdict: safe"), std::string::npos) << r.out;
}

// With --max-rate 0.001 rad/s the law barely moves within a block, and a
// stretch's last block cannot reach where the next stretch's head starts
// with a free start (its own optimum, hundredths of a radian away): the
// joins are given up, one after the other, and the program is one stretch
// chained from 0, each block from where the last one ends. The program is
// safe with the spin 0; with --max-rate 0.01 its three stretches join.
TEST(GcodeOptimizeStretchesE2E, AJoinThatCannotBeMadeMakesTwoStretchesOne) {
  const std::string program = write_temp("unjoined.ngc",
                                         "G21 G90 G93\nG1 X0 Y0 Z120 A0 B25 C0 F15\nG1 X40 F30\nG1 Y40 F30\n"
                                         "G2 X0 Y40 I-20 J0 F30\nG1 X0 Y0 F15\nG1 Z100 B0 F30\nM30\n");
  // Under the sanitizers (11 times slower) the joined run and the one-thread
  // comparison are left to the Release build: the given-up joins are what
  // only this test reaches.
  if (!ivm::test::kSanitized) {
    const Optimized freer = optimize(program, "joined_rate", "--dt 0.5 --max-rate 0.01 --threads 2");
    ASSERT_EQ(freer.exit_code, 0) << freer.out;
    EXPECT_EQ(freer.report["stretches"], 3) << freer.out;  // 32 steps: the cut makes three
    expect_one_continuous_law(freer);
  }
  const Optimized o = optimize(program, "unjoined", "--dt 0.5 --max-rate 0.001 --threads 2");
  ASSERT_EQ(o.exit_code, 0) << o.out;
  EXPECT_EQ(o.report["stretches"], 1) << o.out;
  expect_one_continuous_law(o);
  for (const json& b : o.report["blocks"]) EXPECT_EQ(b["stretch"], 0);
  if (!ivm::test::kSanitized) {
    const Optimized serial = optimize(program, "unjoined_t1", "--dt 0.5 --max-rate 0.001 --threads 1");
    ASSERT_EQ(serial.exit_code, 0) << serial.out;
    EXPECT_EQ(read_file(serial.table), read_file(o.table));
  }
  const auto r = run_ivmotion("gcode " + in_quotes(o.emitted) + " --machine " + in_quotes(machine()));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}
