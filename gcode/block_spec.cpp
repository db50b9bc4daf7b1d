#include "gcode/block_spec.hpp"

#include "gcode/plane.hpp"

#include <fmt/core.h>

#include <cmath>
#include <functional>
#include <stdexcept>

namespace ivm::gcode {

namespace {

// The parameters of each shape, in the order block_parameters gives them.
const std::vector<std::string> kLineNames = {"x0", "y0", "z0", "x1", "y1", "z1",
                                             "a0", "b0", "c0", "a1", "b1", "c1"};
// u, v: the plane's first and second coordinates (its centre), w its normal;
// the radius goes from r0 to r1 and the angle from angle0 by `turn` (signed
// sweep, radians) over the block.
const std::vector<std::string> kArcNames = {"cu", "cv", "r0", "r1", "angle0", "turn", "w0", "w1",
                                            "a0", "b0", "c0", "a1", "b1", "c1"};

// The program axes by index (0 X, 1 Y, 2 Z), as the spec names them.
constexpr const char* kProgramAxes[3] = {"gx", "gy", "gz"};

// The plane of an arc's shape (the inverse of shape_of).
Plane plane_of(Shape s) {
  switch (s) {
    case Shape::arc_zx: return Plane::zx;
    case Shape::arc_yz: return Plane::yz;
    default: return Plane::xy;
  }
}

// A double as a literal the spec encloses: 17 significant digits identify it.
std::string literal(double x) {
  if (!std::isfinite(x)) throw std::invalid_argument("block spec: a non-finite number");
  const std::string s = fmt::format("{:.17g}", x);
  return x < 0 ? "(" + s + ")" : s;
}

// How a block's duration follows from its numbers (the reader's timing,
// reader.hpp "Durations").
enum class Timing {
  instant,       // it moves nothing: the placeholder 1 s
  dwell,         // P seconds
  inverse_time,  // G93: 1/F minutes
  line,          // XYZ length of a line over the rate
  arc,           // sqrt((r0 turn)^2 + (w1 - w0)^2) over the rate
  rotary,        // the rotary axes' travel (degrees) over the rate
};

Timing timing_of(const Piece& p) {
  if (!(p.duration > 0)) return Timing::instant;
  if (p.kind == Kind::dwell) return Timing::dwell;
  if (p.feed_mode == FeedMode::inverse_time && !p.inverse_time_by_rate) return Timing::inverse_time;
  if (p.path_in_degrees) return Timing::rotary;
  return p.kind == Kind::arc ? Timing::arc : Timing::line;
}

// The components whose Euclidean norm is the timed path, as (end, start)
// parameter pairs, or for an arc's turn the product r0 * turn.
std::vector<std::pair<std::string, std::string>> path_terms(Timing t) {
  switch (t) {
    case Timing::line: return {{"x1", "x0"}, {"y1", "y0"}, {"z1", "z0"}};
    case Timing::rotary: return {{"a1", "a0"}, {"b1", "b0"}, {"c1", "c0"}};
    case Timing::arc: return {{"r0*turn", ""}, {"w1", "w0"}};
    default: return {};
  }
}

// An arc's planar length as LinuxCNC's planner times it (its fit of the
// spiral's arc length): r0 x turn for a circle, else the mean of
// sqrt(r^2 + k^2) at both ends times the turn, k = (r1 - r0) / turn.
std::string arc_planar_text(const Piece& p, const std::function<std::string(const std::string&)>& v) {
  if (p.radius == p.end_radius) return v("r0") + "*" + v("turn");
  const std::string k = "sqr((" + v("r1") + " - " + v("r0") + ")/" + v("turn") + ")";
  return v("turn") + "*(sqrt(sqr(" + v("r0") + ") + " + k + ") + sqrt(sqr(" + v("r1") + ") + " + k + "))/2";
}

}  // namespace

Interval arc_planar_length(const Piece& p, const Interval& r0, const Interval& r1, const Interval& turn) {
  RoundingUpward up;
  if (p.radius == p.end_radius) return r0 * turn;
  const Interval k = sqr((r1 - r0) / turn);
  return turn * (sqrt(sqr(r0) + k) + sqrt(sqr(r1) + k)) / Interval(2.0);
}

namespace {

// The duration written from the block's numbers, `v` giving each one's text.
std::string duration_formula(const Piece& p, const std::function<std::string(const std::string&)>& v) {
  const Timing t = timing_of(p);
  switch (t) {
    case Timing::instant: return "1";
    case Timing::dwell: return literal(p.dwell);
    case Timing::inverse_time: return "60/" + literal(p.rate);
    default: break;
  }
  std::string sum;
  for (const auto& [a, b] : path_terms(t)) {
    const std::string term = !b.empty() ? v(a) + " - " + v(b) : arc_planar_text(p, v);
    sum += (sum.empty() ? "sqr(" : " + sqr(") + term + ")";
  }
  const std::string rate = p.rate_inches ? "(" + literal(p.rate) + "*25.4)" : literal(p.rate);
  return "60*sqrt(" + sum + ")/" + rate;
}

// The lets of a shape and T's declaration, each number written by `v` (a
// literal or a parameter name). `time_decl` declares T.
std::string formulas(Shape shape, const std::function<std::string(const std::string&)>& v,
                     const std::string& time_decl) {
  std::string s = time_decl + "\nlet\n";
  auto lerp = [&](const std::string& a, const std::string& b) {
    return v(a) + " + (" + v(b) + " - " + v(a) + ")*gcode_s";
  };
  const char* rotary_names[3][3] = {{"ga", "a0", "a1"}, {"gb", "b0", "b1"}, {"gc", "c0", "c1"}};
  // The fraction of the block done at T.
  s += "  gcode_s = T/gcode_d;\n";
  if (shape == Shape::line) {
    for (const char* axis : {"x", "y", "z"})
      s += fmt::format("  g{} = {} unit \"mm\";\n", axis, lerp(std::string(axis) + "0", std::string(axis) + "1"));
  } else {
    // The program axes that play u, v, w in the arc's plane.
    const auto [iu, iv, iw] = plane_axes(plane_of(shape)).axes;
    const char *u = kProgramAxes[iu], *vv = kProgramAxes[iv], *w = kProgramAxes[iw];
    s += "  gcode_r = " + lerp("r0", "r1") + " unit \"mm\";\n";
    s += "  gcode_angle = " + v("angle0") + " + " + v("turn") + "*gcode_s unit \"rad\";\n";
    s += fmt::format("  {} = {} + gcode_r*cos(gcode_angle) unit \"mm\";\n", u, v("cu"));
    s += fmt::format("  {} = {} + gcode_r*sin(gcode_angle) unit \"mm\";\n", vv, v("cv"));
    s += fmt::format("  {} = {} unit \"mm\";\n", w, lerp("w0", "w1"));
  }
  for (const auto& r : rotary_names) s += fmt::format("  {} = {} unit \"deg\";\n", r[0], lerp(r[1], r[2]));
  return s;
}

std::string spin_declaration(Spin spin) {
  return spin == Spin::zero ? "constants\n  gspin = 0 unit \"rad\";\n\n" : "free\n  gspin in [-pi, pi] unit \"rad\";\n\n";
}

std::string include_line(const std::string& machine_path) {
  if (machine_path.find('"') != std::string::npos || machine_path.find('\n') != std::string::npos)
    throw std::invalid_argument("machine path '" + machine_path + "' cannot be written in an include");
  return "\ninclude \"" + machine_path + "\";\nend\n";
}

// A comment that the spec parser reads whatever the block held.
std::string comment_text(const std::string& text) {
  std::string out;
  for (const char c : text) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return out;
}

// sqrt(sum of squares of `terms`) enclosed, with bounds that cannot
// underflow to 0: the norm lies between the largest |term| and their sum.
Interval norm_of(const std::vector<Interval>& terms) {
  Interval squares(0.0), largest(0.0), sum(0.0);
  for (const Interval& x : terms) {
    const Interval a = abs(x);
    squares += sqr(x);
    largest = max(largest, a);
    sum += a;
  }
  return intersect(sqrt(squares), Interval(largest.lo(), sum.hi()));
}

}  // namespace

Shape shape_of(const Piece& piece) {
  if (piece.kind != Kind::arc) return Shape::line;
  switch (piece.plane) {
    case Plane::xy: return Shape::arc_xy;
    case Plane::zx: return Shape::arc_zx;
    case Plane::yz: return Shape::arc_yz;
  }
  return Shape::arc_xy;
}

const std::vector<std::string>& parameter_names(Shape shape) {
  if (shape == Shape::line) return kLineNames;
  return kArcNames;
}

std::vector<double> block_parameters(const Piece& p) {
  const Shape shape = shape_of(p);
  const Rotary& ra = p.rotary_start;
  const Rotary& rb = p.rotary_end;
  if (shape == Shape::line)
    return {p.start.x, p.start.y, p.start.z, p.end.x, p.end.y, p.end.z, ra.a, ra.b, ra.c, rb.a, rb.b, rb.c};
  // The arc as position_at computes it: the start angle from the centre, the
  // signed sweep, the radius from start to end, the normal axis linear.
  const double start[3] = {p.start.x, p.start.y, p.start.z};
  const double end[3] = {p.end.x, p.end.y, p.end.z};
  const double centre[3] = {p.centre.x, p.centre.y, p.centre.z};
  const auto [iu, iv, iw] = plane_axes(p.plane).axes;
  const double sign = p.direction == Direction::ccw ? 1 : -1;
  const double angle0 = std::atan2(start[iv] - centre[iv], start[iu] - centre[iu]);
  return {centre[iu], centre[iv], p.radius, p.end_radius, angle0, sign * p.sweep,
          start[iw],  end[iw],    ra.a,     ra.b,         ra.c,   rb.a,           rb.b, rb.c};
}

Interval block_duration(const Piece& p) {
  const Timing t = timing_of(p);
  RoundingUpward up;
  switch (t) {
    case Timing::instant: return Interval(1.0);
    case Timing::dwell: return Interval(p.dwell);
    case Timing::inverse_time: return Interval(60.0) / Interval(p.rate);
    default: break;
  }
  const std::vector<double> values = block_parameters(p);
  const std::vector<std::string>& names = parameter_names(shape_of(p));
  auto value = [&](const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return Interval(values[i]);
    throw std::logic_error("block spec: no parameter " + name);
  };
  std::vector<Interval> terms;
  for (const auto& [a, b] : path_terms(t))
    terms.push_back(!b.empty() ? value(a) - value(b) : arc_planar_length(p, value("r0"), value("r1"), value("turn")));
  const Interval rate = p.rate_inches ? Interval(p.rate) * enclose_decimal("25.4") : Interval(p.rate);
  return Interval(60.0) * norm_of(terms) / rate;
}

std::string block_spec(const Piece& piece, const std::string& machine_path, Spin spin) {
  const Shape shape = shape_of(piece);
  const std::vector<double> values = block_parameters(piece);
  const std::vector<std::string>& names = parameter_names(shape);
  auto v = [&](const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return literal(values[i]);
    throw std::logic_error("block spec: no parameter " + name);
  };
  std::string s = fmt::format("# G-code block, line {}: {}\n# written by ivmotion gcode; rerun with ivmotion verify\n",
                              piece.line, comment_text(piece.source));
  s += "# T is the block's own time, from its start (0) to its duration gcode_d.\n";
  if (!(piece.duration > 0)) s += "# The block moves nothing: its pose holds at one instant; T's range is a placeholder.\n";
  s += "\n" + spin_declaration(spin);
  s += "constants\n  gcode_d = " + duration_formula(piece, v) + " unit \"s\";   # the block's duration\n\n";
  s += formulas(shape, v, "time T in [0, gcode_d] unit \"s\";");
  return s + include_line(machine_path);
}

std::string block_template(Shape shape, const std::string& machine_path, Spin spin) {
  const std::vector<std::string>& names = parameter_names(shape);
  // Placeholder domains of positive width, so that nothing in the compiler
  // could take a parameter for a constant; gcode_d > 0 on its own.
  std::string s = "# template of a G-code block's spec (ivmotion gcode): parameters filled per block\n\n" +
                  spin_declaration(spin) + "uncertain\n  gcode_d in [2, 3];\n";
  for (const std::string& n : names) s += "  gcode_" + n + " in [0, 1];\n";
  s += "\n" + formulas(shape, [](const std::string& n) { return "gcode_" + n; }, "time T in [0, 1] unit \"s\";");
  return s + include_line(machine_path);
}

}  // namespace ivm::gcode
