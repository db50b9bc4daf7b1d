// The checker and compiler of the spec language: statements (parser/ast.hpp)
// -> Problem. One pass over the statements in source order; every vector and
// matrix is expanded into scalar Dag nodes here, so that the Dag only ever
// holds scalars (plus Det / Solve nodes).
//
// Recursion is bounded: the expression tree depth is bounded by the bracket
// nesting (limited by the pre-scan) because chains are n-ary and sign runs
// are collapsed by the grammar; chains are folded with loops.
//
// Private to parser/. The Compiler is implemented in
//   compiler.cpp     the pass over the statements: definitions, declarations,
//                    the objective; the entry points of parser/spec.hpp;
//   constants.cpp    constant expressions: the `constants` section, exact
//                    spellings, domain bounds, the scope of --fix NAME=EXPR;
//   expressions.cpp  expressions to Dag nodes: numbers, names, operators,
//                    lists, indexing, matrix products, det and solve;
//   functions.cpp    calls of the language's functions;
//   constraints.cpp  constraints: names, components, forms, texts;
//   units.cpp        the units that reports show;
//   includes.cpp     files and includes.
#pragma once

#include "core/derivative.hpp"
#include "core/simplify.hpp"
#include "parser/ast.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace ivm::spec {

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

// "a scalar", "a 3-vector", "a 2x3 matrix": for messages.
std::string shape_name(const Value& x);

// Is `n` a function of the language (an operator of the Dag called by name,
// or one of the matrix functions)?
bool is_function(std::string_view n);

// Limits that keep hostile input from exhausting memory or time.
inline constexpr double kMaxComponents = 1e5;      // entries of one vector / matrix
inline constexpr double kMaxWork = 1e6;            // multiply-adds of one matrix product
inline constexpr std::size_t kMaxNodes = 30000000;  // requested Dag nodes (time)
inline constexpr int kMaxLinalg = 100;             // det / solve size

// The message for a spec whose Dag reached the builder's node limit.
std::string node_limit_message(std::size_t limit);

// Comments removed, whitespace collapsed.
std::string collapse_blanks(std::string_view t);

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

// The bounds of a domain: enclosures and exact spellings ("" when unknown).
struct DomainBounds {
  Interval lo, hi;
  std::string lo_exact, hi_exact;
};

class Compiler {
 public:
  Compiler(Ast& ast, std::vector<Stmt> stmts);
  // For a lone constant expression in the context of a compiled spec.
  Compiler(Ast& ast, const ConstantScope& scope);

  Problem run();
  // The enclosure of the constant scalar expression `expr_id` (scope mode):
  // finite and certainly defined, else a SpecError.
  Interval enclose_constant(std::uint32_t expr_id);
  // After run(): the spec's names as a constant expression may use them.
  std::shared_ptr<const ConstantScope> constant_scope() const { return scope_out_; }

 private:
  // ---- the pass over the statements (compiler.cpp) ----
  std::size_t count_vars();
  void fill_rate_variables();
  void define_default_time();
  void compile_statement(const Stmt& s, std::size_t index);
  void declare_variable(const Stmt& s, std::size_t index);
  void set_objective(const Stmt& s);
  void define(const Stmt& s, Value v, std::string unit);
  std::string stmt_name(const Stmt& s) const { return std::string(ast_.text(s.file, s.name_begin, s.name_end)); }

  [[noreturn]] void error(const Expr& x, const std::string& what) const { fail(ast_, x.file, x.begin, what); }
  [[noreturn]] void error_at(std::uint32_t file, std::uint32_t off, const std::string& what) const {
    fail(ast_, file, off, what);
  }
  // "line N" of a definition, or "FILE:N" when it is in another file than
  // the one of the message.
  std::string where_text(std::uint32_t file, std::uint32_t off, std::uint32_t from_file) const;

  // ---- constant expressions (constants.cpp) ----
  void define_constant(const Stmt& s);
  void define_builtins();
  void make_constant_scope();
  DomainBounds domain_bounds(const Stmt& s);
  // The exact decimal spelling of the constant scalar expression `expr_id`
  // compiled to node `n`, when known: a literal, a negated one, a constant
  // defined by one, or a Const node that is a single double; else "".
  std::string exact_text(std::uint32_t expr_id, NodeId n) const;
  std::string exact_spelling(std::uint32_t expr_id) const;

  // ---- expressions (expressions.cpp) ----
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
  Value eval_number(const Expr& x);
  Value eval_name(const Expr& x);
  [[noreturn]] void unknown_name(const Expr& x, const std::string& n) const;
  Value eval_sum(const Expr& x);
  Value eval_product(const Expr& x);
  Value eval_power(const Expr& x);
  Value eval_index(const Expr& x);
  Value eval_list(const Expr& x);
  NodeId eval_scalar(std::uint32_t id, const char* what);
  Value map1(const Value& a, const std::function<NodeId(NodeId)>& f);
  // Elementwise binary with scalar broadcasting.
  Value map2(const Expr& at, const Value& a, const Value& c, const std::string& op,
             const std::function<NodeId(NodeId, NodeId)>& f);
  Value matmul(const Expr& at, const Value& a, const Value& c);
  NodeId det(const Value& m);
  std::vector<NodeId> solve(const Value& m, const Value& rhs);

