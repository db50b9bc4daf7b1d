// The checker and compiler of the spec language: statements (parser/ast.hpp)
// -> Problem. One pass over the statements in source order; every vector and
// matrix is expanded into scalar Dag nodes here, so that the Dag only ever
// holds scalars (plus Det / Solve nodes).
//
// Recursion is bounded: the expression tree depth is bounded by the bracket
// nesting (limited by the pre-scan) because chains are n-ary and sign runs
// are collapsed by the grammar; chains are folded with loops.
#include "core/derivative.hpp"
#include "core/interval_eigen.hpp"
#include "core/linalg.hpp"
#include "core/simplify.hpp"
#include "parser/ast.hpp"
#include "parser/spec.hpp"

#include <filesystem>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

namespace ivm {

namespace spec {
namespace {

// A compiled value: a scalar (1x1), a column vector (n x 1) or a matrix,
// entries by rows.
struct Value {
  int rows = 1, cols = 1;
  std::vector<NodeId> v;
  // A 1x1 value that is a vector of one component (what solve returns for
  // n = 1): it can be indexed with [1] (or [1, 1]); otherwise a scalar.
  bool vector1 = false;
  bool scalar() const { return rows == 1 && cols == 1; }
  bool vector() const { return cols == 1 && rows > 1; }
  NodeId at(int r, int c) const { return v[static_cast<std::size_t>(r) * cols + c]; }
  static Value of(NodeId n) { return Value{1, 1, {n}}; }
};

std::string shape_name(const Value& x) {
  if (x.scalar()) return x.vector1 ? "a 1-vector" : "a scalar";
  if (x.vector()) return "a " + std::to_string(x.rows) + "-vector";
  return "a " + std::to_string(x.rows) + "x" + std::to_string(x.cols) + " matrix";
}

// The functions of the language that are no operator of the Dag (the
// operators' names come from the operator table, core/operators.hpp).
const char* const kMatrixFunctions[] = {"transpose", "dot", "cross", "norm", "det", "solve",
                                        "rotx", "roty", "rotz", "euler", "diff"};
bool is_function(std::string_view n) {
  if (function_op(n)) return true;
  for (const char* f : kMatrixFunctions)
    if (n == f) return true;
  return false;
}

// Limits that keep hostile input from exhausting memory or time.
constexpr double kMaxComponents = 1e5;  // entries of one vector / matrix
constexpr double kMaxWork = 1e6;        // multiply-adds of one matrix product
constexpr std::size_t kMaxNodes = 30000000;  // requested Dag nodes (time)
// Distinct Dag nodes (memory), checked by the builder as nodes are created.
// Measured: about 146 bytes per node at the limit with one word of dependency
// bits (Node 48 bytes, hash-consing entry about 90, dependency bits 8 per 64
// variables, plus the vectors' spare capacity), i.e. under 600 MB at 4 million
// nodes. The limit shrinks when there are many variables (the dependency bits
// grow with them), so that memory at the limit stays under about 700 MB.
constexpr std::size_t kMaxDagNodes = 4000000;
constexpr double kMaxDagBytes = 7e8;
std::size_t dag_node_limit(std::size_t num_vars) {
  const double words = static_cast<double>((num_vars + 63) / 64);
  const double per_node = 160.0 + 16.0 * words;  // with the dependency vector's spare capacity
  return std::min(kMaxDagNodes, static_cast<std::size_t>(kMaxDagBytes / per_node));
}
constexpr int kMaxLinalg = 100;         // det / solve size

struct Symbol {
  Value value;  // empty for a predefined constant not used yet (then `predefined`)
  std::uint32_t file = 0, offset = 0;
  bool builtin = false;
  bool constant = false;  // defined in `constants`
  std::string unit;  // from `unit "..."`, "" when none
  // A scalar constant known exactly: its decimal spelling (see exact_text).
  std::string exact;
  // A predefined constant (deg) that becomes a Dag node when first used, so
  // that a spec which does not use it has no node for it.
  Interval predefined = Interval::empty();
};

// What a constant expression outside the spec (--fix NAME=EXPR) may use of
// it: the enclosures of its constants, and for every other name a message
// saying why it cannot be used there.
struct ScopeEntry {
  int rows = 1, cols = 1;
  bool vector1 = false;
  std::vector<Interval> values;  // by rows
  std::string unusable;          // non-empty: using the name is this error
};
struct ConstantScope {
  std::unordered_map<std::string, ScopeEntry> names;
};

// The predefined constant deg = pi/180, enclosed.
Interval deg_enclosure() {
  RoundingUpward up;
  return ivm::pi() / Interval(180.0);
}

// The bounds of a domain: enclosures and exact spellings ("" when unknown).
struct DomainBounds {
  Interval lo, hi;
  std::string lo_exact, hi_exact;
};

class Compiler {
 public:
  Compiler(Ast& ast, std::vector<Stmt> stmts) : ast_(ast), stmts_(std::move(stmts)), b_(count_vars()) {
    b_.set_max_nodes(dag_node_limit(b_.num_vars()));
  }
  // For a lone constant expression in the context of a compiled spec.
  Compiler(Ast& ast, const ConstantScope& scope) : ast_(ast), scope_(&scope), b_(count_vars()) {
    b_.set_max_nodes(dag_node_limit(b_.num_vars()));
  }

  Problem run();
  // The enclosure of the constant scalar expression `expr_id` (scope mode):
  // finite and certainly defined, else a SpecError.
  Interval enclose_constant(std::uint32_t expr_id);
  // After run(): the spec's names as a constant expression may use them.
  std::shared_ptr<const ConstantScope> constant_scope() const { return scope_out_; }

 private:
  std::size_t count_vars();
  void fill_rate_variables();
  [[noreturn]] void error(const Expr& x, const std::string& what) const { fail(ast_, x.file, x.begin, what); }
  [[noreturn]] void error_at(std::uint32_t file, std::uint32_t off, const std::string& what) const {
    fail(ast_, file, off, what);
  }
  std::string where_text(std::uint32_t file, std::uint32_t off, std::uint32_t from_file) const {
    const SourceLoc l = locate(ast_.files[file], off);
    std::string s = "line " + std::to_string(l.line);
    if (file != from_file) s = ast_.files[file].name + ":" + std::to_string(l.line);
    return s;
  }

  bool is_const(NodeId n) const { return b_.node(n).op == Op::Const; }
  // Nodes with the exact simplifications of core/simplify.hpp: the 0 terms
  // and 1 factors of matrix products, rotations and cross products dropped.
  // Products by the rule that checks the domain (0 * x is folded only when x
  // is certainly finite): nothing else keeps the domain of a spec's
  // expression.
  NodeId cst(double v) { return simplify_.cst(v); }
  NodeId add(NodeId a, NodeId c) { return simplify_.add(a, c); }
  NodeId sub(NodeId a, NodeId c) { return simplify_.sub(a, c); }
  NodeId mul(NodeId a, NodeId c) { return simplify_.mul(a, c); }

