// Differential fuzzer of `ivmotion gcode`: random programs of every kind of
// block the reader takes (lines, rapid moves, arcs and helices in the three
// planes with I J K or R and P turns, rotary moves alone or with X Y Z,
// dwells short and very long, G20/G21, G90/G91, G93/G94, G54 .. G59.3, G43
// H / G49, G53), each judged twice:
//  1. its path against LinuxCNC's rs274 (tests/support/rs274_oracle.hpp):
//     the same motions, end points, centres, feeds, and each block's
//     duration recomputed here from rs274's numbers (a rotary-only move
//     timed along a rounding of X Y Z lasted 1e-16 s instead of seconds);
//  2. its verdicts on a machine (the seed Gough machine, strokes; the
//     LinuxCNC hexapod, strokes and leg speeds) against a dense long-double
//     evaluation of the legs, here and independently of the spec language
//     (tests/support/gcode_machines.hpp's geometry): a block called safe
//     has no sample where the nominal legs, or the legs at the tolerance
//     corner that pushes each one outward (inward), pass a stroke, and no
//     sample whose leg speed (over the block's duration computed here from
//     its own numbers) passes the limit; a block called violated has a
//     sample within a sampling step of a broken bound.
// A fixed number of questions (IVM_FUZZ_GCODE_QUESTIONS, IVM_FUZZ_GCODE_SEED
// for longer runs); question k is generated from seed + k alone, so a failure
// prints the seed that reproduces it.
#include "gcode/reader.hpp"
#include "support/gcode_machines.hpp"
#include "support/mpfr_reference.hpp"
#include "support/rs274_oracle.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace {

using ivm::gcode::Piece;
using ivm::test::MachineModel;
using ivm::test::Random;
using nlohmann::json;

constexpr std::size_t kDefaultQuestions = ivm::test::kSanitized ? 50 : 200;

constexpr int kSamples = 400;  // per block, for the dense evaluation
constexpr double kMmPerInch = 25.4;

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? v : fallback;
}

// ---- the generator ------------------------------------------------------------------

// A number with 4 decimals, as a CAM post writes it.
std::string num(double x) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4f", x);
  std::string s = buf;
  if (s == "-0.0000") s = "0.0000";
  return s;
}

// The program text and what it was made to exercise.
struct Program {
  std::string text;
  bool long_dwell = false, frame_change = false, arcs = false, rotary_only = false;
};

// Writes random blocks. It tracks only what validity needs: the units (for
// magnitudes), G93 (F on every feed block) and the plane; arcs are written
// in G91, where their end and centre are offsets from where they start, so
// the generator need not know the position.
class Generator {
 public:
  Generator(Random& r, bool linuxcnc) : r_(r), linuxcnc_(linuxcnc) {}

  Program program() {
    Program p;
    out_ = "%\n(fuzz)\nG21 G90 G94 G17 F" + std::to_string(300 + r_.pick(2000)) + "\n";
    const int blocks = 3 + r_.pick(12);
    for (int k = 0; k < blocks; ++k) block(p);
    out_ += r_.pick(3) == 0 ? "%\n" : "M2\n";
    p.text = out_;
    return p;
  }

 private:
  double scale() const { return inches_ ? 1 / kMmPerInch : 1.0; }
  double length(double mm) { return r_.uniform(-mm, mm) * scale(); }
  std::string feed() {
    if (inverse_) return " F" + num(r_.uniform(0.5, 60));
    if (r_.pick(4) == 0) return " F" + num((linuxcnc_ ? r_.uniform(200, 4500) : r_.uniform(50, 3000)) * scale());
    return "";
  }
  std::string rotary(bool always) {
    std::string s;
    const char* axes[3] = {"A", "B", "C"};
    for (int i = 0; i < 3; ++i)
      if (always ? r_.pick(2) == 0 || (i == 2 && s.empty()) : r_.pick(5) == 0)
        s += std::string(" ") + axes[i] + num(i < 2 ? r_.uniform(-6, 6) : r_.uniform(-40, 40));
    return s;
  }
  std::string xyz(double reach) {
    std::string s;
    const char* axes[3] = {"X", "Y", "Z"};
    for (int i = 0; i < 3; ++i)
      if (r_.pick(3) != 0) s += std::string(" ") + axes[i] + num(length(reach));
    return s;
  }

