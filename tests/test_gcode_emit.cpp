// The emitter (gcode/emit.hpp): a program written back with a spin law,
// read back with the reader, gives the same tool-tip path and durations,
// carries R(A, B, C) * Rz(phi(t)) at the law's rows, keeps its angles
// continuous, recomputes inverse-time feeds, and LinuxCNC's rs274 accepts it.
//
// The program as a function of time and the same-path check are in
// tests/support/gcode_timeline.hpp; `ivmotion gcode --optimize`, which
// writes such programs, is tested end to end in test_gcode_optimize_e2e.cpp.
#include "gcode/emit.hpp"

#include "gcode/reader.hpp"
#include "support/gcode_timeline.hpp"
#include "support/rs274.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

using namespace ivm::gcode;
using ivm::test::timeline::distance;
using ivm::test::timeline::expect_same_path;
using ivm::test::timeline::Timeline;

namespace {

// Every kind of block the emitter rewrites: a CAM header, G55 and G43 (the
// frame undone and redone), lines, I J K and R arcs in G17, G18 and G19 both
// ways, a long R arc, a helix, full circles (one with P2), G93 lines and arcs,
// a rotary-only feed and traverse, a dwell, an incremental move, words passed
// through on motion lines, a B tilt throughout so that the spin moves A and C.
const char* kProgram = R"(%
(a CAM header)
G21 G90 G94 G17 G40 G49 G80 G91.1
G55
T1 M6
G43 H1
S12000 M3
N5 G0 X0 Y0 Z20 A0 B15 C0
N10 G1 Z5 F600
G1 X30 Y10 A5 B20 C10 (tilting)
G2 X50 Y10 I10 J0
G3 X30 Y10 R10
G3 X30 Y10 Z2 I0 J10 ; a helix, one full turn
G2 X30 Y10 I-10 J0 P2
G18 G2 X40 Z2 I5 K0
G18 G3 X30 Z2 R5
G19 G2 Y20 Z2 J5 K0
G19 G3 Y10 Z2 R-5
G17
G93 G1 X20 Y0 F30
G2 X10 Y10 I0 J10 F20
G94 F500
G1 A30
G4 P0.5
G1 X20 M8
G0 Z30
G0 C90
G91 G0 X5
G90
G1 X0 Y0 B-10 F800
M5 M9
M30
%
)";

Options machine() {
  Options o;
  o.rapid_feed = 3000;
  o.rapid_rotary_feed = 1800;
  o.tool_lengths[1] = 38.1;
  o.work_offsets[1] = {{10, -5, 2}, {0, 0, 5}};
  return o;
}

// rs274's tool table and parameters for the same tool and G55 (inches,
// rs274's standalone machine; only acceptance is asked of rs274 here).
const char* kRs274Tools = "T1 P1 Z1.5 ;\n";
const char* kRs274Parameters = "5220 1.000000\n5241 0.3937\n5242 -0.19685\n5243 0.07874\n5246 5\n";

std::vector<Piece> read_back(const std::string& text) {
  std::istringstream in(text);
  return read_all(in, "out.ngc", machine());
}


// A spin law of program time through rows given as doubles (each one the
// decimal that reads back as it).
ivm::Law spin_law(const std::vector<double>& t, const std::vector<double>& phi) {
  ivm::Law law;
  law.time_name = "T";
  law.names = {"gspin"};
  for (std::size_t k = 0; k < t.size(); ++k) law.add_row(ivm::shortest_decimal(t[k]), {ivm::shortest_decimal(phi[k])});
  return law;
}

std::string emit(const std::string& program, const ivm::Law& law) {
  const std::string path = ivm::test::write_temp("emit_in.ngc", program);
  std::ostringstream out;
  emit_with_spin(path, machine(), law, out);
  return out.str();
}

double matrix_gap(const Matrix3& a, const Matrix3& b) {
  double g = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) g = std::max(g, std::fabs(a[i][j] - b[i][j]));
  return g;
}

// An independent R = Rz(C) Ry(B) Rx(A), written out element by element.
Matrix3 rotation(const Rotary& r) {
  const double d = std::numbers::pi / 180;
  const double ca = std::cos(r.a * d), sa = std::sin(r.a * d), cb = std::cos(r.b * d), sb = std::sin(r.b * d),
               cc = std::cos(r.c * d), sc = std::sin(r.c * d);
  return {{{cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa},
           {sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa},
           {-sb, cb * sa, cb * ca}}};
}

