#include "parser/law.hpp"

#include "parser/spec.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ivm {

namespace {

// Each row is a segment to verify: a bound on the work one table can ask for.
constexpr std::size_t kMaxLawRows = 100000;

[[noreturn]] void fail(const LawTable& t, SourceLoc where, const std::string& what) {
  const std::string line =
      where.line >= 1 && static_cast<std::size_t>(where.line) <= t.lines.size() ? t.lines[where.line - 1] : "";
  throw SpecError(t.file, where, what, line);
}

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// The fields of one line (1-based line number `ln`).
std::vector<LawTable::Field> split(const LawTable& t, const std::string& line, int ln) {
  std::vector<LawTable::Field> out;
  std::size_t i = 0;
  for (;;) {
    while (i < line.size() && blank(line[i])) ++i;
    LawTable::Field f;
    f.where = {ln, static_cast<int>(i) + 1};
    if (i < line.size() && line[i] == '"') {
      ++i;
      for (;;) {
        if (i >= line.size()) fail(t, f.where, "unterminated quoted field");
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            f.text += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        f.text += line[i++];
      }
      while (i < line.size() && blank(line[i])) ++i;
      if (i < line.size() && line[i] != ',')
        fail(t, {ln, static_cast<int>(i) + 1}, "expected ',' after a quoted field");
    } else {
      const std::size_t start = i;
      while (i < line.size() && line[i] != ',') {
        if (line[i] == '"') fail(t, {ln, static_cast<int>(i) + 1}, "a quote inside an unquoted field");
        ++i;
      }
      std::size_t end = i;
      while (end > start && blank(line[end - 1])) --end;
      f.text = line.substr(start, end - start);
    }
    out.push_back(std::move(f));
    if (i >= line.size()) break;
    ++i;  // the comma
  }
  return out;
}

bool skipped(const std::string& line) {
  std::size_t i = 0;
  while (i < line.size() && blank(line[i])) ++i;
  return i == line.size() || line[i] == '#';
}

// Exact comparison of two decimal numbers of the table or the spec.
int compare_exact(const std::string& a, const std::string& b) { return *decimal::compare(a, b); }

}  // namespace

LawTable parse_law_table(std::string_view text, const std::string& file) {
  LawTable t;
  t.file = file;
  {
    std::size_t start = 0;
    while (start <= text.size()) {
      const std::size_t nl = text.find('\n', start);
      const std::size_t end = nl == std::string_view::npos ? text.size() : nl;
      t.lines.emplace_back(text.substr(start, end - start));
      if (nl == std::string_view::npos) break;
      start = nl + 1;
    }
  }
  for (std::size_t k = 0; k < t.lines.size(); ++k) {
    const std::string& line = t.lines[k];
    const int ln = static_cast<int>(k) + 1;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const unsigned char c = static_cast<unsigned char>(line[i]);
      if (c == 0 || (c < 0x20 && c != '\t' && c != '\r') || c == 0x7f)
        fail(t, {ln, static_cast<int>(i) + 1}, "not a text file (control byte)");
    }
    if (skipped(line)) continue;
    std::vector<LawTable::Field> fields = split(t, line, ln);
    if (t.header.empty()) {
      for (std::size_t a = 0; a < fields.size(); ++a) {
        if (fields[a].text.empty()) fail(t, fields[a].where, "empty column name");
        for (std::size_t b = 0; b < a; ++b)
          if (fields[b].text == fields[a].text) fail(t, fields[a].where, "column '" + fields[a].text + "' given twice");
      }
      if (fields.size() < 2) fail(t, fields[0].where, "the header needs the time and at least one more column");
      t.header = std::move(fields);
      continue;
    }
    if (fields.size() != t.header.size())
      fail(t, fields[fields.size() > t.header.size() ? t.header.size() : fields.size() - 1].where,
           std::to_string(fields.size()) + " fields, the header has " + std::to_string(t.header.size()));
    if (t.rows.size() >= kMaxLawRows)
      fail(t, fields[0].where, "more than " + std::to_string(kMaxLawRows) + " rows: not a law table this tool can verify");
    t.rows.push_back(std::move(fields));
  }
  if (t.header.empty()) fail(t, {1, 1}, "empty table: no header line");
  if (t.rows.empty()) fail(t, t.header[0].where, "no data row after the header");
  return t;
}

LawTable read_law_table(const std::string& path) {
  return parse_law_table(read_input_file(path), path);
}