  void block(Program& p) {
    switch (r_.pick(14)) {
      case 0: case 1: case 2: line("G1", p); break;
      case 3: line("G0", p); break;
      case 4: case 5: arc(p); break;
      case 6: dwell(p); break;
      case 7: rotary_move(p); break;
      case 8: frame(p); break;
      case 9: units(); break;
      case 10: feed_mode(); break;
      case 11: plane(); break;
      case 12: machine_move(); break;
      default: out_ += "M3 S" + std::to_string(1000 + r_.pick(9000)) + "\n"; break;
    }
  }
  void line(const char* code, Program&) {
    std::string words = xyz(50) + rotary(false);
    if (words.empty()) words = " X" + num(length(50));
    const bool feed_move = std::string(code) == "G1";
    out_ += std::string("G90 ") + code + words + (feed_move ? feed() : "") + "\n";
  }
  // G53. Not after a change of units with a tool length on: the standalone
  // rs274 (saicanon) re-reads the tool length unconverted there and puts a
  // G53 move off by it (LinuxCNC's emccanon converts it; so does the reader).
  void machine_move() {
    if (tool_units_ >= 0 && tool_units_ != inches_) return;
    out_ += "G90 G53 G0" + xyz(40) + "\n";
  }
  void rotary_move(Program& p) {
    p.rotary_only = true;
    const bool rapid = r_.pick(4) == 0;
    out_ += std::string(rapid ? "G90 G0" : "G90 G1") + rotary(true) + (rapid ? "" : feed()) + "\n";
  }
  // An arc in G91: the centre at offset c from the start, the end on the
  // circle at an angle; R arcs by their chord; helices; P turns.
  void arc(Program& p) {
    p.arcs = true;
    static const char* first[3] = {"X", "Z", "Y"};   // G17, G18, G19: the plane's first axis
    static const char* second[3] = {"Y", "X", "Z"};
    static const char* normal[3] = {"Z", "Y", "X"};
    static const char* off1[3] = {"I", "K", "J"};
    static const char* off2[3] = {"J", "I", "K"};
    const double r = r_.uniform(0.5, 15) * scale();
    const double a0 = r_.uniform(0, 2 * M_PI), sweep = r_.uniform(0.05, 2 * M_PI - 0.05);
    const double cu = -r * std::cos(a0), cv = -r * std::sin(a0);  // centre from the start
    const bool ccw = r_.pick(2) == 0;
    const double a1 = a0 + (ccw ? sweep : -sweep);
    double eu = cu + r * std::cos(a1), ev = cv + r * std::sin(a1);
    std::string s = std::string("G91 ") + (ccw ? "G3" : "G2");
    const int kind = r_.pick(6);
    if (kind == 0) {  // a full circle, maybe several turns
      s += std::string(" ") + first[plane_] + "0 " + second[plane_] + "0 " + off1[plane_] + num(cu) + " " +
           off2[plane_] + num(cv);
      if (r_.pick(2) == 0) s += " P" + std::to_string(2 + r_.pick(2));
    } else if (kind == 1) {  // R form, the short or the long arc
      const double chord = std::hypot(eu, ev);
      const double radius = std::max(chord / 2 * (1 + r_.uniform(0.01, 1)), 0.01 * scale());
      s += std::string(" ") + first[plane_] + num(eu) + " " + second[plane_] + num(ev) + " R" +
           num(r_.pick(3) == 0 ? -radius : radius);
    } else {
      s += std::string(" ") + first[plane_] + num(eu) + " " + second[plane_] + num(ev) + " " + off1[plane_] + num(cu) +
           " " + off2[plane_] + num(cv);
      if (kind == 2) s += std::string(" ") + normal[plane_] + num(length(10));  // a helix
    }
    if (r_.pick(4) == 0) s += rotary(false);
    out_ += s + feed() + "\nG90\n";
  }
  void dwell(Program& p) {
    const int k = r_.pick(5);
    if (k >= 3) p.long_dwell = true;
    const char* times[5] = {"0.25", "1.5", "0.1", "1000000", "68719476736"};
    const std::string g4 = std::string("G4 P") + times[k];
    // Sometimes with a short, fast move on the same line: two blocks.
    if (r_.pick(3) == 0)
      out_ += g4 + " G91 G1 X" + num(r_.uniform(0.001, 0.02) * scale()) + feed() + "\nG90\n";
    else
      out_ += g4 + "\n";
  }
  void frame(Program& p) {
    p.frame_change = true;
    switch (r_.pick(4)) {
      case 0: out_ += "G5" + std::to_string(4 + r_.pick(6)) + "\n"; break;
      case 1: out_ += "G59." + std::to_string(1 + r_.pick(3)) + "\n"; break;
      case 2:
        out_ += "G43 H1\n";
        tool_units_ = inches_;
        break;
      default:
        out_ += "G49\n";
        tool_units_ = -1;
        break;
    }
  }
  void units() {
    inches_ = r_.pick(2) == 0;
    out_ += std::string(inches_ ? "G20" : "G21") + (inverse_ ? "" : " F" + num(800 * scale())) + "\n";
  }
  void feed_mode() {
    inverse_ = !inverse_;
    out_ += inverse_ ? "G93\n" : "G94 F" + num(1000 * scale()) + "\n";
  }
  void plane() {
    plane_ = r_.pick(3);
    out_ += plane_ == 0 ? "G17\n" : plane_ == 1 ? "G18\n" : "G19\n";
  }

