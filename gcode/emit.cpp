// Writing a program back with a spin law (gcode/emit.hpp, docs/gcode.md).
#include "gcode/emit.hpp"

#include "gcode/plane.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>

namespace ivm::gcode {

namespace {

constexpr double kDeg = std::numbers::pi / 180;
constexpr double kMmPerInch = 25.4;
// Decimals written: 9 in mm (10 in inches) and 9 in degrees, so that the
// rounding (at most 5e-10 mm) keeps the path far inside 1e-5 mm and the
// durations, which telescope over the sub-blocks of a block, within 1e-9.
constexpr int kMmDecimals = 9;
constexpr int kInchDecimals = 10;
constexpr int kDegreeDecimals = 9;
// A row instant that would leave a sub-block shorter than this (mm of path,
// or this fraction of the block) is not split at: a sub-arc of a few
// nanometres reads back as a full turn (LinuxCNC's CART_FUZZ), and the spin
// there differs from the block end's only by the law's rate times a
// nanosecond.
constexpr double kMinSubPath = 1e-5;
// rad: LinuxCNC's planner takes an arc's angle from its cosine, which loses
// digits near 0 (an arc under about 1e-8 rad runs 5e-7 rad): none that short.
constexpr double kMinSubArc = 1e-5;
constexpr double kMinSubFraction = 1e-9;
// Within this of |sin B| = 1 the Euler angles are in gimbal lock.
constexpr double kGimbal = 1e-6;

// Fixed-point text of v with `decimals` places, trailing zeros dropped
// (RS274NGC has no exponent; "-0" is written "0").
std::string fixed(double v, int decimals) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

// An inverse-time F (1/min) or a dwell P (s) with 12 significant digits.
std::string significant(double v) {
  const int before = v >= 1 ? static_cast<int>(std::floor(std::log10(v))) + 1 : 0;
  return fixed(v, std::max(0, 12 - before));
}

double unwrap_near(double angle, double reference) {
  return angle + 360 * std::round((reference - angle) / 360);
}

// The letters of an arc's centre offsets in its plane (the normal one
// omitted) with their axes, in the order I, J, K (gcode/plane.hpp).
std::array<std::pair<char, int>, 2> centre_letters(Plane p) {
  const PlaneAxes& plane = plane_axes(p);
  const int low = std::min(plane.first(), plane.second()), high = std::max(plane.first(), plane.second());
  return {{{centre_letter(low), low}, {centre_letter(high), high}}};
}

// The modes of the program being written, as far as the sub-blocks depend on
// them: each sub-block writes the codes that differ from what it needs.
struct OutModes {
  bool absolute = true;   // G90 (LinuxCNC's start)
  bool inverse = false;   // G93
  std::optional<double> f;  // the F in effect, unknown after a mode change
  Plane plane = Plane::xy;

  // What a line that is written as it is (or a motion line's other words) sets.
  void follow(const std::vector<WrittenWord>& words) {
    for (const WrittenWord& w : words) {
      if (w.letter == 'F') f = w.value;
      if (w.letter != 'G') continue;
      const long g = std::lround(w.value * 10);
      if (g == 900) absolute = true;
      if (g == 910) absolute = false;
      if (g == 930 || g == 940) {
        inverse = g == 930;
        f.reset();
      }
      if (g == 200 || g == 210) f.reset();  // F's unit changes
      if (const auto selected = plane_of_code(static_cast<int>(g))) plane = *selected;
    }
  }
};

// Comments of a line as written: every "( ... )" and a ';' tail.
std::string comments_of(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == ';') {
      out += (out.empty() ? "" : " ") + text.substr(i);
      break;
    }
    if (text[i] == '(') {
      const std::size_t close = text.find(')', i);
      if (close == std::string::npos) break;
      out += (out.empty() ? "" : " ") + text.substr(i, close - i + 1);
      i = close;
    }
  }
  return out;
}

bool is_stop_code(const WrittenWord& w) {
  const long m = std::lround(w.value * 10);
  return w.letter == 'M' && (m == 0 || m == 10 || m == 20 || m == 300 || m == 600);
}

class Emitter {
 public:
  Emitter(const Law& law, std::ostream& out, const std::string& file, double axis_tolerance)
      : law_(law), out_(out), file_(file), axis_tolerance_(axis_tolerance) {}

  // A line that is not a motion block.
  void pass(const std::string& text, std::size_t line, bool in_program) {
    out_ << text << '\n';
    if (!in_program) return;
    const std::size_t first = text.find_first_not_of(" \t\f\v");
    if (first == std::string::npos || text[first] == '%') return;
    modes_.follow(lex_block(text, file_, line).words);
  }

