// Entry point of the parser module: spec text -> Problem.
#pragma once

#include "core/problem.hpp"

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ivm {

// A bad spec file: where, what, and the offending line.
class SpecError : public std::runtime_error {
 public:
  // An include statement that leads to the file of the error.
  struct IncludeSite {
    std::string file;
    SourceLoc where;  // of the `include` keyword
  };
  SpecError(std::string file, SourceLoc where, std::string what, std::string line_text,
            std::vector<IncludeSite> included_from = {})
      : std::runtime_error(what), file_(std::move(file)), where_(where),
        line_text_(std::move(line_text)), included_from_(std::move(included_from)) {}
  const std::string& file() const noexcept { return file_; }
  SourceLoc where() const noexcept { return where_; }
  const std::string& line_text() const noexcept { return line_text_; }
  // The chain of includes that leads to file(), innermost first (empty for
  // an error in the top-level file).
  const std::vector<IncludeSite>& included_from() const noexcept { return included_from_; }
  // "FILE:LINE:COLUMN: error: WHAT\n<line>\n<caret>\n", then one
  // "  included from OUTER:LINE:COLUMN\n" per include site, innermost first.
  std::string format() const;

 private:
  std::string file_;
  SourceLoc where_;
  std::string line_text_;
  std::vector<IncludeSite> included_from_;
};

// Parses, checks and compiles a spec. Throws SpecError for any invalid input.
Problem compile_spec(std::string_view text, const std::string& file_name);

// The whole content of an input file (a spec, a law table). A file that
// cannot be opened, or a directory, is a SpecError at line 0.
std::string read_input_file(const std::string& path);

// Reads FILE and compiles it. A file that cannot be opened (or is a
// directory) is a SpecError at line 0 (no position: "FILE: error: WHAT");
// a non-text file is one at its offending byte.
Problem compile_spec_file(const std::string& path);

}  // namespace ivm
