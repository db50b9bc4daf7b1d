// Symbolic derivatives on the Dag: the spec language's diff(e, T).
//
// differentiate(b, e, var) builds, in the builder b, the node of the exact
// derivative of node e with respect to variable `var` (the time variable),
// by the chain rule operator by operator (one visit_op dispatch), with
// memoisation so that a shared sub-expression is differentiated once and the
// result stays a DAG. Terms known to be 0 (the derivative of a node that does
// not depend on `var`) and factors 1 are dropped, so the derivative of a
// large model stays small.
//
// Soundness (interval evaluation of the result):
// - The derivative is undefined wherever e is: when the derivative's
//   expression does not reach e and e may be undefined somewhere (it holds a
//   sqrt, a division, ...), the result is d + 0*atan(e), which is d exactly
//   where e is defined and carries e's domain flag (and emptiness) where it
//   is not (atan keeps the guard bounded, so 0*guard is never 0*inf).
// - Where f is not differentiable the derivative is undefined through its
//   expression: sqrt'(0) (x'/(2 sqrt x)), log, 1/x, x^-k, asin / acos at +-1,
//   pow at x = 0, atan2 at the origin and on its branch cut (y = 0, x < 0,
//   where atan2 jumps), sign at 0 (sign's derivative is 0*atan(1/x): 0 where
//   x != 0, undefined at 0, where sign jumps), det / solve through their
//   entries, solve where the matrix is singular.
// - abs, min and max are Lipschitz: their derivative is written with sign():
//   |x|' = sign(x) x', max(a,b)' = (a'+b')/2 + sign(a-b)(a'-b')/2, min's with
//   -sign. Over a box of positive width around a kink, sign's enclosure is a
//   hull of -1, 0, 1 that contains both sides, so the enclosure contains both
//   one-sided derivatives (every one-sided derivative is a limit of values on
//   its side of the box). At a kink itself the point value is the mean of the
//   two one-sided derivatives: a point where it violates a bound [lo, hi]
//   (an interval, convex) has a one-sided derivative that violates it too.
#pragma once

#include "core/dag.hpp"
#include "core/simplify.hpp"

#include <cstddef>
#include <stdexcept>
#include <unordered_map>
#include <vector>

namespace ivm {

// Thrown when a node has no derivative the Dag can express.
class DerivativeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Differentiates nodes of one builder with respect to one variable,
// remembering every derivative it built (valid as long as the builder lives:
// its nodes never change). Iterative: no recursion over the Dag's depth.
class Differentiator {
 public:
  Differentiator(DagBuilder& b, std::size_t var) : b_(b), simplify_(b, Simplifier::Signs::Folded), var_(var) {}
  // With time derivatives of other variables: rates[v] is the variable that
  // is d v / d var (kNoRate: v is constant in `var`, derivative 0;
  // kUnknownRate: v varies in a way not modelled, derivative [-inf, +inf]).
  static constexpr std::size_t kNoRate = static_cast<std::size_t>(-1);
  static constexpr std::size_t kUnknownRate = static_cast<std::size_t>(-2);
  Differentiator(DagBuilder& b, std::size_t var, std::vector<std::size_t> rates)
      : b_(b), simplify_(b, Simplifier::Signs::Folded), var_(var), rates_(std::move(rates)) {
    for (std::size_t v = 0; v < rates_.size(); ++v)
      if (rates_[v] != kNoRate) varying_.push_back(v);
  }
  // The derivative of node e, guarded by e's domain (see above).
  NodeId operator()(NodeId e);
  std::size_t var() const noexcept { return var_; }

  // What the operators' derive() (core/operators.hpp) build with: the exact
  // simplifications of core/simplify.hpp, which drop terms known to be 0 and
  // factors 1, and fold the signs the chain rule makes. A product or quotient
  // with an exact 0 is 0 whatever the other operand (the _domain_kept forms):
  // a 0 term is the derivative of something that does not depend on the
  // variable, and what it multiplied has its domain kept by the root guard
  // of operator().
  bool is_value(NodeId n, double v) const { return simplify_.is_value(n, v); }
  NodeId cst(double v) { return simplify_.cst(v); }
  NodeId add(NodeId x, NodeId y) { return simplify_.add(x, y); }
  NodeId sub(NodeId x, NodeId y) { return simplify_.sub(x, y); }
  NodeId mul(NodeId x, NodeId y) { return simplify_.mul_domain_kept(x, y); }
  NodeId div(NodeId x, NodeId y) { return simplify_.div_domain_kept(x, y); }
  NodeId neg(NodeId x) { return simplify_.neg(x); }
  NodeId unary(Op op, NodeId x) { return b_.unary(op, x); }
  NodeId binary(Op op, NodeId x, NodeId y) { return b_.binary(op, x, y); }
  NodeId pown(NodeId x, int k) { return b_.pown(x, k); }
  // x + 0*atan(g): x, but undefined where g is.
  NodeId guard(NodeId x, NodeId g);

 private:
  NodeId raw(NodeId e);          // the chain rule, without the root guard
  NodeId rule(NodeId id);        // one node, its arguments' derivatives known
  void solve_rule(NodeId sid);   // the derivatives of a Solve node's components
  bool may_be_undefined(NodeId e);
  bool reaches(NodeId from, NodeId target) const;
  bool varies(NodeId id) const;  // depends on var_ or on a variable with a rate
  void kids(NodeId id, std::vector<NodeId>& out) const;

  DagBuilder& b_;
  Simplifier simplify_;  // over b_
  std::size_t var_;
  std::vector<std::size_t> rates_;  // by variable; empty: none has a rate
  std::vector<std::size_t> varying_;  // the variables with a rate
  std::unordered_map<NodeId, NodeId> memo_;
  std::unordered_map<NodeId, std::vector<NodeId>> solved_;  // Solve node -> component derivatives
  std::unordered_map<NodeId, bool> partial_;                // may_be_undefined, per node
};

// The derivative of node e with respect to variable `var` (one-off).
NodeId differentiate(DagBuilder& b, NodeId e, std::size_t var);

}  // namespace ivm
