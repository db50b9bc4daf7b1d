#include "gcode/block_spec.hpp"

#include <fmt/core.h>

#include <cmath>
#include <functional>
#include <stdexcept>

namespace ivm::gcode {

namespace {

// The parameters of each shape, in the order block_parameters gives them.
const std::vector<std::string> kLineNames = {"t0", "t1", "x0", "y0", "z0", "x1", "y1", "z1",
                                             "a0", "b0", "c0", "a1", "b1", "c1"};
// u, v: the plane's first and second coordinates (its centre), w its normal;
// the radius goes from r0 to r1 and the angle from angle0 by `turn` (signed
// sweep, radians) over the block.
const std::vector<std::string> kArcNames = {"t0", "t1", "cu", "cv", "r0", "r1", "angle0", "turn", "w0", "w1",
                                            "a0", "b0", "c0", "a1", "b1", "c1"};

// The program axes that play u, v, w in an arc's plane (reader.hpp, Plane).
std::array<const char*, 3> plane_axes(Shape s) {
  switch (s) {
    case Shape::arc_zx: return {"gz", "gx", "gy"};
    case Shape::arc_yz: return {"gy", "gz", "gx"};
    default: return {"gx", "gy", "gz"};
  }
}

// A double as a literal the spec encloses: 17 significant digits identify it.
std::string literal(double x) {
  if (!std::isfinite(x)) throw std::invalid_argument("block spec: a non-finite number");
  const std::string s = fmt::format("{:.17g}", x);
  return x < 0 ? "(" + s + ")" : s;
}

// The lets of a shape and T's declaration, each number written by `v` (a
// literal or a parameter name). `time_decl` declares T.
std::string formulas(Shape shape, const std::function<std::string(const std::string&)>& v,
                     const std::string& time_decl, Spin spin) {
  std::string s = spin == Spin::zero ? "constants\n  gspin = 0 unit \"rad\";\n\n"
                                     : "free\n  gspin in [-pi, pi] unit \"rad\";\n\n";
  s += time_decl + "\nlet\n";
  auto lerp = [&](const std::string& a, const std::string& b) {
    return v(a) + " + (" + v(b) + " - " + v(a) + ")*gcode_s";
  };
  const char* rotary_names[3][3] = {{"ga", "a0", "a1"}, {"gb", "b0", "b1"}, {"gc", "c0", "c1"}};
  // The fraction of the block done at T.
  s += "  gcode_s = (T - " + v("t0") + ")/(" + v("t1") + " - " + v("t0") + ");\n";
  if (shape == Shape::line) {
    for (const char* axis : {"x", "y", "z"})
      s += fmt::format("  g{} = {} unit \"mm\";\n", axis, lerp(std::string(axis) + "0", std::string(axis) + "1"));
  } else {
    const auto [u, w_first, w] = plane_axes(shape);
    const char* vv = w_first;
    s += "  gcode_r = " + lerp("r0", "r1") + " unit \"mm\";\n";
    s += "  gcode_angle = " + v("angle0") + " + " + v("turn") + "*gcode_s unit \"rad\";\n";
    s += fmt::format("  {} = {} + gcode_r*cos(gcode_angle) unit \"mm\";\n", u, v("cu"));
    s += fmt::format("  {} = {} + gcode_r*sin(gcode_angle) unit \"mm\";\n", vv, v("cv"));
    s += fmt::format("  {} = {} unit \"mm\";\n", w, lerp("w0", "w1"));
  }
  for (const auto& r : rotary_names) s += fmt::format("  {} = {} unit \"deg\";\n", r[0], lerp(r[1], r[2]));
  return s;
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

}  // namespace

double block_end(const Piece& piece, double t0) { return t0 + (piece.duration > 0 ? piece.duration : 1.0); }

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

std::vector<double> block_parameters(const Piece& p, double t0) {
  const Shape shape = shape_of(p);
  const Rotary& ra = p.rotary_start;
  const Rotary& rb = p.rotary_end;
  const double t1 = block_end(p, t0);
  if (shape == Shape::line)
    return {t0, t1, p.start.x, p.start.y, p.start.z, p.end.x, p.end.y, p.end.z, ra.a, ra.b, ra.c, rb.a, rb.b, rb.c};
  // The arc as position_at computes it: the start angle from the centre, the
  // signed sweep, the radius from start to end, the normal axis linear.
  const double start[3] = {p.start.x, p.start.y, p.start.z};
  const double end[3] = {p.end.x, p.end.y, p.end.z};
  const double centre[3] = {p.centre.x, p.centre.y, p.centre.z};
  const int iu = shape == Shape::arc_xy ? 0 : shape == Shape::arc_zx ? 2 : 1;
  const int iv = shape == Shape::arc_xy ? 1 : shape == Shape::arc_zx ? 0 : 2;
  const int iw = 3 - iu - iv;
  const double sign = p.direction == Direction::ccw ? 1 : -1;
  const double angle0 = std::atan2(start[iv] - centre[iv], start[iu] - centre[iu]);
  return {t0,           t1,       centre[iu], centre[iv], p.radius, p.end_radius, angle0, sign * p.sweep,
          start[iw],    end[iw],  ra.a,       ra.b,       ra.c,     rb.a,         rb.b,   rb.c};
}

std::string block_spec(const Piece& piece, double t0, const std::string& machine_path, Spin spin) {
  const Shape shape = shape_of(piece);
  const std::vector<double> values = block_parameters(piece, t0);
  const std::vector<std::string>& names = parameter_names(shape);
  auto v = [&](const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return literal(values[i]);
    throw std::logic_error("block spec: no parameter " + name);
  };
  std::string s = fmt::format("# G-code block, line {}: {}\n# written by ivmotion gcode; rerun with ivmotion verify\n",
                              piece.line, comment_text(piece.source));
  if (!(piece.duration > 0)) s += "# The block moves nothing: its pose holds at one instant; T's range is a placeholder.\n";
  s += "\n" + formulas(shape, v, "time T in [" + v("t0") + ", " + v("t1") + "] unit \"s\";", spin);
  return s + include_line(machine_path);
}

std::string block_template(Shape shape, const std::string& machine_path, Spin spin) {
  const std::vector<std::string>& names = parameter_names(shape);
  // Placeholder domains of positive width, so that nothing in the compiler
  // could take a parameter for a constant; t1 - t0 > 0 on them.
  std::string s = "# template of a G-code block's spec (ivmotion gcode): parameters filled per block\n\nuncertain\n";
  for (const std::string& n : names) s += "  gcode_" + n + (n == "t1" ? " in [2, 3];\n" : " in [0, 1];\n");
  s += "\n" + formulas(shape, [](const std::string& n) { return "gcode_" + n; }, "time T in [0, 1] unit \"s\";", spin);
  return s + include_line(machine_path);
}

}  // namespace ivm::gcode
