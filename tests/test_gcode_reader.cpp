// The G-code reader (gcode/reader.hpp) against LinuxCNC's own interpreter:
// every program of tests/data/gcode and every sample program LinuxCNC ships
// is run through `rs274 -g`, and its canonical motions are compared block by
// block with the reader's pieces (docs/gcode.md#the-oracle-test). Then the
// arc tolerances at their thresholds (the verdicts again checked against
// rs274), durations, errors and the evaluation helper.
#include "gcode/reader.hpp"
#include "support/rs274_oracle.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <streambuf>
#include <string>
#include <vector>

using namespace ivm::gcode;
namespace fs = std::filesystem;

namespace {

constexpr double kMmPerInch = 25.4;
constexpr double kPrinted = ivm::test::kRs274Printed;
const char* kSamples = "/usr/share/linuxcnc/ncfiles";

// ---- the oracle (tests/support/rs274_oracle.hpp) ----------------------------------------

using ivm::test::find_rs274;
using ivm::test::OracleRun;
using ivm::test::run_rs274;
using ivm::test::TempDir;

Options machine_options(bool with_offsets) { return ivm::test::oracle_machine_options(with_offsets); }

void compare_with_oracle(const std::string& name, const std::vector<Piece>& pieces, const OracleRun& run) {
  for (const std::string& d : ivm::test::oracle_differences(name, pieces, run)) ADD_FAILURE() << d;
}

std::vector<Piece> read_text(const std::string& text, const Options& o = machine_options(false),
                             const std::string& name = "prog.ngc") {
  std::istringstream in(text);
  return read_all(in, name, o);
}

// The error the reader gives for a program, formatted, or "" if it reads.
std::string reader_error(const std::string& text, const Options& o = machine_options(false)) {
  try {
    read_text(text, o);
  } catch (const GcodeError& e) {
    return e.format();
  }
  return "";
}

// ---- 1. the test programs --------------------------------------------------------------

TEST(GcodeOracle, TestProgramsMatchRs274) {
  REQUIRE_RS274();
  const fs::path dir = fs::path(IVM_TEST_DATA) / "gcode";
  // A subroutine file NAME.ngc, whose first statement (comments, blanks and
  // '%' lines aside) is `o<NAME> sub`, is no program: the programs beside it
  // call it by name, and both rs274 (run in the program's folder) and the
  // reader (the program's own directory first) find it there.
  const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; };
  const auto is_subroutine_file = [&](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::string line;
    while (std::getline(in, line)) {
      std::string s;  // the statement: comments and blanks out, lower case
      int depth = 0;
      for (const char c : line) {
        if (depth == 0 && c == ';') break;
        if (c == '(') ++depth;
        else if (c == ')' && depth > 0) --depth;
        else if (depth == 0 && c != ' ' && c != '\t' && c != '\r') s += lower(c);
      }
      if (s.empty() || s == "%") continue;
      std::string stem = p.stem().string();
      for (char& c : stem) c = lower(c);
      return s == "o<" + stem + ">sub";
    }
    return false;
  };
  std::vector<fs::path> programs;
  std::size_t subroutine_files = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".ngc") {
      if (is_subroutine_file(e.path())) ++subroutine_files;
      else programs.push_back(e.path());
    }
  std::sort(programs.begin(), programs.end());
  ASSERT_GE(programs.size(), 20u);
  ASSERT_GE(subroutine_files, 3u);  // bolt_circle, peck_or_drill, clearance (flange.ngc calls them)
  for (const fs::path& prog : programs) {
    SCOPED_TRACE(prog.filename().string());
    const OracleRun run = run_rs274(prog.string(), true);
    ASSERT_TRUE(run.ok) << "rs274 rejects a test program: " << run.error << "\n" << run.output;
    std::vector<Piece> pieces;
    try {
      pieces = read_file(prog.string(), machine_options(true));
    } catch (const GcodeError& e) {
      FAIL() << e.format();
    }
    EXPECT_FALSE(pieces.empty());
    compare_with_oracle(prog.filename().string(), pieces, run);
  }
}

// ---- 2. LinuxCNC's sample programs -----------------------------------------------------

// The samples the reader refuses, each with the words of its error: every
// one uses a feature outside the supported subset (or is bad input for
// LinuxCNC too). A sample not listed must read, and match rs274.
const std::map<std::string, std::string> kRejectedSamples = {
#include "data/gcode/rejected_samples.inc"
};

