// The G-code reader (gcode/reader.hpp, docs/gcode.md): a hand-written lexer
// of blocks, then one block at a time through LinuxCNC's order of execution.
#include "gcode/reader.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <string_view>

namespace ivm::gcode {

std::string GcodeError::format() const {
  if (line_ == 0) return file_ + ": error: " + what();
  return file_ + ":" + std::to_string(line_) + ": error: " + what();
}

namespace {

constexpr double kMmPerInch = 25.4;
// A block longer than this is not a program a CAM tool wrote: it is refused
// rather than read into memory whole (LinuxCNC itself stops at 256 bytes).
constexpr std::size_t kMaxLineBytes = 65536;

// LinuxCNC's arc tolerances (src/emc/rs274ngc/interp_internal.hh), in inches;
// the millimetre values are its own, not a conversion, where it has them.
struct ArcTolerances {
  double radius;        // R arcs: half chord beyond |R|; I J K arcs: the smallest radius
  double spiral_abs;    // I J K arcs: start and end radius may differ by this
  double spiral_rel;    // ... or by this fraction of the larger one
};
constexpr ArcTolerances kInchArcs{0.00005, 2 * 0.001 * std::numbers::sqrt2, 0.001};
constexpr ArcTolerances kMmArcs{0.00005 * kMmPerInch, 2 * 0.01 * std::numbers::sqrt2, 0.001};
// interp_arc.cc: an R arc whose half chord is this close to |R| (relative)
// is a semicircle.
constexpr double kSemicircleTiny = 1e-12;
// LinuxCNC's planner (posemath CART_FUZZ): an arc whose end is this close to
// its start in the plane is a full turn.
constexpr double kFullTurnFuzz = 1e-8;
constexpr double kLinuxcncCircleFuzz = 1e-6;  // rad (posemath.h)
// The slowest feed of an inverse-time move, program units (or degrees) per
// minute (interp_inverse.cc).
constexpr double kInverseTimeFloor = 0.1;

// ---- lexing ------------------------------------------------------------------

struct RawWord {
  char letter;   // upper case
  double value;
  std::string_view text;  // the number as written, for messages
};

struct Lexed {
  bool block_delete = false;
  std::optional<long> n;
  std::vector<RawWord> words;
};

[[noreturn]] void fail(const std::string& file, std::size_t line, const std::string& what) {
  throw GcodeError(file, line, what);
}

std::string byte_hex(unsigned char c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", c);
  return buf;
}

// Bytes that never occur in a text program: NUL and the other control
// characters but tab, carriage return, form feed and vertical tab.
bool is_binary(unsigned char c) {
  return (c < 0x20 && c != '\t' && c != '\r' && c != '\f' && c != '\v') || c == 0x7f;
}

// What a word that LinuxCNC knows but this reader does not support is called
// in the error (they change the path in ways the pieces cannot carry).
std::optional<std::string> unsupported_character(char c) {
  switch (c) {
    case '#': return "parameters (#)";
    case '[': case ']': return "expressions ([ ])";
    case '@': case '^': return "polar coordinates (@ ^)";
    default: return std::nullopt;
  }
}

class Lexer {
 public:
  Lexer(std::string_view text, const std::string& file, std::size_t line)
      : text_(text), file_(file), line_(line) {}

  // The block's words, comments and blanks removed. LinuxCNC ignores blanks
  // anywhere outside comments ("G 1 X 1 0" is G1 X10), so does this lexer.
  Lexed lex() {
    squeeze();
    Lexed out;
    pos_ = 0;
    if (peek() == '/') {  // block delete: the block is read (docs/gcode.md)
      ++pos_;
      out.block_delete = true;
    }
    if (peek() == 'N') out.n = line_number();
    while (pos_ < squeezed_.size()) out.words.push_back(word());
    return out;
  }

 private:
  [[noreturn]] void error(const std::string& what) const { fail(file_, line_, what); }
  char peek() const { return pos_ < squeezed_.size() ? squeezed_[pos_] : '\0'; }

  // Copies the text without blanks and comments into squeezed_, upper case.
  void squeeze() {
    for (std::size_t i = 0; i < text_.size(); ++i) {
      const char c = text_[i];
      if (c == ';') return;
      if (c == '(') {
        i = comment_end(i);
        continue;
      }
      if (c == ')') error("')' with no comment to close");
      if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') continue;
      if (static_cast<unsigned char>(c) >= 0x80) error("character " + byte_hex(c) + " outside a comment");
      squeezed_ += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    }
  }

  std::size_t comment_end(std::size_t open) const {
    for (std::size_t i = open + 1; i < text_.size(); ++i) {
      if (text_[i] == ')') return i;
      if (text_[i] == '(') error("nested comment: '(' inside a comment");
    }
    error("comment not closed: '(' with no ')' on its line");
  }

  long line_number() {
    ++pos_;
    const std::size_t from = pos_;
    while (std::isdigit(static_cast<unsigned char>(peek()))) ++pos_;
    if (pos_ == from) error("N with no line number");
    if (pos_ - from > 9) error("N number too long");
    return std::stol(squeezed_.substr(from, pos_ - from));
  }

