// The LinuxCNC front end (gcode/linuxcnc_frontend.hpp): its pieces against
// rs274 on every oracle program and on cutter-compensated ones (which only
// it reads), the same report as the built-in reader's on every program both
// read, and its errors: LinuxCNC's refusals at their line, a subroutine
// file's lines told apart from none, no LinuxCNC at all.
#include "gcode/linuxcnc_frontend.hpp"
#include "support/rs274_oracle.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace ivm::gcode;
using ivm::test::run_ivmotion;
using ivm::test::source_path;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::vector<Piece> read_linuxcnc(const std::string& program, const Options& o, const FrontendOptions& f = {}) {
  LinuxcncReader reader(program, o, f);
  std::vector<Piece> pieces;
  while (auto p = reader.next()) pieces.push_back(std::move(*p));
  return pieces;
}

// The test programs the oracle test reads (tests/data/gcode), without the
// subroutine files, and the cutter-compensated ones (tests/data/gcode/frontend).
std::vector<fs::path> programs(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".ngc") continue;
    std::ifstream in(e.path());
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find(" sub\n") != std::string::npos && text.find("o<" + e.path().stem().string() + "> sub") != std::string::npos)
      continue;  // a subroutine file
    out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Where LinuxCNC's module parts from LinuxCNC's machine (and from rs274 and
// the built-in reader): it forgets a tool length set by G10 L1 at the next
// tool change (its canon layer's SET_TOOL_TABLE_ENTRY does nothing, and M6
// reloads the table).
bool module_diverges(const fs::path& p) { return p.filename() == "home_tools.ngc"; }

bool calls_files(const fs::path& p) {
  std::ifstream in(p);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return text.find("o<bolt_circle> call") != std::string::npos;
}

}  // namespace

TEST(LinuxcncFrontend, PiecesMatchRs274OnEveryOracleProgramAndWithCutterCompensation) {
  REQUIRE_RS274();
  const fs::path data = fs::path(IVM_TEST_DATA) / "gcode";
  std::vector<fs::path> all = programs(data);
  const std::vector<fs::path> comp = programs(data / "frontend");
  ASSERT_GE(comp.size(), 3u);
  all.insert(all.end(), comp.begin(), comp.end());
  std::size_t compared = 0;
  for (const fs::path& prog : all) {
    SCOPED_TRACE(prog.filename().string());
    const ivm::test::OracleRun run = ivm::test::run_rs274(prog.string(), true);
    ASSERT_TRUE(run.ok) << "rs274 rejects a test program: " << run.error << "\n" << run.output;
    std::vector<Piece> pieces;
    try {
      pieces = read_linuxcnc(prog.string(), ivm::test::oracle_machine_options(true));
    } catch (const GcodeError& e) {
      FAIL() << e.format();
    }
    const std::vector<std::string> differences = ivm::test::oracle_differences(prog.filename().string(), pieces, run);
    if (module_diverges(prog)) {
      EXPECT_FALSE(differences.empty()) << "the module's G10 L1 divergence is gone: compare home_tools.ngc again";
      continue;
    }
    for (const std::string& d : differences) ADD_FAILURE() << d;
    ++compared;
  }
  EXPECT_GE(compared, 24u);
}

// Cutter compensation offsets the path by the tool's radius: comp_contour.ngc
// runs its rectangle counterclockwise with G41 (the tool left of the path),
// so the tool centre runs 1/4 in (tool 2's diameter 0.5 in) inside the
// programmed left edge X = 0, and outside corners get arcs.
TEST(LinuxcncFrontend, CutterCompensationOffsetsThePathByTheToolRadius) {
  const std::string prog = (fs::path(IVM_TEST_DATA) / "gcode" / "frontend" / "comp_contour.ngc").string();
  ivm::gcode::Options o = ivm::test::oracle_machine_options(false);
  const std::vector<Piece> pieces = read_linuxcnc(prog, o);
  bool seen = false;
  for (const Piece& p : pieces)
    if (p.line == 22 && p.kind == Kind::feed_line) {  // G1 Y0 down the left edge, the tool on its left: X = +r
      EXPECT_NEAR(p.end.x, 0.25 * 25.4, 1e-9);
      EXPECT_NEAR(p.end.y, 0, 1e-9);
      seen = true;
    }
  EXPECT_TRUE(seen);
  EXPECT_GT(std::count_if(pieces.begin(), pieces.end(), [](const Piece& p) { return p.kind == Kind::arc; }), 6);
}