// Samples where the standalone rs274 and LinuxCNC itself part ways, and the
// reader follows LinuxCNC: rs274 is given the sample with one text replaced.
// skeleton.ngc has T1 M06 G43 H1 in one block; after a tool change the
// interpreter re-reads its position from the canonical layer, and rs274's
// layer (saicanon) does not move its program position when the tool length
// changes, so the next move without Z drops the machine by the tool length.
// LinuxCNC's own layer (emccanon) takes the new length into account: the
// machine stays, as it does for G43 in a block of its own.
struct Divergence {
  std::string text, replacement, why;
};
const std::map<std::string, Divergence> kDivergentSamples = {
    {"skeleton.ngc", {"T1 M06 G43 H1", "T1 M06\nG43 H1", "rs274 re-reads its position after M6 without the new tool length"}},
};

std::string sample_for_rs274(const fs::path& sample, const std::string& name, const TempDir& dir) {
  const auto d = kDivergentSamples.find(name);
  if (d == kDivergentSamples.end()) return sample.string();
  std::ifstream in(sample, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::size_t at = text.find(d->second.text);
  if (at == std::string::npos) throw std::runtime_error(name + ": the divergent text is gone");
  text.replace(at, d->second.text.size(), d->second.replacement);
  return dir.write(fs::path(name).filename().string(), text);
}

TEST(GcodeOracle, LinuxcncSamplesMatchRs274) {
  REQUIRE_RS274();
  ASSERT_TRUE(fs::is_directory(kSamples)) << kSamples << " is missing: run scripts/test.sh (linuxcnc-uspace)";
  std::vector<fs::path> samples;
  for (const auto& e : fs::recursive_directory_iterator(kSamples))
    if (e.is_regular_file() && e.path().extension() == ".ngc") samples.push_back(e.path());
  std::sort(samples.begin(), samples.end());
  ASSERT_GT(samples.size(), 50u);
  std::size_t accepted = 0;
  std::set<std::string> seen;
  for (const fs::path& sample : samples) {
    const std::string name = fs::relative(sample, kSamples).string();
    seen.insert(name);
    SCOPED_TRACE(name);
    std::vector<Piece> pieces;
    std::string error;
    try {
      pieces = read_file(sample.string(), machine_options(false));
    } catch (const GcodeError& e) {
      error = e.format();
    }
    const auto listed = kRejectedSamples.find(name);
    if (!error.empty()) {
      if (listed == kRejectedSamples.end()) {
        // The line to list it with, if the reason is one of the subset's limits.
        const std::string what = error.substr(error.find("error: ") + 7);
        ADD_FAILURE() << "a sample is rejected and not listed: " << error << "\n  {\"" << name << "\", \""
                      << what.substr(0, what.find(" (")) << "\"},";
        continue;
      }
      EXPECT_NE(error.find(listed->second), std::string::npos)
          << "rejected for another reason than listed ('" << listed->second << "'): " << error;
      continue;
    }
    EXPECT_EQ(listed, kRejectedSamples.end()) << "a listed sample now reads: remove it from the list";
    TempDir dir;
    const OracleRun run = run_rs274(sample_for_rs274(sample, name, dir), false);
    EXPECT_TRUE(run.ok) << "the reader accepts what rs274 rejects: " << run.error;
    compare_with_oracle(name, pieces, run);
    ++accepted;
  }
  for (const auto& [name, reason] : kRejectedSamples)
    EXPECT_TRUE(seen.count(name)) << "listed sample " << name << " is not in " << kSamples;
  EXPECT_GE(accepted, 10u);
  std::printf("[ samples  ] %zu of %zu LinuxCNC samples read and match rs274; %zu rejected as listed\n", accepted,
              samples.size(), samples.size() - accepted);
}

// ---- 3. arc rules at their thresholds -------------------------------------------------------

struct ArcCase {
  const char* what;
  std::string program;
  bool good;
};

std::vector<ArcCase> arc_cases() {
  // I J arcs in mm: start radius 10 (or 100, 10000), end radius beyond it.
  // Absolute 0.028284 mm and relative 0.1 %, or 2.8284 mm whatever the ratio.
  const auto ij = [](const char* units, double r, double end_r) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s G17 G90 G94 F100\nG0 X%.6f Y0 Z0\nG3 X0 Y%.6f I%.6f J0\nM2\n", units, r,
                  end_r, -r);
    return std::string(buf);
  };
  // R arcs: half chord against |R|, tolerance 0.00127 mm / 0.00005 in.
  const auto rr = [](const char* units, double chord, double r) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s G17 G90 G94 F100\nG0 X0 Y0 Z0\nG2 X%.6f Y0 R%.6f\nM2\n", units, chord, r);
    return std::string(buf);
  };
  return {
      {"mm: abs 0.028 < 0.028284, rel 0.28 %", ij("G21", 10, 10.028), true},
      {"mm: abs 0.029 > 0.028284 and rel 0.29 % > 0.1 %", ij("G21", 10, 10.029), false},
      {"mm: abs 0.09 > 0.028284 but rel 0.09 % < 0.1 %", ij("G21", 100, 100.09), true},
      {"mm: abs 0.11, rel 0.11 %", ij("G21", 100, 100.11), false},
      {"mm: abs 2.8 < 100 x 0.028284, rel 0.028 %", ij("G21", 10000, 10002.8), true},
      {"mm: abs 2.9 > 100 x 0.028284 whatever the rel", ij("G21", 10000, 10002.9), false},
      {"inch: abs 0.0028 < 0.0028284", ij("G20", 1, 1.0028), true},
      {"inch: abs 0.0029 > 0.0028284, rel 0.29 %", ij("G20", 1, 1.0029), false},
      {"inch: abs 0.009 rel 0.09 %", ij("G20", 10, 10.009), true},
      {"inch: abs 0.29 > 100 x 0.0028284", ij("G20", 1000, 1000.29), false},
      {"mm: half chord 0.00125 beyond R, within 0.00127", rr("G21", 10.0025, 5), true},
      {"mm: half chord 0.0013 beyond R", rr("G21", 10.0026, 5), false},
      {"mm: R < 0, half chord 0.00125 beyond |R|", rr("G21", 10.0025, -5), true},
      {"inch: half chord 0.000045 beyond R, within 0.00005", rr("G20", 2.00009, 1), true},
      {"inch: half chord 0.000055 beyond R", rr("G20", 2.00011, 1), false},
  };
}