  // A motion line and its pieces (two for a dwell with a motion).
  void motion_line(const std::string& text, const std::vector<Piece>& pieces) {
    const WrittenBlock written = lex_block(text, file_, pieces.front().line);
    line_ = pieces.front().line;
    column_ = first_word_column(text);
    const bool has_p = std::any_of(pieces.begin(), pieces.end(),
                                   [](const Piece& p) { return p.kind == Kind::arc || p.kind == Kind::dwell; });
    // A canned cycle or G28 / G30 is written as the motions it makes: its
    // code and its words (R Q L P) go, the sub-blocks say everything.
    const bool generated =
        std::any_of(pieces.begin(), pieces.end(), [](const Piece& p) { return p.generated; });
    for (const Piece& p : pieces)
      if (p.manual)
        throw GcodeError(file_, line_, column_,
                         "G88 stops for a retract by hand: a program with it cannot be written back with a spin law");
    std::vector<WrittenWord> kept, stops;
    for (const WrittenWord& w : written.words) {
      const long g = std::lround(w.value * 10);
      if (w.letter == 'G' && (g == 0 || g == 10 || g == 20 || g == 30 || g == 40 || g == 530)) continue;
      if (w.letter == 'G' && generated && (g == 280 || g == 300 || g == 730 || g == 740 || (g >= 810 && g <= 890)))
        continue;
      if (std::string("XYZABCIJKRF").find(w.letter) != std::string::npos) continue;
      if (w.letter == 'P' && (has_p || generated)) continue;
      if ((w.letter == 'Q' || w.letter == 'L') && generated) continue;
      (is_stop_code(w) ? stops : kept).push_back(w);
    }
    prefix_ = written.block_delete ? "/" : "";
    std::string words, stop_words;
    bool own_line = false;  // a code of a group the sub-blocks may write themselves
    for (const WrittenWord& w : kept) {
      words += " " + std::string(1, w.letter) + w.number;
      const long g = std::lround(w.value * 10);
      if (w.letter == 'G' && (g == 900 || g == 910 || g == 930 || g == 940 || plane_of_code(static_cast<int>(g))))
        own_line = true;
    }
    for (const WrittenWord& w : stops) stop_words += " M" + w.number;
    std::string comments = comments_of(text);
    if (!comments.empty()) comments.insert(0, " ");
    n_ = written.n;
    // The line's other words go on its first sub-block (the reader gives them
    // to that block again), its stops (M0, M1, M2, M30, M60: after the motion
    // in LinuxCNC's order) on the last; on a line of their own before the
    // sub-blocks when they set a mode the sub-blocks write too (two codes of
    // one modal group in a block are an error).
    if (own_line) {
      out_ << prefix_ << words.substr(1) << comments << '\n';
      words.clear();
      comments.clear();
    }
    modes_.follow(kept);
    blocks_.clear();
    for (const Piece& p : pieces) piece(p);
    blocks_.front() += words;
    blocks_.back() += stop_words;
    // LinuxCNC reads lines of at most kMaxLinuxcncLine characters: the
    // comments go on a line of their own before when the first sub-block
    // would be longer with them (its coordinates are longer than the
    // original's).
    const auto written_length = [&](const std::string& b) {
      return prefix_.size() + (n_ ? 1 + std::to_string(*n_).size() + b.size() : b.size() - 1);
    };
    if (!comments.empty() && written_length(blocks_.front() + comments) > kMaxLinuxcncLine) {
      out_ << prefix_ << comments.substr(1) << '\n';
      comments.clear();
    }
    blocks_.front() += comments;  // a ';' comment ends its line
    for (const std::string& b : blocks_) {
      if (written_length(b) > kMaxLinuxcncLine)
        throw GcodeError(file_, line_, column_,
                         "the block written back would be longer than the " + std::to_string(kMaxLinuxcncLine) +
                             " characters LinuxCNC reads");
      out_ << prefix_;
      if (n_) out_ << "N" << *n_ << b;
      else out_ << b.substr(1);
      n_.reset();
      out_ << '\n';
    }
    stats_.sub_blocks += blocks_.size();
  }

  const EmitStats& stats() const { return stats_; }

 private:

  // The shortest sub-block, as a fraction of the block.
  static double min_fraction(const Piece& p) {
    const bool measured_in_mm = !p.path_in_degrees && p.kind != Kind::dwell;
    // A sub-arc of a few microradians would run another angle on LinuxCNC
    // (the reader's planner_sweep): none under kMinSubArc.
    const double min_arc = p.kind == Kind::arc && p.sweep > 0 ? kMinSubArc / p.sweep : 0.0;
    return std::max({kMinSubFraction, measured_in_mm && p.path_length > 0 ? kMinSubPath / p.path_length : 0.0,
                     min_arc});
  }

