// The machine rs274 is given and the reader of its canonical calls: see
// rs274_oracle.hpp.
#include "support/rs274_oracle.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>
#include <sstream>

namespace ivm::test {

using namespace ivm::gcode;

namespace {

constexpr double kMmPerInch = 25.4;
constexpr double kPrinted = kRs274Printed;

// ---- the machine both interpreters are given --------------------------------------

// Tool lengths and work offsets in inches with at most two decimals: rs274's
// standalone machine works in inches, and these are exact in its 4-decimal
// output whether the program is in inches or millimetres.
const std::map<int, double> kToolsInch = {{1, 1.5}, {2, -0.25}, {3, 2.0}, {4, 0.75}, {5, 1.25}};
// Their diameters (inches, exact in binary): what cutter compensation offsets by.
const std::map<int, double> kDiametersInch = {{1, 0.25}, {2, 0.5}, {3, 0.125}, {4, 0.375}, {5, 1.0}};
struct OffsetInch {
  double x, y, z, a, b, c;
};
const OffsetInch kOffsetsInch[9] = {
    {1, 2, -0.5, 10, 0, 0}, {-3, 0.25, 1, 0, 0, 0}, {0.5, 0.5, 0.5, 0, 5, 0},
    {-1.25, 0, 0, 0, 0, 20}, {0, -2, 0, 0, 0, 0}, {0, 0, -3, 0, 0, 0},
    {4, 4, 4, 0, 0, 0}, {-4, 0, 0, 0, 0, 0}, {0, 0.75, -0.75, 0, 0, 0},
};

}  // namespace

Options oracle_machine_options(bool with_offsets) {
  Options o;
  o.rapid_feed = 6000;
  o.rapid_rotary_feed = 3600;
  for (const auto& [tool, len] : kToolsInch) o.tool_lengths[tool] = len * kMmPerInch;
  for (const auto& [tool, d] : kDiametersInch) o.tool_diameters[tool] = d * kMmPerInch;
  if (with_offsets)
    for (int i = 0; i < 9; ++i) {
      const OffsetInch& w = kOffsetsInch[i];
      o.work_offsets[i] = {{w.x * kMmPerInch, w.y * kMmPerInch, w.z * kMmPerInch}, {w.a, w.b, w.c}};
    }
  return o;
}

std::string oracle_tool_table() {
  std::string t;
  for (const auto& [tool, len] : kToolsInch)
    t += "T" + std::to_string(tool) + " P" + std::to_string(tool) + " Z" + std::to_string(len) + " D" +
         std::to_string(kDiametersInch.at(tool)) + " ;\n";
  return t;
}

// Parameters 5221.. hold G54's X Y Z A B C U V W, each system 20 further on.
std::string oracle_var_file(bool with_offsets) {
  std::string t = "5220 1.000000\n";
  if (!with_offsets) return t;
  for (int i = 0; i < 9; ++i) {
    const OffsetInch& w = kOffsetsInch[i];
    const double v[6] = {w.x, w.y, w.z, w.a, w.b, w.c};
    for (int k = 0; k < 6; ++k) t += std::to_string(5221 + 20 * i + k) + " " + std::to_string(v[k]) + "\n";
  }
  return t;
}

namespace {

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

std::string show(const Point3& p) {
  std::ostringstream s;
  s.precision(10);
  s << "(" << p.x << ", " << p.y << ", " << p.z << ")";
  return s.str();
}

// The comparisons of one block, each difference a message in `out`.
class Comparison {
 public:
  Comparison(std::vector<std::string>& out, std::string what) : out_(out), what_(std::move(what)) {}

  void point(const Point3& got, const Point3& want, double tol, const std::string& which) {
    if (!(near(got.x, want.x, tol) && near(got.y, want.y, tol) && near(got.z, want.z, tol)))
      fail(which + ": reader " + show(got) + " rs274 " + show(want));
  }

