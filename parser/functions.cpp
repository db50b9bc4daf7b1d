// Calls of the language's functions (parser/compiler.hpp): the operators of
// the Dag called by name, and the matrix functions, which expand into scalar
// nodes here (transpose, dot, cross, norm, rotations), into Det / Solve nodes
// (det, solve), or into derivatives built on the Dag (diff).
#include "parser/compiler.hpp"

#include <optional>
#include <string>

namespace ivm::spec {
namespace {

// The functions of the language that are no operator of the Dag (the
// operators' names come from the operator table, core/operators.hpp).
const char* const kMatrixFunctions[] = {"transpose", "dot", "cross", "norm", "det", "solve",
                                        "rotx", "roty", "rotz", "euler", "diff"};

}  // namespace

bool is_function(std::string_view n) {
  if (function_op(n)) return true;
  for (const char* f : kMatrixFunctions)
    if (n == f) return true;
  return false;
}

Value Compiler::eval_call(const Expr& x) {
  const std::string f(ast_.name_of(x));
  if (const std::optional<Op> op = function_op(f)) {
    if (op_spelling(*op) == Spelling::Fold) return call_fold(x, *op);
    if (op_arity(*op) == 1) return call_componentwise(x, *op);
    if (op_arity(*op) == 2) return call_elementwise(x, *op);
  }
  if (f == "transpose") return call_transpose(x);
  if (f == "dot") return call_dot(x);
  if (f == "cross") return call_cross(x);
  if (f == "norm") return call_norm(x);
  if (f == "det") return call_det(x);
  if (f == "solve") return call_solve(x);
  if (f == "diff") return call_diff(x);
  if (f == "rotx" || f == "roty" || f == "rotz") return call_rotation(x, f[3]);
  if (f == "euler") return call_euler(x);
  if (names_.count(f)) error_at(x.file, x.name_begin, "'" + f + "' is not a function");
  error_at(x.file, x.name_begin, "unknown function '" + f + "'");
}

void Compiler::check_arity(const Expr& x, std::uint32_t lo, std::uint32_t hi) const {
  if (x.count >= lo && x.count <= hi) return;
  std::string want = std::to_string(lo);
  if (hi != lo) want = hi > 1000 ? "at least " + want : want + " or " + std::to_string(hi);
  error_at(x.file, x.name_begin,
           std::string(ast_.name_of(x)) + " expects " + want + " argument" + (lo == 1 && hi == lo ? "" : "s") +
               ", got " + std::to_string(x.count));
}

Value Compiler::call_componentwise(const Expr& x, Op op) {
  check_arity(x, 1, 1);
  return map1(eval(arg_id(x, 0)), [&](NodeId a) { return b_.unary(op, a); });
}

Value Compiler::call_elementwise(const Expr& x, Op op) {
  check_arity(x, 2, 2);
  const Value a = eval(arg_id(x, 0)), c = eval(arg_id(x, 1));
  return map2(x, a, c, std::string(ast_.name_of(x)), [&](NodeId p, NodeId q) { return b_.binary(op, p, q); });
}

Value Compiler::call_fold(const Expr& x, Op op) {
  check_arity(x, 1, 0xffffffffu);
  const std::string f(ast_.name_of(x));
  Value acc = eval(arg_id(x, 0));
  if (x.count == 1) {
    NodeId r = acc.v[0];
    for (std::size_t i = 1; i < acc.v.size(); ++i) r = b_.binary(op, r, acc.v[i]);
    return Value::of(r);
  }
  for (std::uint32_t k = 1; k < x.count; ++k)
    acc = map2(arg(x, k), acc, eval(arg_id(x, k)), f, [&](NodeId p, NodeId q) { return b_.binary(op, p, q); });
  return acc;
}

Value Compiler::call_transpose(const Expr& x) {
  check_arity(x, 1, 1);
  const Value a = eval(arg_id(x, 0));
  Value r;
  r.rows = a.cols;
  r.cols = a.rows;
  r.v.resize(a.v.size());
  for (int i = 0; i < a.rows; ++i)
    for (int j = 0; j < a.cols; ++j) r.v[static_cast<std::size_t>(j) * r.cols + i] = a.at(i, j);
  return r;
}

Value Compiler::call_dot(const Expr& x) {
  check_arity(x, 2, 2);
  const Value a = eval(arg_id(x, 0)), c = eval(arg_id(x, 1));
  if (a.rows != c.rows || a.cols != c.cols)
    error(x, "dimension mismatch: dot of " + shape_name(a) + " and " + shape_name(c));
  NodeId s = mul(a.v[0], c.v[0]);
  for (std::size_t i = 1; i < a.v.size(); ++i) s = add(s, mul(a.v[i], c.v[i]));
  return Value::of(s);
}

Value Compiler::call_cross(const Expr& x) {
  check_arity(x, 2, 2);
  const Value a = eval(arg_id(x, 0)), c = eval(arg_id(x, 1));
  if (!(a.vector() && a.rows == 3)) error(arg(x, 0), "cross needs 3-vectors, got " + shape_name(a));
  if (!(c.vector() && c.rows == 3)) error(arg(x, 1), "cross needs 3-vectors, got " + shape_name(c));
  auto term = [&](int i, int j) { return sub(mul(a.v[i], c.v[j]), mul(a.v[j], c.v[i])); };
  return Value{3, 1, {term(1, 2), term(2, 0), term(0, 1)}};
}

// The Euclidean norm of a vector (or of a matrix's entries); |s| of a scalar.
Value Compiler::call_norm(const Expr& x) {
  check_arity(x, 1, 1);
  const Value a = eval(arg_id(x, 0));
  if (a.scalar()) return Value::of(b_.unary(Op::Abs, a.v[0]));
  NodeId s = b_.unary(Op::Sqr, a.v[0]);
  for (std::size_t i = 1; i < a.v.size(); ++i) s = add(s, b_.unary(Op::Sqr, a.v[i]));
  return Value::of(b_.unary(Op::Sqrt, s));
}

Value Compiler::call_det(const Expr& x) {
  check_arity(x, 1, 1);
  const Value a = eval(arg_id(x, 0));
  if (a.rows != a.cols) error(arg(x, 0), "det needs a square matrix, got " + shape_name(a));
  if (a.rows > kMaxLinalg) error(arg(x, 0), "det of a matrix larger than 100x100 is not supported");
  return Value::of(det(a));
}

Value Compiler::call_solve(const Expr& x) {
  check_arity(x, 2, 2);
  const Value m = eval(arg_id(x, 0)), rhs = eval(arg_id(x, 1));
  if (m.rows != m.cols) error(arg(x, 0), "solve needs a square matrix, got " + shape_name(m));
  if (m.rows > kMaxLinalg) error(arg(x, 0), "solve with a matrix larger than 100x100 is not supported");
  if (rhs.cols != 1 || rhs.rows != m.rows)
    error(arg(x, 1), "solve(M, b): b must be a " + std::to_string(m.rows) + "-vector, got " + shape_name(rhs));
  const std::vector<NodeId> s = solve(m, rhs);
  Value r{m.rows, 1, s};
  r.vector1 = m.rows == 1;  // a vector even when n = 1
  return r;
}

// diff(e, T): the derivative of e with respect to the time variable, built
// on the Dag (core/derivative.hpp), componentwise. One Differentiator for
// the whole spec, so that a sub-expression is differentiated once.
Value Compiler::call_diff(const Expr& x) {
  check_arity(x, 2, 2);
  const Expr& t = arg(x, 1);
  const std::string time_name = problem_.vars.empty() ? "T" : problem_.vars[problem_.time_var].name;
  const std::string want = "diff(e, " + time_name + "): the second argument must be the time variable '" + time_name + "'";
  if (t.kind != ExprKind::Name) error(t, want);
  const std::string given(ast_.name_of(t));
  const Value tv = eval(arg_id(x, 1));  // errors for unknown names and names used too early
  if (problem_.vars.empty() || given != time_name || !tv.scalar() || b_.node(tv.v[0]).op != Op::Var ||
      static_cast<std::size_t>(b_.node(tv.v[0]).k) != problem_.time_var)
    error(t, want + ", got '" + given + "'");
  const Value e = eval(arg_id(x, 0));
  if (!diff_) diff_ = std::make_unique<Differentiator>(b_, problem_.time_var, rates_);
  try {
    return map1(e, [&](NodeId n) { return (*diff_)(n); });
  } catch (const DerivativeError& err) {
    error_at(x.file, x.name_begin, err.what());
  }
}

// rotx(a), roty(a), rotz(a): the rotation matrices about one axis.
Value Compiler::call_rotation(const Expr& x, char axis) {
  check_arity(x, 1, 1);
  const NodeId a = eval_scalar(arg_id(x, 0), "the angle");
  const NodeId c = b_.unary(Op::Cos, a), s = b_.unary(Op::Sin, a), ms = b_.unary(Op::Neg, s);
  const NodeId o = cst(0.0), l = cst(1.0);
  if (axis == 'x') return Value{3, 3, {l, o, o, o, c, ms, o, s, c}};
  if (axis == 'y') return Value{3, 3, {c, o, s, o, l, o, ms, o, c}};
  return Value{3, 3, {c, ms, o, s, c, o, o, o, l}};
}

// euler(psi, theta, phi): the seed paper's z-x-z rotation matrix (section 3.1).
Value Compiler::call_euler(const Expr& x) {
  check_arity(x, 3, 3);
  const NodeId psi = eval_scalar(arg_id(x, 0), "an Euler angle");
  const NodeId th = eval_scalar(arg_id(x, 1), "an Euler angle");
  const NodeId phi = eval_scalar(arg_id(x, 2), "an Euler angle");
  const NodeId cps = b_.unary(Op::Cos, psi), sps = b_.unary(Op::Sin, psi);
  const NodeId cth = b_.unary(Op::Cos, th), sth = b_.unary(Op::Sin, th);
  const NodeId cph = b_.unary(Op::Cos, phi), sph = b_.unary(Op::Sin, phi);
  const NodeId r11 = sub(mul(cps, cph), mul(mul(sps, cth), sph));
  const NodeId r12 = sub(b_.unary(Op::Neg, mul(cps, sph)), mul(mul(sps, cth), cph));
  const NodeId r13 = mul(sps, sth);
  const NodeId r21 = add(mul(sps, cph), mul(mul(cps, cth), sph));
  const NodeId r22 = add(b_.unary(Op::Neg, mul(sps, sph)), mul(mul(cps, cth), cph));
  const NodeId r23 = b_.unary(Op::Neg, mul(cps, sth));
  const NodeId r31 = mul(sth, sph), r32 = mul(sth, cph), r33 = cth;
  return Value{3, 3, {r11, r12, r13, r21, r22, r23, r31, r32, r33}};
}

}  // namespace ivm::spec