  RawWord word() {
    const char letter = squeezed_[pos_];
    if (auto what = unsupported_character(letter)) error("unsupported: " + *what);
    if (letter == 'O') error("unsupported: O-codes (subroutines and control flow)");
    if (letter == 'N') error("N number not at the start of the block");
    if (letter < 'A' || letter > 'Z') error(std::string("unexpected character '") + letter + "'");
    ++pos_;
    if (auto what = unsupported_character(peek())) error("unsupported: " + *what);
    return {letter, number(letter), current_number_};
  }

  // A decimal number as LinuxCNC reads it: sign, digits, at most one point,
  // no exponent.
  double number(char letter) {
    const std::size_t from = pos_;
    if (peek() == '+' || peek() == '-') ++pos_;
    std::size_t digits = 0;
    bool point = false;
    while (std::isdigit(static_cast<unsigned char>(peek())) || (peek() == '.' && !point)) {
      if (peek() == '.') point = true;
      else ++digits;
      ++pos_;
    }
    if (digits == 0) error(std::string("word ") + letter + " with no number");
    std::string_view s(squeezed_.data() + from, pos_ - from);
    current_number_ = s;
    if (s.front() == '+') s.remove_prefix(1);
    double v = 0;
    std::string buf(s);
    if (buf.back() == '.') buf.pop_back();
    if (buf.front() == '.' || (buf.size() > 1 && buf[0] == '-' && buf[1] == '.'))
      buf.insert(buf.front() == '-' ? 1 : 0, "0");
    const auto r = std::from_chars(buf.data(), buf.data() + buf.size(), v);
    if (r.ec != std::errc() || r.ptr != buf.data() + buf.size() || !std::isfinite(v))
      error(std::string("bad number after ") + letter);
    return v;
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t line_;
  std::string squeezed_;
  std::size_t pos_ = 0;
  std::string_view current_number_;
};

// ---- the block's words, by meaning ---------------------------------------------

// G codes are handled as ten times their number (G90.1 is 901).
int g_tenths(double v) { return std::fabs(v) < 1e6 ? static_cast<int>(std::lround(v * 10)) : -1; }

// LinuxCNC's modal groups of the G codes this reader knows (0: non-modal).
enum Group { g_nonmodal, g_motion, g_plane, g_distance, g_arc_distance, g_feed_mode, g_units,
             g_cutter, g_tool_length, g_return, g_coord, g_path, g_spindle, g_lathe, g_count };

struct GInfo {
  int code;
  Group group;
  const char* unsupported;  // why it is refused, or nullptr
};

constexpr GInfo kGCodes[] = {
    {0, g_motion, nullptr}, {10, g_motion, nullptr}, {20, g_motion, nullptr}, {30, g_motion, nullptr},
    {40, g_nonmodal, nullptr},
    {50, g_motion, "G5 (cubic spline)"}, {51, g_motion, "G5.1 (quadratic spline)"},
    {52, g_motion, "G5.2 (NURBS)"}, {53, g_motion, "G5.3 (NURBS)"},
    {70, g_lathe, "G7 (lathe diameter mode)"}, {80, g_lathe, "G8 (lathe radius mode)"},
    {100, g_nonmodal, "G10 (setting offsets or tool data)"},
    {170, g_plane, nullptr}, {180, g_plane, nullptr}, {190, g_plane, nullptr},
    {171, g_plane, "G17.1 (U-V plane)"}, {181, g_plane, "G18.1 (W-U plane)"}, {191, g_plane, "G19.1 (V-W plane)"},
    {200, g_units, nullptr}, {210, g_units, nullptr},
    {280, g_nonmodal, "G28 (return to a stored position)"}, {281, g_nonmodal, "G28.1 (storing a position)"},
    {300, g_nonmodal, "G30 (return to a stored position)"}, {301, g_nonmodal, "G30.1 (storing a position)"},
    {330, g_motion, "G33 (spindle-synchronised motion)"}, {331, g_motion, "G33.1 (rigid tapping)"},
    {381, g_motion, "G38.x (probing)"}, {382, g_motion, "G38.x (probing)"}, {383, g_motion, "G38.x (probing)"},
    {384, g_motion, "G38.x (probing)"}, {385, g_motion, "G38.x (probing)"},
    {400, g_cutter, nullptr},
    {410, g_cutter, "G41 (cutter compensation)"}, {411, g_cutter, "G41.1 (cutter compensation)"},
    {420, g_cutter, "G42 (cutter compensation)"}, {421, g_cutter, "G42.1 (cutter compensation)"},
    {430, g_tool_length, nullptr}, {431, g_tool_length, "G43.1 (dynamic tool length)"},
    {432, g_tool_length, "G43.2 (added tool length)"}, {490, g_tool_length, nullptr},
    {520, g_nonmodal, "G52 (local offset)"}, {530, g_nonmodal, nullptr},
    {540, g_coord, nullptr}, {550, g_coord, nullptr}, {560, g_coord, nullptr}, {570, g_coord, nullptr},
    {580, g_coord, nullptr}, {590, g_coord, nullptr}, {591, g_coord, nullptr}, {592, g_coord, nullptr},
    {593, g_coord, nullptr},
    {610, g_path, nullptr}, {611, g_path, nullptr}, {640, g_path, nullptr},
    {730, g_motion, "G73 (canned cycle)"}, {740, g_motion, "G74 (canned cycle)"},
    {760, g_motion, "G76 (threading cycle)"}, {800, g_motion, nullptr},
    {810, g_motion, "G81 (canned cycle)"}, {820, g_motion, "G82 (canned cycle)"},
    {830, g_motion, "G83 (canned cycle)"}, {840, g_motion, "G84 (canned cycle)"},
    {850, g_motion, "G85 (canned cycle)"}, {860, g_motion, "G86 (canned cycle)"},
    {870, g_motion, "G87 (canned cycle)"}, {880, g_motion, "G88 (canned cycle)"},
    {890, g_motion, "G89 (canned cycle)"},
    {900, g_distance, nullptr}, {910, g_distance, nullptr},
    {901, g_arc_distance, nullptr}, {911, g_arc_distance, nullptr},
    {920, g_nonmodal, "G92 (coordinate offset)"}, {921, g_nonmodal, "G92.1 (coordinate offset)"},
    {922, g_nonmodal, "G92.2 (coordinate offset)"}, {923, g_nonmodal, "G92.3 (coordinate offset)"},
    {930, g_feed_mode, nullptr}, {940, g_feed_mode, nullptr},
    {950, g_feed_mode, "G95 (feed per revolution)"},
    {960, g_spindle, nullptr}, {970, g_spindle, nullptr},
    {980, g_return, nullptr}, {990, g_return, nullptr},
};

const GInfo* find_g(int code) {
  for (const GInfo& g : kGCodes)
    if (g.code == code) return &g;
  return nullptr;
}

std::string g_name(int tenths) {
  return "G" + std::to_string(tenths / 10) + (tenths % 10 ? "." + std::to_string(tenths % 10) : "");
}

// The words of one block, each letter at most once (but G and M).
struct Block {
  std::array<int, g_count> g{};  // per group, the code in tenths; -1 none
  std::vector<int> m;
  std::array<std::optional<double>, 26> value{};  // by letter
  std::vector<Word> passed;                       // M, S, T, D, H, Q, harmless G codes
  bool has(char c) const { return value[c - 'A'].has_value(); }
  double get(char c) const { return *value[c - 'A']; }
  bool axis_words() const {
    return has('X') || has('Y') || has('Z') || has('A') || has('B') || has('C');
  }
};

// ---- the interpreter's state -------------------------------------------------------

enum class Motion { none, traverse, feed, cw, ccw };

struct Axes {  // the six axes of a position, linear in program units or mm
  double v[6] = {0, 0, 0, 0, 0, 0};  // x y z a b c
};

}  // namespace

struct Reader::State {
  std::istream& in;
  std::string file;
  Options options;