Matrix3 spin(double phi) {
  return {{{std::cos(phi), -std::sin(phi), 0}, {std::sin(phi), std::cos(phi), 0}, {0, 0, 1}}};
}

Matrix3 product(const Matrix3& a, const Matrix3& b) {
  Matrix3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}

// A law with rows every 0.37 s (so that most blocks are split, some several
// times), spinning back and forth by up to about 1.6 rad.
// A law with a row every 0.37 s from 0 to past `until`, phi = f(t).
template <class F>
ivm::Law rows_every_037_s(double until, F f) {
  std::vector<double> ts, phi;
  for (double t = 0; t < until + 1; t += 0.37) {
    ts.push_back(t);
    phi.push_back(f(t));
  }
  return spin_law(ts, phi);
}

ivm::Law wavy_law(double until) {
  return rows_every_037_s(until, [](double t) { return 0.9 * std::sin(0.8 * t) + 0.05 * t; });
}


TEST(GcodeEmit, ZeroLawGivesTheSamePieces) {
  const std::string path = ivm::test::write_temp("emit_zero.ngc", kProgram);
  const std::vector<Piece> in = read_file(path, machine());
  const ivm::Law zero = spin_law({0, 1000}, {0, 0});
  const std::vector<Piece> out = read_back(emit(kProgram, zero));
  // Without a split every block is one block again (the dwell too).
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    SCOPED_TRACE("line " + std::to_string(in[i].line) + ": " + in[i].source);
    EXPECT_NEAR(out[i].duration, in[i].duration, 1e-9 * std::max(1.0, in[i].duration));
    for (double s : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      EXPECT_LE(distance(position_at(out[i], s), position_at(in[i], s)), 1e-5);
      const Rotary a = rotary_at(out[i], s), b = rotary_at(in[i], s);
      EXPECT_NEAR(a.a, b.a, 1e-8);
      EXPECT_NEAR(a.b, b.b, 1e-8);
      EXPECT_NEAR(a.c, b.c, 1e-8);
    }
    EXPECT_EQ(out[i].n, in[i].n);
    EXPECT_EQ(out[i].words.size(), in[i].words.size());
  }
  expect_same_path(Timeline(in), Timeline(out));
}

TEST(GcodeEmit, SpinLawKeepsThePathAndSpinsThePlatform) {
  const std::string path = ivm::test::write_temp("emit_law.ngc", kProgram);
  const Timeline in(read_file(path, machine()));
  const ivm::Law law = wavy_law(in.total);
  const std::string text = emit(kProgram, law);
  const Timeline out(read_back(text));
  EXPECT_GT(out.pieces.size(), in.pieces.size() + 20) << text;
  expect_same_path(in, out);

  // At every end of an output block (the law's rows among them, and the
  // input's block ends) the platform is R(A, B, C) Rz(phi(t)) of the input.
  std::size_t rows_hit = 0;
  for (std::size_t j = 0; j < out.pieces.size(); ++j) {
    const Piece& p = out.pieces[j];
    const double t = out.start[j] + p.duration;
    if (p.duration == 0) continue;
    const Matrix3 want = product(rotation(in.rotary(t)), spin(law.at(0, t)));
    EXPECT_LE(matrix_gap(rotation(p.rotary_end), want), 1e-8) << "line " << p.line << " at t = " << t;
    for (const ivm::Decimal& row : law.times)
      if (std::fabs(row.nearest - t) < 1e-9) ++rows_hit;
  }
  EXPECT_GT(rows_hit, 30u);
  // Continuous angles: no jump of half a turn between consecutive blocks.
  for (std::size_t j = 1; j < out.pieces.size(); ++j) {
    const Rotary& a = out.pieces[j - 1].rotary_end;
    const Rotary& b = out.pieces[j].rotary_end;
    EXPECT_LT(std::fabs(a.a - b.a), 180);
    EXPECT_LT(std::fabs(a.b - b.b), 180);
    EXPECT_LT(std::fabs(a.c - b.c), 180) << "line " << out.pieces[j].line;
  }
  // Inverse time: the split G93 blocks got their share of the duration (a
  // spiral arc's within the 1e-11 by which the planner's length of it
  // differs from the interpreter's, which sets its feed).
  std::size_t inverse = 0;
  for (const Piece& p : out.pieces)
    if (p.feed_mode == FeedMode::inverse_time && p.duration > 0) {
      EXPECT_NEAR(p.duration, 60 / p.f_word, (p.inverse_time_by_rate ? 1e-9 : 1e-12) * p.duration);
      ++inverse;
    }
  EXPECT_GT(inverse, 6u);
  // Passed through: the header, the tool change, the N numbers, M8.
  EXPECT_NE(text.find("(a CAM header)"), std::string::npos);
  EXPECT_NE(text.find("T1 M6"), std::string::npos);
  EXPECT_NE(text.find("G43 H1"), std::string::npos);
  EXPECT_NE(text.find("N10 "), std::string::npos);
  EXPECT_NE(text.find("M8"), std::string::npos);
  EXPECT_NE(text.find("(tilting)"), std::string::npos);
  // A mode the sub-blocks may set too goes on a line of its own.
  EXPECT_NE(text.find("\nG91\n"), std::string::npos) << text;
}

