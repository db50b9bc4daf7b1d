// The G-code reader (gcode/reader.hpp) against LinuxCNC's own interpreter:
// every program of tests/data/gcode and every sample program LinuxCNC ships
// is run through `rs274 -g`, and its canonical motions are compared block by
// block with the reader's pieces (docs/gcode.md#the-oracle-test). Then the
// arc tolerances at their thresholds (the verdicts again checked against
// rs274), durations, errors and the evaluation helper.
#include "gcode/reader.hpp"
#include "support/rs274.hpp"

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
// rs274 prints 4 decimals: a printed value is within half a unit of the last
// place, in the program's units (or degrees).
constexpr double kPrinted = 0.5e-4 + 1e-9;
const char* kSamples = "/usr/share/linuxcnc/ncfiles";

// ---- the machine both interpreters are given --------------------------------------

// Tool lengths and work offsets in inches with at most two decimals: rs274's
// standalone machine works in inches, and these are exact in its 4-decimal
// output whether the program is in inches or millimetres.
const std::map<int, double> kToolsInch = {{1, 1.5}, {2, -0.25}, {3, 2.0}, {4, 0.75}, {5, 1.25}};
struct OffsetInch {
  double x, y, z, a, b, c;
};
const OffsetInch kOffsetsInch[9] = {
    {1, 2, -0.5, 10, 0, 0}, {-3, 0.25, 1, 0, 0, 0}, {0.5, 0.5, 0.5, 0, 5, 0},
    {-1.25, 0, 0, 0, 0, 20}, {0, -2, 0, 0, 0, 0}, {0, 0, -3, 0, 0, 0},
    {4, 4, 4, 0, 0, 0}, {-4, 0, 0, 0, 0, 0}, {0, 0.75, -0.75, 0, 0, 0},
};

Options machine_options(bool with_offsets) {
  Options o;
  o.rapid_feed = 6000;
  o.rapid_rotary_feed = 3600;
  for (const auto& [tool, len] : kToolsInch) o.tool_lengths[tool] = len * kMmPerInch;
  if (with_offsets)
    for (int i = 0; i < 9; ++i) {
      const OffsetInch& w = kOffsetsInch[i];
      o.work_offsets[i] = {{w.x * kMmPerInch, w.y * kMmPerInch, w.z * kMmPerInch}, {w.a, w.b, w.c}};
    }
  return o;
}

std::string tool_table_text() {
  std::string t;
  for (const auto& [tool, len] : kToolsInch)
    t += "T" + std::to_string(tool) + " P" + std::to_string(tool) + " Z" + std::to_string(len) + " ;\n";
  return t;
}

// Parameters 5221.. hold G54's X Y Z A B C U V W, each system 20 further on.
std::string var_file_text(bool with_offsets) {
  std::string t = "5220 1.000000\n";
  if (!with_offsets) return t;
  for (int i = 0; i < 9; ++i) {
    const OffsetInch& w = kOffsetsInch[i];
    const double v[6] = {w.x, w.y, w.z, w.a, w.b, w.c};
    for (int k = 0; k < 6; ++k) t += std::to_string(5221 + 20 * i + k) + " " + std::to_string(v[k]) + "\n";
  }
  return t;
}

// ---- running rs274 (tests/support/rs274.hpp) -------------------------------------

using ivm::test::find_rs274;
using ivm::test::TempDir;

// A motion rs274 printed, in the machine frame in mm (as the reader's pieces).
struct OracleMotion {
  std::string call;  // STRAIGHT_TRAVERSE, STRAIGHT_FEED, ARC_FEED, DWELL
  Point3 end, centre;
  Rotary rotary;
  Plane plane = Plane::xy;
  int turn = 0;
  double rate = 0;    // the last SET_FEED_RATE, program units (or degrees) per minute
  double scale = 1;   // mm per program unit at the time
  double dwell = 0;
  std::string line;   // as printed, for messages
};

struct OracleRun {
  std::vector<OracleMotion> motions;
  bool ok = false;
  std::string error;  // rs274's message when it stopped on an error
  std::string output;
};

