// The contractor: HC4Revise on the negation of a constraint. The points it
// removes from a box cannot violate the constraint, so they are proven; what
// is left is the part of the box that still needs deciding.
// Unit tests: tests/verifier/test_contractor.cpp.
#pragma once

#include "verifier/bounders.hpp"
#include "verifier/model.hpp"

namespace ivm::steps {

struct Contraction {
  enum class Result {
    Proven,     // no point of the box can violate the constraint
    Shrunk,     // `box` is what is left (some range lost a share of its width)
    Unchanged,  // nothing worth deciding again was removed
  };
  Result result = Result::Unchanged;
  Box box;  // Shrunk: the part of the box left to decide
  // The values the expression takes at the removed points, as far as known
  // (they satisfy the constraint, so they lie outside the negated target):
  // part of the range the report gives; empty when nothing was removed.
  Interval removed = Interval::empty();
};

// HC4 on the negated constraint over `box`, given the box's best enclosure
// `en`. Only on a box where every operation is defined: an undefined point
// violates the constraint, and the projections would drop it (then, and
// when the negated target is unbounded on both sides: Unchanged).
// `shrink_ratio`: a range must keep less than this share of its width for
// the box to count as Shrunk.
Contraction contract_negation(const Problem& p, const ConstraintModel& m, const Box& box, const Enclosure& en,
                              double shrink_ratio, Workspace& ws);

// The mean-value step on the negated constraint (in the manner of Ibex's
// centred-form contractors): a point x of the box where the constraint may
// fail has f(c) + sum_j g_j (x_j - c_j) in the negated target, c the
// midpoint and g the gradient enclosure over the box (`gradient`, over
// m.vars), so each x_k is narrowed, in turn, to what that linear relation
// allows given the others. Sharp where HC4 is weak: a variable that occurs
// many times, whose dependency the linear form keeps. Same conditions as
// mean_value (defined and continuous on the box; `en.continuous`).
Contraction contract_mean_value(const Problem& p, const ConstraintModel& m, const Box& box, const Enclosure& en,
                                const std::vector<Interval>& gradient, double shrink_ratio, Workspace& ws);

}  // namespace ivm::steps