  std::size_t line = 0;
  bool finished = false;
  bool opened_by_percent = false;
  bool seen_block = false;

  // Modal state, as LinuxCNC starts it (no INI file): mm, G17, G90, G91.1,
  // G94 with F 0, G54, no tool length, no motion mode (G80).
  bool inches = false;
  bool incremental = false;
  bool arc_centre_absolute = false;
  Plane plane = Plane::xy;
  bool inverse_time = false;
  double f_word = 0;
  Motion motion = Motion::none;
  int coord_system = 0;
  double tool_length = 0;  // mm, Z
  int selected_tool = 0;
  int loaded_tool = 0;

  Axes machine;  // mm and degrees, the current position
  // A block with G4 and a motion makes two pieces: the motion waits here.
  std::optional<Piece> pending;

  State(std::istream& i, std::string f, Options o) : in(i), file(std::move(f)), options(std::move(o)) {}

  [[noreturn]] void error(const std::string& what) const { fail(file, line, what); }
  double scale() const { return inches ? kMmPerInch : 1.0; }

  bool read_line(std::string& out);
  std::optional<Piece> next();
  std::optional<Piece> execute(const std::string& text, const Lexed& lexed);
  Block classify(const Lexed& lexed) const;
  void add_g(Block& b, double value) const;
  void check_words(const Block& b) const;

  void set_modes(const Block& b);
  void set_tool_length(const Block& b);
  double tool_table_length(int tool) const;

  // Offsets of the program frame from the machine frame, per axis (mm, degrees).
  Axes origin() const;
  Axes to_program(const Axes& machine_pos) const;
  Axes to_machine(const Axes& program_pos) const;
  Axes block_end(const Block& b, bool machine_coordinates) const;

