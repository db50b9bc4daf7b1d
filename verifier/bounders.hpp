// The bounders: enclosures of a constraint's expression and bounds over a
// box, each a function that returns its result as a value (nothing is left
// in the Workspace for a later line to read). natural and
// natural_with_gradient give the whole Enclosure; mean_value, monotone and
// centred_det sharpen its `expr` and return that interval; centred_regular is
// the seed paper's regularity proof for det != 0.
//
// None of them decides what "satisfied" means: they enclose, and the
// constraint's meaning (core/problem.hpp: judge, side_holds, side_fails,
// negated_target) decides. Unit tests: tests/verifier/test_bounders.cpp.
#pragma once

#include "core/problem.hpp"
#include "verifier/model.hpp"

#include <cstdint>
#include <vector>

namespace ivm::steps {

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


}  // namespace ivm::steps
