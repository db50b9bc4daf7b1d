// The verifier's decision steps, each a function of a box that returns a
// value: bounders (natural, mean-value, monotonicity, centred regularity) and
// point certification. The branch and bound (verifier.cpp) combines them; the
// unit tests (tests/test_verifier_steps.cpp) try each one alone.
//
// None of them decides what "satisfied" means: they enclose, and the
// constraint's meaning (core/problem.hpp: judge, side_holds, side_fails,
// negated_target) decides.
#pragma once

#include "core/problem.hpp"

#include <cstdint>
#include <vector>

namespace ivm::steps {

// What one constraint needs, computed once per run.
struct ConstraintModel {
  const Constraint* c = nullptr;
  std::vector<NodeId> cone;         // expr, lo and hi
  std::vector<NodeId> expr_cone;    // expr only (HC4 root)
  std::vector<std::uint32_t> vars;  // variables the constraint depends on, sorted
  // When the expression is det(K), abs(det(K)) or -det(K): the det node and
  // the operation around it (Op::Const for none), for the centred bounders.
  NodeId det = kNoNode;
  Op det_wrap = Op::Const;
  // Some constant sub-expression was left unfolded because it may be
  // undefined: no box can ever be proven, and splitting cannot change that.
  bool maybe_undefined_constant = false;
};

ConstraintModel make_model(const Problem& p, const Constraint& c);

// Enclosures of a constraint's expression and bounds over one box.
struct Enclosure {
  Interval expr = Interval::entire();
  Interval lo = Interval::entire();  // entire when the constraint has no lower bound
  Interval hi = Interval::entire();  // likewise
  // Every operation is applied inside its domain on the whole box.
  bool defined = false;
  // ... and no operation may be discontinuous there.
  bool continuous = false;
  // Some sub-expression is certainly undefined at every point of the box.
  bool undefined = false;
};

// Natural interval evaluation over `box`.
Enclosure natural(const Problem& p, const ConstraintModel& m, const Box& box, Workspace& ws);

// Natural evaluation plus an enclosure of the gradient of the expression with
// respect to m.vars over the box (reverse mode), in `gradient`.
Enclosure natural_with_gradient(const Problem& p, const ConstraintModel& m, const Box& box, Workspace& ws,
                                std::vector<Interval>& gradient);

// The midpoint of a box (a double inside each coordinate).
std::vector<double> midpoint(const Box& box);

// Mean-value form f(c) + g . (box - c) at the point c of the box, intersected
// with `natural`. Valid only when the expression is defined and continuous on
// the box and `gradient` encloses its (generalised) gradient there; returns
// `natural` when the value at c is unusable.
Interval mean_value(const Problem& p, const ConstraintModel& m, const Box& box, const std::vector<double>& c,
                    const std::vector<Interval>& gradient, const Interval& natural, Workspace& ws);

// Monotonicity: every variable whose partial derivative has a constant sign
// on the box is pinned to the end where the expression is largest (side =
// Upper) or smallest (side = Lower); the reduced box is then bounded by the
// natural and mean-value forms. Returns an enclosure of the expression over
// the WHOLE box that is sharp on that side only: [-inf, max] or [min, +inf],
// entire when nothing could be pinned. Same validity conditions as
// mean_value.
Interval monotone(const Problem& p, const ConstraintModel& m, const Box& box, const std::vector<Interval>& gradient,
                  Side side, Workspace& ws);

// det(K) != 0 over the box, for a `det` constraint: regularity of the centred,
// preconditioned parametric matrix (seed paper, section 5). True proves that
// det(K(x)) has a constant non-zero sign for every x in the box.
bool centred_regular(const Problem& p, const ConstraintModel& m, const Box& box, Workspace& ws);

// An enclosure of the expression over the box when it is det(K), abs(det(K))
// or -det(K): det(K) by the same centred preconditioning (det(C K) / det(C)),
// then the wrapping operation. Entire for other expressions.
Interval centred_det(const Problem& p, const ConstraintModel& m, const Box& box, Workspace& ws);

// Certified evaluation at a point: `point` must be a degenerate box (a
// variable whose real domain is a single non-double keeps its enclosure).
struct PointValue {
  Enclosure at;
  Judgement judgement = Judgement::Undecided;  // Violated: a certified counterexample
  bool undefined = false;                      // the expression has no value there
  int sign = 0;                                // != 0: +1 / -1 when the value's sign is certain
};
PointValue evaluate_point(const Problem& p, const ConstraintModel& m, const Box& point, Workspace& ws);

}  // namespace ivm::steps
