// The line reader (gcode/line.hpp): LinuxCNC's lexical rules and its
// expression language, evaluated in doubles as its interpreter does (these
// numbers define the program's path; the proof is about that path).
#include "gcode/line.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>

namespace ivm::gcode::detail {

const char* okind_name(OKind k) {
  switch (k) {
    case OKind::sub: return "sub";
    case OKind::endsub: return "endsub";
    case OKind::call: return "call";
    case OKind::do_: return "do";
    case OKind::while_: return "while";
    case OKind::repeat: return "repeat";
    case OKind::if_: return "if";
    case OKind::elseif: return "elseif";
    case OKind::else_: return "else";
    case OKind::endif: return "endif";
    case OKind::break_: return "break";
    case OKind::continue_: return "continue";
    case OKind::endwhile: return "endwhile";
    case OKind::endrepeat: return "endrepeat";
    case OKind::return_: return "return";
  }
  return "?";
}

namespace {

constexpr double kDegree = std::numbers::pi / 180;
// LinuxCNC's TOLERANCE_EQUAL: EQ and NE compare within it.
constexpr double kEqualTolerance = 0.0001;

// The O-word keywords, longest first where one starts another.
constexpr std::pair<const char*, OKind> kOKeywords[] = {
    {"ENDSUB", OKind::endsub},   {"SUB", OKind::sub},         {"CALL", OKind::call},
    {"DO", OKind::do_},          {"ENDWHILE", OKind::endwhile}, {"WHILE", OKind::while_},
    {"ENDREPEAT", OKind::endrepeat}, {"REPEAT", OKind::repeat}, {"ELSEIF", OKind::elseif},
    {"ELSE", OKind::else_},      {"ENDIF", OKind::endif},     {"IF", OKind::if_},
    {"BREAK", OKind::break_},    {"CONTINUE", OKind::continue_}, {"RETURN", OKind::return_},
};

std::string byte_hex(unsigned char c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", c);
  return buf;
}

// The line without blanks and comments, upper case (LinuxCNC ignores
// blanks anywhere outside comments: "G 1 X 1 0" is G1 X10, "#<my name>" is
// #<myname>); the comments' texts into `comments` and the column (from 1)
// of each character kept into `columns`, when given.
std::string squeeze(std::string_view text, const std::string& file, std::size_t line,
                    std::vector<std::string>* comments = nullptr, std::vector<std::size_t>* columns = nullptr) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == ';') {
      if (comments) comments->emplace_back(text.substr(i + 1));
      break;
    }
    if (c == '(') {
      std::size_t j = i + 1;
      for (; j < text.size() && text[j] != ')'; ++j)
        if (text[j] == '(') throw GcodeError(file, line, j + 1, "nested comment: '(' inside a comment");
      if (j >= text.size()) throw GcodeError(file, line, i + 1, "comment not closed: '(' with no ')' on its line");
      if (comments) comments->emplace_back(text.substr(i + 1, j - i - 1));
      i = j;
      continue;
    }
    if (c == ')') throw GcodeError(file, line, i + 1, "')' with no comment to close");
    if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') continue;
    if (static_cast<unsigned char>(c) >= 0x80)
      throw GcodeError(file, line, i + 1, "character " + byte_hex(static_cast<unsigned char>(c)) + " outside a comment");
    out += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (columns) columns->push_back(i + 1);
  }
  return out;
}

