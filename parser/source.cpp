// Source positions, error messages and the byte-level pre-scan of spec files.
#include "parser/ast.hpp"
#include "parser/spec.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ivm {

std::string read_input_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw SpecError(path, {0, 0}, "cannot read file: it is a directory", "");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SpecError(path, {0, 0}, std::string("cannot open file: ") + std::strerror(errno), "");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string SpecError::format() const {
  std::string sites;
  for (const IncludeSite& s : included_from_)
    sites += "  included from " + s.file + ":" + std::to_string(s.where.line) + ":" +
             std::to_string(s.where.column) + "\n";
  // Line 0: an error about the file itself (cannot be opened), no line to show.
  if (where_.line == 0) return file_ + ": error: " + what() + "\n" + sites;
  const std::string head = file_ + ":" + std::to_string(where_.line) + ":" + std::to_string(where_.column) +
                           ": error: " + what() + "\n";
  // The line as a terminal can show it: bytes that are not printable (binary
  // garbage, a stray control character) are shown as '?', long lines cut.
  constexpr std::size_t kMaxShown = 200;
  std::string shown;
  for (std::size_t i = 0; i < line_text_.size() && i < kMaxShown; ++i) {
    const unsigned char ch = static_cast<unsigned char>(line_text_[i]);
    shown += ch == '\t' || (ch >= 0x20 && ch != 0x7f) ? static_cast<char>(ch) : '?';
  }
  if (line_text_.size() > kMaxShown) shown += " ...";
  std::string caret(where_.column > 0 ? static_cast<std::size_t>(where_.column - 1) : 0, ' ');
  // Keep tabs under tabs so that the caret lines up in a terminal.
  for (std::size_t i = 0; i < caret.size() && i < line_text_.size(); ++i)
    if (line_text_[i] == '\t') caret[i] = '\t';
  if (caret.size() > kMaxShown + 4) caret.assign(kMaxShown + 4, ' ');
  return head + shown + "\n" + caret + "^\n" + sites;
}

}  // namespace ivm

namespace ivm::spec {

namespace {
// Length of the valid UTF-8 sequence starting at s[i], or 0 if invalid.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xbf;  // allowed range of the second byte
  if (c >= 0xc2 && c <= 0xdf) n = 2;
  else if (c >= 0xe0 && c <= 0xef) {
    n = 3;
    if (c == 0xe0) lo = 0xa0;
    if (c == 0xed) hi = 0x9f;  // no surrogates
  } else if (c >= 0xf0 && c <= 0xf4) {
    n = 4;
    if (c == 0xf0) lo = 0x90;
    if (c == 0xf4) hi = 0x8f;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (b(i + k) < 0x80 || b(i + k) > 0xbf) return 0;
  return n;
}

bool is_control(unsigned char c) {
  return (c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f' && c != '\v') || c == 0x7f;
}

std::string hex_byte(unsigned char c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", c);
  return buf;
}
}  // namespace

void index_lines(SourceFile& f) {
  f.line_starts.clear();
  f.line_starts.push_back(0);
  for (std::size_t i = 0; i < f.text.size(); ++i)
    if (f.text[i] == '\n') f.line_starts.push_back(static_cast<std::uint32_t>(i + 1));
}

SourceLoc locate(const SourceFile& f, std::uint32_t offset) {
  const auto it = std::upper_bound(f.line_starts.begin(), f.line_starts.end(), offset);
  const std::size_t line = static_cast<std::size_t>(it - f.line_starts.begin());  // >= 1
  SourceLoc loc;
  loc.line = static_cast<int>(line);
  loc.column = static_cast<int>(offset - f.line_starts[line - 1]) + 1;
  return loc;
}

std::string line_text(const SourceFile& f, int line) {
  if (line < 1 || static_cast<std::size_t>(line) > f.line_starts.size()) return {};
  const std::size_t b = f.line_starts[line - 1];
  std::size_t e = f.text.find('\n', b);
  if (e == std::string::npos) e = f.text.size();
  if (e > b && f.text[e - 1] == '\r') --e;
  // Keep the line printable: bytes that are not text become '?' (one byte
  // each, so the caret column stays right).
  std::string out;
  out.reserve(e - b);
  const std::string_view s(f.text);
  for (std::size_t i = b; i < e;) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (is_control(c)) { out += '?'; ++i; continue; }
    const std::size_t n = utf8_length(s, i);
    if (n == 0) { out += '?'; ++i; continue; }
    out.append(s.substr(i, n));
    i += n;
  }
  return out;
}

void fail(const Ast& ast, std::uint32_t file, std::uint32_t offset, const std::string& what) {
  const SourceFile& f = ast.files[file];
  SourceLoc loc = locate(f, offset);
  // At the very end of a file that ends with a newline, point just after the
  // last line rather than at an empty line that does not exist for the user.
  if (offset >= f.text.size() && loc.column == 1 && loc.line > 1) {
    const std::string prev = line_text(f, loc.line - 1);
    loc.line -= 1;
    loc.column = static_cast<int>(prev.size()) + 1;
  }
  // Where the file was included from, innermost first.
  std::vector<SpecError::IncludeSite> sites;
  for (int p = f.parent, off = static_cast<int>(f.parent_offset); p >= 0;) {
    const SourceFile& outer = ast.files[static_cast<std::size_t>(p)];
    sites.push_back({outer.name, locate(outer, static_cast<std::uint32_t>(off))});
    off = static_cast<int>(outer.parent_offset);
    p = outer.parent;
  }
  throw SpecError(f.name, loc, what, line_text(f, loc.line), std::move(sites));
}

std::uint32_t skip_blanks(std::string_view t, std::uint32_t i) {
  while (i < t.size()) {
    const char c = t[i];
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') {
      ++i;
    } else if (c == '#') {
      while (i < t.size() && t[i] != '\n') ++i;
    } else {
      break;
    }
  }
  return i;
}

void prescan(const Ast& ast, std::uint32_t file) {
  const std::string_view s(ast.files[file].text);
  if (s.size() > 0x3fffffffu) fail(ast, file, 0, "file too large (more than 1 GiB)");
  int depth = 0;
  bool comment = false, string = false;
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const auto at = static_cast<std::uint32_t>(i);
    if (c == 0) fail(ast, file, at, "NUL byte in the file (byte " + std::to_string(i + 1) + "): not a text file");
    if (is_control(c))
      fail(ast, file, at, "invalid control character " + hex_byte(c) + " (byte " + std::to_string(i + 1) + ")");
    const std::size_t n = utf8_length(s, i);
    if (n == 0) fail(ast, file, at, "invalid UTF-8 byte " + hex_byte(c) + " (byte " + std::to_string(i + 1) + ")");
    if (c == '\n') {
      comment = string = false;
    } else if (!comment && !string) {
      if (c == '#') comment = true;
      else if (c == '"') string = true;
      else if (c == '(' || c == '[') {
        if (++depth > kMaxNesting)
          fail(ast, file, at, "brackets nested deeper than " + std::to_string(kMaxNesting));
      } else if ((c == ')' || c == ']') && depth > 0) {
        --depth;
      }
    } else if (string && c == '"') {
      string = false;
    }
    i += n;
  }
}

}  // namespace ivm::spec