// The same report, block by block, from both front ends on every program
// both read: lines, sources, kinds, verdicts of every constraint, times.
TEST(LinuxcncFrontend, TheReportIsTheBuiltInReadersOnEveryProgramBothRead) {
  std::vector<std::string> files = {source_path("trajectories/gcode/pocket.ngc"),
                                    source_path("trajectories/gcode/fiveaxis.ngc")};
  for (const fs::path& p : programs(fs::path(IVM_TEST_DATA) / "gcode")) files.push_back(p.string());
  const std::string machine = source_path("robots/seed_gough_machine.ivm");
  // The tools the programs use (lengths a few mm: the seed machine's reach).
  const std::string tools = ivm::test::write_temp(
      "frontend_tools.tbl", "T1 P1 Z5 D6\nT2 P2 Z-2 D8\nT3 P3 Z1 D3\nT4 P4 Z2.5 D10\nT5 P5 Z4 D12\n");
  std::size_t compared = 0, blocks = 0;
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    if (module_diverges(file)) continue;
    const std::string args =
        "gcode '" + file + "' --machine '" + machine + "' --json - --threads 1 --tool-table '" + tools + "'";
    const auto builtin = run_ivmotion(args);
    ASSERT_NE(builtin.exit_code, 3) << builtin.err;
    const auto linuxcnc = run_ivmotion(args + " --interpreter linuxcnc");
    ASSERT_EQ(linuxcnc.exit_code, builtin.exit_code) << linuxcnc.err;
    const json a = json::parse(builtin.out), b = json::parse(linuxcnc.out);
    ASSERT_EQ(a["blocks"].size(), b["blocks"].size());
    const bool files_called = calls_files(file);
    for (std::size_t i = 0; i < a["blocks"].size(); ++i) {
      const json &x = a["blocks"][i], &y = b["blocks"][i];
      SCOPED_TRACE("block " + std::to_string(i) + " line " + x["line"].dump());
      EXPECT_EQ(x["kind"], y["kind"]);
      EXPECT_EQ(x["verdict"], y["verdict"]);
      if (!files_called) {
        EXPECT_EQ(x["line"], y["line"]);
        EXPECT_EQ(x["source"], y["source"]);
        EXPECT_EQ(x["n"], y["n"]);
      } else {
        // LinuxCNC tells a line of the file it runs, not which file.
        EXPECT_EQ(y.value("file", ""), "?");
      }
      for (int k : {0, 1})
        EXPECT_NEAR(x["time"][k].get<double>(), y["time"][k].get<double>(), 1e-9 * (1 + x["time"][k].get<double>()));
      ASSERT_EQ(x["constraints"].size(), y["constraints"].size());
      for (std::size_t c = 0; c < x["constraints"].size(); ++c)
        EXPECT_EQ(x["constraints"][c]["verdict"], y["constraints"][c]["verdict"]) << x["constraints"][c]["name"];
      ++blocks;
    }
    EXPECT_EQ(a["summary"]["verdict"], b["summary"]["verdict"]);
    ++compared;
  }
  EXPECT_GE(compared, 20u);
  EXPECT_GE(blocks, 1500u);
}