  Random& r_;
  bool linuxcnc_;
  std::string out_;
  bool inches_ = false, inverse_ = false;
  int plane_ = 0;
  int tool_units_ = -1;  // the units G43 was given in (0 mm, 1 inch), -1 without
};

// ---- oracle 1: the path, against rs274 ----------------------------------------------

// A block's duration recomputed from rs274's numbers (4 decimals): the XYZ
// length over the feed, or, when X Y Z do not move in its output, the rotary
// travel over F in degrees per minute; with the error of its 4-decimal
// rounding.
struct Expected {
  double seconds = 0, error = 0;
};

// An arc's length from rs274's numbers as LinuxCNC's planner times it: the
// radii from its centre to the start and to the end, the sweep from the
// start's angle to the end's in its direction plus its extra turns, the
// planner's fit of the spiral's planar length (the mean of sqrt(r^2 + k^2)
// at both ends times the sweep, k = (r1 - r0) / sweep), the normal axis's
// travel (a helix); with the error that 4 decimals leave in it.
std::pair<double, double> arc_length(const ivm::test::OracleMotion& m, const ivm::gcode::Point3& from) {
  const double s[3] = {from.x, from.y, from.z}, e[3] = {m.end.x, m.end.y, m.end.z},
               c[3] = {m.centre.x, m.centre.y, m.centre.z};
  const int u = m.plane == ivm::gcode::Plane::xy ? 0 : m.plane == ivm::gcode::Plane::zx ? 2 : 1;
  const int v = m.plane == ivm::gcode::Plane::xy ? 1 : m.plane == ivm::gcode::Plane::zx ? 0 : 2;
  const int w = 3 - u - v;
  const double r = std::hypot(s[u] - c[u], s[v] - c[v]);
  const double a0 = std::atan2(s[v] - c[v], s[u] - c[u]), a1 = std::atan2(e[v] - c[v], e[u] - c[u]);
  double sweep = m.turn > 0 ? a1 - a0 : a0 - a1;
  while (sweep <= 0) sweep += 2 * M_PI;
  const double printed = ivm::test::kRs274Printed * m.scale;
  if (std::hypot(e[u] - s[u], e[v] - s[v]) < 10 * printed) sweep = 2 * M_PI;  // a full turn, as LinuxCNC runs it
  sweep += (std::abs(m.turn) - 1) * 2 * M_PI;
  const double dw = e[w] - s[w];
  const double r1 = std::hypot(e[u] - c[u], e[v] - c[v]), k = (r1 - r) / sweep;
  const double planar = r == r1 ? r * sweep : sweep * (std::hypot(r, k) + std::hypot(r1, k)) / 2;
  const double length = std::hypot(planar, dw);
  // 4 decimals move the radius by 2 printed units and each angle by
  // 2 printed / r.
  const double error = 4 * printed * sweep + 8 * printed + 4 * printed * (r > 0 ? r / std::max(r, printed) : 1);
  return {length, error};
}