std::vector<double> numbers_in(const std::string& args) {
  std::vector<double> out;
  std::string tok;
  std::stringstream ss(args);
  while (ss >> tok) {
    std::stringstream parts(tok);
    std::string part;
    while (std::getline(parts, part, ','))
      if (!part.empty()) out.push_back(std::strtod(part.c_str(), nullptr));
  }
  return out;
}

// Reads rs274's canonical calls, keeping what moves the machine and the state
// that places it: units, work and G92 offsets, tool length, plane, feed rate.
// Its coordinates are program coordinates in program units; the machine
// position is program + G5x offset + G92 offset + tool offset.
void interpret_canon(OracleRun& run) {
  static const std::regex call_re(R"(^\s*\d+\s+N\S*\s+([A-Z_0-9]+)\((.*)\)\s*$)");
  double scale = 1, rate = 0;
  double g5x[6] = {}, g92[6] = {}, tool[3] = {};
  Plane plane = Plane::xy;
  std::stringstream ss(run.output);
  std::string line;
  while (std::getline(ss, line)) {
    std::smatch m;
    if (!std::regex_match(line, m, call_re)) continue;
    const std::string name = m[1], args = m[2];
    const std::vector<double> v = numbers_in(args);
    const auto linear = [&](int axis, double prog) { return prog * scale + g5x[axis] + g92[axis] + tool[axis]; };
    const auto rotary = [&](int axis, double prog) { return prog + g5x[axis] + g92[axis]; };
    if (name == "USE_LENGTH_UNITS") scale = args.find("INCHES") != std::string::npos ? kMmPerInch : 1;
    else if (name == "SET_G5X_OFFSET")
      for (int k = 0; k < 6; ++k) g5x[k] = v[k + 1] * (k < 3 ? scale : 1);
    else if (name == "SET_G92_OFFSET")
      for (int k = 0; k < 6; ++k) g92[k] = v[k] * (k < 3 ? scale : 1);
    else if (name == "USE_TOOL_LENGTH_OFFSET")
      for (int k = 0; k < 3; ++k) tool[k] = v[k] * scale;
    else if (name == "SET_FEED_RATE") rate = v[0];
    else if (name == "SELECT_PLANE")
      plane = args.find("XZ") != std::string::npos ? Plane::zx : args.find("YZ") != std::string::npos ? Plane::yz : Plane::xy;
    else if (name == "STRAIGHT_TRAVERSE" || name == "STRAIGHT_FEED" || name == "ARC_FEED" || name == "DWELL") {
      OracleMotion mo;
      mo.call = name;
      mo.rate = rate;
      mo.scale = scale;
      mo.plane = plane;
      mo.line = line;
      if (name == "DWELL") {
        mo.dwell = v[0];
      } else if (name == "ARC_FEED") {
        // ARC_FEED(first end, second end, first centre, second centre,
        // rotation, normal end, A, B, C): first and second in the plane's
        // order (G18: Z then X; G19: Y then Z).
        double e[3], c[3];
        const int u = plane == Plane::xy ? 0 : plane == Plane::zx ? 2 : 1;
        const int w = plane == Plane::xy ? 1 : plane == Plane::zx ? 0 : 2;
        const int n = 3 - u - w;
        e[u] = v[0], e[w] = v[1], c[u] = v[2], c[w] = v[3], e[n] = v[5], c[n] = 0;
        mo.turn = static_cast<int>(v[4]);
        mo.end = {linear(0, e[0]), linear(1, e[1]), linear(2, e[2])};
        mo.centre = {linear(0, c[0]), linear(1, c[1]), linear(2, c[2])};
        mo.rotary = {rotary(3, v[6]), rotary(4, v[7]), rotary(5, v[8])};
      } else {
        mo.end = {linear(0, v[0]), linear(1, v[1]), linear(2, v[2])};
        mo.rotary = {rotary(3, v[3]), rotary(4, v[4]), rotary(5, v[5])};
      }
      run.motions.push_back(mo);
    }
  }
}