TEST(GcodeArcRules, ThresholdsAgreeWithRs274) {
  REQUIRE_RS274();
  TempDir dir;
  for (const ArcCase& c : arc_cases()) {
    SCOPED_TRACE(c.what);
    const std::string err = reader_error(c.program);
    EXPECT_EQ(err.empty(), c.good) << err;
    if (!c.good) {
      // At the R word of an R arc (its radius is at fault), at the G code of
      // an I J arc (its two radii disagree).
      std::istringstream lines(c.program);
      std::string line3;
      for (int k = 0; k < 3; ++k) std::getline(lines, line3);
      const std::size_t r = line3.find('R');
      const std::string at = std::to_string(r == std::string::npos ? 1 : r + 1);
      EXPECT_EQ(err.rfind("prog.ngc:3:" + at + ": error: G", 0), 0u) << err;
    }
    const OracleRun run = run_rs274(dir.write("arc.ngc", c.program), false);
    EXPECT_EQ(run.ok, c.good) << "rs274: " << run.error;
    if (c.good && run.ok) {
      compare_with_oracle(c.what, read_text(c.program), run);
    }
  }
}

TEST(GcodeArcRules, SemicircleWithinToleranceHasItsCentreOnTheChord) {
  const auto pieces = read_text("G21 G17 F100\nG0 X0 Y0\nG2 X10.0025 Y0 R5\n");
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_NEAR(pieces[1].centre.x, 5.00125, 1e-9);
  EXPECT_NEAR(pieces[1].centre.y, 0, 1e-9);
  EXPECT_NEAR(pieces[1].sweep, std::numbers::pi, 1e-9);
}

// The planner's arc rules (full turns, tiny arcs, spiral lengths) are checked
// against LinuxCNC's own posemath in tests/test_gcode_planner.cpp.

// ---- 4. durations and errors --------------------------------------------------------

