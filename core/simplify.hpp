// Exact simplifications on the Dag: the one place where a sum, difference,
// product or quotient with an exact 0 or an exact +-1 is built shorter. Both
// the compiler of the spec language (parser/) and the differentiator
// (core/derivative.hpp) build through it.
//
// Every rule here but one is exact and keeps every operand that matters:
// x + 0, x - 0, 1 * x, -1 * x, -(-x) and x / 1 have the value of what
// replaces them, with no rounding (negation is exact in floating point), and
// the operand that is kept is still evaluated, so its domain is still checked.
//
// The exception is folding 0 * x to 0: it drops the evaluation of x, and with
// it x's domain (0 * sqrt(-1) is undefined, not 0; 0 * (1/0) too). So it has
// two forms, and each call says which one holds:
// - mul(x, y) folds 0 * y only when y is certainly a finite real wherever it
//   is evaluated (a variable, or a finite non-empty constant): then dropping
//   it loses nothing. Otherwise the Mul node is kept, and evaluation still
//   flags y's domain.
// - mul_domain_kept(x, y) and div_domain_kept(x, y) fold 0 * y and 0 / y to 0
//   whatever y is. Only for a caller that keeps y's domain some other way:
//   the differentiator guards every derivative with the domain of the
//   expression it differentiates (Differentiator::guard), so the terms it
//   drops cannot make the derivative defined where the expression is not.
//
// Signs are a choice of the builder's owner (Signs): the differentiator folds
// the -1 factors and double negations that the chain rule makes (cofactor
// signs, cos'' = -(-cos)); the compiler keeps a spec's negations as written,
// because whether an operand folds to a constant decides the form of its
// constraint and the text of its report (core/problem.hpp, Constraint).
//
// The DagBuilder itself folds operations on constants (core/dag.hpp): the
// rules here are those that involve a non-constant operand.
#pragma once

#include "core/dag.hpp"

namespace ivm {

class Simplifier {
 public:
  enum class Signs {
    AsWritten,  // a negation is a Neg node, a -1 factor a Mul (the compiler)
    Folded,     // -1 * x = -x, -(-x) = x, -0 = 0 (the differentiator)
  };
  Simplifier(DagBuilder& b, Signs signs) noexcept : b_(b), signs_(signs) {}

  // Is node n a constant that is exactly [v, v]? (-0 counts as 0.)
  bool is_value(NodeId n, double v) const;
  // Is node n certainly a finite real wherever it is evaluated (a variable,
  // or a bounded non-empty constant)? Then 0 * n is exactly 0.
  bool certainly_finite(NodeId n) const;
  NodeId cst(double v) { return b_.constant(Interval(v)); }

  NodeId add(NodeId x, NodeId y);  // 0 + y = y, x + 0 = x
  NodeId sub(NodeId x, NodeId y);  // x - 0 = x, 0 - y = neg(y)
  NodeId neg(NodeId x);            // folded by Signs
  // 1 * y = y; 0 * y = 0 only when y is certainly_finite; -1 * y = -y when
  // Signs::Folded.
  NodeId mul(NodeId x, NodeId y);
  // 0 * y = 0 for any y, else mul: the caller keeps y's domain (see above).
  NodeId mul_domain_kept(NodeId x, NodeId y);
  // 0 / y = 0 for any y (even y = 0): the caller keeps y's domain (see
  // above); x / 1 = x.
  NodeId div_domain_kept(NodeId x, NodeId y);

 private:
  DagBuilder& b_;
  Signs signs_;
};

}  // namespace ivm