// `from_printed` is how far the start's printed coordinates may be off (in
// mm: the previous motion's units).
Expected oracle_duration(const ivm::test::OracleMotion& m, const ivm::gcode::Point3& from,
                         const ivm::gcode::Rotary& rot_from, double from_printed, const ivm::gcode::Options& o,
                         const Piece& p) {
  Expected e;
  if (m.call == "DWELL") {
    e.seconds = m.dwell;
    e.error = ivm::test::kRs274Printed;
    return e;
  }
  const double dx = m.end.x - from.x, dy = m.end.y - from.y, dz = m.end.z - from.z;
  const double printed = std::max(ivm::test::kRs274Printed * m.scale, from_printed);  // per coordinate, mm
  double xyz = std::sqrt(dx * dx + dy * dy + dz * dz);
  double arc_error = 0;
  if (m.call == "ARC_FEED") {
    const auto [length, error] = arc_length(m, from);
    xyz = length;
    arc_error = error;
  }
  const double rot = std::sqrt((m.rotary.a - rot_from.a) * (m.rotary.a - rot_from.a) +
                               (m.rotary.b - rot_from.b) * (m.rotary.b - rot_from.b) +
                               (m.rotary.c - rot_from.c) * (m.rotary.c - rot_from.c));
  const bool rotary_only = xyz <= 4 * printed && rot > 0;
  // In G93 too the planner moves at the rate rs274 sets (length x F, or
  // LinuxCNC's floor of 0.1 units per minute), in program units.
  const double rate = m.call == "STRAIGHT_TRAVERSE" ? (rotary_only ? o.rapid_rotary_feed : o.rapid_feed)
                                                    : (rotary_only ? m.rate : m.rate * m.scale);
  if (p.feed_mode == ivm::gcode::FeedMode::inverse_time && m.rate > 0.1 + 1e-9 && m.call != "ARC_FEED") {
    // Above the floor the rate is length x F with rs274's own length, the
    // length the planner runs: 1/F. (An arc's planned length may differ from
    // the interpreter's: it runs its own at rs274's rate, below.)
    e.seconds = (xyz > 0 || rot > 0) ? 60 / p.f_word : 0;
    e.error = 1e-9 * e.seconds;
    return e;
  }
  if (!(rate > 0)) return e;
  e.seconds = 60 * (rotary_only ? rot : xyz) / rate;
  e.error = 60 * (4 * (rotary_only ? ivm::test::kRs274Printed : printed) + arc_error) / rate + 1e-9 * e.seconds;
  // The 4 decimals of rs274's feed.
  if (p.feed_mode == ivm::gcode::FeedMode::inverse_time) e.error += e.seconds * ivm::test::kRs274Printed / m.rate;
  return e;
}

std::vector<std::string> path_problems(const std::string& file, const std::vector<Piece>& pieces) {
  const ivm::test::OracleRun run = ivm::test::run_rs274(file, true);
  if (!run.ok) return {"rs274 rejects what the reader reads: " + run.error};
  std::vector<std::string> out = ivm::test::oracle_differences("fuzz", pieces, run);
  if (!out.empty()) return out;
  const ivm::gcode::Options o = ivm::test::oracle_machine_options(true);
  ivm::gcode::Point3 from = pieces.empty() ? ivm::gcode::Point3{} : pieces[0].start;
  ivm::gcode::Rotary rot_from = pieces.empty() ? ivm::gcode::Rotary{} : pieces[0].rotary_start;
  double from_printed = 0;  // the machine starts where the reader says, exactly
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Expected e = oracle_duration(run.motions[i], from, rot_from, from_printed, o, pieces[i]);
    // A block that moves by less than rs274 can print is timed either way.
    const bool tiny = pieces[i].path_length < 1e-3 && !pieces[i].path_in_degrees;
    if (!tiny && std::fabs(pieces[i].duration - e.seconds) > e.error)
      out.push_back("line " + std::to_string(pieces[i].line) + " '" + pieces[i].source + "': duration " +
                    std::to_string(pieces[i].duration) + " s, rs274's numbers give " + std::to_string(e.seconds) +
                    " s");
    if (run.motions[i].call != "DWELL") {
      from = run.motions[i].end;
      rot_from = run.motions[i].rotary;
      from_printed = ivm::test::kRs274Printed * run.motions[i].scale;
    }
  }
  return out;
}

// ---- oracle 2: the verdicts, against dense long-double legs -----------------------------

using LVec = std::array<long double, 3>;