TEST(GcodeDurations, InverseTimeFeedAndRapid) {
  const auto p = read_text(
      "G21 G17 G90 G94\nG0 X100\nG1 X0 F600\nG1 A90 F360\nG93 G1 X30 Y40 F2\n"
      "G2 X30 Y40 I-10 Z-5 F0.5\nG94\nG1 X0 Y0 Z0 F300\nG4 P0.5\nG1 X10 Y0 A0 F600\n");
  ASSERT_EQ(p.size(), 8u);
  EXPECT_DOUBLE_EQ(p[0].duration, 1.0);  // 100 mm at 6000 mm/min
  EXPECT_EQ(p[0].feed_mode, FeedMode::rapid);
  EXPECT_DOUBLE_EQ(p[1].duration, 10.0);  // 100 mm at 600 mm/min
  EXPECT_TRUE(p[2].path_in_degrees);
  EXPECT_DOUBLE_EQ(p[2].duration, 15.0);  // 90 degrees at 360 degrees/min
  EXPECT_DOUBLE_EQ(p[3].duration, 30.0);  // G93 F2: half a minute
  EXPECT_EQ(p[3].feed_mode, FeedMode::inverse_time);
  EXPECT_DOUBLE_EQ(p[4].duration, 120.0);
  EXPECT_NEAR(p[4].path_length, std::hypot(2 * std::numbers::pi * 10, 5), 1e-9);  // helix
  EXPECT_NEAR(p[5].duration, 60 * std::sqrt(30.0 * 30 + 40 * 40 + 5 * 5) / 300, 1e-9);
  EXPECT_EQ(p[6].kind, Kind::dwell);
  EXPECT_DOUBLE_EQ(p[6].duration, 0.5);
  EXPECT_FALSE(p[7].path_in_degrees);  // X and A together: timed along X
  EXPECT_DOUBLE_EQ(p[7].duration, 1.0);
}

TEST(GcodeDurations, InchFeedIsConvertedRotaryFeedIsNot) {
  const auto p = read_text("G20 G94\nG1 X10 F10\nG1 A36 F10\n");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[0].feed, 254.0);
  EXPECT_DOUBLE_EQ(p[0].end.x, 254.0);
  EXPECT_DOUBLE_EQ(p[0].duration, 60.0);
  EXPECT_DOUBLE_EQ(p[1].duration, 3.6 * 60);  // 36 degrees at 10 degrees/min
}

