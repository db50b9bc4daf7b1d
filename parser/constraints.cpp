// Constraints (parser/compiler.hpp): a constraint on vectors or matrices is
// one Constraint per component (name[i], name[i,j]); each is an expression
// with constant or symbolic bounds, or a - b against 0 when both sides (or
// neither) depend on variables. Their texts are the spec's, as written, for
// reports.
#include "parser/compiler.hpp"

#include <string>
#include <utility>

namespace ivm::spec {
namespace {

// Component i of a constraint's operand: a scalar operand applies to every
// component.
NodeId component_of(const Value& v, std::size_t i) { return v.scalar() ? v.v[0] : v.v[i]; }

// "[2]" or "[1,2]" for component i of a rows x cols constraint, "" for a
// scalar one.
std::string component_suffix(std::size_t i, int rows, int cols) {
  if (rows == 1 && cols == 1) return {};
  const int r = static_cast<int>(i) / cols + 1, col = static_cast<int>(i) % cols + 1;
  std::string s;  // appended piecewise: GCC 12 warns falsely on "[" + std::to_string(r)
  s.push_back('[');
  s.append(std::to_string(r));
  if (cols != 1) {
    s.push_back(',');
    s.append(std::to_string(col));
  }
  s.push_back(']');
  return s;
}

bool upward(RelOp op) { return op == RelOp::Le || op == RelOp::Lt; }
bool strict(RelOp op) { return op == RelOp::Lt || op == RelOp::Gt; }

}  // namespace

std::string collapse_blanks(std::string_view t) {
  std::string out;
  bool space = false;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '#') {
      while (i + 1 < t.size() && t[i + 1] != '\n') ++i;
      space = true;
    } else if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') {
      space = true;
    } else {
      if (space && !out.empty()) out += ' ';
      space = false;
      out += c;
    }
  }
  return out;
}

std::string Compiler::normalized_text(const Stmt& s) const {
  return collapse_blanks(ast_.text(s.file, s.body_begin, s.end));
}

std::string Compiler::operand_text(std::uint32_t expr_id, const Value& v, const std::string& component) const {
  const Expr& x = ast_.exprs[expr_id];
  std::string t = collapse_blanks(ast_.text(x.file, x.begin, x.end));
  if (v.scalar() || component.empty()) return t;
  // Postfix indexing binds tightest: only a primary can take it unbracketed.
  const bool primary = x.kind == ExprKind::Name || x.kind == ExprKind::Call || x.kind == ExprKind::List ||
                       x.kind == ExprKind::Index;
  return (primary ? t : "(" + t + ")") + component;
}

std::string Compiler::difference_text(const Stmt& s, const std::vector<Value>& vals,
                                      const std::string& component) const {
  const Expr& xb = ast_.exprs[s.exprs[1]];
  std::string tb = operand_text(s.exprs[1], vals[1], component);
  if (xb.kind == ExprKind::Sum || xb.kind == ExprKind::Neg) tb = "(" + tb + ")";
  return operand_text(s.exprs[0], vals[0], component) + " - " + tb;
}

// The label, else c<LINE> (c<LINE>_<COLUMN> when that is taken).
std::string Compiler::constraint_name(const Stmt& s, SourceLoc loc) const {
  if (s.has_name) return stmt_name(s);
  std::string name = "c" + std::to_string(loc.line);
  if (constraint_names_.count(name)) name += "_" + std::to_string(loc.column);
  return name;
}

void Compiler::claim_constraint_name(const Stmt& s, const std::string& name) {
  if (auto it = constraint_names_.find(name); it != constraint_names_.end())
    error_at(s.file, s.has_name ? s.name_begin : s.begin,
             "constraint name '" + name + "' is already used (" +
                 where_text(it->second.first, it->second.second, s.file) + ")");
  constraint_names_.emplace(name, std::pair{s.file, s.has_name ? s.name_begin : s.begin});
}

std::vector<Value> Compiler::constraint_operands(const Stmt& s, int& rows, int& cols) {
  std::vector<Value> vals;
  for (std::uint32_t e : s.exprs) vals.push_back(eval(e));
  // The common shape: every operand is a scalar or has this shape.
  const Value* shape = &vals[0];
  for (const Value& v : vals)
    if (!v.scalar()) shape = &v;
  for (std::size_t k = 0; k < vals.size(); ++k)
    if (!vals[k].scalar() && (vals[k].rows != shape->rows || vals[k].cols != shape->cols))
      error(ast_.exprs[s.exprs[k]], "dimension mismatch in a constraint: " + shape_name(vals[k]) + " and " +
                                        shape_name(*shape));
  rows = shape->rows;
  cols = shape->cols;
  return vals;
}