  Piece straight(const Block& b, Kind kind, bool machine_coordinates);
  Piece arc(const Block& b, Direction dir);
  void fill_timing(Piece& p, bool xyz_moves) const;
  void check_feed(const Block& b, const char* code) const;
};

namespace {

Point3 point_of(const Axes& a) { return {a.v[0], a.v[1], a.v[2]}; }
Rotary rotary_of(const Axes& a) { return {a.v[3], a.v[4], a.v[5]}; }

// The plane's first, second and normal axis indices (0 x, 1 y, 2 z).
std::array<int, 3> plane_axes(Plane p) {
  switch (p) {
    case Plane::xy: return {0, 1, 2};
    case Plane::zx: return {2, 0, 1};
    case Plane::yz: return {1, 2, 0};
  }
  return {0, 1, 2};
}

// The centre-offset letters of the plane's first and second axis, and the one
// that is not allowed in it.
std::array<char, 3> plane_offset_letters(Plane p) {
  switch (p) {
    case Plane::xy: return {'I', 'J', 'K'};
    case Plane::zx: return {'K', 'I', 'J'};
    case Plane::yz: return {'J', 'K', 'I'};
  }
  return {'I', 'J', 'K'};
}

const char* plane_code(Plane p) {
  switch (p) {
    case Plane::xy: return "G17";
    case Plane::zx: return "G18";
    case Plane::yz: return "G19";
  }
  return "";
}

// The angle turned from start to end about the centre, > 0, in the arc's
// direction, plus (turns - 1) full turns: LinuxCNC's find_turn, with its
// planner's rule that an end this close to the start closes a full turn.
double sweep_angle(double su, double sv, double eu, double ev, double cu, double cv, Direction dir,
                   int turns, double fuzz) {
  const double two_pi = 2 * std::numbers::pi;
  double alpha = std::atan2(sv - cv, su - cu);
  double beta = std::atan2(ev - cv, eu - cu);
  double theta;
  if (std::hypot(eu - su, ev - sv) < fuzz) {
    theta = two_pi;
  } else if (dir == Direction::ccw) {
    if (beta <= alpha) beta += two_pi;
    theta = beta - alpha;
  } else {
    if (alpha <= beta) alpha += two_pi;
    theta = alpha - beta;
  }
  // LinuxCNC's motion planner (posemath's pmCircleInit) runs an arc of less
  // than CIRCLE_FUZZ = 1e-6 rad as a full turn: the path the machine cuts.
  if (theta < kLinuxcncCircleFuzz) theta = two_pi;
  return theta + (turns - 1) * two_pi;
}

}  // namespace

// ---- lines -------------------------------------------------------------------------

// One line into `out` without its end; false at the end of the stream. A line
// is read byte by byte up to kMaxLineBytes, so that a file with no line ends
// cannot make the reader hold it whole.
bool Reader::State::read_line(std::string& out) {
  out.clear();
  std::streambuf* buf = in.rdbuf();
  if (!buf) return false;
  bool any = false;
  for (;;) {
    const int c = buf->sbumpc();
    if (c == std::char_traits<char>::eof()) return any;
    any = true;
    if (c == '\n') return true;
    if (out.size() >= kMaxLineBytes) {
      line += 1;
      error("line longer than " + std::to_string(kMaxLineBytes) + " bytes");
    }
    out += static_cast<char>(c);
  }
}

std::optional<Piece> Reader::State::next() {
  if (pending) {
    std::optional<Piece> p = std::move(pending);
    pending.reset();
    return p;
  }
  std::string text;
  while (!finished && read_line(text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.size() > kMaxLinuxcncLine)
      error("a line of " + std::to_string(text.size()) + " characters: LinuxCNC reads at most " +
            std::to_string(kMaxLinuxcncLine) + " (\"Command too long\")");
    for (std::size_t i = 0; i < text.size(); ++i)
      if (is_binary(static_cast<unsigned char>(text[i])))
        error("not a text file: byte " + byte_hex(text[i]) + " at column " + std::to_string(i + 1));
    const std::size_t first = text.find_first_not_of(" \t\f\v");
    if (first != std::string::npos && text[first] == '%') {
      // The first % opens the program, the next one ends it; a % after
      // blocks with none before also ends it.
      if (opened_by_percent || seen_block) finished = true;
      opened_by_percent = true;
      continue;
    }
    Lexed lexed = Lexer(text, file, line).lex();
    if (lexed.words.empty()) continue;
    seen_block = true;
    if (auto piece = execute(text, lexed)) return piece;
  }
  finished = true;
  return std::nullopt;
}

// ---- words --------------------------------------------------------------------------

void Reader::State::add_g(Block& b, double value) const {
  const int code = g_tenths(value);
  const GInfo* info = std::abs(value * 10 - code) < 1e-6 ? find_g(code) : nullptr;
  if (!info) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "G%g", value);
    error(std::string("unknown G code ") + buf);
  }
  if (info->unsupported) error(std::string("unsupported: ") + info->unsupported);
  if (info->group == g_nonmodal) {
    // G4 and G53 may come together (LinuxCNC allows one of group 0; so do we).
    if (b.g[g_nonmodal] >= 0) error(g_name(b.g[g_nonmodal]) + " and " + g_name(code) + " in one block");
  } else if (b.g[info->group] >= 0) {
    error(g_name(b.g[info->group]) + " and " + g_name(code) + " in one block (same modal group)");
  }
  b.g[info->group] = code;
  if (info->group == g_path || info->group == g_spindle || info->group == g_return)
    b.passed.push_back({'G', code / 10.0});
}