  // The fractions of the block where it is split, the last one 1.
  std::vector<double> split_points(const Piece& p, double t0) const {
    std::vector<double> s;
    const double d = p.duration;
    const double min_s = min_fraction(p);
    if (d > 0) {
      const auto first = std::upper_bound(law_.times.begin(), law_.times.end(), t0,
                                          [](double t, const Decimal& row) { return t < row.nearest; });
      for (auto it = first; it != law_.times.end() && it->nearest < t0 + d; ++it) {
        const double f = (it->nearest - t0) / d;
        if (f - (s.empty() ? 0.0 : s.back()) >= min_s && 1 - f >= min_s) s.push_back(f);
      }
    }
    s.push_back(1);
    return s;
  }

  // The A B C of the platform at fraction s of p, spun by the law at time
  // t, on the branch nearest `previous`.
  Rotary spun_from(const Piece& p, double s, double t, const Rotary& previous) const {
    return genhex_angles(multiply(genhex_rotation(rotary_at(p, s)), rot_z(law_.rows() ? law_.at(0, t) : 0.0)), previous);
  }
  Rotary spun(const Piece& p, double s, double t) {
    angles_ = spun_from(p, s, t, angles_ ? *angles_ : rotary_at(p, s));
    return *angles_;
  }

  static double time_at(const Piece& p, double t0, double s) { return s == 1 ? t0 + p.duration : t0 + s * p.duration; }