void Compiler::add_constraint(const Stmt& s) {
  const SourceLoc loc = locate(ast_.files[s.file], s.begin);
  const std::string name = constraint_name(s, loc);
  int rows = 1, cols = 1;
  const std::vector<Value> vals = constraint_operands(s, rows, cols);
  const std::string text = normalized_text(s);
  const std::string own_unit = unit_of(s);
  const Expr& first_expr = ast_.exprs[s.exprs[0]];
  for (std::size_t i = 0; i < static_cast<std::size_t>(rows) * cols; ++i) {
    Constraint c;
    const std::string component = component_suffix(i, rows, cols);
    c.name = name + component;
    claim_constraint_name(s, c.name);
    c.text = text;
    c.where = loc;
    const int operand = relate(s, vals, i, component, c);
    if (operand >= 0) {
      const auto k = static_cast<std::size_t>(operand);
      c.expr_text = operand_text(s.exprs[k], vals[k], component);
    }
    c.unit = constraint_unit(s, operand, own_unit);
    if (c.lo != kNoNode && c.hi != kNoNode && is_const(c.lo) && is_const(c.hi) &&
        b_.node(c.lo).value.lo() > b_.node(c.hi).value.hi())
      error(first_expr, "empty range: the lower bound is greater than the upper bound");
    problem_.constraints.push_back(std::move(c));
  }
}

int Compiler::relate(const Stmt& s, const std::vector<Value>& vals, std::size_t i, const std::string& component,
                     Constraint& c) {
  if (s.rform == RelForm::NotEqual) {  // a != b: a - b, or a when b is 0
    c.kind = Constraint::Kind::NotZero;
    const NodeId a = component_of(vals[0], i), z = component_of(vals[1], i);
    if (simplify_.is_value(z, 0.0)) {
      c.expr = a;
      return 0;
    }
    c.expr = sub(a, z);
    c.expr_text = difference_text(s, vals, component);
    return -1;
  }
  if (s.rform == RelForm::In) {  // e in [lo, hi]
    c.expr = component_of(vals[0], i);
    c.lo = component_of(vals[1], i);
    c.hi = component_of(vals[2], i);
    return 0;
  }
  if (s.relops.size() == 2) return relate_two_sided(s, vals, i, c);
  return relate_one_sided(s, vals, i, component, c);
}

// lo <= e <= hi, or hi >= e >= lo: the middle operand between the others.
int Compiler::relate_two_sided(const Stmt& s, const std::vector<Value>& vals, std::size_t i, Constraint& c) const {
  const bool up0 = upward(s.relops[0]);
  if (up0 != upward(s.relops[1]))
    error_at(s.file, s.relop_pos[1], "a two-sided constraint goes one way: 'lo <= e <= hi' or 'hi >= e >= lo'");
  const bool strict0 = strict(s.relops[0]), strict1 = strict(s.relops[1]);
  c.expr = component_of(vals[1], i);
  if (up0) {
    c.lo = component_of(vals[0], i);
    c.hi = component_of(vals[2], i);
    c.lo_strict = strict0;
    c.hi_strict = strict1;
  } else {
    c.hi = component_of(vals[0], i);
    c.lo = component_of(vals[2], i);
    c.hi_strict = strict0;
    c.lo_strict = strict1;
  }
  return 1;
}

// a op b: the side that depends on variables against the constant one, else
// a - b against 0.
int Compiler::relate_one_sided(const Stmt& s, const std::vector<Value>& vals, std::size_t i,
                               const std::string& component, Constraint& c) {
  const bool le = upward(s.relops[0]);
  const bool is_strict = strict(s.relops[0]);
  const NodeId a = component_of(vals[0], i), bb = component_of(vals[1], i);
  const bool da = !is_const(a), db = !is_const(bb);
  if (da && !db) {  // a op const
    c.expr = a;
    (le ? c.hi : c.lo) = bb;
    (le ? c.hi_strict : c.lo_strict) = is_strict;
    return 0;
  }
  if (db && !da) {  // const op b
    c.expr = bb;
    (le ? c.lo : c.hi) = a;
    (le ? c.lo_strict : c.hi_strict) = is_strict;
    return 1;
  }
  c.expr = sub(a, bb);
  c.expr_text = difference_text(s, vals, component);
  (le ? c.hi : c.lo) = cst(0.0);
  (le ? c.hi_strict : c.lo_strict) = is_strict;
  return -1;
}

}  // namespace ivm::spec
