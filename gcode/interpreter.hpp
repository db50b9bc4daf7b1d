// The built-in RS274NGC interpreter behind gcode::Reader (docs/gcode.md):
// LinuxCNC's modal state and order of execution, its parameters, its
// O-word control flow and subroutines, canned cycles, G28/G30, G92/G52 and
// G10, polar coordinates; each motion a Piece, in the machine frame, in mm.
//
// The program is read line by line from its stream; control flow seeks back
// to the start of a remembered line (a loop, a subroutine), as LinuxCNC
// does, so a program is never held whole, loops included. Its files:
// interpreter.cpp (the start, parameters, a block's order of execution),
// interpreter_words.cpp (words and their checks), interpreter_modes.cpp
// (modes and tools), interpreter_frames.cpp (frames, a block's end point),
// interpreter_offsets.cpp (G10, G92, G52, G28, G30), interpreter_motion.cpp
// (lines, dwells, arcs), interpreter_flow.cpp (sources, O-words, subroutine
// calls), cycles.cpp (canned cycles); interpreter_common.hpp what they share.
#pragma once

#include "gcode/line.hpp"
#include "gcode/reader.hpp"

#include <array>
#include <deque>
#include <fstream>
#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace ivm::gcode::detail {

// LinuxCNC's modal groups of the G codes this reader knows (0: non-modal).
enum Group { g_nonmodal, g_motion, g_plane, g_distance, g_arc_distance, g_feed_mode, g_units,
             g_cutter, g_tool_length, g_return, g_coord, g_path, g_spindle, g_lathe, g_count };

// The words of one block by meaning, each letter at most once (but G and M).
struct Block {
  std::array<int, g_count> g{};  // per group, the code in tenths; -1 none
  std::vector<int> m;
  std::array<std::optional<double>, 26> value{};  // by letter
  std::optional<double> polar_radius, polar_angle;  // @ and ^
  std::vector<Word> passed;                         // M, S, T, D, H, Q, harmless G codes
  // Where the words are in the line as written, for errors (columns from 1;
  // 0 for a word the block does not have): by letter, the G code of each
  // group, each M code (as m), @ and ^.
  std::array<std::size_t, 26> column{};
  std::array<std::size_t, g_count> g_column{};
  std::vector<std::size_t> m_column;
  std::size_t polar_radius_column = 0, polar_angle_column = 0;
  bool has(char c) const { return value[c - 'A'].has_value(); }
  double get(char c) const { return *value[c - 'A']; }
  std::size_t at(char c) const { return column[c - 'A']; }
  // The first of the letters the block has (0: none of them).
  std::size_t first_at(std::initializer_list<char> letters) const {
    std::size_t first = 0;
    for (const char c : letters)
      if (at(c) && (!first || at(c) < first)) first = at(c);
    return first;
  }
  std::size_t polar_at() const { return polar_radius_column ? polar_radius_column : polar_angle_column; }
  bool axis_words() const {
    return has('X') || has('Y') || has('Z') || has('A') || has('B') || has('C') || polar_radius || polar_angle;
  }
};

enum class Motion { none, traverse, feed, cw, ccw, cycle };

// A position on the six axes: X Y Z in program units or mm, A B C in degrees.
struct Axes {
  double v[6] = {0, 0, 0, 0, 0, 0};
};

// An arc's start (su, sv) and end (eu, ev) on its plane's first and second
// axis, in program coordinates.
struct ArcEnds {
  double su = 0, sv = 0, eu = 0, ev = 0;
};

// Where a line comes from: a source (the program, or a subroutine file).
struct Source {
  std::string file;
  std::istream* in = nullptr;
  std::unique_ptr<std::ifstream> owned;  // a subroutine file
  // Where the next unread byte is, counted here: tellg() is a system call
  // (lseek) per line, a tenth of the time of a program's blocks. -1 when
  // the stream cannot tell (then nothing can seek back either).
  std::streampos pos = std::streampos(-1);
  void moved_to(std::streampos p) { pos = p; }
};

// A remembered O-word line: a subroutine's `sub` line, a loop's or an if's
// first line (LinuxCNC's offset map).
struct OLabel {
  OKind kind;
  int source = 0;
  std::streampos pos;     // the start of the line
  std::size_t line = 0;   // its number (1-based)
  int repeat_left = -1;   // repeat: the iterations left, -1 before the first
};

