// The syntax tree of a spec file, as produced by the grammar (parser/grammar.cpp)
// and consumed by the compiler (parser/compiler.hpp).
//
// Expressions live in one flat arena (Ast::exprs) and refer to their children
// by index, so that no tree is ever destroyed recursively. Operator chains
// (a + b - c + ..., a * b / c ...) are n-ary nodes, runs of unary signs are
// collapsed into at most one Neg, and index chains (v[1][2]) are one Index
// node: the depth of an expression tree is bounded by the bracket nesting,
// which the grammar limits to kMaxNesting before parsing.
//
// This header does not include Spirit X3.
#pragma once

#include "core/problem.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ivm::spec {

inline constexpr int kMaxNesting = 256;     // brackets ( [ nested deeper: error
inline constexpr int kMaxIncludeDepth = 16;  // include depth
inline constexpr int kMaxUnitLength = 32;    // characters of a `unit "..."` annotation

enum class ExprKind : std::uint8_t {
  Number,   // span = the literal
  Name,     // span = the name
  Neg,      // kids[first] = operand
  Sum,      // kids[first .. first+count), kid_ops '+' / '-' (the first is '+')
  Product,  // kids[first .. first+count), kid_ops '*' / '/' (the first is '*')
  Power,    // kids[first] = base, exponent
  Call,     // name span = the function, kids = arguments
  List,     // [a, b, c]: kids = elements
  Index,    // kids[first] = base, groups[group_first .. +group_count)
};

struct IndexGroup {  // one [i] or [i, j]
  std::uint32_t begin = 0, end = 0;  // span of the bracket group
  int n = 0;                         // 1 or 2
  long long i = 0, j = 0;            // as written (1-based)
  std::uint32_t i_pos = 0, j_pos = 0;
};

struct Expr {
  ExprKind kind = ExprKind::Number;
  std::uint32_t file = 0;
  std::uint32_t begin = 0, end = 0;            // byte span in the file
  std::uint32_t name_begin = 0, name_end = 0;  // Name / Call: the identifier
  std::uint32_t first = 0, count = 0;          // children in Ast::kids
  std::uint32_t group_first = 0, group_count = 0;
  long long exponent = 0;                      // Power
  std::uint32_t exponent_pos = 0;
};

enum class StmtKind : std::uint8_t { Constant, Uncertain, Time, Free, Let, Constraint, Objective, Include };
enum class DomainForm : std::uint8_t { Range, Tolerance };  // in [a, b] / = c +- d
enum class RelForm : std::uint8_t { Compare, In, NotEqual };
enum class RelOp : std::uint8_t { Le, Lt, Ge, Gt };

struct Stmt {
  StmtKind kind = StmtKind::Constant;
  std::uint32_t file = 0;
  std::uint32_t begin = 0, end = 0;            // the statement without its ';'
  bool has_name = false;
  std::uint32_t name_begin = 0, name_end = 0;  // defined name / constraint label / include path
  DomainForm dform = DomainForm::Range;
  RelForm rform = RelForm::Compare;
  std::vector<std::uint32_t> exprs;            // operands, in source order
  std::vector<RelOp> relops;                   // Compare: 1 or 2
  std::vector<std::uint32_t> relop_pos;
  std::uint32_t body_begin = 0;                // constraint: after the label
  // `unit "..."` before the ';' (definitions, declarations, constraints):
  // the span of the text between the quotes. The statement span (begin, end)
  // stops before the `unit` keyword.
  bool has_unit = false;
  std::uint32_t unit_keyword = 0;              // offset of `unit`
  std::uint32_t unit_begin = 0, unit_end = 0;
};

struct SourceFile {
  std::string name;   // as reported in messages
  std::string path;   // for resolving includes (may be empty: relative to cwd)
  std::string text;
  std::vector<std::uint32_t> line_starts;
  // The include that brings this file in: the including file and the offset
  // of its `include` statement (-1: the top-level file).
  int parent = -1;
  std::uint32_t parent_offset = 0;
};

struct Ast {
  std::vector<SourceFile> files;
  std::vector<Expr> exprs;
  std::vector<std::uint32_t> kids;
  std::vector<char> kid_ops;  // parallel to kids (Sum / Product only)
  std::vector<IndexGroup> groups;

  std::string_view text(std::uint32_t file, std::uint32_t b, std::uint32_t e) const {
    return std::string_view(files[file].text).substr(b, e - b);
  }
  std::string_view name_of(const Expr& x) const { return text(x.file, x.name_begin, x.name_end); }
};

// ---- source positions and errors (parser/source.cpp) ------------------------
void index_lines(SourceFile& f);
SourceLoc locate(const SourceFile& f, std::uint32_t offset);
std::string line_text(const SourceFile& f, int line);
[[noreturn]] void fail(const Ast& ast, std::uint32_t file, std::uint32_t offset, const std::string& what);

// Rejects NUL bytes, other control characters, invalid UTF-8 and brackets
// nested deeper than kMaxNesting, with the position of the offending byte.
void prescan(const Ast& ast, std::uint32_t file);

// ---- the grammar (parser/grammar.cpp) ------------------------------------------
// Parses ast.files[file] (after prescan) into statements, appending its
// expressions to the arena. Include statements are returned unresolved.
std::vector<Stmt> parse_file(Ast& ast, std::uint32_t file);

// Parses the whole of ast.files[file] (after prescan) as one expression;
// returns its id in the arena.
std::uint32_t parse_expression(Ast& ast, std::uint32_t file);

// Offset of the first byte at or after `offset` that is not whitespace or
// part of a comment.
std::uint32_t skip_blanks(std::string_view text, std::uint32_t offset);

}  // namespace ivm::spec