Block Reader::State::classify(const Lexed& lexed) const {
  Block b;
  b.g.fill(-1);
  for (const RawWord& w : lexed.words) {
    switch (w.letter) {
      case 'G': add_g(b, w.value); continue;
      case 'M':
        if (!(std::fabs(w.value) < 1e6)) error("M code out of range");
        b.m.push_back(static_cast<int>(std::lround(w.value)));
        b.passed.push_back({'M', w.value});
        continue;
      case 'U': case 'V': case 'W': error(std::string("unsupported: ") + w.letter + " axis");
      case 'E': error("unknown word 'E'");
      default: break;
    }
    if (b.has(w.letter)) error(std::string("two ") + w.letter + " words in one block");
    b.value[w.letter - 'A'] = w.value;
    if (w.letter == 'S' || w.letter == 'T' || w.letter == 'D' || w.letter == 'H' || w.letter == 'Q')
      b.passed.push_back({w.letter, w.value});
  }
  return b;
}

namespace {
// A whole number that fits an int (converting anything else would be undefined).
bool is_tool_number(double v) { return v >= 0 && v <= 1e9 && v == std::floor(v); }
}  // namespace

// Words that no code of the block uses are errors, as in LinuxCNC.
void Reader::State::check_words(const Block& b) const {
  const int m = b.g[g_motion];
  const bool arc_code = m == 20 || m == 30 || (m < 0 && (motion == Motion::cw || motion == Motion::ccw) && b.axis_words());
  const bool any_arc_word = b.has('I') || b.has('J') || b.has('K') || b.has('R');
  if (any_arc_word && !arc_code) error("I, J, K or R word with no G2 or G3 to use it");
  const bool dwell = b.g[g_nonmodal] == 40;
  const bool path_p = b.g[g_path] == 640;
  if (b.has('P') && !arc_code && !dwell && !path_p && b.m.empty())
    error("P word with no G2, G3, G4, G64 or M code to use it");
  if (b.has('Q') && !path_p && b.m.empty()) error("Q word with no G64 or M code to use it");
  // L is used by M66 (wait for an input), and otherwise by G10 and the
  // canned cycles, which are refused on their own.
  if (b.has('L') && b.m.empty()) error("L word with no code to use it");
  if (dwell && !b.has('P')) error("G4 with no P word (dwell time)");
  if (dwell && b.get('P') < 0) error("negative dwell time");
  for (char c : {'T', 'H'})
    if (b.has(c) && !is_tool_number(b.get(c))) error(std::string(1, c) + " word is not a tool number");
  if (b.has('F') && b.get('F') < 0) error("negative F word");
  if (b.g[g_motion] == 800 && b.axis_words()) error("axis words with G80 (motion cancelled)");
}

// ---- modes, in LinuxCNC's order of execution ---------------------------------------

double Reader::State::tool_table_length(int tool) const {
  if (tool == 0) return 0;
  const auto it = options.tool_lengths.find(tool);
  if (it == options.tool_lengths.end())
    error("tool " + std::to_string(tool) + " is not in the tool table");
  return it->second;
}

void Reader::State::set_tool_length(const Block& b) {
  if (b.g[g_tool_length] == 490) tool_length = 0;
  if (b.g[g_tool_length] == 430)
    tool_length = tool_table_length(b.has('H') ? static_cast<int>(b.get('H')) : loaded_tool);
}

void Reader::State::set_modes(const Block& b) {
  // Feed mode, then F: G93 and G94 both forget the feed rate (LinuxCNC sets it
  // to 0 when entering G94; G93 needs F on every block anyway).
  if (b.g[g_feed_mode] == 930) inverse_time = true;
  if (b.g[g_feed_mode] == 940) {
    inverse_time = false;
    f_word = 0;
  }
  if (b.has('F')) f_word = b.get('F');
  if (b.has('T')) selected_tool = static_cast<int>(b.get('T'));
  for (int m : b.m) {
    if (m == 6) loaded_tool = selected_tool;
    if (m == 61) {
      if (!b.has('Q') || !is_tool_number(b.get('Q'))) error("M61 with no tool number (Q word)");
      loaded_tool = static_cast<int>(std::lround(b.get('Q')));
    }
  }
  switch (b.g[g_plane]) {
    case 170: plane = Plane::xy; break;
    case 180: plane = Plane::zx; break;
    case 190: plane = Plane::yz; break;
    default: break;
  }
  if (b.g[g_units] == 200) inches = true;
  if (b.g[g_units] == 210) inches = false;
  set_tool_length(b);
  if (b.g[g_coord] >= 540) {
    const int c = b.g[g_coord];
    coord_system = c <= 590 ? (c - 540) / 10 : 6 + (c - 591);
  }
  if (b.g[g_distance] == 900) incremental = false;
  if (b.g[g_distance] == 910) incremental = true;
  if (b.g[g_arc_distance] == 901) arc_centre_absolute = true;
  if (b.g[g_arc_distance] == 911) arc_centre_absolute = false;
}

