#include "core/simplify.hpp"

namespace ivm {

bool Simplifier::is_value(NodeId n, double v) const {
  const Node& x = b_.node(n);
  return x.op == Op::Const && x.value.lo() == v && x.value.hi() == v;
}

bool Simplifier::certainly_finite(NodeId n) const {
  const Node& x = b_.node(n);
  return x.op == Op::Var || (x.op == Op::Const && x.value.is_bounded() && !x.value.is_empty());
}

NodeId Simplifier::add(NodeId x, NodeId y) {
  if (is_value(x, 0.0)) return y;
  if (is_value(y, 0.0)) return x;
  return b_.binary(Op::Add, x, y);
}

NodeId Simplifier::sub(NodeId x, NodeId y) {
  if (is_value(y, 0.0)) return x;
  if (is_value(x, 0.0)) return neg(y);
  return b_.binary(Op::Sub, x, y);
}

NodeId Simplifier::neg(NodeId x) {
  if (signs_ == Signs::Folded) {
    // The same 0 node, not the -0 constant that folding Neg would make.
    if (is_value(x, 0.0)) return x;
    if (const Node& n = b_.node(x); n.op == Op::Neg) return n.a;
  }
  return b_.unary(Op::Neg, x);
}

NodeId Simplifier::mul(NodeId x, NodeId y) {
  if (is_value(x, 1.0)) return y;
  if (is_value(y, 1.0)) return x;
  // 0 * y drops y: exact only when y cannot be undefined or infinite.
  if ((is_value(x, 0.0) && certainly_finite(y)) || (is_value(y, 0.0) && certainly_finite(x))) return cst(0.0);
  if (signs_ == Signs::Folded) {
    if (is_value(x, -1.0)) return neg(y);
    if (is_value(y, -1.0)) return neg(x);
  }
  return b_.binary(Op::Mul, x, y);
}

NodeId Simplifier::mul_domain_kept(NodeId x, NodeId y) {
  if (is_value(x, 0.0) || is_value(y, 0.0)) return cst(0.0);
  return mul(x, y);
}

NodeId Simplifier::div_domain_kept(NodeId x, NodeId y) {
  if (is_value(x, 0.0)) return cst(0.0);
  if (is_value(y, 1.0)) return x;
  return b_.binary(Op::Div, x, y);
}

}  // namespace ivm