TEST(GcodeErrors, NameTheLine) {
  const struct {
    std::string program;
    const char* error;
  } cases[] = {
      {"G21 G1 X1 F100\nG1 X2 E5\n", "prog.ngc:2:7: error: unknown word 'E'"},
      {"G21 F100\nG0 X0 Y0\nG2 X10 Y0 I3 J0\n", "prog.ngc:3:1: error: G2 radius to the end of the arc"},
      {"G21\nG93\nG1 X1\n", "prog.ngc:3:1: error: G1 in inverse time (G93) with no F word"},
      {"G21\nG93 G1 X1 F1\nG2 X0 Y0 R2\n", "prog.ngc:3:1: error: G2 in inverse time (G93) with no F word"},
      {"G21\nG1 X10\n", "prog.ngc:2:1: error: G1 with no feed rate"},
      {"G21 G1 X1 F100\nG94 G1 X2\n", "prog.ngc:2:5: error: G1 with no feed rate"},
      {std::string("G0 X1\nG1 X\0\x01\x02", 12), "prog.ngc:2:5: error: not a text file: byte 0x00"},
      {"G0 X1\nG41 D3 G1 X2 F100\n", "prog.ngc:2:1: error: unsupported: G41 (cutter compensation: use --interpreter linuxcnc)"},
      {"G0 X1\nG42 G1 X2 F100\n", "prog.ngc:2:1: error: unsupported: G42 (cutter compensation: use --interpreter linuxcnc)"},
      {"G0 X1 Z5\nG81 X2 Y2 Z-1 F100\n", "prog.ngc:2:1: error: R clearance plane unspecified in canned cycle G81"},
      {"G0 X1\nG83 X2 Z-1 R1 F100\n", "prog.ngc:2:1: error: Q word missing with G83"},
      {"G0 X1 Z5\nG81 X2 Y2 R2 F100\n", "prog.ngc:2:1: error: Z value unspecified in XY plane canned cycle G81"},
      {"G0 X1 Z5\nG81 X2 Y2 Z3 R2 F100\n", "prog.ngc:2:14: error: R less than Z in canned cycle G81"},
      {"G0 X1 Z5\nG86 X2 Y2 Z-1 R2 P1 F100\n", "prog.ngc:2:1: error: spindle not turning in G86"},
      {"G0 X1 Z5\nG81 X2 Y2 Z-1 R2 A1 F100\n", "prog.ngc:2:18: error: cannot put an A in a canned cycle"},
      // The words only some codes use (interp_check.cc): Q and P with G81,
      // L with G74, R without a code that uses it, polar words outside G17.
      {"G0 X1 Z5\nG81 X2 Y2 Z-1 R2 Q1 F100\n", "prog.ngc:2:18: error: Q word with no G10, G64, G73, G83"},
      {"G0 X1 Z5\nG81 X2 Y2 Z-1 R2 P0.5 F100\n", "prog.ngc:2:18: error: P word with no G2, G3, G4, G10, G64, G82"},
      {"G0 X1 Z5\nM4 S100\nG74 X2 Y2 Z-1 R2 F100\nG91 G99 X0.5 L3\n", "prog.ngc:4:14: error: L word with no G10"},
      {"G0 X1 Z5\nG1 X2 R3 F100\n", "prog.ngc:2:7: error: R word with no G2, G3, G10, canned cycle or M19"},
      {"G0 X1\nG18\nG1 @20 ^30 F100\n", "prog.ngc:3:4: error: cannot use polar coordinates except in the G17 plane"},
      {"G0 X1\nG33 Z-1 K1\n", "prog.ngc:2:1: error: unsupported: G33"},
      {"G0 X1\nG76 P1 Z-1\n", "prog.ngc:2:1: error: unsupported: G76"},
      {"G0 X1\nG5.2 X1\n", "prog.ngc:2:1: error: unsupported: G5.2"},
      {"G0 X1\nG7\n", "prog.ngc:2:1: error: unsupported: G7"},
      {"G0 X1\nO100 sub\n", "prog.ngc:2:1: error: the program ends while looking for o100 (from line 2)"},
      {"G0 X1\nO100 if [0]\nG0 X2\n", "prog.ngc:3:1: error: the program ends while looking for o100 (from line 2)"},
      {"O100 endwhile\n", "prog.ngc:1:1: error: undefined O-word label o100"},
      {"O<nowhere> call\n", "prog.ngc:1:1: error: subroutine o<nowhere> not found"},
      {"O100 sub\nO101 sub\n", "prog.ngc:2:1: error: nested subroutine definition"},
      {"O100 if [1] G0 X1\n", "prog.ngc:1:13: error: unexpected character after an O-word statement"},
      {"#6000 = 5\n", "prog.ngc:1:1: error: parameter number 6000 out of range"},
      {"G0 X#<nope>\n", "prog.ngc:1:4: error: named parameter #<nope> not defined"},
      {"G0 X[1/0]\n", "prog.ngc:1:4: error: attempt to divide by zero"},
      {"G0 X[1+2\n", "prog.ngc:1:4: error: expression not closed"},
      {"G0 X[SQRT[-1]]\n", "prog.ngc:1:4: error: negative argument to SQRT"},
      {"G0 X[FOO[1]]\n", "prog.ngc:1:4: error: unknown function 'FOO'"},
      {"G0 X1\n(abort, stop here)\n", "prog.ngc:2:1: error: the program aborts here"},
      {"T7\n", "prog.ngc:1:1: error: requested tool 7 not found in the tool table"},
      {"M61 Q7\n", "prog.ngc:1:5: error: requested tool 7 not found in the tool table"},
      {"G10 L2 P1 R30 X1\n", "prog.ngc:1:11: error: unsupported: G10 L2 R (a rotated coordinate system)"},
      {"G0 X1\nG92\n", "prog.ngc:2:1: error: G92 with no axis words"},
      {"G0 X1\nM98 P100\n", "prog.ngc:2:1: error: unsupported: M98 / M99"},
      {"G0 @1 X2\n", "prog.ngc:1:7: error: cannot specify X or Y words with polar coordinates"},
      {"G0 X1\nG12 X1\n", "prog.ngc:2:1: error: unknown G code G12"},
      {"G0 X1 (open\n", "prog.ngc:1:7: error: comment not closed"},
      {"X1\n", "prog.ngc:1:1: error: axis words with no motion code"},
      {"G0 X1 X2\n", "prog.ngc:1:7: error: two X words in one block"},
      {"G0 G1 X1\n", "prog.ngc:1:4: error: G0 and G1 in one block"},
      {"G1 X1 F100\nG2 X5 Y0 R2 P0\n", "prog.ngc:2:13: error: P word of G2 must be 1 or more"},
      {"G1 X1 F100\nG3 X5 Y0 R2 K1\n", "prog.ngc:2:13: error: G3 with both R and I, J, K words"},
      {"G1 X1 F100\nG3 X1 Y0 R2\n", "prog.ngc:2:10: error: G3 R arc whose end is its start"},
      {"G1 X0 F100\nG2 X10 R4\n", "prog.ngc:2:8: error: G2 R arc too small"},
      {"G1 X0 F100\nG18 G2 X10 J4\n", "prog.ngc:2:12: error: J word in an arc in the G18 plane"},
      {"G43 H9\n", "prog.ngc:1:5: error: requested tool 9 not found in the tool table"},
      {"G53 G2 X1 I1\n", "prog.ngc:1:1: error: G53 with an arc"},
      {"G1 X1 F100 U3\n", "prog.ngc:1:12: error: unsupported: U axis"},
      {"G43 H99999999999\n", "prog.ngc:1:5: error: H word is not a tool number"},
      {"G1 X0 F100\nG2 X0 Y0 I1 P10000000\n", "prog.ngc:2:13: error: P word of G2 asks for more than a million turns"},
      {"G0 X1\nG1000000000 X2\n", "prog.ngc:2:1: error: unknown G code"},
  };
  for (const auto& c : cases) {
    const std::string err = reader_error(c.program);
    EXPECT_EQ(err.rfind(c.error, 0), 0u) << "program:\n" << c.program << "\nerror: " << err;
  }
}