OracleRun run_rs274(const std::string& program, bool with_offsets) {
  const ivm::test::Rs274Output out =
      ivm::test::run_rs274_program(program, tool_table_text(), var_file_text(with_offsets));
  OracleRun run;
  run.output = out.output;
  run.ok = out.ok;
  run.error = out.error;
  interpret_canon(run);
  return run;
}

// ---- comparing ---------------------------------------------------------------------

const char* call_of(Kind k) {
  switch (k) {
    case Kind::traverse: return "STRAIGHT_TRAVERSE";
    case Kind::feed_line: return "STRAIGHT_FEED";
    case Kind::arc: return "ARC_FEED";
    case Kind::dwell: return "DWELL";
  }
  return "";
}

bool near(double a, double b, double tol) { return std::fabs(a - b) <= tol; }

std::string where(const std::string& name, const Piece& p, const OracleMotion& m) {
  return name + ":" + std::to_string(p.line) + ": '" + p.source + "' vs rs274 '" + m.line + "'";
}

void expect_point(const Point3& got, const Point3& want, double tol, const std::string& what) {
  EXPECT_TRUE(near(got.x, want.x, tol) && near(got.y, want.y, tol) && near(got.z, want.z, tol))
      << what << ": reader (" << got.x << ", " << got.y << ", " << got.z << ") rs274 (" << want.x << ", "
      << want.y << ", " << want.z << ")";
}

// The feed rs274 reports for a block: the F number as programmed in units
// per minute; in inverse time, the interpreter's path length times F.
void expect_feed(const Piece& p, const OracleMotion& m, const std::string& what) {
  if (p.kind == Kind::traverse || p.kind == Kind::dwell) return;
  if (p.feed_mode == FeedMode::inverse_time) {
    const double length = p.path_in_degrees ? p.path_length : p.path_length / m.scale;
    if (length == 0) return;  // rs274 leaves the rate alone for a move to nowhere
    const double want = length * p.f_word;
    EXPECT_TRUE(near(m.rate, want, kPrinted + 1e-7 * want)) << what << ": inverse-time rate " << want << " vs " << m.rate;
  } else {
    EXPECT_TRUE(near(m.rate, p.f_word, kPrinted)) << what << ": feed " << p.f_word << " vs " << m.rate;
    EXPECT_TRUE(near(p.feed, p.f_word * m.scale, 1e-9 * p.feed)) << what << ": feed in mm/min";
  }
}

void expect_arc(const Piece& p, const OracleMotion& m, double tol, const std::string& what) {
  EXPECT_EQ(p.plane, m.plane) << what;
  EXPECT_EQ(p.direction == Direction::ccw ? p.turns : -p.turns, m.turn) << what << ": rotation";
  // The centre in the plane (rs274 gives no normal coordinate for it).
  Point3 c = p.centre, want = m.centre;
  if (p.plane == Plane::xy) c.z = want.z = 0;
  if (p.plane == Plane::zx) c.y = want.y = 0;
  if (p.plane == Plane::yz) c.x = want.x = 0;
  expect_point(c, want, tol, what + ": centre");
}

