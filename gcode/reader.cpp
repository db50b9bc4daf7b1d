// The G-code reader (gcode/reader.hpp, docs/gcode.md): the public face of
// the built-in interpreter (gcode/interpreter.hpp), and the evaluation of a
// piece's path.
#include "gcode/reader.hpp"

#include "gcode/interpreter.hpp"
#include "gcode/line.hpp"
#include "gcode/plane.hpp"

#include <cmath>
#include <fstream>
#include <numbers>

namespace ivm::gcode {

std::string GcodeError::format() const {
  if (line_ == 0) return file_ + ": error: " + what();
  return file_ + ":" + std::to_string(line_) + ":" + std::to_string(column_) + ": error: " + what();
}

std::size_t first_word_column(std::string_view text) {
  std::size_t first_comment = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') continue;
    if (c == '(' || c == ';') {
      if (!first_comment) first_comment = i + 1;
      if (c == ';') break;
      const std::size_t close = text.find(')', i);
      if (close == std::string_view::npos) break;
      i = close;
      continue;
    }
    return i + 1;
  }
  return first_comment ? first_comment : 1;
}

namespace {

// A view of no parameter: a block to write back word for word reads none.
class NoParameters final : public detail::ParameterView {
 public:
  double numbered(int) const override { return 0; }
  std::optional<double> named(const std::string&) const override { return std::nullopt; }
};

}  // namespace

struct Reader::State {
  detail::Interpreter interpreter;
  State(std::istream& in, std::string file, Options o) : interpreter(in, std::move(file), std::move(o)) {}
};

// ---- the public face ---------------------------------------------------------------

Reader::Reader(std::istream& in, std::string file, Options options)
    : state_(std::make_unique<State>(in, std::move(file), std::move(options))) {}
Reader::~Reader() = default;
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;

std::optional<Piece> Reader::next() {
  if (finished_) return std::nullopt;
  try {
    std::optional<Piece> p = state_->interpreter.next();
    if (!p) finished_ = true;
    return p;
  } catch (...) {
    finished_ = true;  // a reader that failed reads no further
    throw;
  }
}

std::vector<Piece> read_all(std::istream& in, const std::string& file, const Options& options) {
  Reader reader(in, file, options);
  std::vector<Piece> pieces;
  while (auto p = reader.next()) pieces.push_back(std::move(*p));
  return pieces;
}

std::vector<Piece> read_file(const std::string& path, const Options& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw GcodeError(path, 0, 0, "cannot open file");
  return read_all(in, path, options);
}

WrittenBlock lex_block(const std::string& text, const std::string& file, std::size_t line) {
  const NoParameters none;
  const detail::Line l = detail::read_line(text, file, line, none);
  if (l.o) throw GcodeError(file, line, l.o->column, "an O-word line cannot be written back word for word");
  if (l.computed || !l.assignments.empty())
    throw GcodeError(file, line, l.computed_column,
                     "a block with parameters or expressions cannot be written back word for word");
  WrittenBlock out;
  out.block_delete = l.block_delete;
  out.n = l.n;
  for (const detail::LineWord& w : l.words) out.words.push_back({w.letter, w.value, w.text});
  return out;
}

Rotary rotary_at(const Piece& p, double s) {
  const auto lerp = [s](double a, double b) { return a + s * (b - a); };
  return {lerp(p.rotary_start.a, p.rotary_end.a), lerp(p.rotary_start.b, p.rotary_end.b),
          lerp(p.rotary_start.c, p.rotary_end.c)};
}

Point3 position_at(const Piece& p, double s) {
  const auto lerp = [s](double a, double b) { return a + s * (b - a); };
  if (p.kind != Kind::arc) return {lerp(p.start.x, p.end.x), lerp(p.start.y, p.end.y), lerp(p.start.z, p.end.z)};
  const auto [iu, iv, iw] = plane_axes(p.plane).axes;
  const double start[3] = {p.start.x, p.start.y, p.start.z};
  const double end[3] = {p.end.x, p.end.y, p.end.z};
  const double centre[3] = {p.centre.x, p.centre.y, p.centre.z};
  const double sign = p.direction == Direction::ccw ? 1 : -1;
  const double angle0 = std::atan2(start[iv] - centre[iv], start[iu] - centre[iu]);
  const double angle = angle0 + sign * s * p.sweep;
  const double r = lerp(p.radius, p.end_radius);
  double out[3];
  out[iu] = centre[iu] + r * std::cos(angle);
  out[iv] = centre[iv] + r * std::sin(angle);
  out[iw] = lerp(start[iw], end[iw]);
  // The ends exactly: the caller joins pieces at them.
  if (s == 0) return p.start;
  if (s == 1) return p.end;
  return {out[0], out[1], out[2]};
}

}  // namespace ivm::gcode