// The column is a byte count in the line as written, blanks, tabs and
// comments included, whatever the reader squeezes out; the column of the
// word at fault, of the character at fault, or of the line's first word.
TEST(GcodeErrors, NameTheColumnInTheLineAsWritten) {
  const struct {
    std::string program;
    const char* error;
  } cases[] = {
      {"  g0 (c) x1 x2\n", "prog.ngc:1:13: error: two X words in one block"},
      {"\tG0\tX1\tX2\n", "prog.ngc:1:8: error: two X words in one block"},
      {"G 0 X 1 X 2\n", "prog.ngc:1:9: error: two X words in one block"},
      {"N10 G0 X1 X2\n", "prog.ngc:1:11: error: two X words in one block"},
      {"/G0 X1 X2\n", "prog.ngc:1:8: error: two X words in one block"},
      {"(note) G1000 X1\n", "prog.ngc:1:8: error: unknown G code G1000"},
      {"G0 X1 (a (b) c)\n", "prog.ngc:1:10: error: nested comment"},
      {"G0 X1 )\n", "prog.ngc:1:7: error: ')' with no comment to close"},
      {"G0 X[1 ** 2 ? 3]\n", "prog.ngc:1:13: error: unknown operation at '?3]'"},
      {"  (note) O100 endwhile\n", "prog.ngc:1:10: error: undefined O-word label o100"},
      {"  G0 X1\n  O100 sub\n", "prog.ngc:2:3: error: the program ends while looking for o100"},
      {"G0 X1\n   (abort, now)\n", "prog.ngc:2:4: error: the program aborts here"},
      {"G0 X1\n  #<_x> = 1\n", "prog.ngc:2:3: error: #<_x> is read-only"},
      {"G1 X1 F100\nG1 X2 F-1\n", "prog.ngc:2:7: error: negative F word"},
      {"G0 X1\n  G4 X1\n", "prog.ngc:2:3: error: G4 with no P word (dwell time)"},
  };
  for (const auto& c : cases) {
    const std::string err = reader_error(c.program);
    EXPECT_EQ(err.rfind(c.error, 0), 0u) << "program:\n" << c.program << "\nerror: " << err;
  }
}

// A loop that never ends and never moves is bad input, not a hang.
TEST(GcodeErrors, AnEndlessLoopWithoutMotionIsBadInput) {
  Options o = machine_options(false);
  o.max_lines_without_motion = 1000;
  const std::string err = reader_error("G0 X1\nO100 while [1]\n#1 = [#1 + 1]\nO100 endwhile\n", o);
  EXPECT_NE(err.find("error: 1000 lines run without a motion: the program loops without end"), std::string::npos) << err;
  // A loop that moves runs: 1000 motions of a repeat.
  const auto p = read_text("G21 F100\nO1 repeat [1000]\nG91 G1 X0.001\nO1 endrepeat\n", o);
  EXPECT_EQ(p.size(), 1000u);
}