// ---- frames -----------------------------------------------------------------------

Axes Reader::State::origin() const {
  const WorkOffset& w = options.work_offsets[coord_system];
  Axes o;
  o.v[0] = w.linear.x;
  o.v[1] = w.linear.y;
  o.v[2] = w.linear.z + tool_length;
  o.v[3] = w.rotary.a;
  o.v[4] = w.rotary.b;
  o.v[5] = w.rotary.c;
  return o;
}

// Program coordinates: linear axes in program units, rotary in degrees.
Axes Reader::State::to_program(const Axes& m) const {
  const Axes o = origin();
  Axes p;
  for (int i = 0; i < 6; ++i) p.v[i] = (m.v[i] - o.v[i]) / (i < 3 ? scale() : 1.0);
  return p;
}

Axes Reader::State::to_machine(const Axes& p) const {
  const Axes o = origin();
  Axes m;
  for (int i = 0; i < 6; ++i) m.v[i] = p.v[i] * (i < 3 ? scale() : 1.0) + o.v[i];
  return m;
}

// The block's end point in the machine frame. G53: the words are machine
// coordinates (in program units); otherwise absolute or incremental program
// coordinates. An axis without a word stays where it is.
Axes Reader::State::block_end(const Block& b, bool machine_coordinates) const {
  static constexpr char kLetters[6] = {'X', 'Y', 'Z', 'A', 'B', 'C'};
  if (machine_coordinates) {
    Axes end = machine;
    for (int i = 0; i < 6; ++i)
      if (b.has(kLetters[i])) end.v[i] = b.get(kLetters[i]) * (i < 3 ? scale() : 1.0);
    return end;
  }
  // Only the axes with a word go through the program frame: the others keep
  // their machine value exactly (machine -> program -> machine is not exact,
  // (0.1 - 100) + 100 != 0.1, and would make a rotary-only move after a
  // frame change move X, Y or Z by a rounding, timed along that instead).
  const Axes p = to_program(machine);
  Axes target = p;
  for (int i = 0; i < 6; ++i)
    if (b.has(kLetters[i])) target.v[i] = incremental ? p.v[i] + b.get(kLetters[i]) : b.get(kLetters[i]);
  const Axes moved = to_machine(target);
  Axes end = machine;
  for (int i = 0; i < 6; ++i)
    if (b.has(kLetters[i])) end.v[i] = moved.v[i];
  return end;
}

// ---- motions ----------------------------------------------------------------------

void Reader::State::check_feed(const Block& b, const char* code) const {
  if (inverse_time) {
    if (!b.has('F')) error(std::string(code) + " in inverse time (G93) with no F word");
    if (b.get('F') <= 0) error(std::string(code) + " in inverse time (G93) with F 0");
  } else if (f_word <= 0) {
    error(std::string(code) + " with no feed rate (F missing before the first feed move)");
  }
}

// Path length and duration. A move of the rotary axes alone is measured in
// degrees, as LinuxCNC times it (F in degrees per minute); a move that also
// moves X, Y or Z is measured along XYZ, the rotary axes keeping pace.
void Reader::State::fill_timing(Piece& p, bool xyz_moves) const {
  const double da = p.rotary_end.a - p.rotary_start.a, db = p.rotary_end.b - p.rotary_start.b,
               dc = p.rotary_end.c - p.rotary_start.c;
  const double rotary = std::sqrt(da * da + db * db + dc * dc);
  p.path_in_degrees = !xyz_moves && rotary > 0;
  if (p.path_in_degrees) p.path_length = rotary;
  p.f_word = p.kind == Kind::traverse ? 0 : f_word;
  if (p.kind == Kind::traverse) {
    p.feed_mode = FeedMode::rapid;
    p.feed = options.rapid_feed;
    p.rate = p.path_in_degrees ? options.rapid_rotary_feed : options.rapid_feed;
    p.duration = p.path_length > 0 ? 60 * p.path_length / p.rate : 0;
  } else if (inverse_time) {
    p.feed_mode = FeedMode::inverse_time;
    p.feed = p.rate = f_word;
    p.duration = p.path_length > 0 ? 60 / f_word : 0;
    // LinuxCNC (2.9, interp_inverse.cc) feeds an inverse-time move at
    // max(0.1, length x F) program units (degrees) per minute: a move so short
    // that length x F < 0.1 runs at that floor, and lasts longer than 1/F.
    const double length = p.path_in_degrees ? p.path_length : p.path_length / scale();
    if (length > 0 && length * f_word < kInverseTimeFloor) {
      p.inverse_time_floor = true;
      p.rate = kInverseTimeFloor;
      p.rate_inches = inches && !p.path_in_degrees;
      p.duration = 60 * length / kInverseTimeFloor;
    }
  } else {
    p.feed_mode = FeedMode::units_per_minute;
    p.feed = f_word * scale();
    p.rate = f_word;
    p.rate_inches = inches && !p.path_in_degrees;
    const double rate = p.path_in_degrees ? f_word : p.feed;
    p.duration = p.path_length > 0 ? 60 * p.path_length / rate : 0;
  }
}