  // ---- function calls (functions.cpp) ----
  Value eval_call(const Expr& x);
  // The k-th argument of call x: its id in the arena, its expression.
  std::uint32_t arg_id(const Expr& x, std::uint32_t k) const { return ast_.kids[x.first + k]; }
  const Expr& arg(const Expr& x, std::uint32_t k) const { return ast_.exprs[arg_id(x, k)]; }
  // A SpecError unless call x has lo..hi arguments (hi > 1000: no upper limit).
  void check_arity(const Expr& x, std::uint32_t lo, std::uint32_t hi) const;
  // The operators of the Dag called by name (core/operators.hpp).
  Value call_componentwise(const Expr& x, Op op);  // unary: f(v) on each component
  Value call_elementwise(const Expr& x, Op op);    // binary: f(u, v), scalars broadcast
  Value call_fold(const Expr& x, Op op);           // max(v) over v; max(u, v, ...) elementwise
  Value call_transpose(const Expr& x);
  Value call_dot(const Expr& x);
  Value call_cross(const Expr& x);
  Value call_norm(const Expr& x);
  Value call_det(const Expr& x);
  Value call_solve(const Expr& x);
  Value call_diff(const Expr& x);
  Value call_rotation(const Expr& x, char axis);
  Value call_euler(const Expr& x);

  // ---- constraints (constraints.cpp) ----
  void add_constraint(const Stmt& s);
  std::string constraint_name(const Stmt& s, SourceLoc loc) const;
  void claim_constraint_name(const Stmt& s, const std::string& name);
  // The operands of a constraint, every one a scalar or of the one shape
  // (rows x cols) it returns.
  std::vector<Value> constraint_operands(const Stmt& s, int& rows, int& cols);
  // Component i of the relation of constraint s into c: its expression and
  // bounds. Returns the operand that is c's expression, or -1 for a - b.
  int relate(const Stmt& s, const std::vector<Value>& vals, std::size_t i, const std::string& component,
             Constraint& c);
  int relate_two_sided(const Stmt& s, const std::vector<Value>& vals, std::size_t i, Constraint& c) const;
  int relate_one_sided(const Stmt& s, const std::vector<Value>& vals, std::size_t i, const std::string& component,
                       Constraint& c);
  // "a - b" as written (b bracketed when it is a sum or a negation).
  std::string difference_text(const Stmt& s, const std::vector<Value>& vals, const std::string& component) const;
  std::string normalized_text(const Stmt& s) const;
  // Text of an operand as written, with the component index of a vector or
  // matrix operand of a constraint on components.
  std::string operand_text(std::uint32_t expr_id, const Value& v, const std::string& component) const;

  // ---- units (units.cpp) ----
  std::string unit_of(const Stmt& s) const;
  // Unit of an operand that is a single name with a unit, else "".
  std::string name_unit(std::uint32_t expr_id) const;
  // The unit of a name, or of abs / max / min / norm of operands that all
  // have it ("" otherwise): the objective's unit, for plots.
  std::string magnitude_unit(std::uint32_t expr_id) const;
  // The one unit of those operands that are single names with a unit ("" when
  // none has one or they disagree): a bound has the unit of what it bounds.
  std::string bounds_unit(const Stmt& s, const std::vector<std::size_t>& operands) const;
  // A constraint's unit: its own, else that of its one operand, else that of
  // its bounds.
  std::string constraint_unit(const Stmt& s, int operand, const std::string& own_unit) const;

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
  const Stmt* objective_stmt_ = nullptr;      // the objective statement, once seen
  const ConstantScope* scope_ = nullptr;      // scope mode: the spec's names
  std::shared_ptr<ConstantScope> scope_out_;  // made by run()
  DagBuilder b_;  // its initializer (count_vars) fills the members above
  Simplifier simplify_{b_, Simplifier::Signs::AsWritten};  // the spec's negations kept
  // diff(e, T): the derivatives built so far, shared by every diff of the spec.
  std::unique_ptr<Differentiator> diff_;
};

// ---- files and includes (includes.cpp) ----
// Adds a file to the Ast (lines indexed, pre-scanned); `parent` /
// `parent_offset`: the file and offset of the include that brings it in (-1
// for the top-level file).
std::uint32_t add_file(Ast& ast, std::string name, std::string path, std::string text, int parent = -1,
                       std::uint32_t parent_offset = 0);
// The key that identifies a file in the chain of includes (its canonical path
// when it has one).
std::string canonical_key(const std::string& path);
// The statements of `file` with its includes spliced in, appended to `out`;
// `chain`: the keys of the files being included, for cycles.
void expand(Ast& ast, std::uint32_t file, int depth, std::vector<std::string>& chain, std::vector<Stmt>& out);

// A constant expression in the context of a compiled spec (constants.cpp).
// Throws std::invalid_argument with the parser's message (and its column when
// not 1).
Interval enclose_constant_expression(const ConstantScope& scope, const std::string& text);

}  // namespace ivm::spec