TEST(GcodeErrors, BinaryGarbageAndLongLines) {
  std::string garbage = "G0 X1\n";
  for (int i = 0; i < 4096; ++i) garbage += static_cast<char>((i * 131) & 0xff);
  EXPECT_EQ(reader_error(garbage).rfind("prog.ngc:2:1: error: not a text file", 0), 0u) << reader_error(garbage);
  EXPECT_EQ(reader_error("G0 X1 (\xc3\xa9t\xc3\xa9 in a comment)\nG0 X\xc3\xa9\n").rfind("prog.ngc:2:5: error: character 0xC3", 0), 0u);
  const std::string endless(200000, 'X');
  EXPECT_EQ(reader_error(endless).rfind("prog.ngc:1:65537: error: line longer than", 0), 0u);
}

// LinuxCNC reads lines of at most 252 characters ("Command too long" from
// 253 on): the reader draws the line where rs274 does.
TEST(GcodeErrors, LinesLongerThanLinuxcncReadsAreBadInput) {
  auto program = [](std::size_t length) {
    const std::string head = "G1 X1 F100 (";
    return "G21\n" + head + std::string(length - head.size() - 1, 'x') + ")\nM2\n";
  };
  EXPECT_EQ(reader_error(program(252)), "");
  EXPECT_EQ(reader_error(program(253)).rfind("prog.ngc:2:253: error: a line of 253 characters: LinuxCNC reads at most 252", 0),
            0u)
      << reader_error(program(253));
  if (!ivm::test::find_rs274()) GTEST_SKIP() << "rs274 not installed";
  for (std::size_t length : {252u, 253u}) {
    ivm::test::TempDir dir;
    const ivm::test::Rs274Output run = ivm::test::run_rs274_program(dir.write("long.ngc", program(length)), "", "");
    EXPECT_EQ(run.ok, length <= 252) << length << ": " << run.error;
  }
}

TEST(GcodeErrors, FileThatCannotBeOpened) {
  try {
    read_file("/nonexistent/dir/prog.ngc");
    FAIL() << "no error";
  } catch (const GcodeError& e) {
    EXPECT_EQ(e.format(), "/nonexistent/dir/prog.ngc: error: cannot open file");
  }
}

// A program of a million blocks made on the fly: the pull reader streams it.
class GeneratedProgram : public std::streambuf {
 public:
  explicit GeneratedProgram(long blocks) : blocks_(blocks) {}

 protected:
  int_type underflow() override {
    if (next_ > blocks_) return traits_type::eof();
    line_ = next_ == 0 ? "G21 G90 G94 F1000\n" : "G1 X" + std::to_string(next_ % 100) + " Y" + std::to_string(next_ % 7) + "\n";
    ++next_;
    setg(line_.data(), line_.data(), line_.data() + line_.size());
    return traits_type::to_int_type(line_[0]);
  }

 private:
  long blocks_, next_ = 0;
  std::string line_;
};

TEST(GcodeReader, StreamsAMillionBlocks) {
  // A tenth under the sanitizers (13 s there for the million): the same
  // streaming code, the million in the Release build.
  const long blocks = ivm::test::kSanitized ? 100000 : 1000000;
  GeneratedProgram program(blocks);
  std::istream in(&program);
  Reader reader(in, "generated.ngc", machine_options(false));
  long count = 0;
  std::size_t last_line = 0;
  while (auto p = reader.next()) {
    ++count;
    last_line = p->line;
  }
  EXPECT_EQ(count, blocks);
  EXPECT_EQ(last_line, static_cast<std::size_t>(blocks) + 1);
}

TEST(GcodeReader, BlockFieldsAndPassThrough) {
  const auto p = read_text("%\nN10 G21 G17 G90 G94 (head)\nN20 T1 M6\nN30 G43 H1 G0 X1 Z5 M3 S1200\nN40 G1 Z0 F100 M8\nM30\nG1 X100\n");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].line, 4u);
  EXPECT_EQ(p[0].n, 30);
  EXPECT_EQ(p[0].source, "N30 G43 H1 G0 X1 Z5 M3 S1200");
  EXPECT_EQ(p[0].kind, Kind::traverse);
  EXPECT_DOUBLE_EQ(p[0].end.z, 5 + 1.5 * kMmPerInch);  // the tool length of T1
  ASSERT_EQ(p[0].words.size(), 3u);
  EXPECT_EQ(p[0].words[0].letter, 'H');
  EXPECT_EQ(p[0].words[1].letter, 'M');
  EXPECT_EQ(p[0].words[1].value, 3);
  EXPECT_EQ(p[0].words[2].letter, 'S');
  EXPECT_EQ(p[1].words.size(), 1u);
}