Piece Reader::State::straight(const Block& b, Kind kind, bool machine_coordinates) {
  if (kind == Kind::feed_line) check_feed(b, "G1");
  Piece p;
  p.kind = kind;
  const Axes end = block_end(b, machine_coordinates);
  p.start = point_of(machine);
  p.rotary_start = rotary_of(machine);
  p.end = point_of(end);
  p.rotary_end = rotary_of(end);
  const double dx = p.end.x - p.start.x, dy = p.end.y - p.start.y, dz = p.end.z - p.start.z;
  p.path_length = std::sqrt(dx * dx + dy * dy + dz * dz);
  fill_timing(p, p.path_length > 0);
  machine = end;
  return p;
}

Piece Reader::State::arc(const Block& b, Direction dir) {
  const char* code = dir == Direction::cw ? "G2" : "G3";
  check_feed(b, code);
  const bool r_form = b.has('R');
  const auto [l1, l2, lnot] = plane_offset_letters(plane);
  if (!r_form && !b.has(l1) && !b.has(l2) && !b.has(lnot)) error(std::string(code) + " with no R, I, J or K word");
  if (r_form && (b.has('I') || b.has('J') || b.has('K'))) error(std::string(code) + " with both R and I, J, K words");
  if (b.has(lnot)) error(std::string(1, lnot) + " word in an arc in the " + plane_code(plane) + " plane");
  int turns = 1;
  if (b.has('P')) {
    const double pv = b.get('P');
    // A bound that keeps the count an int; no program turns a million times.
    if (pv > 1e6) error(std::string("P word of ") + code + " asks for more than a million turns");
    turns = static_cast<int>(std::lround(pv));
    if (std::fabs(pv - turns) > 0.001) error(std::string("P word of ") + code + " is not an integer");
    if (turns < 1) error(std::string("P word of ") + code + " must be 1 or more");
  }
  const ArcTolerances& tol = inches ? kInchArcs : kMmArcs;
  const auto [iu, iv, iw] = plane_axes(plane);
  const Axes start_p = to_program(machine);
  const Axes end_m = block_end(b, false);
  const Axes end_p = to_program(end_m);
  const double su = start_p.v[iu], sv = start_p.v[iv], eu = end_p.v[iu], ev = end_p.v[iv];
  double cu, cv;
  if (r_form) {
    // interp_arc.cc arc_data_r: the centre on the chord's bisector, on the
    // side that makes the short arc for R > 0, the long one for R < 0.
    const double radius = b.get('R');
    if (eu == su && ev == sv) error(std::string(code) + " R arc whose end is its start (a full circle needs I, J, K)");
    const double abs_r = std::fabs(radius);
    const double mu = (su + eu) / 2, mv = (sv + ev) / 2;
    double half = std::hypot(mu - eu, mv - ev);
    if (half - abs_r > tol.radius)
      error(std::string(code) + " R arc too small to reach its end: half chord " + std::to_string(half) +
            " > |R| " + std::to_string(abs_r) + " beyond the tolerance");
    if (half / abs_r > 1 - kSemicircleTiny) half = abs_r;
    const bool right = (dir == Direction::cw) == (radius > 0);
    const double theta = std::atan2(ev - sv, eu - su) + (right ? -std::numbers::pi / 2 : std::numbers::pi / 2);
    const double offset = abs_r * std::cos(std::asin(half / abs_r));
    cu = mu + offset * std::cos(theta);
    cv = mv + offset * std::sin(theta);
  } else {
    const double ou = b.has(l1) ? b.get(l1) : 0, ov = b.has(l2) ? b.get(l2) : 0;
    if (arc_centre_absolute && (!b.has(l1) || !b.has(l2)))
      error(std::string(1, b.has(l1) ? l2 : l1) + " word missing in an absolute-centre arc (G90.1)");
    cu = arc_centre_absolute ? ou : su + ou;
    cv = arc_centre_absolute ? ov : sv + ov;
    const double r1 = std::hypot(cu - su, cv - sv), r2 = std::hypot(cu - eu, cv - ev);
    if (r1 < tol.radius || r2 < tol.radius) error(std::string(code) + " arc of zero radius");
    // interp_arc.cc arc_data_ijk: far off in absolute terms, or off both
    // absolutely and relatively.
    const double abs_err = std::fabs(r1 - r2), rel_err = abs_err / std::max(r1, r2);
    if (abs_err > 100 * tol.spiral_abs || (rel_err > tol.spiral_rel && abs_err > tol.spiral_abs)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "radius to the end of the arc (%.4f) differs from the radius to its start (%.4f)",
                    r2, r1);
      error(std::string(code) + " " + buf);
    }
  }
  Piece p;
  p.kind = Kind::arc;
  p.plane = plane;
  p.direction = dir;
  p.turns = turns;
  p.start = point_of(machine);
  p.rotary_start = rotary_of(machine);
  p.end = point_of(end_m);
  p.rotary_end = rotary_of(end_m);
  Axes centre_p = start_p;
  centre_p.v[iu] = cu;
  centre_p.v[iv] = cv;
  Axes centre_m = to_machine(centre_p);
  centre_m.v[iw] = machine.v[iw];  // the start's, exactly
  p.centre = point_of(centre_m);
  p.radius = std::hypot(cu - su, cv - sv) * scale();
  p.end_radius = std::hypot(cu - eu, cv - ev) * scale();
  p.sweep = sweep_angle(su, sv, eu, ev, cu, cv, dir, turns, kFullTurnFuzz / scale());
  const double dw = end_m.v[iw] - machine.v[iw];  // 0 exactly when the normal axis has no word
  p.path_length = std::hypot(p.radius * p.sweep, dw);
  fill_timing(p, true);
  machine = end_m;
  return p;
}