void compare_with_oracle(const std::string& name, const std::vector<Piece>& pieces, const OracleRun& run) {
  ASSERT_EQ(pieces.size(), run.motions.size()) << name << ": number of motions\n" << run.output;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Piece& p = pieces[i];
    const OracleMotion& m = run.motions[i];
    const std::string what = where(name, p, m);
    ASSERT_EQ(call_of(p.kind), m.call) << what;
    if (p.kind == Kind::dwell) {
      EXPECT_TRUE(near(p.dwell, m.dwell, kPrinted)) << what;
      continue;
    }
    const double tol = kPrinted * m.scale;
    expect_point(p.end, m.end, tol, what + ": end");
    EXPECT_TRUE(near(p.rotary_end.a, m.rotary.a, kPrinted) && near(p.rotary_end.b, m.rotary.b, kPrinted) &&
                near(p.rotary_end.c, m.rotary.c, kPrinted))
        << what << ": rotary end";
    if (p.kind == Kind::arc) expect_arc(p, m, tol, what);
    expect_feed(p, m, what);
    if (i > 0) {
      EXPECT_EQ(p.start.x, pieces[i - 1].end.x) << what << ": pieces join";
      EXPECT_EQ(p.start.y, pieces[i - 1].end.y) << what << ": pieces join";
      EXPECT_EQ(p.start.z, pieces[i - 1].end.z) << what << ": pieces join";
    }
  }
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
  std::vector<fs::path> programs;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".ngc") programs.push_back(e.path());
  std::sort(programs.begin(), programs.end());
  ASSERT_GE(programs.size(), 8u);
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
      EXPECT_NE(err.find("prog.ngc:3: error: G"), std::string::npos) << err;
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

// LinuxCNC's motion planner runs an arc of less than 1e-6 rad as a full turn
// (posemath's CIRCLE_FUZZ): so does the reader, since that is the path the
// machine cuts; 2.5e-6 rad stays a tiny arc.
TEST(GcodeArcRules, AnArcUnderLinuxcncsCircleFuzzIsAFullTurn) {
  const double r = 40;
  auto sweep_of = [&](double dy) {
    const auto pieces = read_text("G21 G17 F100\nG0 X40 Y0\nG3 X40 Y" + std::to_string(dy) + " I-40 J0\n");
    return pieces.at(1).sweep;
  };
  EXPECT_NEAR(sweep_of(2e-5), 2 * std::numbers::pi, 1e-6);  // 5e-7 rad
  EXPECT_NEAR(sweep_of(1e-4), 1e-4 / r, 1e-9);               // 2.5e-6 rad
}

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
      {"G21 G1 X1 F100\nG1 X2 E5\n", "prog.ngc:2: error: unknown word 'E'"},
      {"G21 F100\nG0 X0 Y0\nG2 X10 Y0 I3 J0\n", "prog.ngc:3: error: G2 radius to the end of the arc"},
      {"G21\nG93\nG1 X1\n", "prog.ngc:3: error: G1 in inverse time (G93) with no F word"},
      {"G21\nG93 G1 X1 F1\nG2 X0 Y0 R2\n", "prog.ngc:3: error: G2 in inverse time (G93) with no F word"},
      {"G21\nG1 X10\n", "prog.ngc:2: error: G1 with no feed rate"},
      {"G21 G1 X1 F100\nG94 G1 X2\n", "prog.ngc:2: error: G1 with no feed rate"},
      {std::string("G0 X1\nG1 X\0\x01\x02", 12), "prog.ngc:2: error: not a text file: byte 0x00"},
      {"G0 X1\nG41 D3 G1 X2 F100\n", "prog.ngc:2: error: unsupported: G41 (cutter compensation)"},
      {"G0 X1\nG42 G1 X2 F100\n", "prog.ngc:2: error: unsupported: G42 (cutter compensation)"},
      {"G0 X1 Z5\nG81 X2 Y2 Z-1 R2 F100\n", "prog.ngc:2: error: unsupported: G81 (canned cycle)"},
      {"G0 X1\nG83 X2 Z-1 R1 Q1 F100\n", "prog.ngc:2: error: unsupported: G83 (canned cycle)"},
      {"G0 X1\nG33 Z-1 K1\n", "prog.ngc:2: error: unsupported: G33"},
      {"G0 X1\nG76 P1 Z-1\n", "prog.ngc:2: error: unsupported: G76"},
      {"G0 X1\nG5.2 X1\n", "prog.ngc:2: error: unsupported: G5.2"},
      {"G0 X1\nG7\n", "prog.ngc:2: error: unsupported: G7"},
      {"G0 X1\nO100 sub\n", "prog.ngc:2: error: unsupported: O-codes"},
      {"#1 = 5\n", "prog.ngc:1: error: unsupported: parameters (#)"},
      {"G0 X#1\n", "prog.ngc:1: error: unsupported: parameters (#)"},
      {"G0 X[1+2]\n", "prog.ngc:1: error: unsupported: expressions ([ ])"},
      {"G0 X1\nG12 X1\n", "prog.ngc:2: error: unknown G code G12"},
      {"G0 X1 (open\n", "prog.ngc:1: error: comment not closed"},
      {"X1\n", "prog.ngc:1: error: axis words with no motion code"},
      {"G0 X1 X2\n", "prog.ngc:1: error: two X words in one block"},
      {"G0 G1 X1\n", "prog.ngc:1: error: G0 and G1 in one block"},
      {"G1 X1 F100\nG2 X5 Y0 R2 P0\n", "prog.ngc:2: error: P word of G2 must be 1 or more"},
      {"G1 X1 F100\nG3 X5 Y0 R2 K1\n", "prog.ngc:2: error: G3 with both R and I, J, K words"},
      {"G1 X1 F100\nG3 X1 Y0 R2\n", "prog.ngc:2: error: G3 R arc whose end is its start"},
      {"G1 X0 F100\nG2 X10 R4\n", "prog.ngc:2: error: G2 R arc too small"},
      {"G1 X0 F100\nG18 G2 X10 J4\n", "prog.ngc:2: error: J word in an arc in the G18 plane"},
      {"G43 H9\n", "prog.ngc:1: error: tool 9 is not in the tool table"},
      {"G53 G2 X1 I1\n", "prog.ngc:1: error: G53 with an arc"},
      {"G1 X1 F100 U3\n", "prog.ngc:1: error: unsupported: U axis"},
      {"G43 H99999999999\n", "prog.ngc:1: error: H word is not a tool number"},
      {"G1 X0 F100\nG2 X0 Y0 I1 P10000000\n", "prog.ngc:2: error: P word of G2 asks for more than a million turns"},
      {"G0 X1\nG1000000000 X2\n", "prog.ngc:2: error: unknown G code"},
  };
  for (const auto& c : cases) {
    const std::string err = reader_error(c.program);
    EXPECT_EQ(err.rfind(c.error, 0), 0u) << "program:\n" << c.program << "\nerror: " << err;
  }
}