bool is_letter(char c) { return c >= 'A' && c <= 'Z'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Binary operators by precedence (LinuxCNC: power, times-like, plus-like,
// relational, logical; left to right within one level).
enum class Op { power, times, divide, mod, plus, minus, eq, ne, gt, ge, lt, le, and_, or_, xor_, close };
int precedence(Op op) {
  switch (op) {
    case Op::power: return 6;
    case Op::times: case Op::divide: case Op::mod: return 5;
    case Op::plus: case Op::minus: return 4;
    case Op::eq: case Op::ne: case Op::gt: case Op::ge: case Op::lt: case Op::le: return 3;
    case Op::and_: case Op::or_: case Op::xor_: return 2;
    case Op::close: return 1;
  }
  return 0;
}

// The squeezed line's parser. An error is placed at the start of the item
// being read (a word, a parameter setting, the N or O word): the column of
// its first character in the line as written; error_here at the character
// being read.
class Parser {
 public:
  Parser(std::string text, std::vector<std::size_t> columns, const std::string& file, std::size_t line,
         const ParameterView& params)
      : s_(std::move(text)), columns_(std::move(columns)), file_(file), line_(line), params_(params) {}

  Line parse() {
    Line out;
    if (peek() == '/') {
      ++pos_;
      out.block_delete = true;
    }
    if (peek() == 'N') out.n = line_number();
    if (peek() == 'O') {
      item_ = pos_;
      out.o = o_statement();
      out.o->column = column_of(item_);
      if (pos_ < s_.size()) error_here("unexpected character after an O-word statement");
      return out;
    }
    while (pos_ < s_.size()) {
      item_ = pos_;
      if (peek() == '#') {
        out.assignments.push_back(assignment());
        note_computed(out);
        continue;
      }
      bool computed = false;
      out.words.push_back(word(computed));
      if (computed) note_computed(out);
    }
    return out;
  }

 private:
  [[noreturn]] void error(const std::string& what) const { throw GcodeError(file_, line_, column_of(item_), what); }
  [[noreturn]] void error_here(const std::string& what) const {
    throw GcodeError(file_, line_, column_of(pos_), what);
  }
  // The column in the line as written of the squeezed character at `at`
  // (just after the last one at the end).
  std::size_t column_of(std::size_t at) const {
    if (at < columns_.size()) return columns_[at];
    return columns_.empty() ? 1 : columns_.back() + 1;
  }
  void note_computed(Line& out) const {
    if (!out.computed) out.computed_column = column_of(item_);
    out.computed = true;
  }
  char peek(std::size_t ahead = 0) const { return pos_ + ahead < s_.size() ? s_[pos_ + ahead] : '\0'; }
  bool take(std::string_view word) {
    if (s_.compare(pos_, word.size(), word) != 0) return false;
    pos_ += word.size();
    return true;
  }

  // N digits, optionally with a fraction (LinuxCNC accepts N10.5).
  long line_number() {
    item_ = pos_;
    ++pos_;
    const std::size_t from = pos_;
    while (is_digit(peek())) ++pos_;
    if (pos_ == from) error("N with no line number");
    if (pos_ - from > 9) error("N number too long");
    const long n = std::stol(s_.substr(from, pos_ - from));
    if (peek() == '.') {
      ++pos_;
      while (is_digit(peek())) ++pos_;
    }
    return n;
  }

  // ---- words ----

  LineWord word(bool& computed) {
    const char letter = peek();
    if (letter == 'O') error("O-word not at the start of the block");
    if (letter == 'N') error("N number not at the start of the block");
    if (!is_letter(letter) && letter != '@' && letter != '^')
      error(std::string("unexpected character '") + letter + "'");
    ++pos_;
    const std::size_t from = pos_;
    const bool plain = plain_number_follows();
    LineWord w{letter, value(std::string(1, letter)), s_.substr(from, pos_ - from), column_of(item_)};
    if (!plain) computed = true;
    return w;
  }

  // Is the value that follows a plain number (sign, digits, point)?
  bool plain_number_follows() const {
    std::size_t i = pos_;
    if (i < s_.size() && (s_[i] == '+' || s_[i] == '-')) ++i;
    const std::size_t start = i;
    while (i < s_.size() && (is_digit(s_[i]) || s_[i] == '.')) ++i;
    return i > start && (i >= s_.size() || is_letter(s_[i]) || s_[i] == '#' || s_[i] == '@' || s_[i] == '^');
  }

  // ---- values (read_real_value) ----

  double value(const std::string& after) {
    const char c = peek();
    if (c == '\0') error("no value after " + after);
    double v;
    if (c == '[') {
      v = expression();
    } else if (c == '#') {
      v = parameter();
    } else if ((c == '+' || c == '-') && peek(1) != '\0' && !is_digit(peek(1)) && peek(1) != '.') {
      ++pos_;
      v = value(after);
      if (c == '-') v = -v;
    } else if (is_letter(c)) {
      v = function();
    } else {
      v = number(after);
    }
    if (std::isnan(v)) error("calculation resulted in 'not a number'");
    if (std::isinf(v)) error("calculation resulted in 'infinity'");
    return v;
  }

  // A number as LinuxCNC reads it: sign, digits and points, no exponent.
  double number(const std::string& after) {
    const std::size_t from = pos_;
    while (peek() == '+' || peek() == '-') ++pos_;
    bool point = false;
    std::size_t digits = 0;
    while (is_digit(peek()) || (peek() == '.' && !point)) {
      if (peek() == '.') point = true;
      else ++digits;
      ++pos_;
    }
    if (digits == 0) error("bad number format after " + after);
    std::string t = s_.substr(from, pos_ - from);
    std::istringstream in(t);
    double v = 0;
    if (!(in >> v) || in.get() != std::char_traits<char>::eof()) error("bad number format '" + t + "' after " + after);
    return v;
  }

  // read_integer_value: within 0.0001 of an integer.
  int integer(const std::string& after) {
    const double v = value(after);
    if (!(std::fabs(v) < 1e9)) error("integer value out of range after " + after);
    int i = static_cast<int>(std::floor(v));
    if (v - i > 0.9999) i = static_cast<int>(std::ceil(v));
    else if (v - i > 0.0001) error("non-integer value for an integer after " + after);
    return i;
  }

  // ---- expressions (read_real_expression: two stacks, left to right) ----

  double expression() {
    ++pos_;  // '['
    std::vector<double> values{value("'['")};
    std::vector<Op> ops;
    for (;;) {
      const Op op = binary_op();
      // Left to right within a precedence: what is pending at the same or
      // a higher one is done first; ']' (the lowest) finishes them all.
      while (!ops.empty() && precedence(ops.back()) >= precedence(op)) {
        const double right = values.back();
        values.pop_back();
        values.back() = binary(values.back(), ops.back(), right);
        ops.pop_back();
      }
      if (op == Op::close) return values.back();
      ops.push_back(op);
      values.push_back(value("an operator"));
    }
  }

  Op binary_op() {
    static constexpr std::pair<const char*, Op> table[] = {
        {"**", Op::power}, {"*", Op::times}, {"/", Op::divide}, {"MOD", Op::mod}, {"+", Op::plus},
        {"-", Op::minus},  {"EQ", Op::eq},   {"NE", Op::ne},    {"GT", Op::gt},   {"GE", Op::ge},
        {"LT", Op::lt},    {"LE", Op::le},   {"AND", Op::and_}, {"OR", Op::or_},  {"XOR", Op::xor_},
        {"]", Op::close},
    };
    for (const auto& [text, op] : table)
      if (take(text)) return op;
    if (pos_ >= s_.size()) error("expression not closed: ']' missing");
    error_here(std::string("unknown operation at '") + s_.substr(pos_, 8) + "'");
  }

  double binary(double a, Op op, double b) const {
    switch (op) {
      case Op::power:
        if (a < 0 && std::floor(b) != b) error("attempt to raise a negative number to a non-integer power");
        return std::pow(a, b);
      case Op::times: return a * b;
      case Op::divide:
        if (b == 0) error("attempt to divide by zero");
        return a / b;
      case Op::mod: {
        const double r = std::fmod(a, b);
        return r < 0 ? r + std::fabs(b) : r;
      }
      case Op::plus: return a + b;
      case Op::minus: return a - b;
      case Op::eq: return std::fabs(a - b) < kEqualTolerance ? 1 : 0;
      case Op::ne: return std::fabs(a - b) >= kEqualTolerance ? 1 : 0;
      case Op::gt: return a > b ? 1 : 0;
      case Op::ge: return a >= b ? 1 : 0;
      case Op::lt: return a < b ? 1 : 0;
      case Op::le: return a <= b ? 1 : 0;
      case Op::and_: return a != 0 && b != 0 ? 1 : 0;
      case Op::or_: return a != 0 || b != 0 ? 1 : 0;
      case Op::xor_: return (a != 0) != (b != 0) ? 1 : 0;
      case Op::close: break;
    }
    error("unknown operation");
  }

  // ---- functions (read_unary, read_atan, EXISTS) ----

  double function() {
    std::size_t end = pos_;
    while (end < s_.size() && is_letter(s_[end])) ++end;
    const std::string name = s_.substr(pos_, end - pos_);
    pos_ = end;
    if (peek() != '[') error("unknown word or function '" + name + "'");
    if (name == "EXISTS") return exists();
    const double x = expression();
    if (name == "ATAN") {
      if (peek() != '/') error("ATAN needs the form ATAN[y]/[x]");
      ++pos_;
      if (peek() != '[') error("ATAN needs the form ATAN[y]/[x]");
      const double d = expression();
      return std::atan2(x, d) / kDegree;
    }
    if (name == "ABS") return std::fabs(x);
    if (name == "ACOS" || name == "ASIN") {
      if (x < -1 || x > 1) error("argument to " + name + " out of range");
      return (name == "ACOS" ? std::acos(x) : std::asin(x)) / kDegree;
    }
    if (name == "COS") return std::cos(x * kDegree);
    if (name == "SIN") return std::sin(x * kDegree);
    if (name == "TAN") return std::tan(x * kDegree);
    if (name == "EXP") return std::exp(x);
    if (name == "FIX") return std::floor(x);
    if (name == "FUP") return std::ceil(x);
    if (name == "LN") {
      if (x <= 0) error("zero or negative argument to LN");
      return std::log(x);
    }
    if (name == "ROUND") {
      if (!(std::fabs(x) < 2e9)) error("argument to ROUND out of range");
      return static_cast<double>(static_cast<int>(x + (x < 0 ? -0.5 : 0.5)));
    }
    if (name == "SQRT") {
      if (x < 0) error("negative argument to SQRT");
      return std::sqrt(x);
    }
    error("unknown function '" + name + "'");
  }

  // EXISTS[#<name>]: 1 when the named parameter is defined; EXISTS[#n]
  // (n an expression, ##1 included): 1 when n is a parameter number.
  double exists() {
    ++pos_;  // '['
    if (!take("#")) error("expected # reading the parameter of EXISTS");
    double v;
    if (take("<")) {
      v = params_.named(parameter_name()) ? 1 : 0;
    } else {
      const int index = integer("'#'");
      v = index >= 1 && index < kParameterCount ? 1 : 0;
    }
    if (!take("]")) error("expected ] after the parameter of EXISTS");
    return v;
  }

  // ---- parameters ----

  std::string parameter_name() {
    const std::size_t close = s_.find('>', pos_);
    if (close == std::string::npos) error("named parameter not closed: '>' missing");
    std::string name = lower(s_.substr(pos_, close - pos_));
    pos_ = close + 1;
    if (name.empty()) error("named parameter with no name");
    return name;
  }

  double parameter() {
    ++pos_;  // '#'
    if (take("<")) {
      const std::string name = parameter_name();
      const std::optional<double> v = params_.named(name);
      if (!v) error("named parameter #<" + name + "> not defined");
      return *v;
    }
    const int index = integer("'#'");
    if (index < 1 || index >= kParameterCount) error("parameter number " + std::to_string(index) + " out of range");
    return params_.numbered(index);
  }

  Assignment assignment() {
    ++pos_;  // '#'
    Assignment a;
    a.column = column_of(item_);
    if (take("<")) {
      a.name = parameter_name();
    } else {
      a.index = integer("'#'");
      if (a.index < 1 || a.index >= kParameterCount)
        error("parameter number " + std::to_string(a.index) + " out of range");
    }
    if (!take("=")) error("'=' missing in a parameter setting");
    a.value = value("'='");
    return a;
  }

  // ---- O-words (read_o) ----

  OStatement o_statement() {
    ++pos_;  // 'O'
    OStatement o;
    if (take("<")) {
      o.label = parameter_name();
      o.named = true;
    } else {
      o.label = std::to_string(integer("O"));
    }
    bool found = false;
    for (const auto& [text, kind] : kOKeywords)
      if (take(text)) {
        o.kind = kind;
        found = true;
        break;
      }
    if (!found) {
      if (pos_ >= s_.size()) error("unsupported: an O-word with no statement (Fanuc-style O program number)");
      error("unknown command in an O-word line");
    }
    switch (o.kind) {
      case OKind::call:
        while (peek() == '[') o.args.push_back(expression());
        if (o.args.size() > 30) error("too many subroutine parameters (at most 30)");
        break;
      case OKind::while_: case OKind::if_: case OKind::elseif: case OKind::repeat:
        if (peek() != '[') error(std::string("left bracket missing after '") + okind_name(o.kind) + "'");
        o.value = expression();
        break;
      case OKind::return_: case OKind::endsub:
        if (peek() == '[') o.value = expression();
        break;
      default: break;
    }
    return o;
  }

  std::string s_;
  std::vector<std::size_t> columns_;  // of each character of s_ in the line as written
  const std::string& file_;
  std::size_t line_;
  const ParameterView& params_;
  std::size_t pos_ = 0;
  std::size_t item_ = 0;  // where the item being read starts in s_
};

}  // namespace

Line read_line(std::string_view text, const std::string& file, std::size_t line, const ParameterView& params) {
  std::vector<std::string> comments;
  std::vector<std::size_t> columns;
  std::string squeezed = squeeze(text, file, line, &comments, &columns);
  Parser parser(std::move(squeezed), std::move(columns), file, line, params);
  Line out = parser.parse();
  out.comments = std::move(comments);
  return out;
}

std::optional<OWordAt> peek_o_word(std::string_view text) {
  std::string s;
  try {
    static const std::string none;
    s = squeeze(text, none, 0);
  } catch (const GcodeError&) {
    return std::nullopt;  // a broken comment on a skipped line is not read
  }
  std::size_t i = 0;
  if (i < s.size() && s[i] == '/') ++i;
  if (i < s.size() && s[i] == 'N') {
    ++i;
    while (i < s.size() && (is_digit(s[i]) || s[i] == '.')) ++i;
  }
  if (i >= s.size() || s[i] != 'O') return std::nullopt;
  ++i;
  OWordAt o{OKind::sub, "", false};
  if (i < s.size() && s[i] == '<') {
    const std::size_t close = s.find('>', i);
    if (close == std::string::npos) return std::nullopt;
    o.label = lower(s.substr(i + 1, close - i - 1));
    o.named = true;
    i = close + 1;
  } else {
    // A numbered label (an expression there is rare; it is evaluated
    // without parameters).
    const std::size_t from = i;
    while (i < s.size() && is_digit(s[i])) ++i;
    if (i == from) return std::nullopt;
    o.label = std::to_string(std::stol(s.substr(from, std::min<std::size_t>(i - from, 9))));
  }
  for (const auto& [kw, kind] : kOKeywords)
    if (s.compare(i, std::char_traits<char>::length(kw), kw) == 0) {
      o.kind = kind;
      return o;
    }
  return std::nullopt;
}

}  // namespace ivm::gcode::detail