// R = Rz(c) Ry(b) Rx(a), angles in degrees, in long double.
std::array<LVec, 3> rotation(long double a, long double b, long double c) {
  const long double k = 3.14159265358979323846264338327950288L / 180;
  a *= k, b *= k, c *= k;
  const long double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b), cc = std::cos(c),
                    sc = std::sin(c);
  return {{{cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa},
           {sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa},
           {-sb, cb * sa, cb * ca}}};
}

// The legs at a pose, nominal and at the tolerance corners: `dir` = +1 puts
// every joint-centre and control error where it lengthens each leg to first
// order, -1 where it shortens it, 0 none (an admissible value of the
// machine's uncertain ranges each way).
std::array<long double, 6> legs(const MachineModel& m, const ivm::gcode::Point3& g, const ivm::gcode::Rotary& abc,
                                int dir, long double tol_joint, long double tol_control) {
  const auto r = rotation(abc.a, abc.b, abc.c);
  const long double gg[3] = {g.x, g.y, g.z};
  LVec c{};
  for (int k = 0; k < 3; ++k)
    c[k] = m.origin[k] + gg[k] * m.unit_per_mm + r[k][2] * m.tool_length_mm * m.unit_per_mm;
  std::array<long double, 6> rho{};
  for (int i = 0; i < 6; ++i) {
    LVec l{};
    for (int k = 0; k < 3; ++k)
      l[k] = c[k] + r[k][0] * m.b[i][0] + r[k][1] * m.b[i][1] + r[k][2] * m.b[i][2] - m.a[i][k];
    if (dir != 0) {
      const long double n = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
      LVec u{l[0] / n, l[1] / n, l[2] / n}, eb{};
      // The platform error eb enters rotated: its worst corner follows R^T u.
      for (int k = 0; k < 3; ++k) eb[k] = tol_joint * dir * (r[0][k] * u[0] + r[1][k] * u[1] + r[2][k] * u[2] > 0 ? 1 : -1);
      for (int k = 0; k < 3; ++k) {
        const long double s = u[k] > 0 ? 1 : -1;
        l[k] += dir * s * (tol_control + tol_joint) + r[k][0] * eb[0] + r[k][1] * eb[1] + r[k][2] * eb[2];
      }
    }
    rho[i] = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
  }
  return rho;
}

// The machine's tolerances in its robot unit: joint centres and control.
struct Tolerances {
  long double joint, control;
};
Tolerances tolerances_of(const MachineModel& m) {
  if (m.file.find("linuxcnc") != std::string::npos) return {1e-3L, 4e-4L};
  return {1e-4L, 1e-5L};
}

// The block's own duration from its numbers, in long double (as the
// reader's Durations say): what its leg speeds are per second of.
long double own_duration(const Piece& p) {
  if (p.kind == ivm::gcode::Kind::dwell) return p.dwell;
  if (!(p.duration > 0)) return 0;
  // G93: 1/F minutes, unless timed as its path over the interpreter's feed.
  if (p.feed_mode == ivm::gcode::FeedMode::inverse_time && !p.inverse_time_by_rate) return 60.0L / p.rate;
  long double len;
  if (p.path_in_degrees) {
    const long double da = p.rotary_end.a - p.rotary_start.a, db = p.rotary_end.b - p.rotary_start.b,
                      dc = p.rotary_end.c - p.rotary_start.c;
    len = std::sqrt(da * da + db * db + dc * dc);
  } else if (p.kind == ivm::gcode::Kind::arc) {
    len = p.path_length;  // the planner's length of the spiral with the normal travel, as LinuxCNC times it
  } else {
    const long double dx = static_cast<long double>(p.end.x) - p.start.x, dy = static_cast<long double>(p.end.y) - p.start.y,
                      dz = static_cast<long double>(p.end.z) - p.start.z;
    len = std::sqrt(dx * dx + dy * dy + dz * dz);
  }
  const long double rate = p.rate_inches ? static_cast<long double>(p.rate) * 25.4L : p.rate;
  return 60 * len / rate;
}

struct Dense {
  long double beyond = -INFINITY;   // largest excess of a stroke, nominal or at a corner, robot unit
  long double nominal = -INFINITY;  // ... of the nominal legs alone
  long double step = 0;             // largest change of a nominal leg between two samples
  long double speed = 0;            // largest nominal leg speed, robot unit per second
};