TEST(GcodeErrors, BinaryGarbageAndLongLines) {
  std::string garbage = "G0 X1\n";
  for (int i = 0; i < 4096; ++i) garbage += static_cast<char>((i * 131) & 0xff);
  EXPECT_EQ(reader_error(garbage).rfind("prog.ngc:2: error: not a text file", 0), 0u) << reader_error(garbage);
  EXPECT_EQ(reader_error("G0 X1 (\xc3\xa9t\xc3\xa9 in a comment)\nG0 X\xc3\xa9\n").rfind("prog.ngc:2: error: character 0xC3", 0), 0u);
  const std::string endless(200000, 'X');
  EXPECT_EQ(reader_error(endless).rfind("prog.ngc:1: error: line longer than", 0), 0u);
}

// LinuxCNC reads lines of at most 252 characters ("Command too long" from
// 253 on): the reader draws the line where rs274 does.
TEST(GcodeErrors, LinesLongerThanLinuxcncReadsAreBadInput) {
  auto program = [](std::size_t length) {
    const std::string head = "G1 X1 F100 (";
    return "G21\n" + head + std::string(length - head.size() - 1, 'x') + ")\nM2\n";
  };
  EXPECT_EQ(reader_error(program(252)), "");
  EXPECT_EQ(reader_error(program(253)).rfind("prog.ngc:2: error: a line of 253 characters: LinuxCNC reads at most 252", 0),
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
  GeneratedProgram program(1000000);
  std::istream in(&program);
  Reader reader(in, "generated.ngc", machine_options(false));
  long count = 0;
  std::size_t last_line = 0;
  while (auto p = reader.next()) {
    ++count;
    last_line = p->line;
  }
  EXPECT_EQ(count, 1000000);
  EXPECT_EQ(last_line, 1000001u);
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
