// The CSV codec of laws (core/law.hpp): the files that give free variables
// as functions of time (`verify --law` reads them; `optimize` and
// `gcode --optimize` write them). The header names the columns:
// the time first, then any columns; those that name a free variable of the
// spec give its value at each row's time, linear interpolation between rows.
// Other columns (the optimiser's bounds and admissible ranges) are kept as
// text and ignored. Fields may be quoted ("a, b"; "" for a quote); blank lines
// and lines starting with '#' are skipped.
#pragma once

#include "core/law.hpp"
#include "core/problem.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace ivm {

struct LawTable {
  struct Field {
    std::string text;  // unquoted, surrounding blanks removed
    SourceLoc where;   // of its first byte
  };
  std::string file;
  std::vector<Field> header;
  std::vector<std::vector<Field>> rows;  // each as long as the header
  std::vector<std::string> lines;        // the file's lines, for error messages
};

// Reads a table. A file that cannot be read, a line with a different number
// of fields than the header, an unterminated quote, a duplicate or empty
// column name, or no data row is a SpecError at its place.
LawTable parse_law_table(std::string_view text, const std::string& file);
LawTable read_law_table(const std::string& path);

// The laws that `table` gives the free variables of `problem` that are not in
// `fixed` (names given by --fix). A SpecError at its place when: the first
// column is not the spec's time name; a free variable has no column; a time
// or value is not a finite decimal number; times do not strictly increase;
// the table's span does not cover the spec's time range; a value lies outside
// its variable's domain.
BoundLaw bind_law(const Problem& problem, const LawTable& table, const std::vector<std::string>& fixed = {});

// `law` as CSV: the header (time, columns, notes), then a line per row, each
// number as its decimal text, notes quoted where they hold a comma or a
// quote. What bind_law reads back as the same law.
std::string write_law_csv(const Law& law);

}  // namespace ivm