TEST(LinuxcncFrontend, LinuxcncsRefusalIsExit3AtItsLineAndNoLinuxcncSaysWhatToInstall) {
  const std::string machine = "--machine '" + source_path("robots/seed_gough_machine.ivm") + "'";
  const std::string bad = ivm::test::write_temp("lcnc_bad.ngc", "G21 G90 G94\nG0 X1 Y1 Z5\nG1 X2\nM2\n");
  const auto r = run_ivmotion("gcode '" + bad + "' " + machine + " --interpreter linuxcnc");
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("lcnc_bad.ngc:3:1: error: LinuxCNC: "), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("verdict"), std::string::npos);

  const std::string good = ivm::test::write_temp("lcnc_good.ngc", "G21 G90\nG0 X1 Y1 Z5\nM2\n");
  const auto missing = run_ivmotion("gcode '" + good + "' " + machine + " --interpreter linuxcnc", "IVM_PYTHON=/nonexistent/python3");
  EXPECT_EQ(missing.exit_code, 3);
  EXPECT_NE(missing.err.find("install the package linuxcnc-uspace"), std::string::npos) << missing.err;

  // --ini belongs to the LinuxCNC front end, and a missing ini is bad input.
  EXPECT_EQ(run_ivmotion("gcode '" + good + "' " + machine + " --ini /nonexistent.ini").exit_code, 3);
  EXPECT_EQ(run_ivmotion("gcode '" + good + "' " + machine + " --interpreter linuxcnc --ini /nonexistent.ini").exit_code, 3);
}

// A user's ini: its SUBROUTINE_PATH finds a subroutine file, as LinuxCNC does.
TEST(LinuxcncFrontend, TheUsersIniGivesTheSubroutinePath) {
  const std::string dir = ivm::test::temp_dir() + "/lcnc_subs";
  fs::create_directories(dir);
  std::ofstream(dir + "/lift.ngc") << "o<lift> sub\nG0 Z#1\no<lift> endsub\nM2\n";
  const std::string ini = ivm::test::write_temp("machine.ini", "[RS274NGC]\nSUBROUTINE_PATH = " + dir + "\n");
  const std::string prog = ivm::test::write_temp("lcnc_calls.ngc", "G21 G90\nG0 X1 Y1 Z5\no<lift> call [20]\nM2\n");
  const std::string machine = "--machine '" + source_path("robots/seed_gough_machine.ivm") + "'";
  const auto none = run_ivmotion("gcode '" + prog + "' " + machine + " --interpreter linuxcnc");
  EXPECT_EQ(none.exit_code, 3) << none.out;
  const auto r = run_ivmotion("gcode '" + prog + "' " + machine + " --interpreter linuxcnc --json - --ini '" + ini + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["blocks"].size(), 2u);
  EXPECT_EQ(j["blocks"][1]["file"], "?");  // the line of lift.ngc, LinuxCNC does not say which file
  EXPECT_EQ(j["blocks"][1]["line"], 2);
}

// LinuxCNC's own sample programs, cutter compensation among them: every one
// the front end reads matches rs274, motion by motion.
TEST(LinuxcncFrontend, LinuxcncsSamplesMatchRs274) {
  REQUIRE_RS274();
  const fs::path samples = "/usr/share/linuxcnc/ncfiles";
  ASSERT_TRUE(fs::is_directory(samples)) << samples << " is missing: run scripts/test.sh (linuxcnc-uspace)";
  std::size_t read = 0, refused = 0;
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(samples))
    if (e.is_regular_file() && e.path().extension() == ".ngc") names.push_back(e.path().string());
  std::sort(names.begin(), names.end());
  // Under the sanitizers a quarter of them (the same code reads each; the
  // Release run reads them all).
  const std::size_t every = ivm::test::kSanitized ? 4 : 1;
  for (std::size_t k = 0; k < names.size(); k += every) {
    const std::string& sample = names[k];
    SCOPED_TRACE(sample);
    std::vector<Piece> pieces;
    try {
      pieces = read_linuxcnc(sample, ivm::test::oracle_machine_options(false));
    } catch (const GcodeError& e) {
      ++refused;
      continue;
    }
    const ivm::test::OracleRun run = ivm::test::run_rs274(sample, false);
    if (!run.ok) continue;
    for (const std::string& d : ivm::test::oracle_differences(sample, pieces, run)) ADD_FAILURE() << d;
    ++read;
  }
  std::printf("[linuxcnc front end] %zu samples read and compared, %zu refused\n", read, refused);
  EXPECT_GE(read, static_cast<std::size_t>(ivm::test::sampled(100)));  // the others are subroutine files, HAL pins, probing, G33 / G76, splines
}