Dense dense(const MachineModel& m, const Piece& p) {
  const Tolerances t = tolerances_of(m);
  Dense d;
  std::array<long double, 6> prev{};
  const long double seconds = own_duration(p);
  for (int k = 0; k <= kSamples; ++k) {
    const double s = static_cast<double>(k) / kSamples;
    const auto g = ivm::gcode::position_at(p, s);
    const auto r = ivm::gcode::rotary_at(p, s);
    const auto nominal = legs(m, g, r, 0, t.joint, t.control);
    const auto up = legs(m, g, r, 1, t.joint, t.control);
    const auto down = legs(m, g, r, -1, t.joint, t.control);
    for (int i = 0; i < 6; ++i) {
      d.nominal = std::max({d.nominal, nominal[i] - m.rho_max, m.rho_min - nominal[i]});
      d.beyond = std::max({d.beyond, d.nominal, up[i] - m.rho_max, m.rho_min - down[i]});
      if (k > 0) d.step = std::max(d.step, std::fabs(nominal[i] - prev[i]));
    }
    prev = nominal;
    // Leg speeds by a central difference over the block's own duration.
    if (seconds > 0 && k > 0 && k < kSamples) {
      const double h = 1e-4;
      const auto a = legs(m, ivm::gcode::position_at(p, s - h), ivm::gcode::rotary_at(p, s - h), 0, 0, 0);
      const auto b = legs(m, ivm::gcode::position_at(p, s + h), ivm::gcode::rotary_at(p, s + h), 0, 0, 0);
      for (int i = 0; i < 6; ++i) d.speed = std::max(d.speed, std::fabs(b[i] - a[i]) / (2 * h * seconds));
    }
  }
  return d;
}

std::vector<ivm::gcode::Piece> read_for(const std::string& file, const MachineModel& m) {
  ivm::gcode::Options o;
  o.rapid_feed = m.rapid_feed;
  o.rapid_rotary_feed = m.rapid_rotary_feed;
  if (m.tool_1 > 0) o.tool_lengths[1] = m.tool_1;
  o.work_offsets[1].linear.z = m.g55_z;
  return ivm::gcode::read_file(file, o);
}

bool is_speed(const std::string& name) { return name.rfind("leg_speed", 0) == 0; }

struct Tally {
  std::size_t questions = 0, rejected = 0, long_dwells = 0, frame_changes = 0, arcs = 0, rotary_only = 0;
  std::size_t safe_blocks = 0, violated_blocks = 0, unknown_blocks = 0;
  std::vector<std::string> failures;
  std::size_t first_failure = 0;  // the question it came at (1-based), 0: none
};

std::vector<std::string> verdict_problems(const std::string& file, const MachineModel& m, Tally& t) {
  std::vector<std::string> out;
  const auto r = ivm::test::run_ivmotion("gcode '" + file + "' --machine '" + ivm::test::source_path(m.file) +
                                         "' --json - --max-boxes 20000");
  if (r.exit_code < 0 || r.exit_code > 2) return {"exit " + std::to_string(r.exit_code) + ": " + r.err};
  const json j = json::parse(r.out, nullptr, false);
  if (j.is_discarded()) return {"no JSON: " + r.out.substr(0, 300)};
  const std::vector<Piece> pieces = read_for(file, m);
  if (j["blocks"].size() != pieces.size()) return {"blocks in the report differ from the reader's"};
  const bool speeds = m.file.find("linuxcnc") != std::string::npos;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const Piece& p = pieces[k];
    const Dense d = dense(m, p);
    bool strokes_safe = true, strokes_violated = false, speed_safe = true, speed_violated = false;
    for (const json& c : j["blocks"][k]["constraints"]) {
      const std::string name = c["name"];
      const std::string v = c["verdict"];
      (is_speed(name) ? speed_safe : strokes_safe) &= v == "safe";
      (is_speed(name) ? speed_violated : strokes_violated) |= v == "violated";
    }
    const std::string verdict = j["blocks"][k]["verdict"];
    (verdict == "safe" ? t.safe_blocks : verdict == "violated" ? t.violated_blocks : t.unknown_blocks)++;
    const std::string where = "line " + std::to_string(p.line) + " '" + p.source + "'";
    const long double rel = 1e-12L * m.rho_max;  // what long double evaluation cannot tell apart
    if (strokes_safe && d.beyond > rel)
      out.push_back(where + ": called safe, a leg passes a stroke by " + std::to_string(static_cast<double>(d.beyond)));
    // A violated stroke needs some nominal sample within the tolerances'
    // reach and a sampling step of a bound.
    if (strokes_violated && d.nominal < -(m.tolerance_reach + d.step + rel))
      out.push_back(where + ": called violated, every leg stays " + std::to_string(static_cast<double>(-d.nominal)) +
                    " inside its strokes");
    if (speeds && speed_safe && d.speed > 2.0L * (1 + 1e-9L))
      out.push_back(where + ": leg speeds called safe, the fastest leg runs at " +
                    std::to_string(static_cast<double>(d.speed)) + " in/s");
    if (speeds && speed_violated && d.speed < 2.0L * 0.8L)
      out.push_back(where + ": leg speeds called violated, the fastest leg runs at " +
                    std::to_string(static_cast<double>(d.speed)) + " in/s");
  }
  return out;
}