  // The largest angle (degrees) between the tool axis the controller runs
  // from `a` to `b` (A B C linear over the sub-block from fraction s0 to s1)
  // and the program's (its own A B C linear over the block), at 15 instants
  // inside. Spun by phi about it, the tool axis R(A, B, C) ez is the
  // program's at the sub-block's ends; between them the written angles,
  // linear, leave it.
  static double axis_gap(const Piece& p, double s0, double s1, const Rotary& a, const Rotary& b) {
    constexpr int kSamples = 16;
    double worst = 0;
    for (int k = 1; k < kSamples; ++k) {
      const double u = static_cast<double>(k) / kSamples;
      const Rotary run{a.a + u * (b.a - a.a), a.b + u * (b.b - a.b), a.c + u * (b.c - a.c)};
      const Matrix3 r = genhex_rotation(run), q = genhex_rotation(rotary_at(p, s0 + u * (s1 - s0)));
      const double dot = r[0][2] * q[0][2] + r[1][2] * q[1][2] + r[2][2] * q[2][2];
      const double cx = r[1][2] * q[2][2] - r[2][2] * q[1][2], cy = r[2][2] * q[0][2] - r[0][2] * q[2][2],
                   cz = r[0][2] * q[1][2] - r[1][2] * q[0][2];
      worst = std::max(worst, std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), dot) / kDeg);
    }
    return worst;
  }

  // `ends` with sub-blocks halved until the tool axis stays within the
  // tolerance of the program's (checked at the instants of axis_gap, with a
  // fifth of the tolerance to spare for what lies between them), from the
  // angles last written (the machine's at the start). A block that needs more than kMaxAxisSplits
  // sub-blocks, or one shorter than the shortest allowed, is refused.
  std::vector<double> keep_tool_axis(const Piece& p, double t0, const std::vector<double>& ends) const {
    if (!(axis_tolerance_ > 0) || p.duration <= 0) return ends;
    constexpr std::size_t kMaxAxisSplits = 4096;
    const double target = 0.8 * axis_tolerance_, min_s = min_fraction(p);
    std::vector<double> out, todo(ends.rbegin(), ends.rend());
    // The first block starts where the machine is, as the program's does.
    Rotary previous = angles_ ? *angles_ : p.rotary_start;
    double from = 0;
    while (!todo.empty()) {
      const double s = todo.back();
      const Rotary a = spun_from(p, s, time_at(p, t0, s), previous);
      if (axis_gap(p, from, s, previous, a) > target) {
        const double mid = (from + s) / 2;
        if (mid - from < min_s || out.size() + todo.size() > kMaxAxisSplits)
          throw GcodeError(file_, line_, column_,
                           "cannot keep the tool axis within " + fixed(axis_tolerance_, 6) +
                               " degrees of the program's here (--axis-tolerance): the spin turns too fast for "
                               "the block's tilt");
        todo.push_back(mid);
        continue;
      }
      out.push_back(s);
      previous = a;
      from = s;
      todo.pop_back();
    }
    return out;
  }

  std::string linear(const Piece& p, double machine, double offset) const {
    const double scale = p.inches ? kMmPerInch : 1.0;
    return fixed((machine - offset) / scale, p.inches ? kInchDecimals : kMmDecimals);
  }

  std::string axes(const Piece& p, const Point3& m, const Rotary& a) const {
    return " X" + linear(p, m.x, p.frame_offset.x) + " Y" + linear(p, m.y, p.frame_offset.y) + " Z" +
           linear(p, m.z, p.frame_offset.z) + rotary_text(p, a);
  }

  static std::string rotary_text(const Piece& p, const Rotary& a) {
    return " A" + fixed(a.a - p.frame_rotary_offset.a, kDegreeDecimals) + " B" +
           fixed(a.b - p.frame_rotary_offset.b, kDegreeDecimals) + " C" +
           fixed(a.c - p.frame_rotary_offset.c, kDegreeDecimals);
  }

  // The feed codes a sub-block needs: inverse time with F = 1/minutes, or
  // units per minute with the block's F.
  std::string feed(bool inverse, double value) {
    std::string s;
    if (inverse != modes_.inverse) {
      s += inverse ? " G93" : " G94";
      modes_.inverse = inverse;
      modes_.f.reset();
    }
    if (inverse || modes_.f != value) {
      s += " F" + (inverse ? significant(value) : fixed(value, 9));
      modes_.f = value;
    }
    return s;
  }

  std::string distance() {
    if (modes_.absolute) return "";
    modes_.absolute = true;
    return " G90";
  }

  // A sub-block, its words each after a blank.
  void write(const std::string& words) { blocks_.push_back(words); }

  void piece(const Piece& p) {
    ++stats_.blocks;
    const double t0 = time_;
    const std::vector<double> ends = keep_tool_axis(p, t0, split_points(p, t0));
    const bool split = ends.size() > 1;
    const bool spiral = p.kind == Kind::arc && p.radius != p.end_radius;
    double from = 0;
    for (double s : ends) {
      const double t = time_at(p, t0, s);
      const double sub_duration = p.duration * (s - from);
      const std::string before = angles_ ? rotary_text(p, *angles_) : std::string();
      const Rotary a = spun(p, s, t);
      const Point3 end = position_at(p, s);
      const bool rotates = rotary_text(p, a) != before;
      const bool rotary_only = p.kind == Kind::dwell || p.path_in_degrees;
      if (rotary_only && sub_duration > 0 && rotates) {
        // Timed by its rotary travel, which the spin changes: inverse time
        // keeps the duration (the feed mode comes back with the next block).
        write(distance() + " G1" + feed(true, 60 / sub_duration) + axes(p, end, a));
      } else if (p.kind == Kind::dwell || (rotary_only && sub_duration > 0)) {
        write(" G4 P" + significant(sub_duration));
      } else if (p.kind == Kind::traverse) {
        write(distance() + " G0" + axes(p, end, a));
      } else {
        // G93 blocks, and the split parts of a spiral arc (their length
        // radius x sweep no longer adds up to the block's), keep their
        // share of the duration in inverse time; the others keep F.
        const bool inverse = p.feed_mode == FeedMode::inverse_time || (split && spiral);
        const double f = !inverse ? p.f_word : sub_duration > 0 ? 60 / sub_duration : p.f_word;
        std::string block = distance();
        if (p.kind == Kind::arc) {
          if (modes_.plane != p.plane) {
            block += std::string(" ") + plane_code(p.plane);
            modes_.plane = p.plane;
          }
          block += p.direction == Direction::cw ? " G2" : " G3";
        } else {
          block += " G1";
        }
        block += feed(inverse, f) + axes(p, end, a);
        if (p.kind == Kind::arc) block += arc_words(p, from, s);
        write(block);
      }
      from = s;
    }
    time_ = t0 + p.duration;
  }

  // I J K (or two of them) and P of the sub-arc from fraction s0 to s1.
  std::string arc_words(const Piece& p, double s0, double s1) const {
    const Point3 start = position_at(p, s0);
    const double c[3] = {p.centre.x, p.centre.y, p.centre.z};
    const double st[3] = {start.x, start.y, start.z};
    const double off[3] = {p.frame_offset.x, p.frame_offset.y, p.frame_offset.z};
    std::string s;
    for (const auto& [letter, axis] : centre_letters(p.plane)) {
      const double scale = p.inches ? kMmPerInch : 1.0;
      const double v = p.centre_absolute ? (c[axis] - off[axis]) / scale : (c[axis] - st[axis]) / scale;
      s += std::string(" ") + letter + fixed(v, p.inches ? kInchDecimals : kMmDecimals);
    }
    // The turns: the whole block's when it is not split (a full circle's end
    // is its start), else the turns the sub-arc's sweep begins.
    int turns = p.turns;
    if (s0 != 0 || s1 != 1) {
      const double sweep = p.sweep * (s1 - s0);
      turns = std::max(1, static_cast<int>(std::ceil(sweep / (2 * std::numbers::pi) - 1e-9)));
    }
    if (turns > 1) s += " P" + std::to_string(turns);
    return s;
  }

  const Law& law_;
  std::ostream& out_;
  const std::string& file_;
  double axis_tolerance_;  // degrees; 0: no check
  std::size_t line_ = 0;  // the program line being written back
  std::size_t column_ = 1;  // the column of its first word, where its errors are placed
  OutModes modes_;
  std::optional<Rotary> angles_;  // machine frame, the last written
  double time_ = 0;
  std::string prefix_;
  std::vector<std::string> blocks_;  // the sub-blocks of the line being written
  std::optional<long> n_;
  EmitStats stats_;
};

}  // namespace