// Inches, absolute arc centres (G90.1), G54's rotary offset none, G53.
const char* kInchProgram = R"(G20 G90 G90.1 G17 G94
G0 X0 Y0 Z1 A0 B10 C0
G1 X1 Y0.5 Z0.2 F20
G2 X2 Y0.5 I1.5 J0.5
G3 X1 Y0.5 Z0.1 I1.5 J0.5 P2
G53 G0 Z1
G18 G2 X1.5 Z1 I1.25 K1
M2
)";

TEST(GcodeEmit, InchesAndAbsoluteCentres) {
  const std::string path = ivm::test::write_temp("emit_inch.ngc", kInchProgram);
  const Timeline in(read_file(path, machine()));
  const ivm::Law law = wavy_law(in.total);
  const std::string text = emit(kInchProgram, law);
  const Timeline out(read_back(text));
  EXPECT_GT(out.pieces.size(), in.pieces.size() + 5) << text;
  expect_same_path(in, out);
  for (const Piece& p : out.pieces) {
    EXPECT_TRUE(p.inches);
    if (p.kind == Kind::arc) {
      EXPECT_TRUE(p.centre_absolute);
    }
  }
  EXPECT_EQ(text.find("G53"), std::string::npos) << text;
}

TEST(GcodeEmit, Rs274AcceptsTheEmittedProgram) {
  REQUIRE_RS274();
  const std::string path = ivm::test::write_temp("emit_rs.ngc", kProgram);
  const Timeline in(read_file(path, machine()));
  for (const char* program : {kProgram, kInchProgram})
    for (const ivm::Law& law : {spin_law({0, 1000}, {0, 0}), wavy_law(in.total)}) {
      const std::string out = ivm::test::write_temp("emit_rs_out.ngc", emit(program, law));
      const ivm::test::Rs274Output run = ivm::test::run_rs274_program(out, kRs274Tools, kRs274Parameters);
      EXPECT_TRUE(run.ok) << run.error << "\n" << ivm::test::read_file(out);
      EXPECT_NE(run.output.find("ARC_FEED"), std::string::npos);
    }
}

// A comment that fits on the original line but not beside the split
// block's longer coordinates goes on a line of its own before it: every
// emitted line stays within the 252 characters LinuxCNC reads.
TEST(GcodeEmit, ALongCommentMovesToItsOwnLine) {
  const std::string comment = "(" + std::string(218, 'x') + ")";
  const std::string program = "G21 G90 G94\nG0 X10 Y0 Z120\nG1 X20 Y3.333 Z121.1 F1200 " + comment + "\nM30\n";
  const ivm::Law law = spin_law({0, 0.3, 0.6, 0.9}, {0, 0.1, 0.2, 0.25});
  const std::string written = emit(program, law);
  std::istringstream lines(written);
  std::string line;
  bool seen = false;
  while (std::getline(lines, line)) {
    EXPECT_LE(line.size(), kMaxLinuxcncLine) << line;
    seen |= line.find(comment) != std::string::npos;
  }
  EXPECT_TRUE(seen) << written;
}