// ---- running ----------------------------------------------------------------------------

void question(std::uint64_t seed, Tally& t) {
  Random r(seed);
  const bool linuxcnc = seed % 2 == 1;
  Generator gen(r, linuxcnc);
  const Program prog = gen.program();
  const std::string file = ivm::test::write_temp("fuzz.ngc", prog.text);
  ++t.questions;
  t.long_dwells += prog.long_dwell;
  t.frame_changes += prog.frame_change;
  t.arcs += prog.arcs;
  t.rotary_only += prog.rotary_only;
  auto fail = [&](const std::string& what) {
    if (!t.first_failure) t.first_failure = t.questions;
    t.failures.push_back("seed " + std::to_string(seed) + ": " + what + "\n" + prog.text);
  };
  std::vector<Piece> pieces;
  try {
    pieces = ivm::gcode::read_file(file, ivm::test::oracle_machine_options(true));
  } catch (const ivm::gcode::GcodeError& e) {
    // The generator writes only what LinuxCNC reads: the reader must too
    // (unless rs274 refuses it as well).
    const ivm::test::OracleRun run = ivm::test::run_rs274(file, true);
    if (run.ok) fail("the reader refuses what rs274 reads: " + e.format());
    ++t.rejected;
    return;
  }
  for (const std::string& p : path_problems(file, pieces)) fail(p);
  const MachineModel m = linuxcnc ? ivm::test::linuxcnc_machine() : ivm::test::seed_machine();
  for (const std::string& p : verdict_problems(file, m, t)) fail(p);
}

}  // namespace

TEST(FuzzGcode, RandomProgramsAgreeWithRs274AndDenseLegs) {
  REQUIRE_RS274();
  const std::uint64_t seed = std::stoull(env_or("IVM_FUZZ_GCODE_SEED", "20261222"));
  const std::size_t n = std::stoull(env_or("IVM_FUZZ_GCODE_QUESTIONS", std::to_string(kDefaultQuestions)));
  Tally t;
  const auto start = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0; k < n && t.failures.size() < 20; ++k) question(seed + k, t);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[fuzz-gcode] seed %llu: %zu questions in %.1f s (%.2f questions/s); %zu with long dwells, %zu with frame "
              "changes, %zu with arcs, %zu with rotary-only moves, %zu rejected by both; blocks safe %zu, violated %zu, "
              "unknown %zu; failures %zu (the first at question %zu)\n",
              static_cast<unsigned long long>(seed), t.questions, seconds, t.questions / seconds, t.long_dwells,
              t.frame_changes, t.arcs, t.rotary_only, t.rejected, t.safe_blocks, t.violated_blocks, t.unknown_blocks,
              t.failures.size(), t.first_failure);
  for (const std::string& f : t.failures) ADD_FAILURE() << f;
  // The generator must keep reaching what it is for.
  EXPECT_GT(t.long_dwells, t.questions / 10);
  EXPECT_GT(t.frame_changes, t.questions / 10);
  EXPECT_GT(t.arcs, t.questions / 10);
  EXPECT_GT(t.rotary_only, t.questions / 10);
  EXPECT_LT(t.rejected, t.questions / 4);
  EXPECT_GT(t.safe_blocks, t.questions);
  EXPECT_GT(t.violated_blocks, t.questions / 10);
}
