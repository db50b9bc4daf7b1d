#include "gcode/linuxcnc_files.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

namespace ivm::gcode {

namespace {

// A file's lines; a missing or unreadable file, a directory or a binary
// byte is bad input.
std::vector<std::string> lines_of(const std::string& path, const char* what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw GcodeError(path, 0, 0, std::string("the ") + what + " is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw GcodeError(path, 0, 0, std::string("cannot open the ") + what);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (line.size() > 4096) throw GcodeError(path, lines.size() + 1, 4097, "a line longer than 4096 bytes");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    for (std::size_t i = 0; i < line.size(); ++i)
      if ((static_cast<unsigned char>(line[i]) < 0x20 && line[i] != '\t') || line[i] == 0x7f)
        throw GcodeError(path, lines.size() + 1, i + 1,
                         std::string("not a text file: the ") + what + " holds a control byte");
    lines.push_back(line);
    if (lines.size() > 1000000)
      throw GcodeError(path, lines.size(), 1, std::string("more than a million lines: not a ") + what);
  }
  return lines;
}

// A finite decimal (sign, digits, point, exponent as C reads it).
bool number(std::string_view text, double& out) {
  if (text.empty()) return false;
  if (text.front() == '+') text.remove_prefix(1);
  const auto r = std::from_chars(text.data(), text.data() + text.size(), out);
  return r.ec == std::errc() && r.ptr == text.data() + text.size() && std::isfinite(out);
}

}  // namespace

namespace {

// A word of a tool table line: its value and the column of its letter.
struct ToolWord {
  double value = 0;
  std::size_t column = 0;
};

// The words of one tool table line (`;` and what follows removed), by letter.
std::map<char, ToolWord> tool_words(const std::string& path, std::size_t ln, const std::string& text) {
  std::map<char, ToolWord> words;
  std::size_t i = 0;
  while (i < text.size()) {
    if (std::isspace(static_cast<unsigned char>(text[i]))) {
      ++i;
      continue;
    }
    const std::size_t column = i + 1;
    const char letter = static_cast<char>(std::toupper(static_cast<unsigned char>(text[i])));
    if (!std::strchr("TPXYZABCUVWDIJQ", letter) || letter == '\0')
      throw GcodeError(path, ln, column, std::string("unknown word '") + text[i] + "' in the tool table");
    std::size_t j = ++i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
    double v = 0;
    if (!number(std::string_view(text).substr(i, j - i), v))
      throw GcodeError(path, ln, column, std::string("the ") + letter + " word of the tool table has no number");
    if (words.count(letter))
      throw GcodeError(path, ln, column, std::string("two ") + letter + " words on one tool's line");
    words[letter] = {v, column};
    i = j;
  }
  return words;
}

}  // namespace

void read_tool_table(const std::string& path, double mm_per_unit, Options& options) {
  const std::vector<std::string> lines = lines_of(path, "tool table");
  std::map<int, double> lengths, diameters;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const std::size_t ln = k + 1;
    std::map<char, ToolWord> words = tool_words(path, ln, lines[k].substr(0, lines[k].find(';')));
    if (words.empty()) continue;
    if (!words.count('T'))
      throw GcodeError(path, ln, words.begin()->second.column, "a tool table line with no T word (tool number)");
    const ToolWord& tw = words['T'];
    const double t = tw.value;
    if (!(t >= 0 && t <= 1e9 && t == std::floor(t)))
      throw GcodeError(path, ln, tw.column, "the T word is not a tool number");
    const int tool = static_cast<int>(t);
    if (lengths.count(tool)) throw GcodeError(path, ln, tw.column, "tool " + std::to_string(tool) + " given twice");
    lengths[tool] = (words.count('Z') ? words['Z'].value : 0.0) * mm_per_unit;
    if (words.count('D')) {
      if (words['D'].value < 0) throw GcodeError(path, ln, words['D'].column, "a negative tool diameter");
      diameters[tool] = words['D'].value * mm_per_unit;
    }
  }
  for (const auto& [tool, length] : lengths) options.tool_lengths[tool] = length;
  for (const auto& [tool, d] : diameters) options.tool_diameters[tool] = d;
}

void read_var_file(const std::string& path, double mm_per_unit, Options& options) {
  const std::vector<std::string> lines = lines_of(path, "parameter file");
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const std::size_t ln = k + 1;
    const std::string& line = lines[k];
    std::size_t a = line.find_first_not_of(" \t");
    if (a == std::string::npos) continue;
    std::size_t b = line.find_first_of(" \t", a);
    if (b == std::string::npos) throw GcodeError(path, ln, a + 1, "a parameter line needs a number and a value");
    std::size_t c = line.find_first_not_of(" \t", b);
    std::size_t d = c == std::string::npos ? c : line.find_first_of(" \t", c);
    double index = 0, value = 0;
    if (!number(std::string_view(line).substr(a, b - a), index) || index != std::floor(index) || index < 1 ||
        index > 5601)
      throw GcodeError(path, ln, a + 1, "'" + line.substr(a, b - a) + "' is not a parameter number (1 to 5601)");
    if (c == std::string::npos || !number(std::string_view(line).substr(c, d == std::string::npos ? d : d - c), value))
      throw GcodeError(path, ln, c == std::string::npos ? b + 1 : c + 1,
                       "the value of parameter " + line.substr(a, b - a) + " is not a number");
    const std::size_t extra = d == std::string::npos ? d : line.find_first_not_of(" \t", d);
    if (extra != std::string::npos)
      throw GcodeError(path, ln, extra + 1, "more than a number and a value on a parameter line");
    options.parameters[static_cast<int>(index)] = value;
  }
  options.parameter_unit = mm_per_unit;
}

}  // namespace ivm::gcode