// ---- the evaluation helper --------------------------------------------------------------

TEST(GcodeEvaluation, PositionAlongLinesArcsAndHelices) {
  const auto p = read_text(
      "G21 G17 G90 G94 F100\nG0 X10 Y0 Z0 A0\nG3 X0 Y10 I-10 J0 A90\nG2 X0 Y10 I0 J-10 Z-4 P2\n"
      "G0 X0 Y0 Z10\nG18 G2 X10 Z0 I0 K-10\nG0 X0 Y10 Z0\nG19 G3 Y0 Z10 J-10 K0\nG1 X0 Y0 Z0\n");
  ASSERT_EQ(p.size(), 8u);
  // A ccw quarter: its middle at 45 degrees, A halfway.
  const Point3 mid = position_at(p[1], 0.5);
  EXPECT_NEAR(mid.x, 10 * std::cos(std::numbers::pi / 4), 1e-12);
  EXPECT_NEAR(mid.y, 10 * std::sin(std::numbers::pi / 4), 1e-12);
  EXPECT_NEAR(rotary_at(p[1], 0.5).a, 45, 1e-12);
  // Two cw turns around (0, 0) from (0, 10), Z down 4: a quarter of the way
  // is half a turn, at (0, -10) and Z -1.
  const Point3 q = position_at(p[2], 0.25);
  EXPECT_NEAR(q.x, 0, 1e-12);
  EXPECT_NEAR(q.y, -10, 1e-12);
  EXPECT_NEAR(q.z, -1, 1e-12);
  EXPECT_NEAR(p[2].sweep, 4 * std::numbers::pi, 1e-12);
  // G18, cw seen from +Y, from Z 10 X 0 to Z 0 X 10: three quarters of a
  // turn through Z -10 (Z to X is the positive turn about Y).
  EXPECT_NEAR(p[4].sweep, 1.5 * std::numbers::pi, 1e-12);
  const Point3 r = position_at(p[4], 1.0 / 3);
  EXPECT_NEAR(r.z, 0, 1e-9);
  EXPECT_NEAR(r.x, -10, 1e-9);
  // G19, ccw seen from +X, from Y 10 Z 0 to Y 0 Z 10: a quarter (Y to Z is positive about X).
  EXPECT_NEAR(p[6].sweep, std::numbers::pi / 2, 1e-12);
  const Point3 s = position_at(p[6], 0.5);
  EXPECT_NEAR(s.y, 10 * std::cos(std::numbers::pi / 4), 1e-9);
  EXPECT_NEAR(s.z, 10 * std::sin(std::numbers::pi / 4), 1e-9);
  for (const Piece& piece : p) {
    const Point3 a = position_at(piece, 0), b = position_at(piece, 1);
    EXPECT_EQ(a.x, piece.start.x);
    EXPECT_EQ(b.x, piece.end.x);
    EXPECT_EQ(b.y, piece.end.y);
    EXPECT_EQ(b.z, piece.end.z);
  }
}

}  // namespace

// G80 may share a block with another motion code, which wins (LinuxCNC's
// read_g): CAM posts write `G80 G0 Z10`.
TEST(GcodeReader, G80BesideAnotherMotionCodeIsIgnored) {
  for (const char* block : {"G80 G0 Z10", "G0 G80 Z10"}) {
    const auto pieces = read_text(std::string("G21 G90\nG0 X1 Y1 Z5\n") + block + "\nX2\n");
    ASSERT_EQ(pieces.size(), 3u) << block;
    EXPECT_EQ(pieces[1].kind, Kind::traverse);
    EXPECT_EQ(pieces[1].end.z, 10);
    EXPECT_EQ(pieces[2].kind, Kind::traverse);  // G0 stays in effect
  }
  EXPECT_THROW(read_text("G21 G90\nG80 G0 G1 X1 F100\n"), GcodeError);  // two codes besides G80
}