// A subroutine call in progress.
struct Frame {
  std::string name;  // the subroutine
  int source = 0;    // where to return: the line after the call
  std::streampos pos;
  std::size_t line = 0;
  std::size_t column = 0;  // of the call's O word
  CallSite call;     // the calling line, for reports
  std::array<double, 30> saved{};  // the caller's #1 .. #30
  std::unordered_map<std::string, double> locals;  // named local parameters
};

// Marks the pieces emitted while it lives as generated (Piece::generated).
struct Generating {
  explicit Generating(bool& flag) : flag_(flag), was_(flag) { flag_ = true; }
  ~Generating() { flag_ = was_; }
  Generating(const Generating&) = delete;
  Generating& operator=(const Generating&) = delete;

 private:
  bool& flag_;
  bool was_;
};

class Interpreter final : public ParameterView {
 public:
  Interpreter(std::istream& in, std::string file, Options options);
  ~Interpreter() override;

  // The next piece, or nothing at the program's end. Throws GcodeError.
  std::optional<Piece> next();

  // ParameterView: what expressions read.
  double numbered(int index) const override;
  std::optional<double> named(const std::string& name) const override;

 private:
  // ---- flow (interpreter_flow.cpp) ----
  bool read_next_line(std::string& text);  // from the current source; false at its end
  bool step();                             // reads and runs one line; false at the program's end
  void control(const OStatement& o, const std::string& text);
  std::string full_label(const OStatement& o) const;
  bool skipping() const { return skipping_o_.has_value() || skipping_to_sub_.has_value(); }
  bool skipped_line(const std::string& text);
  void jump_to(const OLabel& at);
  void call(const OStatement& o, const std::string& label);
  void do_return(const OStatement& o);
  void open_subroutine_file(const std::string& name);
  void end_of_source();
  // Bad input at the current line: at the column of its first word, or at
  // `column` (0: not known, the first word's).
  [[noreturn]] void error(const std::string& what) const;
  [[noreturn]] void error_at(std::size_t column, const std::string& what) const;
  int current_motion_code() const;
  // The current position in program coordinates: exact_ while it holds,
  // else recomputed from the machine's.
  Axes current_program() const;
  // Notes that the program point `program` is the machine point `machine`.
  void note_program(const Axes& machine, const Axes& program) const;

  // ---- parameters ----
  void assign(const Assignment& a);
  std::optional<double> predefined(const std::string& name) const;
  void load_parameters();

  // ---- the block (interpreter.cpp) ----
  void execute(const std::string& text, const Line& line);
  void magic_comments(const Line& line) const;
  // Words (interpreter_words.cpp).
  Block classify(const Line& line) const;
  void add_g(Block& b, const LineWord& w) const;
  void check_words(const Block& b) const;
  // Modes and tools (interpreter_modes.cpp).
  void set_modes(const Block& b);
  void select_tool(const Block& b);
  void set_tool_length(const Block& b);
  double tool_length(int tool, std::size_t column) const;  // column: of the word naming it
  // Offsets (interpreter_offsets.cpp).
  void offsets(const Block& b);
  void g10(const Block& b);
  void g92(const Block& b);
  void home(const Block& b);

  // Frames (interpreter_frames.cpp): program value = (machine - origin) / scale on X Y Z.
  Axes origin() const;
  Axes to_program(const Axes& machine_pos) const;
  Axes to_machine(const Axes& program_pos) const;
  double scale() const { return inches_ ? 25.4 : 1.0; }
  Axes block_end(const Block& b, bool machine_coordinates) const;
  void polar(const Block& b, Axes& program_end) const;

