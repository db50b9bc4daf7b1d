// The operator table: every operation of the Dag described once.
//
// Each operator is a struct in namespace ivm::ops with static members only:
//   kind        what its node holds (OpKind below) and so how it is called;
//   name        op_name(); for a function of the spec language, its name there;
//   spelling    how the spec language writes it (the parser looks functions
//               up by name here);
// and, for the unary (f(a)), integer-parameter (f(a, k)) and binary (f(a, b))
// operators, the functions every pass needs (all inside RoundingUpward except
// point; ARGS = a | a, k | a, b):
//   forward(ARGS)    the enclosure of f with IEEE 1788 set semantics (core/elementary.cpp);
//   defined(ARGS)    are the arguments wholly inside f's natural domain? (else
//                    forward() flags Workspace::domain_ok and the builder does not fold);
//   continuous(ARGS) given defined(ARGS), is f continuous on the box? (else
//                    forward() flags Workspace::continuous: sign at 0, atan2's cut);
//   partials(a, [b | k,] y, fa[, fb])
//                    interval local derivatives over the box (y: the node's
//                    value), false when unknown there (a pole, a kink that is
//                    not Lipschitz, a jump); where f is only Lipschitz (abs,
//                    min, max) the generalised derivative keeps the mean-value
//                    enclosure valid;
//   backward(y, ARGS...)
//                    the HC4 projection (core/projections.cpp), contracting the
//                    arguments in place; false when proven empty;
//   point(ARGS)      double evaluation (round-to-nearest, not rigorous);
//   derive(d, y, ARGS, da[, db])
//                    the node of the derivative of y = f(ARGS) by the chain
//                    rule, built with d (core/derivative.hpp) from the
//                    arguments' derivatives da, db: undefined where f is not
//                    differentiable, sign-based where f is only Lipschitz.
// The structural nodes (Const, Var, Det, Solve, Pick) are entries too, with
// their kind and name only: each pass handles them itself.
//
// The one dispatch on the operator code is visit_op(op, f), which calls
// f(ops::Name{}) for the operator `op`; every pass (folding in DagBuilder,
// forward evaluation, contraction, gradients, point evaluation) is written
// once over the operator type with `if constexpr` on its kind, and the
// compiler inlines each operator's functions into its case.
//
// The structs are grouped by family, one header each, all included here
// (include this header, not those):
//   core/operator_base.hpp          the codes, the kinds, the bases, the structural nodes;
//   core/operators_arithmetic.hpp   + - * /, neg, sqr, pown, pow;
//   core/operators_elementary.hpp   sqrt, exp, log, sin .. atan, sinh .. tanh, atan2;
//   core/operators_nonsmooth.hpp    abs, sign, min, max, kink, jump.
//
// Adding an operator: its struct in its family's header, its name in
// IVM_OPERATORS (core/operator_base.hpp), its elementary function
// (interval.hpp), projection (projections.hpp) and derivative rule (derive).
#pragma once

#include "core/operator_base.hpp"
#include "core/operators_arithmetic.hpp"
#include "core/operators_elementary.hpp"
#include "core/operators_nonsmooth.hpp"

#include <optional>
#include <string_view>
#include <utility>

namespace ivm {

// The one dispatch on the operator code: f(ops::Name{}) for op == Op::Name.
// `op` must be one of the enumerators (every node built by DagBuilder is).
template <class F>
[[gnu::always_inline]] constexpr decltype(auto) visit_op(Op op, F&& f) {
  switch (op) {
#define IVM_OP_CASE(name) \
  case Op::name: return std::forward<F>(f)(ops::name{});
    IVM_OPERATORS(IVM_OP_CASE)
#undef IVM_OP_CASE
  }
  __builtin_unreachable();
}

// Is `op` one of the enumerators?
constexpr bool is_op(Op op) noexcept { return static_cast<unsigned>(op) < kOpCount; }

constexpr OpKind op_kind(Op op) noexcept {
  return visit_op(op, [](auto o) { return decltype(o)::kind; });
}

// "+", "sqrt", "^", ...; "?" for a value that is no operator.
constexpr const char* op_name(Op op) noexcept {
  if (!is_op(op)) return "?";
  return visit_op(op, [](auto o) { return decltype(o)::name; });
}

// 0 (Const, Var), 1 (unary, Pown, Pick), 2 (binary), or -1 for n-ary (Det, Solve).
constexpr int op_arity(Op op) noexcept {
  if (!is_op(op)) return 1;
  const OpKind k = op_kind(op);
  if (k == OpKind::Const || k == OpKind::Var) return 0;
  if (k == OpKind::Binary) return 2;
  if (k == OpKind::Det || k == OpKind::Solve) return -1;
  return 1;
}

constexpr Spelling op_spelling(Op op) noexcept {
  return visit_op(op, [](auto o) { return decltype(o)::spelling; });
}

// The operator that the spec language calls `name` (Spelling::Call or Fold):
// "sin", "atan2", "min", ...; nullopt for any other name.
constexpr std::optional<Op> function_op(std::string_view name) noexcept {
  for (unsigned i = 0; i < kOpCount; ++i) {
    const Op op = static_cast<Op>(i);
    if (op_spelling(op) != Spelling::Syntax && name == op_name(op)) return op;
  }
  return std::nullopt;
}

}  // namespace ivm