// An arc is never split into sub-arcs whose angle LinuxCNC's planner takes
// from a cosine that has lost its digits: none under 1e-5 rad. The slow arc of 2.5e-6 rad lasts
// 3 s, crossing ten law rows, and is written whole.
TEST(GcodeEmit, NoSubArcUnderTenTimesLinuxcncsCircleFuzz) {
  std::vector<double> ts, phi;
  for (int k = 0; k <= 40; ++k) {
    ts.push_back(0.3 * k);
    phi.push_back(0.01 * k);
  }
  const ivm::Law law = spin_law(ts, phi);
  const std::string written = emit("G21 G90 G94\nG0 X40 Y0 Z120\nG3 X40 Y0.0001 I-40 J0 F0.002\nM30\n", law);
  std::istringstream lines(written);
  std::string line;
  int arcs = 0;
  while (std::getline(lines, line)) arcs += line.find("G3") != std::string::npos;
  EXPECT_EQ(arcs, 1) << written;
}

TEST(GcodeEmit, AnglesNearGimbalLockAndOnTheOtherBranch) {
  // B = 90: only C - A is determined; A is kept, C follows.
  const Rotary prev{12, 89.9, 40};
  const Rotary got = genhex_angles(rotation({12, 90, 40}), prev);
  EXPECT_LE(matrix_gap(rotation(got), rotation({12, 90, 40})), 1e-12);
  EXPECT_DOUBLE_EQ(got.a, 12);
  // B = 100 is the branch (A + 180, 80, C + 180): the nearer one is kept.
  const Rotary far = genhex_angles(rotation({10, 100, 20}), {9, 99, 21});
  EXPECT_NEAR(far.a, 10, 1e-9);
  EXPECT_NEAR(far.b, 100, 1e-9);
  EXPECT_NEAR(far.c, 20, 1e-9);
  // Unwrapped: C near 719 stays near 719.
  const Rotary wound = genhex_angles(rotation({0, 0, 718}), {0, 0, 719});
  EXPECT_NEAR(wound.c, 718, 1e-9);
}

}  // namespace

// Canned cycles and G28 / G30 are written back as the motions they make
// (their codes and R Q L P words dropped): the same path, timed alike, the
// spin law on every motion, and rs274 reads the result.
const char* kCycleProgram = R"(G21 G90 G94 G17
G0 X0 Y0 Z20 A0 B12 C0
G98 G81 X10 Y5 Z-2 R3 F400
X20
G99 G82 X25 Y10 Z-1 R2 P0.4
G83 X30 Y0 Z-6 R2 Q2.5
G73 X35 Y0 Z-4 R1 Q1.5
G80
G0 Z15
G91 G81 X4 Z-3 R-14 L3
G90 G80
G18 G98 G85 X10 Y-4 Z8 R12 F300
G17 G80
G28 Z30
G30
M2
)";

TEST(GcodeEmit, CannedCyclesAndG28AreWrittenAsTheirMotions) {
  const std::string path = ivm::test::write_temp("emit_cycles.ngc", kCycleProgram);
  const Timeline in(read_file(path, machine()));
  ASSERT_GT(in.pieces.size(), 40u);
  for (const ivm::Law& law : {spin_law({0, 1000}, {0, 0}), wavy_law(in.total)}) {
    const std::string text = emit(kCycleProgram, law);
    SCOPED_TRACE(text);
    const Timeline out(read_back(text));
    expect_same_path(in, out);
    for (const Piece& p : out.pieces) EXPECT_FALSE(p.generated) << p.source;
    for (const char* gone : {"G81", "G82", "G83", "G73", "G85", "G28", "G30", " Q", " L3", " R"})
      EXPECT_EQ(text.find(gone), std::string::npos) << gone;
  }
}

TEST(GcodeEmit, Rs274ReadsTheCyclesWrittenBack) {
  REQUIRE_RS274();
  const std::string path = ivm::test::write_temp("emit_cycles_rs.ngc", kCycleProgram);
  const Timeline in(read_file(path, machine()));
  const std::string out = ivm::test::write_temp("emit_cycles_out.ngc", emit(kCycleProgram, wavy_law(in.total)));
  const ivm::test::Rs274Output run = ivm::test::run_rs274_program(out, kRs274Tools, kRs274Parameters);
  EXPECT_TRUE(run.ok) << run.error << "\n" << ivm::test::read_file(out);
}