std::optional<Piece> Reader::State::execute(const std::string& text, const Lexed& lexed) {
  const Block b = classify(lexed);
  check_words(b);
  set_modes(b);
  // G4 comes before the motion in LinuxCNC's order: a block may dwell, then move.
  std::optional<Piece> dwell;
  if (b.g[g_nonmodal] == 40) {
    dwell.emplace();
    dwell->kind = Kind::dwell;
    dwell->start = dwell->end = point_of(machine);
    dwell->rotary_start = dwell->rotary_end = rotary_of(machine);
    dwell->dwell = dwell->duration = b.get('P');
    dwell->feed_mode = inverse_time ? FeedMode::inverse_time : FeedMode::units_per_minute;
    dwell->f_word = f_word;
  }
  std::optional<Piece> piece;
  switch (b.g[g_motion]) {
    case 0: motion = Motion::traverse; break;
    case 10: motion = Motion::feed; break;
    case 20: motion = Motion::cw; break;
    case 30: motion = Motion::ccw; break;
    case 800: motion = Motion::none; break;
    default: break;
  }
  const bool machine_coordinates = b.g[g_nonmodal] == 530;
  // A motion code moves even with no axis word (LinuxCNC emits the move);
  // axis words alone move in the modal motion.
  const bool moves = (b.g[g_motion] >= 0 && b.g[g_motion] != 800) || b.axis_words();
  if (moves) {
    if (motion == Motion::none) error("axis words with no motion code (G0, G1, G2, G3) in effect");
    if (machine_coordinates && motion != Motion::traverse && motion != Motion::feed)
      error("G53 with an arc: G53 needs G0 or G1");
    if (machine_coordinates && incremental) error("G53 in incremental distance mode (G91)");
    switch (motion) {
      case Motion::traverse: piece = straight(b, Kind::traverse, machine_coordinates); break;
      case Motion::feed: piece = straight(b, Kind::feed_line, machine_coordinates); break;
      case Motion::cw: piece = arc(b, Direction::cw); break;
      case Motion::ccw: piece = arc(b, Direction::ccw); break;
      case Motion::none: break;
    }
  } else if (machine_coordinates) {
    error("G53 with no motion");
  }
  for (int m : b.m)
    if (m == 2 || m == 30) finished = true;
  for (std::optional<Piece>* p : {&dwell, &piece}) {
    if (!*p) continue;
    (*p)->line = line;
    (*p)->source = text;
    (*p)->n = lexed.n;
    (*p)->words = b.passed;
    const Axes o = origin();
    (*p)->frame_offset = point_of(o);
    (*p)->frame_rotary_offset = rotary_of(o);
    (*p)->inches = inches;
    (*p)->centre_absolute = arc_centre_absolute;
  }
  if (dwell && piece) {
    pending = std::move(piece);
    return dwell;
  }
  return dwell ? dwell : piece;
}

// ---- the public face ---------------------------------------------------------------

Reader::Reader(std::istream& in, std::string file, Options options)
    : state_(std::make_unique<State>(in, std::move(file), std::move(options))) {
  if (!(state_->options.rapid_feed > 0) || !(state_->options.rapid_rotary_feed > 0))
    throw GcodeError(state_->file, 0, "rapid rates must be > 0");
}
Reader::~Reader() = default;
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;

std::optional<Piece> Reader::next() {
  if (state_->finished && !state_->pending) return std::nullopt;
  try {
    return state_->next();
  } catch (...) {
    state_->finished = true;  // a reader that failed reads no further
    state_->pending.reset();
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
  if (!in) throw GcodeError(path, 0, "cannot open file");
  return read_all(in, path, options);
}

WrittenBlock lex_block(const std::string& text, const std::string& file, std::size_t line) {
  Lexer lexer(text, file, line);  // the words' texts point into it
  const Lexed lexed = lexer.lex();
  WrittenBlock out;
  out.block_delete = lexed.block_delete;
  out.n = lexed.n;
  for (const RawWord& w : lexed.words) out.words.push_back({w.letter, w.value, std::string(w.text)});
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
  const auto [iu, iv, iw] = plane_axes(p.plane);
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