Matrix3 rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
}

Matrix3 multiply(const Matrix3& a, const Matrix3& b) {
  Matrix3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}

Matrix3 genhex_rotation(const Rotary& g) {
  const double a = g.a * kDeg, b = g.b * kDeg;
  const Matrix3 ry = {{{std::cos(b), 0, std::sin(b)}, {0, 1, 0}, {-std::sin(b), 0, std::cos(b)}}};
  const Matrix3 rx = {{{1, 0, 0}, {0, std::cos(a), -std::sin(a)}, {0, std::sin(a), std::cos(a)}}};
  return multiply(multiply(rot_z(g.c * kDeg), ry), rx);
}

Rotary genhex_angles(const Matrix3& r, const Rotary& prev) {
  // R = Rz(C) Ry(B) Rx(A): R[2][0] = -sin B, R[2][1] = cos B sin A,
  // R[2][2] = cos B cos A, R[1][0] = sin C cos B, R[0][0] = cos C cos B.
  const double cb = std::hypot(r[0][0], r[1][0]);
  const double b = std::atan2(-r[2][0], cb) / kDeg;
  if (cb < kGimbal) {
    // sin B = +1: R[0][1] = sin(A - C), R[1][1] = cos(A - C);
    // sin B = -1: R[0][1] = -sin(A + C), R[1][1] = cos(A + C).
    const double a = prev.a;
    const double c = b > 0 ? a - std::atan2(r[0][1], r[1][1]) / kDeg : std::atan2(-r[0][1], r[1][1]) / kDeg - a;
    return {a, unwrap_near(b, prev.b), unwrap_near(c, prev.c)};
  }
  const double a = std::atan2(r[2][1], r[2][2]) / kDeg, c = std::atan2(r[1][0], r[0][0]) / kDeg;
  const Rotary one{unwrap_near(a, prev.a), unwrap_near(b, prev.b), unwrap_near(c, prev.c)};
  const Rotary other{unwrap_near(a + 180, prev.a), unwrap_near(180 - b, prev.b), unwrap_near(c + 180, prev.c)};
  const auto distance = [&prev](const Rotary& x) {
    return std::pow(x.a - prev.a, 2) + std::pow(x.b - prev.b, 2) + std::pow(x.c - prev.c, 2);
  };
  return distance(other) < distance(one) ? other : one;
}

EmitStats emit_with_spin(const std::string& program_path, const Options& options, const Law& law,
                         std::ostream& out, double axis_tolerance) {
  std::ifstream for_reader(program_path, std::ios::binary), for_lines(program_path, std::ios::binary);
  if (!for_reader || !for_lines) throw GcodeError(program_path, 0, 0, "cannot open the program");
  Reader reader(for_reader, program_path, options);
  Emitter emitter(law, out, program_path, axis_tolerance);
  std::optional<Piece> next = reader.next();
  bool in_program = true;
  std::string text;
  for (std::size_t line = 1; std::getline(for_lines, text); ++line) {
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (!next || next->line != line) {
      emitter.pass(text, line, in_program && next.has_value());
      continue;
    }
    std::vector<Piece> pieces;
    while (next && next->line == line) {
      pieces.push_back(std::move(*next));
      next = reader.next();
    }
    emitter.motion_line(text, pieces);
    in_program = next.has_value();
  }
  // Only a line run twice (a loop) or in another file (a subroutine) leaves
  // motions behind, and their O-word lines are refused above.
  if (next)
    throw GcodeError(program_path, next->line, first_word_column(next->source),
                     "a motion that cannot be written back at its line");
  return emitter.stats();
}

}  // namespace ivm::gcode