// What cannot be written back line for line is refused with its line: an
// O-word (a loop, a call, a condition), a parameter, an expression, G88's
// retract by hand.
TEST(GcodeEmit, ProgramsWithControlFlowParametersOrG88AreRefusedAtTheirLine) {
  struct Case {
    const char* program;
    std::size_t line;
  };
  const Case cases[] = {
      {"G21 G90\nG0 X0 Y0 Z5\no100 repeat [2]\nG1 X5 F100\no100 endrepeat\nM2\n", 3},
      {"G21 G90\n#1 = 4\nG0 X#1\nM2\n", 2},
      {"G21 G90\nG0 X[1 + 2]\nM2\n", 2},
      {"G21 G90\nG0 X0 Y0 Z5\no<s> sub\nG1 X1 F100\no<s> endsub\no<s> call\nM2\n", 3},
      {"G21 G90 F100\nG0 X0 Y0 Z5\nG88 X1 Y1 Z-1 R2 P0.5\nM2\n", 3},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.program);
    const std::string path = ivm::test::write_temp("emit_refused.ngc", c.program);
    std::ostringstream out;
    try {
      emit_with_spin(path, machine(), ivm::Law{}, out);
      ADD_FAILURE() << "written back";
    } catch (const GcodeError& e) {
      EXPECT_EQ(e.line(), c.line) << e.what();
    }
  }
}

// The tool axis (the platform's z axis) of a rotation R(A, B, C).
std::array<double, 3> tool_axis(const Rotary& r) {
  const Matrix3 m = rotation(r);
  return {m[0][2], m[1][2], m[2][2]};
}

double axis_angle_degrees(const Rotary& a, const Rotary& b) {
  const auto u = tool_axis(a), v = tool_axis(b);
  const double dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
  const double cross = std::hypot(u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]);
  return std::atan2(cross, dot) * 180 / std::numbers::pi;
}

// The largest angle between the written program's tool axis and the
// original's, over 200 000 instants.
double worst_axis_gap(const Timeline& in, const Timeline& out) {
  double worst = 0;
  for (int k = 0; k <= 200000; ++k) {
    const double t = in.total * k / 200000;
    worst = std::max(worst, axis_angle_degrees(in.rotary(t), out.rotary(t)));
  }
  return worst;
}

// A spin law of about 2 rad/s, rows every 0.37 s: between rows the A B C
// the controller interpolates linearly leave the program's tool axis by up
// to about a degree on a tilted tool, unless the blocks are split.
ivm::Law fast_law(double until) {
  return rows_every_037_s(until, [](double t) { return 1.2 * std::sin(1.7 * t) + 0.4 * t; });
}

TEST(GcodeEmit, TheToolAxisStaysWithinTheToleranceEverywhere) {
  const std::string fiveaxis = ivm::test::read_file(ivm::test::source_path("trajectories/gcode/fiveaxis.ngc"));
  for (const std::string& program : {std::string(kProgram), fiveaxis}) {
    const std::string path = ivm::test::write_temp("emit_axis.ngc", program);
    const Timeline in(read_file(path, machine()));
    const ivm::Law law = fast_law(in.total);
    std::ostringstream unchecked;
    emit_with_spin(path, machine(), law, unchecked, 0);
    // Without the check the axis leaves the program's: what the check is for.
    EXPECT_GT(worst_axis_gap(in, Timeline(read_back(unchecked.str()))), 0.05);
    for (const double tolerance : {0.1, kDefaultAxisTolerance, 0.002}) {
      SCOPED_TRACE("tolerance " + std::to_string(tolerance));
      std::ostringstream written;
      emit_with_spin(path, machine(), law, written, tolerance);
      const Timeline out(read_back(written.str()));
      expect_same_path(in, out);
      EXPECT_LE(worst_axis_gap(in, out), tolerance);
    }
  }
}

// A tolerance no split can reach is refused at the block's line, not written.
TEST(GcodeEmit, AToolAxisThatCannotBeKeptIsRefusedAtItsLine) {
  const std::string program = "G21 G90 G94\nG0 X0 Y0 Z5\nG1 X10 A30 B70 C50 F600\nM2\n";
  const std::string path = ivm::test::write_temp("emit_axis_bad.ngc", program);
  std::ostringstream out;
  try {
    emit_with_spin(path, machine(), fast_law(10), out, 1e-12);
    ADD_FAILURE() << "written";
  } catch (const GcodeError& e) {
    EXPECT_EQ(e.line(), 3u) << e.what();
    EXPECT_NE(std::string(e.what()).find("tool axis"), std::string::npos) << e.what();
  }
}