BoundLaw bind_law(const Problem& problem, const LawTable& table, const std::vector<std::string>& fixed) {
  const Variable& time = problem.vars[problem.time_var];
  if (table.header[0].text != time.name)
    fail(table, table.header[0].where,
         "the first column must be the time '" + time.name + "', not '" + table.header[0].text + "'");
  auto number = [&](const LawTable::Field& f) {
    const std::optional<Decimal> x = decimal_number(f.text);
    if (!x) fail(table, f.where, "'" + f.text + "' is not a finite decimal number");
    return *x;
  };
  BoundLaw out;
  Law& law = out.law;
  law.time_name = time.name;
  // The columns of the free variables that follow the law.
  std::vector<std::size_t> cols;
  for (std::size_t v = 0; v < problem.vars.size(); ++v) {
    const Variable& var = problem.vars[v];
    if (var.kind != VarKind::Free || std::find(fixed.begin(), fixed.end(), var.name) != fixed.end()) continue;
    std::size_t col = 0;
    for (std::size_t c = 1; c < table.header.size(); ++c)
      if (table.header[c].text == var.name) col = c;
    if (col == 0)
      fail(table, table.header.back().where,
           "no column for the free variable '" + var.name + "' (give it a column, or fix it with --fix)");
    law.names.push_back(var.name);
    out.vars.push_back(v);
    cols.push_back(col);
  }
  // The time column: exact decimals, strictly increasing.
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const LawTable::Field& f = table.rows[r][0];
    Decimal t = number(f);
    if (r > 0 && compare_exact(table.rows[r - 1][0].text, f.text) >= 0)
      fail(table, f.where, "times must increase strictly: " + f.text + " after " + table.rows[r - 1][0].text);
    std::vector<Decimal> row;
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const LawTable::Field& g = table.rows[r][cols[c]];
      Decimal x = number(g);
      const Variable& var = problem.vars[out.vars[c]];
      if (x.enclosure.lo() > var.outer.hi() || x.enclosure.hi() < var.outer.lo())
        fail(table, g.where, "'" + g.text + "' lies outside the domain of '" + var.name + "' " +
                                 format_interval(var.outer, 10));
      row.push_back(std::move(x));
    }
    law.add_row(std::move(t), std::move(row));
  }
  if (table.rows.size() < 2) fail(table, table.rows[0][0].where, "a law needs at least two rows");
  // Rows closer than a rounding cannot be told apart by the segments.
  for (std::size_t r = 1; r < law.rows(); ++r)
    if (!(law.times[r - 1].enclosure.hi() < law.times[r].enclosure.lo()))
      fail(table, table.rows[r][0].where, "times " + table.rows[r - 1][0].text + " and " + table.rows[r][0].text +
                                              " are closer than the precision of a double");
  // The table's span must cover the spec's time range [lo, hi].
  auto before_or_at = [](const std::string& a_text, const Interval& a, const std::string& b_text,
                         const Interval& b) {  // a <= b, certainly
    if (!a_text.empty() && !b_text.empty() && decimal::valid(a_text) && decimal::valid(b_text))
      return compare_exact(a_text, b_text) <= 0;
    return a.hi() <= b.lo();
  };
  const Interval t_lo = time.lo_bound.is_empty() ? Interval(time.outer.lo()) : time.lo_bound;
  const Interval t_hi = time.hi_bound.is_empty() ? Interval(time.outer.hi()) : time.hi_bound;
  const LawTable::Field& first = table.rows.front()[0];
  const LawTable::Field& last = table.rows.back()[0];
  if (!before_or_at(first.text, law.times.front().enclosure, time.lo_exact, t_lo))
    fail(table, first.where, "the table starts at " + first.text + ", after the start of the time range of '" +
                                 time.name + "' (" + format_lower(time.outer.lo(), 10) + ")");
  if (!before_or_at(time.hi_exact, t_hi, last.text, law.times.back().enclosure))
    fail(table, last.where, "the table ends at " + last.text + ", before the end of the time range of '" +
                                time.name + "' (" + format_upper(time.outer.hi(), 10) + ")");
  return out;
}

namespace {

// A field as CSV writes it: quoted when it holds a comma, a quote or blanks
// at its ends (read back as they were).
std::string csv_field(const std::string& text) {
  const bool plain = text.find_first_of(",\"") == std::string::npos &&
                     (text.empty() || (!blank(text.front()) && !blank(text.back())));
  if (plain) return text;
  std::string q = "\"";
  for (char c : text) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::string write_law_csv(const Law& law) {
  std::string out = csv_field(law.time_name);
  for (const std::string& n : law.names) out += "," + csv_field(n);
  for (const std::string& n : law.note_names) out += "," + csv_field(n);
  out += "\n";
  for (std::size_t r = 0; r < law.rows(); ++r) {
    out += law.times[r].text;
    for (const Decimal& v : law.values[r]) out += "," + v.text;
    if (!law.note_names.empty())
      for (std::size_t n = 0; n < law.note_names.size(); ++n)
        out += "," + (r < law.notes.size() ? csv_field(law.notes[r][n]) : std::string());
    out += "\n";
  }
  return out;
}

}  // namespace ivm