  // Motions (interpreter_motion.cpp): each pushes its pieces.
  void motion(const Block& b, bool machine_coordinates);
  void straight(const Block& b, Kind kind, const Axes& end);
  void arc(const Block& b, Direction dir);
  // An arc's parts (`code`: G2 or G3, for messages): the turns of its P
  // word, its centre in the plane from R or from its centre words l1, l2.
  int arc_turns(const Block& b, const char* code) const;
  std::array<double, 2> r_arc_centre(const Block& b, Direction dir, const char* code, const ArcEnds& ends) const;
  std::array<double, 2> ijk_arc_centre(const Block& b, const char* code, char l1, char l2, const ArcEnds& ends) const;
  void dwell(double seconds);  // a G4 or a cycle's dwell
  void traverse_to(const Axes& machine_end);
  void feed_to(const Axes& machine_end);
  // `interpreter_length`: an arc's length as the interpreter measures it
  // (mm), which sets an inverse-time arc's feed; < 0: the piece's own.
  void fill_timing(Piece& p, bool xyz_moves, double interpreter_length = -1) const;
  void check_feed(const Block& b, const char* code) const;
  void emit(Piece p);

  // Canned cycles (cycles.cpp).
  void cycle(const Block& b);

  // ---- state ----
  Options options_;
  std::vector<Source> sources_;
  int current_ = 0;                   // the source being read
  std::size_t line_ = 0;              // its line number (1-based) of the last line read
  std::size_t column_ = 1;            // the column of that line's first word (first_word_column)
  std::streampos line_pos_;           // where that line starts
  std::string text_;                  // that line, as written
  std::optional<long> n_;             // its N number
  bool finished_ = false;
  bool opened_by_percent_ = false;
  bool seen_block_ = false;

  // Control flow.
  std::unordered_map<std::string, OLabel> labels_;
  std::vector<Frame> frames_;  // the calls in progress
  std::optional<std::string> skipping_o_, skipping_to_sub_;
  std::size_t skip_started_ = 0;  // the line the skipping began at
  bool defining_sub_ = false;
  std::string sub_name_;  // being defined, or the current call's
  bool executed_if_ = false, doing_break_ = false, doing_continue_ = false;
  std::optional<double> return_value_;

  // Parameters.
  std::vector<double> params_;  // #0 .. #5601
  std::unordered_map<std::string, double> globals_;  // #<_name>
  std::unordered_map<std::string, double> top_locals_;  // #<name> outside any call

  // Modal state, as LinuxCNC starts it (no INI file): mm, G17, G90, G91.1,
  // G94 with F 0, G54, no tool length, no motion mode (G80), G98.
  bool inches_ = false;
  bool incremental_ = false;
  bool arc_centre_absolute_ = false;
  Plane plane_ = Plane::xy;
  bool inverse_time_ = false;
  double f_word_ = 0;
  double s_word_ = 0;
  int spindle_ = 0;  // 1 clockwise (M3), -1 counterclockwise (M4), 0 stopped
  Motion motion_ = Motion::none;
  int cycle_code_ = 0;  // the canned cycle in effect (tenths: 810 for G81)
  int coord_system_ = 0;
  double tool_length_ = 0;  // mm, Z
  int selected_tool_ = 0;
  int loaded_tool_ = 0;
  bool retract_to_r_ = false;  // G99 (else G98: the old Z)
  Axes g92_;                   // mm and degrees, the G92 / G52 offsets
  bool g92_on_ = false;
  // The canned cycle's sticky numbers (program units): Z, R, Q, P; the
  // initial level of the cycle's sequence.
  double cycle_z_ = 0, cycle_r_ = 0, cycle_q_ = 0, cycle_p_ = 0, cycle_i_ = 0, cycle_j_ = 0, cycle_k_ = 0;
  std::optional<double> cycle_initial_;
  bool cycle_continues_ = false;  // the block's cycle was already in effect before it

  Axes machine_;  // mm and degrees, the current position
  // The position in program coordinates as LinuxCNC holds it: the numbers a
  // motion was commanded to (not recomputed from the machine's, which is off
  // by a rounding, enough to turn a comparison of a canned cycle), with the
  // machine position and the frame they hold for (current_program).
  struct ExactPosition {
    Axes machine, program, origin;
    double scale = 1;
  };
  mutable std::optional<ExactPosition> exact_;
  mutable std::optional<ExactPosition> pending_target_;  // the last programmed end (block_end)
  std::deque<Piece> pending_;
  std::size_t block_in_line_ = 0;  // pieces so far of the current line
  bool generating_ = false;        // in a canned cycle or G28 / G30: Piece::generated
  std::size_t lines_without_motion_ = 0;
};

}  // namespace ivm::gcode::detail