  // eval_expr, with the builder's node limit reported at this expression.
  Value eval(std::uint32_t id);
  Value eval_expr(std::uint32_t id);
  Value eval_call(const Expr& x);
  Value eval_index(const Expr& x);
  Value eval_list(const Expr& x);
  NodeId eval_scalar(std::uint32_t id, const char* what);
  Value map1(const Value& a, const std::function<NodeId(NodeId)>& f) {
    Value r = a;
    for (auto& n : r.v) n = f(n);
    return r;
  }
  // Elementwise binary with scalar broadcasting.
  Value map2(const Expr& at, const Value& a, const Value& c, const std::string& op,
             const std::function<NodeId(NodeId, NodeId)>& f) {
    if (a.scalar() && !c.scalar()) return map1(c, [&](NodeId y) { return f(a.v[0], y); });
    if (c.scalar() && !a.scalar()) return map1(a, [&](NodeId y) { return f(y, c.v[0]); });
    if (a.rows != c.rows || a.cols != c.cols)
      error(at, "dimension mismatch: " + op + " of " + shape_name(a) + " and " + shape_name(c));
    Value r = a;
    r.vector1 = a.vector1 || c.vector1;
    for (std::size_t i = 0; i < r.v.size(); ++i) r.v[i] = f(a.v[i], c.v[i]);
    return r;
  }
  Value matmul(const Expr& at, const Value& a, const Value& c);
  NodeId det(const Value& m);
  std::vector<NodeId> solve(const Value& m, const Value& rhs);

  void define(const Stmt& s, Value v, std::string unit);
  void define_builtins();
  void make_constant_scope();
  std::string stmt_name(const Stmt& s) const { return std::string(ast_.text(s.file, s.name_begin, s.name_end)); }
  DomainBounds domain_bounds(const Stmt& s);
  // The exact decimal spelling of the constant scalar expression `expr_id`
  // compiled to node `n`, when known: a literal, a negated one, a constant
  // defined by one, or a Const node that is a single double; else "".
  std::string exact_text(std::uint32_t expr_id, NodeId n) const;
  std::string exact_spelling(std::uint32_t expr_id) const;
  void add_constraint(const Stmt& s);
  std::string normalized_text(const Stmt& s) const;
  std::string unit_of(const Stmt& s) const {
    return s.has_unit ? std::string(ast_.text(s.file, s.unit_begin, s.unit_end)) : std::string();
  }
  // Unit of an operand that is a single name with a unit, else "".
  std::string name_unit(std::uint32_t expr_id) const;
  // The unit of a name, or of abs / max / min / norm of operands that all
  // have it ("" otherwise): the objective's unit, for plots.
  std::string magnitude_unit(std::uint32_t expr_id) const;
  // The one unit of those operands that are single names with a unit ("" when
  // none has one or they disagree): a bound has the unit of what it bounds.
  std::string bounds_unit(const Stmt& s, const std::vector<std::size_t>& operands) const;
  // Text of an operand as written, with the component index of a vector or
  // matrix operand of a constraint on components.
  std::string operand_text(std::uint32_t expr_id, const Value& v, const std::string& component) const;

