// The G-code reader: an RS274NGC program (the subset CAM tools emit) read
// with LinuxCNC's semantics, one piece per motion block (docs/gcode.md).
//
// The reader pulls one block at a time from a stream, so a program of any
// length is read in flat memory; read_all() gathers every piece for small
// programs and tests. Every coordinate of a piece is in millimetres in the
// machine frame: the program's value in program units, plus the work offset
// of the active coordinate system, plus the tool length (Z) of G43.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <istream>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ivm::gcode {

struct Point3 {
  double x = 0, y = 0, z = 0;
};

// Rotary axes, in degrees.
struct Rotary {
  double a = 0, b = 0, c = 0;
};

enum class Kind {
  traverse,   // G0, at the caller's rapid rate
  feed_line,  // G1
  arc,        // G2, G3: a circular arc, or a helix when the normal axis moves
  dwell,      // G4: the machine stands still for P seconds
};

// The plane of an arc, named by its codes' meaning: G17 is X-Y (normal Z),
// G18 is Z-X (normal Y), G19 is Y-Z (normal X). In each, the first and the
// second coordinate and the normal make a right-handed frame, so that
// "counterclockwise seen from the positive normal axis" is the positive turn
// in the plane's own coordinates, as in LinuxCNC. Each plane's axes, codes
// and names: gcode/plane.hpp.
enum class Plane { xy, zx, yz };

enum class Direction { cw, ccw };  // G2, G3

enum class FeedMode {
  units_per_minute,  // G94: feed is mm/min (degrees/min for a rotary-only move)
  inverse_time,      // G93: feed is 1/min, the block lasts 1/F minutes
  rapid,             // G0: feed is the caller's rapid rate, mm/min
};

// A word the reader does not interpret but keeps for later stages: M codes,
// S, T, D, H, Q, and G codes that change nothing on the path (G61, G64, ...).
struct Word {
  char letter = 0;  // upper case
  double value = 0;
};

// A line that called a subroutine: where a piece of a subroutine comes from.
struct CallSite {
  std::string file;  // "" for the program itself
  std::size_t line = 0;
};

struct Piece {
  std::size_t line = 0;   // line, 1-based, in `file`
  std::string source;     // the block as written, without its line end
  std::optional<long> n;  // its N number, if any
  // The file of the line: "" for the program itself, else the subroutine
  // file it was read from; the calls that led there, innermost first (empty
  // in the program's own body).
  std::string file;
  std::vector<CallSite> called_from;
  // The piece's place among those of its line's execution, from 1: a canned
  // cycle's motions, a dwell and a move on one line.
  std::size_t index_in_line = 1;
  Kind kind = Kind::feed_line;
  // G88's retract, which the operator makes by hand after the cycle stops:
  // taken as a rapid move along the cycle's axis (rs274 emits no motion).
  bool manual = false;
  // Made by the interpreter rather than written as a motion: the moves and
  // dwells of a canned cycle, the two moves of G28 / G30.
  bool generated = false;

  Point3 start, end;            // mm, machine frame
  Rotary rotary_start, rotary_end;  // degrees, machine frame

  // Arcs only.
  Plane plane = Plane::xy;
  Point3 centre;       // machine frame; its normal coordinate is the start's
  Direction direction = Direction::ccw;
  int turns = 1;       // P: 1 for an arc of less than a full turn, more for extra full turns
  double radius = 0;   // mm, from the centre to the start
  double end_radius = 0;  // mm, from the centre to the end (differs within LinuxCNC's tolerance)
  double sweep = 0;    // radians turned, > 0, in `direction`

  FeedMode feed_mode = FeedMode::units_per_minute;
  double f_word = 0;   // the F number in effect, as programmed (program units, or 1/min)
  double feed = 0;     // mm/min (rapid, units per minute) or 1/min (inverse time)
  // The distance the feed is measured along: the XYZ path in mm, or, for a
  // move of the rotary axes alone, their Euclidean travel in degrees (as
  // LinuxCNC's motion planner times such a move). An arc's is the planner's:
  // sqrt(planar^2 + normal travel^2), planar its fit of the spiral's length
  // (radius x sweep for a circle; gcode/block_spec.hpp, arc_planar_length).
  double path_length = 0;
  bool path_in_degrees = false;
  // What the path is timed with, as the program and the machine give it:
  // the rapid rate (mm/min or deg/min), or F (per minute, or 1/min in G93);
  // under G20 an XYZ feed is `rate` inches per minute (`rate_inches`), so
  // that a certified duration can enclose rate x 25.4 rather than trust its
  // rounding (gcode/block_spec.hpp, block_duration).
  double rate = 0;
  bool rate_inches = false;
  // A G93 move timed as path / rate, `rate` the feed LinuxCNC's interpreter
  // sets, max(0.1, length x F) program units (or degrees) per minute with
  // its own length: a move under that floor (length x F < 0.1), or an arc
  // the planner runs longer or shorter than the interpreter measures it (a
  // spiral; an end within the planner's fuzz of the start). Otherwise a G93
  // move lasts 1/F minutes exactly.
  bool inverse_time_by_rate = false;
  double duration = 0;  // seconds, in doubles (program time, for reports)
  double dwell = 0;     // seconds (Kind::dwell)

  std::vector<Word> words;  // passed through, in the block's order

