// One line of an RS274NGC program read as LinuxCNC reads it (its
// interpreter's read_text, read_items, read_real_value, read_o): blanks and
// comments dropped, letters in either case, the words' values evaluated
// (numbers, [expressions] with every operator and function of LinuxCNC,
// #parameters), parameter settings collected to be applied after the line
// is read, and the O-word statement of a control line. The parameters are
// read through a ParameterView, so that the line reader holds no state.
#pragma once

#include "gcode/reader.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ivm::gcode::detail {

// What a line may read: parameter values and their existence.
class ParameterView {
 public:
  virtual ~ParameterView() = default;
  // #index, 1 <= index < kParameterCount (0 for one never set).
  virtual double numbered(int index) const = 0;
  // #<name> (lower case, blanks removed), or nothing when not defined.
  virtual std::optional<double> named(const std::string& name) const = 0;
};

// LinuxCNC's RS274NGC_MAX_PARAMETERS: numbered parameters are 1 .. 5601.
constexpr int kParameterCount = 5602;

struct LineWord {
  char letter = 0;     // upper case; '@' and '^' for polar coordinates
  double value = 0;
  std::string text;    // as written, blanks removed (a number, or an expression)
  std::size_t column = 0;  // of its letter in the line as written, from 1 (for errors)
};

// A parameter setting of the line: `#index = value` or `#<name> = value`.
struct Assignment {
  int index = 0;     // numbered, or 0
  std::string name;  // named (lower case), or ""
  double value = 0;
  std::size_t column = 0;  // of its '#', from 1
};

enum class OKind {
  sub, endsub, call, do_, while_, repeat, if_, elseif, else_, endif, break_, continue_, endwhile, endrepeat,
  return_,
};
const char* okind_name(OKind k);

struct OStatement {
  OKind kind = OKind::sub;
  std::string label;           // "100" (O100) or the name of O<name>, lower case
  bool named = false;          // O<name>
  std::vector<double> args;    // call: [a] [b] ...
  std::optional<double> value;  // while, if, elseif, repeat: the condition or count; return, endsub: the value
  std::size_t column = 0;       // of its O in the line as written, from 1
};

struct Line {
  bool block_delete = false;
  std::optional<long> n;            // N number (its integer part)
  std::optional<OStatement> o;      // a control line
  std::vector<LineWord> words;      // in the order written (G and M may repeat)
  std::vector<Assignment> assignments;
  std::vector<std::string> comments;  // their texts, in order (LinuxCNC's magic comments)
  // Some value is an expression or a parameter (not a plain number): the
  // line cannot be written back word for word; the column of the first
  // word or setting that is.
  bool computed = false;
  std::size_t computed_column = 0;
  bool empty() const { return !o && words.empty() && assignments.empty(); }
};

// Reads a line (without its line end) whose values are evaluated with
// `params`. Throws GcodeError(file, line, column, ...) for bad input, at the
// column of the character at fault (a comment's parenthesis, a byte, an
// unexpected character) or of the word, setting or O-word it is part of.
Line read_line(std::string_view text, const std::string& file, std::size_t line, const ParameterView& params);

// The O-word of a line when it is skipped over (a false `if`, a loop left,
// a subroutine's body being defined): only its kind and label, nothing
// evaluated, nothing else checked; nothing for a line that is no O-word line.
struct OWordAt {
  OKind kind;
  std::string label;
  bool named;
};
std::optional<OWordAt> peek_o_word(std::string_view text);

}  // namespace ivm::gcode::detail
