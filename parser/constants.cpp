// Constant expressions (parser/compiler.hpp): the `constants` section, the
// predefined constants, the exact decimal spellings that reports print, the
// bounds of declared domains, and the constant expressions of --fix
// NAME=EXPR, compiled in the scope of a compiled spec.
//
// A constant expression that may be undefined (an operation on an enclosure
// that straddles its domain's boundary) is left unfolded by the Dag builder:
// where a constant is needed as a number (a domain bound, --fix) that is an
// error; a constant of the spec may stay so, and evaluation then flags it, so
// that nothing is proven from it.
#include "parser/compiler.hpp"

#include "parser/spec.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace ivm::spec {
namespace {

// The predefined constant deg = pi/180, enclosed.
Interval deg_enclosure() {
  RoundingUpward up;
  return ivm::pi() / Interval(180.0);
}

}  // namespace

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

void Compiler::define_constant(const Stmt& s) {
  Value v = eval(s.exprs[0]);
  const Expr& x = ast_.exprs[s.exprs[0]];
  for (std::size_t k = 0; k < v.v.size(); ++k) {
    const NodeId n = v.v[k];
    if (b_.depends_on_variables(n))
      error(x, "a constant must not depend on time, uncertain or free names (define it in 'let')");
    if (!is_const(n)) continue;  // may be undefined: left to evaluation
    const std::string which = v.scalar() ? std::string() : " (component " + std::to_string(k + 1) + ")";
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

// `in [lo, hi]` or `= value +- tolerance`: both operands must be finite
// constants, certainly defined.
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

}  // namespace ivm::spec