  Ast& ast_;
  std::vector<Stmt> stmts_;
  Problem problem_;
  std::unordered_map<std::string, Symbol> names_;
  std::unordered_map<std::string, std::pair<std::uint32_t, std::uint32_t>> later_;  // every definition
  std::unordered_map<std::string, std::pair<std::uint32_t, std::uint32_t>> constraint_names_;
  std::vector<std::size_t> var_index_;  // per statement: Box index of the variable it declares
  std::size_t declared_vars_ = 0;       // the time and the declared variables; then the hidden ones
  std::vector<std::size_t> rates_;      // by variable: its time derivative's (Differentiator's rates)
  bool has_time_line_ = false;
  const ConstantScope* scope_ = nullptr;             // scope mode: the spec's names
  std::shared_ptr<ConstantScope> scope_out_;         // made by run()
  DagBuilder b_;  // its initializer (count_vars) fills the members above
  Simplifier simplify_{b_, Simplifier::Signs::AsWritten};  // the spec's negations kept
  // diff(e, T): the derivatives built so far, shared by every diff of the spec.
  std::unique_ptr<Differentiator> diff_;
};

std::size_t Compiler::count_vars() {
  std::size_t n = 1;  // the time parameter, always index 0
  var_index_.assign(stmts_.size(), 0);
  const Stmt* time_stmt = nullptr;
  std::vector<std::size_t> free_vars;
  for (std::size_t i = 0; i < stmts_.size(); ++i) {
    const Stmt& s = stmts_[i];
    if (s.has_name && s.kind != StmtKind::Constraint && s.kind != StmtKind::Include) {
      later_.emplace(std::string(ast_.text(s.file, s.name_begin, s.name_end)), std::pair{s.file, s.name_begin});
    }
    if (s.kind == StmtKind::Time) {
      if (time_stmt)
        error_at(s.file, s.name_begin,
                 "the time parameter is already defined (" +
                     where_text(time_stmt->file, time_stmt->name_begin, s.file) + ")");
      time_stmt = &s;
      var_index_[i] = 0;
    } else if (s.kind == StmtKind::Uncertain || s.kind == StmtKind::Free) {
      var_index_[i] = n++;
      if (s.kind == StmtKind::Free) free_vars.push_back(var_index_[i]);
    }
  }
  has_time_line_ = time_stmt != nullptr;
  // Each free variable's first and second time derivatives, hidden
  // variables after the declared ones (core/problem.hpp, Variable::rate).
  declared_vars_ = n;
  rates_.assign(n + 2 * free_vars.size(), Differentiator::kNoRate);
  for (std::size_t f : free_vars) {
    const std::size_t r = n++, a = n++;
    rates_[f] = r;
    rates_[r] = a;
    rates_[a] = Differentiator::kUnknownRate;  // a third derivative: not modelled
  }
  return n;
}

// The hidden derivative variables of the free ones, [0, 0]: a free value is
// constant in time until a law replaces them.
void Compiler::fill_rate_variables() {
  for (std::size_t v = 0; v < declared_vars_; ++v) {
    if (rates_[v] == Differentiator::kNoRate) continue;
    const std::size_t r = rates_[v], a = rates_[r];
    const std::string name = problem_.vars[v].name;
    for (const auto& [k, of, text] : {std::tuple{r, v, name + "'"}, std::tuple{a, r, name + "''"}}) {
      Variable& d = problem_.vars[k];
      d.name = text;
      d.kind = VarKind::Uncertain;
      d.outer = d.inner = d.lo_bound = d.hi_bound = Interval(0.0);
      d.lo_exact = d.hi_exact = "0";
      d.derivative_of = of;
      d.where = problem_.vars[v].where;
    }
    problem_.vars[v].rate = r;
    problem_.vars[r].rate = a;
  }
}

std::string node_limit_message(std::size_t limit) {
  return "the spec is too large (more than " + std::to_string(limit) + " distinct expression nodes)";
}

Value Compiler::eval(std::uint32_t id) {
  try {
    return eval_expr(id);
  } catch (const NodeLimitError&) {
    // The innermost expression being compiled when the limit was reached.
    error(ast_.exprs[id], node_limit_message(b_.max_nodes()));
  }
}

Value Compiler::eval_expr(std::uint32_t id) {
  const Expr& x = ast_.exprs[id];
  if (b_.requested() > kMaxNodes) error(x, "the spec is too large (more than 30 million expression nodes)");
  switch (x.kind) {
    case ExprKind::Number: {
      const std::string_view t = ast_.text(x.file, x.begin, x.end);
      const Interval v = enclose_decimal(t);
      if (v.is_empty()) error(x, "malformed number '" + std::string(t) + "'");
      if (!v.is_bounded()) error(x, "number '" + std::string(t) + "' is not finite (too large for a double)");
      return Value::of(b_.constant(v));
    }
    case ExprKind::Name: {
      const std::string n(ast_.name_of(x));
      if (auto it = names_.find(n); it != names_.end()) {
        if (it->second.value.v.empty()) it->second.value = Value::of(b_.constant(it->second.predefined));
        return it->second.value;
      }
      if (scope_) {
        if (auto it = scope_->names.find(n); it != scope_->names.end()) {
          const ScopeEntry& e = it->second;
          if (!e.unusable.empty()) error(x, e.unusable);
          Value v;
          v.rows = e.rows;
          v.cols = e.cols;
          v.vector1 = e.vector1;
          for (const Interval& c : e.values) v.v.push_back(b_.constant(c));
          return v;
        }
      }
      if (is_function(n)) error(x, "'" + n + "' is a function: write " + n + "(...)");
      if (auto it = later_.find(n); it != later_.end() && (it->second.first != x.file || it->second.second > x.begin))
        error(x, "'" + n + "' is used before its definition (" + where_text(it->second.first, it->second.second, x.file) +
                     ")");
      if (n == "T" && has_time_line_) error(x, "unknown name 'T' (the time line names the time parameter otherwise)");
      error(x, "unknown name '" + n + "'");
    }
    case ExprKind::Neg: return map1(eval(ast_.kids[x.first]), [&](NodeId a) { return b_.unary(Op::Neg, a); });
    case ExprKind::Sum: {
      Value acc = eval(ast_.kids[x.first]);
      for (std::uint32_t k = 1; k < x.count; ++k) {
        const std::uint32_t kid = ast_.kids[x.first + k];
        const char op = ast_.kid_ops[x.first + k];
        const Value v = eval(kid);
        if (acc.rows != v.rows || acc.cols != v.cols)
          error(ast_.exprs[kid], std::string("dimension mismatch: ") + shape_name(acc) + " " + op + " " + shape_name(v));
        for (std::size_t i = 0; i < acc.v.size(); ++i) acc.v[i] = op == '+' ? add(acc.v[i], v.v[i]) : sub(acc.v[i], v.v[i]);
        acc.vector1 = acc.vector1 || v.vector1;
      }
      return acc;
    }
    case ExprKind::Product: {
      Value acc = eval(ast_.kids[x.first]);
      for (std::uint32_t k = 1; k < x.count; ++k) {
        const std::uint32_t kid = ast_.kids[x.first + k];
        const Expr& kx = ast_.exprs[kid];
        const Value v = eval(kid);
        if (ast_.kid_ops[x.first + k] == '*') {
          acc = matmul(kx, acc, v);
        } else {
          if (!v.scalar()) error(kx, "the divisor must be a scalar, got " + shape_name(v));
          acc = map1(acc, [&](NodeId a) { return b_.binary(Op::Div, a, v.v[0]); });
        }
      }
      return acc;
    }
    case ExprKind::Power: {
      const Value base = eval(ast_.kids[x.first]);
      const int n = static_cast<int>(x.exponent);
      return map1(base, [&](NodeId a) {
        if (n == 1) return a;
        if (n == 2) return b_.unary(Op::Sqr, a);
        return b_.pown(a, n);
      });
    }
    case ExprKind::Call: return eval_call(x);
    case ExprKind::List: return eval_list(x);
    case ExprKind::Index: return eval_index(x);
  }
  error(x, "internal error: unknown expression");
}

NodeId Compiler::eval_scalar(std::uint32_t id, const char* what) {
  const Value v = eval(id);
  if (!v.scalar()) error(ast_.exprs[id], std::string(what) + " must be a scalar, got " + shape_name(v));
  return v.v[0];
}

Value Compiler::matmul(const Expr& at, const Value& a, const Value& c) {
  if (a.scalar() || c.scalar()) return map2(at, a, c, "*", [&](NodeId p, NodeId q) { return mul(p, q); });
  if (a.cols != c.rows)
    error(at, "dimension mismatch: " + shape_name(a) + " * " + shape_name(c) +
                  (a.vector() && c.vector() ? " (use dot(u, v) for a scalar product)" : ""));
  if (static_cast<double>(a.rows) * c.cols * a.cols > kMaxWork) error(at, "matrix product too large");
  Value r;
  r.rows = a.rows;
  r.cols = c.cols;
  r.v.resize(static_cast<std::size_t>(r.rows) * r.cols);
  for (int i = 0; i < r.rows; ++i)
    for (int j = 0; j < r.cols; ++j) {
      NodeId s = mul(a.at(i, 0), c.at(0, j));
      for (int k = 1; k < a.cols; ++k) s = add(s, mul(a.at(i, k), c.at(k, j)));
      r.v[static_cast<std::size_t>(i) * r.cols + j] = s;
    }
  return r;
}

NodeId Compiler::det(const Value& m) {
  const int n = m.rows;
  if (n == 1) return m.v[0];
  bool all_const = true;
  for (NodeId e : m.v) {
    if (b_.is_empty_constant(e)) return e;  // a certainly undefined entry
    all_const = all_const && is_const(e);
  }
  if (all_const) {
    IMatrix M(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = b_.node(m.at(i, j)).value;
    RoundingUpward up;
    const Interval d = enclose_det(M);
    return b_.constant(d);
  }
  return b_.det(m.v, n);
}

std::vector<NodeId> Compiler::solve(const Value& m, const Value& rhs) {
  const int n = m.rows;
  if (n == 1) return {b_.binary(Op::Div, rhs.v[0], m.v[0])};
  return b_.solve(m.v, rhs.v, n);
}

Value Compiler::eval_list(const Expr& x) {
  std::vector<Value> elems;
  elems.reserve(x.count);
  for (std::uint32_t k = 0; k < x.count; ++k) elems.push_back(eval(ast_.kids[x.first + k]));
  const int n = static_cast<int>(elems.size());
  if (static_cast<double>(n) * elems[0].v.size() > kMaxComponents) error(x, "vector or matrix too large");
  if (elems[0].scalar()) {
    Value r;
    r.rows = n;
    r.cols = 1;
    for (std::uint32_t k = 0; k < x.count; ++k) {
      if (!elems[k].scalar())
        error(ast_.exprs[ast_.kids[x.first + k]],
              "a vector's components must all be scalars (or all vectors for a matrix), got " + shape_name(elems[k]));
      r.v.push_back(elems[k].v[0]);
    }
    return r;
  }
  // Rows of a matrix: column vectors, or 1 x n matrices (transpose(v)).
  auto row_length = [](const Value& e) { return e.vector() ? e.rows : (e.rows == 1 ? e.cols : 0); };
  if (row_length(elems[0]) == 0)
    error(ast_.exprs[ast_.kids[x.first]], "a matrix row must be a vector, got " + shape_name(elems[0]));
  Value r;
  r.rows = n;
  r.cols = row_length(elems[0]);
  for (std::uint32_t k = 0; k < x.count; ++k) {
    if (row_length(elems[k]) != r.cols)
      error(ast_.exprs[ast_.kids[x.first + k]], "matrix rows must have the same length: expected a " +
                                                    std::to_string(r.cols) + "-vector, got " + shape_name(elems[k]));
    r.v.insert(r.v.end(), elems[k].v.begin(), elems[k].v.end());
  }
  return r;
}

Value Compiler::eval_index(const Expr& x) {
  Value cur = eval(ast_.kids[x.first]);
  for (std::uint32_t g = 0; g < x.group_count; ++g) {
    const IndexGroup& ig = ast_.groups[x.group_first + g];
    auto check = [&](long long i, int n, std::uint32_t pos, const char* what) {
      if (i < 1 || i > n)
        error_at(x.file, pos, std::string(what) + " " + std::to_string(i) + " out of range 1.." + std::to_string(n) +
                                  " (indexing " + shape_name(cur) + ")");
    };
    if (cur.scalar() && cur.vector1) {  // a vector of one component
      check(ig.i, 1, ig.i_pos, ig.n == 1 ? "index" : "row index");
      if (ig.n != 1) check(ig.j, 1, ig.j_pos, "column index");
      cur = Value::of(cur.v[0]);
      continue;
    }
    if (cur.scalar()) error_at(x.file, ig.begin, "indexing a scalar");
    if (ig.n == 1) {
      if (cur.vector()) {
        check(ig.i, cur.rows, ig.i_pos, "index");
        cur = Value::of(cur.v[static_cast<std::size_t>(ig.i - 1)]);
      } else {  // a matrix: row i, as a column vector
        check(ig.i, cur.rows, ig.i_pos, "row index");
        Value r;
        r.rows = cur.cols;
        r.cols = 1;
        for (int j = 0; j < cur.cols; ++j) r.v.push_back(cur.at(static_cast<int>(ig.i - 1), j));
        cur = std::move(r);
      }
    } else {
      check(ig.i, cur.rows, ig.i_pos, "row index");
      check(ig.j, cur.cols, ig.j_pos, "column index");
      cur = Value::of(cur.at(static_cast<int>(ig.i - 1), static_cast<int>(ig.j - 1)));
    }
  }
  return cur;
}

Value Compiler::eval_call(const Expr& x) {
  const std::string f(ast_.name_of(x));
  auto arg_expr = [&](std::uint32_t k) -> const Expr& { return ast_.exprs[ast_.kids[x.first + k]]; };
  auto arity = [&](std::uint32_t lo, std::uint32_t hi) {
    if (x.count >= lo && x.count <= hi) return;
    std::string want = std::to_string(lo);
    if (hi != lo) want = hi > 1000 ? "at least " + want : want + " or " + std::to_string(hi);
    error_at(x.file, x.name_begin,
             f + " expects " + want + " argument" + (lo == 1 && hi == lo ? "" : "s") + ", got " + std::to_string(x.count));
  };
  // The scalar functions, by name from the operator table (core/operators.hpp):
  // unary ones componentwise, binary ones elementwise, min / max n-ary.
  const std::optional<Op> scalar_op = function_op(f);
  if (scalar_op && op_spelling(*scalar_op) == Spelling::Call && op_arity(*scalar_op) == 1) {
    arity(1, 1);
    const Op op = *scalar_op;
    return map1(eval(ast_.kids[x.first]), [&](NodeId a) { return b_.unary(op, a); });
  }
  if (scalar_op && op_spelling(*scalar_op) == Spelling::Call && op_arity(*scalar_op) == 2) {
    arity(2, 2);
    const Op op = *scalar_op;
    const Value a = eval(ast_.kids[x.first]), c = eval(ast_.kids[x.first + 1]);
    return map2(x, a, c, f, [&](NodeId p, NodeId q) { return b_.binary(op, p, q); });
  }
  if (scalar_op && op_spelling(*scalar_op) == Spelling::Fold) {
    arity(1, 0xffffffffu);
    const Op op = *scalar_op;
    Value acc = eval(ast_.kids[x.first]);
    if (x.count == 1) {
      NodeId r = acc.v[0];
      for (std::size_t i = 1; i < acc.v.size(); ++i) r = b_.binary(op, r, acc.v[i]);
      return Value::of(r);
    }
    for (std::uint32_t k = 1; k < x.count; ++k)
      acc = map2(arg_expr(k), acc, eval(ast_.kids[x.first + k]), f, [&](NodeId p, NodeId q) { return b_.binary(op, p, q); });
    return acc;
  }
  if (f == "transpose") {
    arity(1, 1);
    const Value a = eval(ast_.kids[x.first]);
    Value r;
    r.rows = a.cols;
    r.cols = a.rows;
    r.v.resize(a.v.size());
    for (int i = 0; i < a.rows; ++i)
      for (int j = 0; j < a.cols; ++j) r.v[static_cast<std::size_t>(j) * r.cols + i] = a.at(i, j);
    return r;
  }
  if (f == "dot" || f == "cross") {
    arity(2, 2);
    const Value a = eval(ast_.kids[x.first]), c = eval(ast_.kids[x.first + 1]);
    if (f == "cross") {
      if (!(a.vector() && a.rows == 3)) error(arg_expr(0), "cross needs 3-vectors, got " + shape_name(a));
      if (!(c.vector() && c.rows == 3)) error(arg_expr(1), "cross needs 3-vectors, got " + shape_name(c));
      auto term = [&](int i, int j) { return sub(mul(a.v[i], c.v[j]), mul(a.v[j], c.v[i])); };
      return Value{3, 1, {term(1, 2), term(2, 0), term(0, 1)}};
    }
    if (a.rows != c.rows || a.cols != c.cols)
      error(x, "dimension mismatch: dot of " + shape_name(a) + " and " + shape_name(c));
    NodeId s = mul(a.v[0], c.v[0]);
    for (std::size_t i = 1; i < a.v.size(); ++i) s = add(s, mul(a.v[i], c.v[i]));
    return Value::of(s);
  }
  if (f == "norm") {
    arity(1, 1);
    const Value a = eval(ast_.kids[x.first]);
    if (a.scalar()) return Value::of(b_.unary(Op::Abs, a.v[0]));
    NodeId s = b_.unary(Op::Sqr, a.v[0]);
    for (std::size_t i = 1; i < a.v.size(); ++i) s = add(s, b_.unary(Op::Sqr, a.v[i]));
    return Value::of(b_.unary(Op::Sqrt, s));
  }
  if (f == "det") {
    arity(1, 1);
    const Value a = eval(ast_.kids[x.first]);
    if (a.rows != a.cols) error(arg_expr(0), "det needs a square matrix, got " + shape_name(a));
    if (a.rows > kMaxLinalg) error(arg_expr(0), "det of a matrix larger than 100x100 is not supported");
    return Value::of(det(a));
  }
  if (f == "solve") {
    arity(2, 2);
    const Value m = eval(ast_.kids[x.first]), rhs = eval(ast_.kids[x.first + 1]);
    if (m.rows != m.cols) error(arg_expr(0), "solve needs a square matrix, got " + shape_name(m));
    if (m.rows > kMaxLinalg) error(arg_expr(0), "solve with a matrix larger than 100x100 is not supported");
    if (rhs.cols != 1 || rhs.rows != m.rows)
      error(arg_expr(1), "solve(M, b): b must be a " + std::to_string(m.rows) + "-vector, got " + shape_name(rhs));
    const std::vector<NodeId> s = solve(m, rhs);
    Value r{m.rows, 1, s};
    r.vector1 = m.rows == 1;  // a vector even when n = 1
    return r;
  }
  if (f == "diff") {
    // diff(e, T): the derivative of e with respect to the time variable,
    // built on the Dag (core/derivative.hpp), componentwise.
    arity(2, 2);
    const Expr& t = arg_expr(1);
    const std::string time_name = problem_.vars.empty() ? "T" : problem_.vars[problem_.time_var].name;
    const std::string want = "diff(e, " + time_name + "): the second argument must be the time variable '" + time_name + "'";
    if (t.kind != ExprKind::Name) error(t, want);
    const std::string given(ast_.name_of(t));
    const Value tv = eval(ast_.kids[x.first + 1]);  // errors for unknown names and names used too early
    if (problem_.vars.empty() || given != time_name || !tv.scalar() || b_.node(tv.v[0]).op != Op::Var ||
        static_cast<std::size_t>(b_.node(tv.v[0]).k) != problem_.time_var)
      error(t, want + ", got '" + given + "'");
    const Value e = eval(ast_.kids[x.first]);
    if (!diff_) diff_ = std::make_unique<Differentiator>(b_, problem_.time_var, rates_);
    try {
      return map1(e, [&](NodeId n) { return (*diff_)(n); });
    } catch (const DerivativeError& err) {
      error_at(x.file, x.name_begin, err.what());
    }
  }
  if (f == "rotx" || f == "roty" || f == "rotz") {
    arity(1, 1);
    const NodeId a = eval_scalar(ast_.kids[x.first], "the angle");
    const NodeId c = b_.unary(Op::Cos, a), s = b_.unary(Op::Sin, a), ms = b_.unary(Op::Neg, s);
    const NodeId o = cst(0.0), l = cst(1.0);
    if (f == "rotx") return Value{3, 3, {l, o, o, o, c, ms, o, s, c}};
    if (f == "roty") return Value{3, 3, {c, o, s, o, l, o, ms, o, c}};
    return Value{3, 3, {c, ms, o, s, c, o, o, o, l}};
  }
  if (f == "euler") {
    arity(3, 3);
    const NodeId psi = eval_scalar(ast_.kids[x.first], "an Euler angle");
    const NodeId th = eval_scalar(ast_.kids[x.first + 1], "an Euler angle");
    const NodeId phi = eval_scalar(ast_.kids[x.first + 2], "an Euler angle");
    const NodeId cps = b_.unary(Op::Cos, psi), sps = b_.unary(Op::Sin, psi);
    const NodeId cth = b_.unary(Op::Cos, th), sth = b_.unary(Op::Sin, th);
    const NodeId cph = b_.unary(Op::Cos, phi), sph = b_.unary(Op::Sin, phi);
    // The seed paper's z-x-z rotation matrix (section 3.1).
    const NodeId r11 = sub(mul(cps, cph), mul(mul(sps, cth), sph));
    const NodeId r12 = sub(b_.unary(Op::Neg, mul(cps, sph)), mul(mul(sps, cth), cph));
    const NodeId r13 = mul(sps, sth);
    const NodeId r21 = add(mul(sps, cph), mul(mul(cps, cth), sph));
    const NodeId r22 = add(b_.unary(Op::Neg, mul(sps, sph)), mul(mul(cps, cth), cph));
    const NodeId r23 = b_.unary(Op::Neg, mul(cps, sth));
    const NodeId r31 = mul(sth, sph), r32 = mul(sth, cph), r33 = cth;
    return Value{3, 3, {r11, r12, r13, r21, r22, r23, r31, r32, r33}};
  }
  if (names_.count(f)) error_at(x.file, x.name_begin, "'" + f + "' is not a function");
  error_at(x.file, x.name_begin, "unknown function '" + f + "'");
}

void Compiler::define(const Stmt& s, Value v, std::string unit) {
  const std::string n = stmt_name(s);
  if (is_function(n)) error_at(s.file, s.name_begin, "'" + n + "' is a function name and cannot be defined");
  if (auto it = names_.find(n); it != names_.end()) {
    if (it->second.builtin) {
      if (n == "T")
        error_at(s.file, s.name_begin,
                 "'T' is the time parameter (write 'time NAME in [a, b];' to give time another name)");
      error_at(s.file, s.name_begin, "'" + n + "' is predefined");
    }
    error_at(s.file, s.name_begin,
             "'" + n + "' is already defined (" + where_text(it->second.file, it->second.offset, s.file) + ")");
  }
  Symbol sym;
  sym.value = std::move(v);
  sym.file = s.file;
  sym.offset = s.name_begin;
  sym.unit = std::move(unit);
  names_.emplace(n, std::move(sym));
}

std::string Compiler::exact_spelling(std::uint32_t expr_id) const {
  const Expr& x = ast_.exprs[expr_id];
  switch (x.kind) {
    case ExprKind::Number: {
      std::string t(ast_.text(x.file, x.begin, x.end));
      return decimal::valid(t) ? t : std::string();
    }
    case ExprKind::Name: {
      const auto it = names_.find(std::string(ast_.name_of(x)));
      return it == names_.end() ? std::string() : it->second.exact;
    }
    case ExprKind::Neg: {
      const std::string t = exact_spelling(ast_.kids[x.first]);
      if (t.empty()) return t;
      return decimal::sub("0", t).value_or(std::string());
    }
    default: return {};
  }
}

std::string Compiler::exact_text(std::uint32_t expr_id, NodeId n) const {
  const Node& node = b_.node(n);
  if (node.op != Op::Const || node.value.is_empty()) return {};
  std::string t = exact_spelling(expr_id);
  if (t.empty() && node.value.is_degenerate()) t = decimal::of_double(node.value.lo()).value_or(std::string());
  return t;
}

DomainBounds Compiler::domain_bounds(const Stmt& s) {
  NodeId lo, hi;
  const NodeId e0 = eval_scalar(s.exprs[0], s.dform == DomainForm::Range ? "a bound" : "a value");
  const NodeId e1 = eval_scalar(s.exprs[1], s.dform == DomainForm::Range ? "a bound" : "a tolerance");
  for (int k = 0; k < 2; ++k) {
    const NodeId n = k == 0 ? e0 : e1;
    const Expr& x = ast_.exprs[s.exprs[k]];
    if (b_.depends_on_variables(n))
      error(x, "a domain bound must be a constant expression (it depends on a variable)");
    if (!is_const(n))
      error(x, "this bound may be undefined: an operation in it is applied to a value that may lie outside its "
               "domain (e.g. sqrt or log of a number that may be negative, a division by a number that may be 0)");
    const Interval v = b_.node(n).value;
    if (v.is_empty()) error(x, "this bound is undefined (its enclosure is empty)");
    if (!v.is_bounded()) error(x, "this bound is not finite");
  }
  const std::string x0 = exact_text(s.exprs[0], e0), x1 = exact_text(s.exprs[1], e1);
  DomainBounds d;
  if (s.dform == DomainForm::Range) {
    lo = e0;
    hi = e1;
    d.lo_exact = x0;
    d.hi_exact = x1;
  } else {
    if (b_.node(e1).value.hi() < 0.0) error(ast_.exprs[s.exprs[1]], "the tolerance must not be negative");
    lo = b_.binary(Op::Sub, e0, e1);
    hi = b_.binary(Op::Add, e0, e1);
    if (!x0.empty() && !x1.empty()) {
      d.lo_exact = decimal::sub(x0, x1).value_or(std::string());
      d.hi_exact = decimal::add(x0, x1).value_or(std::string());
    }
  }
  const Interval L = b_.node(lo).value, U = b_.node(hi).value;
  if (!L.is_bounded() || !U.is_bounded()) error_at(s.file, s.name_begin, "the domain is not finite");
  if (L.lo() > U.hi())
    error(ast_.exprs[s.exprs[0]], "empty range: the lower bound is greater than the upper bound");
  d.lo = L;
  d.hi = U;
  return d;
}

// Comments removed, whitespace collapsed.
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

std::string Compiler::name_unit(std::uint32_t expr_id) const {
  const Expr& x = ast_.exprs[expr_id];
  if (x.kind != ExprKind::Name) return {};
  const auto it = names_.find(std::string(ast_.name_of(x)));
  return it == names_.end() ? std::string() : it->second.unit;
}

std::string Compiler::magnitude_unit(std::uint32_t expr_id) const {
  const Expr& x = ast_.exprs[expr_id];
  if (x.kind == ExprKind::Name) return name_unit(expr_id);
  if (x.kind != ExprKind::Call) return {};
  // Functions whose value has the unit of their arguments.
  const std::string_view f = ast_.name_of(x);
  if (f != "abs" && f != "max" && f != "min" && f != "norm") return {};
  std::string unit;
  for (std::uint32_t k = 0; k < x.count; ++k) {
    const std::string u = magnitude_unit(ast_.kids[x.first + k]);
    if (u.empty() || (!unit.empty() && u != unit)) return {};
    unit = u;
  }
  return unit;
}

std::string Compiler::bounds_unit(const Stmt& s, const std::vector<std::size_t>& operands) const {
  std::string unit;
  for (std::size_t k : operands) {
    const std::string u = name_unit(s.exprs[k]);
    if (u.empty()) continue;
    if (!unit.empty() && u != unit) return {};
    unit = u;
  }
  return unit;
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

void Compiler::add_constraint(const Stmt& s) {
  const SourceLoc loc = locate(ast_.files[s.file], s.begin);
  std::string name;
  if (s.has_name) {
    name = stmt_name(s);
  } else {
    name = "c" + std::to_string(loc.line);
    if (constraint_names_.count(name)) name += "_" + std::to_string(loc.column);
  }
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
  const int rows = shape->rows, cols = shape->cols;
  const std::string text = normalized_text(s);
  const std::string own_unit = unit_of(s);
  auto comp = [&](const Value& v, std::size_t i) { return v.scalar() ? v.v[0] : v.v[i]; };
  const Expr& first_expr = ast_.exprs[s.exprs[0]];

  for (std::size_t i = 0; i < static_cast<std::size_t>(rows) * cols; ++i) {
    Constraint c;
    c.name = name;
    std::string component;  // "[2]" / "[1,2]" for a component, else ""
    if (!(rows == 1 && cols == 1)) {
      const int r = static_cast<int>(i) / cols + 1, col = static_cast<int>(i) % cols + 1;
      // (appended piecewise: GCC 12 warns falsely on "[" + std::to_string(r))
      component.push_back('[');
      component.append(std::to_string(r));
      if (cols != 1) {
        component.push_back(',');
        component.append(std::to_string(col));
      }
      component.push_back(']');
      c.name += component;
    }
    // The constrained expression: one operand (its index), or a - b (-1).
    int operand = -1;
    auto difference_text = [&](std::size_t ka, std::size_t kb) {
      const Expr& xb = ast_.exprs[s.exprs[kb]];
      std::string tb = operand_text(s.exprs[kb], vals[kb], component);
      if (xb.kind == ExprKind::Sum || xb.kind == ExprKind::Neg) tb = "(" + tb + ")";
      return operand_text(s.exprs[ka], vals[ka], component) + " - " + tb;
    };
    if (auto it = constraint_names_.find(c.name); it != constraint_names_.end())
      error_at(s.file, s.has_name ? s.name_begin : s.begin,
               "constraint name '" + c.name + "' is already used (" +
                   where_text(it->second.first, it->second.second, s.file) + ")");
    constraint_names_.emplace(c.name, std::pair{s.file, s.has_name ? s.name_begin : s.begin});
    c.text = text;
    c.where = loc;
    if (s.rform == RelForm::NotEqual) {
      c.kind = Constraint::Kind::NotZero;
      const NodeId a = comp(vals[0], i), z = comp(vals[1], i);
      c.expr = simplify_.is_value(z, 0.0) ? a : sub(a, z);
      if (simplify_.is_value(z, 0.0)) operand = 0;
      else c.expr_text = difference_text(0, 1);
    } else if (s.rform == RelForm::In) {
      operand = 0;
      c.expr = comp(vals[0], i);
      c.lo = comp(vals[1], i);
      c.hi = comp(vals[2], i);
    } else if (s.relops.size() == 2) {
      const bool up0 = s.relops[0] == RelOp::Le || s.relops[0] == RelOp::Lt;
      const bool up1 = s.relops[1] == RelOp::Le || s.relops[1] == RelOp::Lt;
      if (up0 != up1)
        error_at(s.file, s.relop_pos[1],
                 "a two-sided constraint goes one way: 'lo <= e <= hi' or 'hi >= e >= lo'");
      const bool strict0 = s.relops[0] == RelOp::Lt || s.relops[0] == RelOp::Gt;
      const bool strict1 = s.relops[1] == RelOp::Lt || s.relops[1] == RelOp::Gt;
      operand = 1;
      c.expr = comp(vals[1], i);
      if (up0) {
        c.lo = comp(vals[0], i);
        c.hi = comp(vals[2], i);
        c.lo_strict = strict0;
        c.hi_strict = strict1;
      } else {
        c.hi = comp(vals[0], i);
        c.lo = comp(vals[2], i);
        c.hi_strict = strict0;
        c.lo_strict = strict1;
      }
    } else {
      const RelOp op = s.relops[0];
      const bool le = op == RelOp::Le || op == RelOp::Lt;
      const bool strict = op == RelOp::Lt || op == RelOp::Gt;
      const NodeId a = comp(vals[0], i), bb = comp(vals[1], i);
      const bool da = !is_const(a), db = !is_const(bb);
      if (da && !db) {  // a op const
        operand = 0;
        c.expr = a;
        (le ? c.hi : c.lo) = bb;
        (le ? c.hi_strict : c.lo_strict) = strict;
      } else if (db && !da) {  // const op b
        operand = 1;
        c.expr = bb;
        (le ? c.lo : c.hi) = a;
        (le ? c.lo_strict : c.hi_strict) = strict;
      } else {
        c.expr = sub(a, bb);
        c.expr_text = difference_text(0, 1);
        (le ? c.hi : c.lo) = cst(0.0);
        (le ? c.hi_strict : c.lo_strict) = strict;
      }
    }
    if (operand >= 0) {
      const auto k = static_cast<std::size_t>(operand);
      c.expr_text = operand_text(s.exprs[k], vals[k], component);
    }
    c.unit = own_unit;
    if (c.unit.empty() && operand >= 0) c.unit = name_unit(s.exprs[static_cast<std::size_t>(operand)]);
    if (c.unit.empty() && operand >= 0) {  // else that of its bounds
      std::vector<std::size_t> bounds;
      for (std::size_t k = 0; k < s.exprs.size(); ++k)
        if (static_cast<int>(k) != operand) bounds.push_back(k);
      c.unit = bounds_unit(s, bounds);
    }
    if (c.lo != kNoNode && c.hi != kNoNode && is_const(c.lo) && is_const(c.hi) &&
        b_.node(c.lo).value.lo() > b_.node(c.hi).value.hi())
      error(first_expr, "empty range: the lower bound is greater than the upper bound");
    problem_.constraints.push_back(std::move(c));
  }
}

Problem Compiler::run() {
  // Box indices were fixed by count_vars(); fill the variables by index.
  problem_.vars.resize(rates_.size());
  problem_.time_var = 0;
  define_builtins();
  if (!has_time_line_) {
    Variable& t = problem_.vars[0];
    t.name = "T";
    t.kind = VarKind::Time;
    t.outer = t.inner = Interval(0.0, 1.0);
    t.lo_bound = Interval(0.0);
    t.hi_bound = Interval(1.0);
    t.lo_exact = "0";
    t.hi_exact = "1";
    t.where = SourceLoc{1, 1};
    Symbol ts;
    ts.value = Value::of(b_.variable(0));
    ts.builtin = true;
    names_.emplace("T", ts);
  }
  const Stmt* objective = nullptr;
  for (std::size_t i = 0; i < stmts_.size(); ++i) {
    const Stmt& s = stmts_[i];
    try {
    switch (s.kind) {
      case StmtKind::Constant: {
        Value v = eval(s.exprs[0]);
        const Expr& x = ast_.exprs[s.exprs[0]];
        for (std::size_t k = 0; k < v.v.size(); ++k) {
          const NodeId n = v.v[k];
          if (b_.depends_on_variables(n))
            error(x, "a constant must not depend on time, uncertain or free names (define it in 'let')");
          // A constant expression that may be undefined (an operation on an
          // enclosure that straddles its domain's boundary) stays unfolded:
          // evaluation then flags it and nothing is proven from it.
          if (!is_const(n)) continue;
          const std::string which =
              v.scalar() ? std::string() : " (component " + std::to_string(k + 1) + ")";
          const Interval& iv = b_.node(n).value;
          if (iv.is_empty())
            error(x, "constant '" + stmt_name(s) + "' is undefined" + which +
                         ": an operation in it is applied outside its domain (e.g. sqrt or log of a negative "
                         "number, a division by 0)");
          if (!iv.is_bounded())
            error(x, "constant '" + stmt_name(s) + "' has no finite value" + which + " (its enclosure is unbounded)");
        }
        const std::string exact = v.scalar() ? exact_text(s.exprs[0], v.v[0]) : std::string();
        define(s, std::move(v), unit_of(s));
        Symbol& sym = names_[stmt_name(s)];
        sym.exact = exact;
        sym.constant = true;
        break;
      }
      case StmtKind::Let: define(s, eval(s.exprs[0]), unit_of(s)); break;
      case StmtKind::Time:
      case StmtKind::Uncertain:
      case StmtKind::Free: {
        const DomainBounds d = domain_bounds(s);
        const Interval L = d.lo, U = d.hi;
        if (s.kind == StmtKind::Time && !(U.lo() > L.hi()))
          error(ast_.exprs[s.exprs[0]], "the time domain must have positive width (lower < upper)");
        const std::size_t k = var_index_[i];
        Variable& v = problem_.vars[k];
        v.name = stmt_name(s);
        v.kind = s.kind == StmtKind::Time ? VarKind::Time
                                          : (s.kind == StmtKind::Free ? VarKind::Free : VarKind::Uncertain);
        v.outer = Interval(L.lo(), U.hi());
        v.inner = Interval(L.hi(), U.lo());  // empty when the bounds are not exact doubles and touch
        v.lo_bound = L;
        v.hi_bound = U;
        v.lo_exact = d.lo_exact;
        v.hi_exact = d.hi_exact;
        v.where = locate(ast_.files[s.file], s.name_begin);
        v.unit = s.has_unit ? unit_of(s) : bounds_unit(s, {0, 1});
        define(s, Value::of(b_.variable(k)), v.unit);
        break;
      }
      case StmtKind::Constraint: add_constraint(s); break;
      case StmtKind::Objective: {
        if (objective)
          error_at(s.file, s.begin,
                   "the objective is already defined (" + where_text(objective->file, objective->begin, s.file) + ")");
        objective = &s;
        const NodeId e = eval_scalar(s.exprs[0], "the objective");
        Objective o;
        o.expr = e;
        // "minimize EXPR" -> EXPR
        Stmt body = s;
        body.body_begin = skip_blanks(ast_.files[s.file].text, s.begin + 8);
        o.text = normalized_text(body);
        o.where = locate(ast_.files[s.file], s.begin);
        o.unit = magnitude_unit(s.exprs[0]);
        problem_.objective = o;
        break;
      }
      case StmtKind::Include: break;  // resolved before compilation
    }
    } catch (const NodeLimitError&) {  // a node made outside any expression (a constraint's a - b, ...)
      error_at(s.file, s.begin, node_limit_message(b_.max_nodes()));
    }
  }
  if (problem_.constraints.empty()) {
    if (stmts_.empty()) error_at(0, 0, "empty file: no constraints");
    error_at(0, 0, "no constraints (a spec needs a 'constraints' section)");
  }
  problem_.file = ast_.files[0].name;
  fill_rate_variables();
  make_constant_scope();
  problem_.dag = b_.finish();
  return std::move(problem_);
}

void Compiler::define_builtins() {
  Symbol pi_sym;
  pi_sym.value = Value::of(b_.constant(ivm::pi()));
  pi_sym.builtin = true;
  names_.emplace("pi", pi_sym);
  Symbol deg_sym;
  deg_sym.predefined = deg_enclosure();
  deg_sym.builtin = true;
  names_.emplace("deg", deg_sym);
}

void Compiler::make_constant_scope() {
  auto scope = std::make_shared<ConstantScope>();
  for (const auto& [name, sym] : names_) {
    if (name == "pi" || name == "deg") continue;  // predefined in every scope
    ScopeEntry e;
    if (!sym.constant) {
      e.unusable = name == "T" || (!problem_.vars.empty() && problem_.vars[problem_.time_var].name == name)
                       ? "'" + name + "' is the time parameter, not a constant"
                       : "'" + name + "' is not a constant (only the spec's constants, numbers, pi and deg can be used here)";
    } else {
      e.rows = sym.value.rows;
      e.cols = sym.value.cols;
      e.vector1 = sym.value.vector1;
      for (const NodeId n : sym.value.v) {
        if (!is_const(n)) {
          e.values.clear();
          e.unusable = "constant '" + name + "' may be undefined (an operation in it is applied to a value that may "
                       "lie outside its domain)";
          break;
        }
        e.values.push_back(b_.node(n).value);
      }
    }
    scope->names.emplace(name, std::move(e));
  }
  scope_out_ = std::move(scope);
}

Interval Compiler::enclose_constant(std::uint32_t expr_id) {
  define_builtins();
  const Expr& x = ast_.exprs[expr_id];
  const NodeId n = eval_scalar(expr_id, "the value");
  if (!is_const(n))
    error(x, "the value may be undefined: an operation in it is applied to a value that may lie outside its "
             "domain (e.g. sqrt or log of a number that may be negative, a division by a number that may be 0)");
  const Interval v = b_.node(n).value;
  if (v.is_empty())
    error(x, "the value is undefined: an operation in it is applied outside its domain (e.g. sqrt or log of a "
             "negative number, a division by 0)");
  if (!v.is_bounded()) error(x, "the value is not finite");
  return v;
}

// ---- files and includes ------------------------------------------------------
// `parent` / `parent_offset`: the file and offset of the include that brings
// the file in (-1 for the top-level file).
std::uint32_t add_file(Ast& ast, std::string name, std::string path, std::string text, int parent = -1,
                       std::uint32_t parent_offset = 0) {
  SourceFile f;
  f.name = std::move(name);
  f.path = std::move(path);
  f.text = std::move(text);
  f.parent = parent;
  f.parent_offset = parent_offset;
  index_lines(f);
  ast.files.push_back(std::move(f));
  const auto id = static_cast<std::uint32_t>(ast.files.size() - 1);
  prescan(ast, id);
  return id;
}

std::string canonical_key(const std::string& path) {
  std::error_code ec;
  const auto c = std::filesystem::weakly_canonical(std::filesystem::path(path), ec);
  return ec ? path : c.string();
}

void expand(Ast& ast, std::uint32_t file, int depth, std::vector<std::string>& chain, std::vector<Stmt>& out) {
  std::vector<Stmt> stmts = parse_file(ast, file);
  for (Stmt& s : stmts) {
    if (s.kind != StmtKind::Include) {
      out.push_back(std::move(s));
      continue;
    }
    const std::string rel(ast.text(s.file, s.name_begin, s.name_end));
    const std::uint32_t at = s.name_begin - 1;  // the opening quote
    if (rel.empty()) fail(ast, s.file, at, "empty file name in include");
    if (depth + 1 > kMaxIncludeDepth)
      fail(ast, s.file, at, "includes nested deeper than " + std::to_string(kMaxIncludeDepth));
    namespace fs = std::filesystem;
    fs::path p(rel);
    if (p.is_relative()) p = fs::path(ast.files[file].path).parent_path() / p;
    const std::string path = p.lexically_normal().string();
    const std::string key = canonical_key(path);
    for (const std::string& c : chain)
      if (c == key) fail(ast, s.file, at, "include cycle: '" + rel + "' is already being included");
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      if (fs::exists(p, ec)) fail(ast, s.file, at, "cannot include '" + rel + "': not a regular file");
      fail(ast, s.file, at, "cannot open included file '" + rel + "' (" + path + ")");
    }
    if (fs::file_size(p, ec) > 0x3fffffffu) fail(ast, s.file, at, "cannot include '" + rel + "': file too large");
    std::ifstream in(p, std::ios::binary);
    if (!in) fail(ast, s.file, at, "cannot open included file '" + rel + "' (" + path + ")");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::uint32_t id = add_file(ast, path, path, ss.str(), static_cast<int>(s.file), s.begin);
    chain.push_back(key);
    expand(ast, id, depth + 1, chain, out);
    chain.pop_back();
  }
}

// A constant expression in the context of a compiled spec. Throws
// std::invalid_argument with the parser's message (and its column when not 1).
Interval enclose_constant_expression(const ConstantScope& scope, const std::string& text) {
  try {
    Ast ast;
    const std::uint32_t file = add_file(ast, "the value", "", text);
    const std::uint32_t expr = parse_expression(ast, file);
    Compiler c(ast, scope);
    return c.enclose_constant(expr);
  } catch (const SpecError& e) {
    std::string what = e.what();
    if (e.where().column > 1) what += " (at column " + std::to_string(e.where().column) + ")";
    throw std::invalid_argument(what);
  }
}

}  // namespace
}  // namespace spec

Problem compile_spec(std::string_view text, const std::string& file_name) {
  spec::Ast ast;
  ast.files.reserve(4);
  const std::uint32_t root = spec::add_file(ast, file_name, file_name, std::string(text));
  std::vector<std::string> chain{spec::canonical_key(file_name)};
  std::vector<spec::Stmt> stmts;
  spec::expand(ast, root, 0, chain, stmts);
  spec::Compiler c(ast, std::move(stmts));
  Problem p = c.run();
  for (const spec::SourceFile& f : ast.files) p.sources.push_back(f.path);
  p.enclose_constant = [scope = c.constant_scope()](const std::string& text) {
    return spec::enclose_constant_expression(*scope, text);
  };
  return p;
}

Problem compile_spec_file(const std::string& path) {
  return compile_spec(read_input_file(path), path);
}

}  // namespace ivm
