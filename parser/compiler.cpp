// The pass over the statements of a spec (parser/compiler.hpp): variables
// are numbered first (count_vars), then every statement is compiled in
// source order; and the entry points of parser/spec.hpp.
#include "parser/compiler.hpp"

#include "parser/spec.hpp"

#include <algorithm>
#include <string>
#include <tuple>
#include <utility>

namespace ivm {
namespace spec {
namespace {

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

}  // namespace

Compiler::Compiler(Ast& ast, std::vector<Stmt> stmts) : ast_(ast), stmts_(std::move(stmts)), b_(count_vars()) {
  b_.set_max_nodes(dag_node_limit(b_.num_vars()));
}

Compiler::Compiler(Ast& ast, const ConstantScope& scope) : ast_(ast), scope_(&scope), b_(count_vars()) {
  b_.set_max_nodes(dag_node_limit(b_.num_vars()));
}

std::string node_limit_message(std::size_t limit) {
  return "the spec is too large (more than " + std::to_string(limit) + " distinct expression nodes)";
}

std::string Compiler::where_text(std::uint32_t file, std::uint32_t off, std::uint32_t from_file) const {
  const SourceLoc l = locate(ast_.files[file], off);
  std::string s = "line " + std::to_string(l.line);
  if (file != from_file) s = ast_.files[file].name + ":" + std::to_string(l.line);
  return s;
}

// Run before the Dag builder exists (it is sized by the result): every
// definition's place (for "used before its definition"), the Box index of
// each declared variable, and the hidden derivative variables.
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

// Without a time line, the time parameter is T in [0, 1].
void Compiler::define_default_time() {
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

Problem Compiler::run() {
  // Box indices were fixed by count_vars(); fill the variables by index.
  problem_.vars.resize(rates_.size());
  problem_.time_var = 0;
  define_builtins();
  if (!has_time_line_) define_default_time();
  for (std::size_t i = 0; i < stmts_.size(); ++i) {
    const Stmt& s = stmts_[i];
    try {
      compile_statement(s, i);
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

void Compiler::compile_statement(const Stmt& s, std::size_t index) {
  switch (s.kind) {
    case StmtKind::Constant: define_constant(s); break;
    case StmtKind::Let: define(s, eval(s.exprs[0]), unit_of(s)); break;
    case StmtKind::Time:
    case StmtKind::Uncertain:
    case StmtKind::Free: declare_variable(s, index); break;
    case StmtKind::Constraint: add_constraint(s); break;
    case StmtKind::Objective: set_objective(s); break;
    case StmtKind::Include: break;  // resolved before compilation
  }
}

void Compiler::declare_variable(const Stmt& s, std::size_t index) {
  const DomainBounds d = domain_bounds(s);
  const Interval L = d.lo, U = d.hi;
  if (s.kind == StmtKind::Time && !(U.lo() > L.hi()))
    error(ast_.exprs[s.exprs[0]], "the time domain must have positive width (lower < upper)");
  const std::size_t k = var_index_[index];
  Variable& v = problem_.vars[k];
  v.name = stmt_name(s);
  v.kind = s.kind == StmtKind::Time ? VarKind::Time : (s.kind == StmtKind::Free ? VarKind::Free : VarKind::Uncertain);
  v.outer = Interval(L.lo(), U.hi());
  v.inner = Interval(L.hi(), U.lo());  // empty when the bounds are not exact doubles and touch
  v.lo_bound = L;
  v.hi_bound = U;
  v.lo_exact = d.lo_exact;
  v.hi_exact = d.hi_exact;
  v.where = locate(ast_.files[s.file], s.name_begin);
  v.unit = s.has_unit ? unit_of(s) : bounds_unit(s, {0, 1});
  define(s, Value::of(b_.variable(k)), v.unit);
}

void Compiler::set_objective(const Stmt& s) {
  if (objective_stmt_)
    error_at(s.file, s.begin,
             "the objective is already defined (" + where_text(objective_stmt_->file, objective_stmt_->begin, s.file) +
                 ")");
  objective_stmt_ = &s;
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