  // The program frame the block was written in, for tools that write a block
  // back in the program's own coordinates (gcode/emit.hpp): program value =
  // (machine value - frame_offset) / (25.4 if inches else 1) on X Y Z,
  // machine value - frame_rotary_offset on A B C.
  Point3 frame_offset;         // mm: work offset, plus the G43 tool length on Z
  Rotary frame_rotary_offset;  // degrees: the work offset's rotary part
  bool inches = false;         // G20
  bool centre_absolute = false;  // G90.1 (I J K absolute) rather than G91.1
};

// A work offset (G54 .. G59.3) as the caller's machine has it.
struct WorkOffset {
  Point3 linear;   // mm
  Rotary rotary;   // degrees
};

struct Options {
  // The rate of G0 moves in mm/min, and of rotary-only G0 moves in
  // degrees/min. Durations of traverses are path / rate. Must be > 0.
  double rapid_feed = 5000;
  double rapid_rotary_feed = 5000;
  // The tool table: lengths (mm) by tool number, for G43 H (or the tool
  // loaded by M6 / M61), and diameters (mm). A T, M6, M61 or H naming a
  // tool that is not in it is bad input, as in LinuxCNC (tool 0 is none).
  std::map<int, double> tool_lengths;
  std::map<int, double> tool_diameters;
  // G54, G55, ..., G59, G59.1, G59.2, G59.3. G54 is active at the start.
  std::array<WorkOffset, 9> work_offsets{};
  // The positions G28 and G30 return to, machine frame (mm, degrees).
  WorkOffset g28_home, g30_home;
  // Numbered parameters as a LinuxCNC parameter file gives them (applied
  // after the above, which they override: 5161.. G28, 5181.. G30, 5211..
  // G92, 5220 the coordinate system, 5221 + 20 k .. the work offsets),
  // lengths in units of `parameter_unit` mm (25.4 for a machine in inches).
  std::map<int, double> parameters;
  double parameter_unit = 1;
  // Directories searched for the file NAME.ngc of `o<name> call` when the
  // program does not define it (LinuxCNC's SUBROUTINE_PATH); the program's
  // own directory is searched first.
  std::vector<std::string> subroutine_path;
  // Lines run without a motion before the program is taken for an endless
  // loop (a while whose condition never changes): bad input, not a hang.
  std::size_t max_lines_without_motion = 10000000;
};

// The longest line LinuxCNC's interpreter reads (rs274ngc's LINELEN of 255
// bytes with its line end: a line of 253 characters is "Command too long").
constexpr std::size_t kMaxLinuxcncLine = 252;

// Bad input: "FILE:LINE:COLUMN: error: WHAT", as every error of ivmotion
// with a place in a file. Line and column from 1, the column in bytes: of
// the word or character at fault, or of the line's first word when no
// better one is known (first_word_column). Line 0 is the file itself (it
// cannot be opened): "FILE: error: WHAT", as for a spec file.
class GcodeError : public std::runtime_error {
 public:
  GcodeError(std::string file, std::size_t line, std::size_t column, std::string what)
      : std::runtime_error(what),
        file_(std::move(file)),
        line_(line),
        column_(line == 0 ? 0 : std::max<std::size_t>(column, 1)) {}
  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }
  std::size_t column() const noexcept { return column_; }
  std::string format() const;

 private:
  std::string file_;
  std::size_t line_;
  std::size_t column_;
};

// The column (from 1) where the first word of a line as written starts:
// its first character that is neither a blank nor in a comment; a line of
// blanks and comments only, its first comment's; an empty line, 1.
std::size_t first_word_column(std::string_view text);

class Reader {
 public:
  // `in` must outlive the reader. `file` names the program in errors.
  Reader(std::istream& in, std::string file, Options options = {});
  ~Reader();
  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;

  // The next piece, or nothing at the program's end (M2, M30, the closing %,
  // or the end of the stream). Throws GcodeError on bad input.
  std::optional<Piece> next();

 private:
  struct State;
  std::unique_ptr<State> state_;
  bool finished_ = false;
};

// The words of one block as written, lexed by the reader's rules (blanks
// and comments dropped, letters upper case): for tools that rewrite a block
// (gcode/emit.hpp). Throws GcodeError as the reader would, and for a block
// whose values are computed (expressions, parameters) or that is an O-word
// line: such a block cannot be written back word for word.
struct WrittenWord {
  char letter = 0;
  double value = 0;
  std::string number;  // the number as written, blanks removed
};
struct WrittenBlock {
  bool block_delete = false;  // '/'
  std::optional<long> n;
  std::vector<WrittenWord> words;
};
WrittenBlock lex_block(const std::string& text, const std::string& file, std::size_t line);

// Every piece of a program.
std::vector<Piece> read_all(std::istream& in, const std::string& file, const Options& options = {});
std::vector<Piece> read_file(const std::string& path, const Options& options = {});

// The position at fraction s in [0, 1] of a piece: linear for lines, the arc
// (the radius varying linearly from start to end radius, as LinuxCNC's
// planner moves along a slightly spiral arc) with the normal axis linear for
// arcs; the rotary axes move linearly in every kind of piece.
Point3 position_at(const Piece& piece, double s);
Rotary rotary_at(const Piece& piece, double s);

}  // namespace ivm::gcode