  // The feed rs274 reports for a block: the F number as programmed in units
  // per minute; in inverse time, the interpreter's path length times F (at
  // least 0.1): the reader's `rate` when it times the block by it (an arc
  // whose planned length differs from the interpreter's, a move under the
  // floor), else its path length times F.
  void feed(const Piece& p, const OracleMotion& m) {
    if (p.kind == Kind::traverse || p.kind == Kind::dwell) return;
    if (p.feed_mode == FeedMode::inverse_time) {
      const double length = p.path_in_degrees ? p.path_length : p.path_length / m.scale;
      if (length == 0) return;  // rs274 leaves the rate alone for a move to nowhere
      const double want = p.inverse_time_by_rate ? p.rate : std::max(0.1, length * p.f_word);  // interp_inverse.cc
      if (!near(m.rate, want, kPrinted + 1e-7 * want))
        fail("inverse-time rate " + std::to_string(want) + " vs " + std::to_string(m.rate));
    } else {
      if (!near(m.rate, p.f_word, kPrinted)) fail("feed " + std::to_string(p.f_word) + " vs " + std::to_string(m.rate));
      if (!near(p.feed, p.f_word * m.scale, 1e-9 * p.feed)) fail("feed in mm/min");
    }
  }

  void arc(const Piece& p, const OracleMotion& m, double tol) {
    if (p.plane != m.plane) fail("plane");
    if ((p.direction == Direction::ccw ? p.turns : -p.turns) != m.turn) fail("rotation");
    // The centre in the plane (rs274 gives no normal coordinate for it).
    Point3 c = p.centre, want = m.centre;
    if (p.plane == Plane::xy) c.z = want.z = 0;
    if (p.plane == Plane::zx) c.y = want.y = 0;
    if (p.plane == Plane::yz) c.x = want.x = 0;
    point(c, want, tol, "centre");
  }

  void fail(const std::string& why) { out_.push_back(what_ + ": " + why); }

 private:
  std::vector<std::string>& out_;
  std::string what_;
};

}  // namespace

OracleRun run_rs274(const std::string& program, bool with_offsets) {
  const ivm::test::Rs274Output out =
      run_rs274_program(program, oracle_tool_table(), oracle_var_file(with_offsets));
  OracleRun run;
  run.output = out.output;
  run.ok = out.ok;
  run.error = out.error;
  interpret_canon(run);
  return run;
}


std::vector<std::string> oracle_differences(const std::string& name, const std::vector<Piece>& pieces,
                                            const OracleRun& run) {
  std::vector<std::string> out;
  if (pieces.size() != run.motions.size()) {
    out.push_back(name + ": " + std::to_string(pieces.size()) + " pieces, rs274 " + std::to_string(run.motions.size()) +
                  " motions\n" + run.output);
    return out;
  }
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Piece& p = pieces[i];
    const OracleMotion& m = run.motions[i];
    Comparison c(out, where(name, p, m));
    if (call_of(p.kind) != m.call) {
      c.fail("a different motion");
      return out;
    }
    if (p.kind == Kind::dwell) {
      if (!near(p.dwell, m.dwell, kPrinted)) c.fail("dwell time");
      continue;
    }
    const double tol = kPrinted * m.scale;
    c.point(p.end, m.end, tol, "end");
    if (!(near(p.rotary_end.a, m.rotary.a, kPrinted) && near(p.rotary_end.b, m.rotary.b, kPrinted) &&
          near(p.rotary_end.c, m.rotary.c, kPrinted)))
      c.fail("rotary end");
    if (p.kind == Kind::arc) c.arc(p, m, tol);
    c.feed(p, m);
    if (i > 0 && (p.start.x != pieces[i - 1].end.x || p.start.y != pieces[i - 1].end.y ||
                  p.start.z != pieces[i - 1].end.z))
      c.fail("the pieces do not join");
  }
  return out;
}

}  // namespace ivm::test
