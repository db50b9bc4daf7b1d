// The range a safe constraint's report gives: what its expression takes over
// the domain, enclosed. The search's own range gathers the enclosures of the
// boxes it decided and, where HC4 removed a slab, only what the constraint
// allows there (the removed points satisfy it): a range that reaches the
// limit although the expression stays far from it, and no margin. Where that
// may have happened, the expression is enclosed again over time slices of
// the domain (mean-value form), and the two enclosures intersected.
// Unit tests: tests/verifier/test_range.cpp.
#pragma once

#include "verifier/bounders.hpp"
#include "verifier/model.hpp"

namespace ivm::steps {

// Does `range` reach a bound of the constraint over `domain` (so that it may
// have been clipped there)?
bool reaches_a_bound(const Problem& p, const ConstraintModel& m, const Box& domain, const Interval& range,
                     Workspace& ws);

// `range` intersected with the hull of the expression's enclosures over
// `slices` slices of the domain's time range; `range` itself where some
// slice is not certainly defined (nothing better is proven there).
Interval tightened_range(const Problem& p, const ConstraintModel& m, const Box& domain, const Interval& range,
                         Workspace& ws, int slices = 32);

}  // namespace ivm::steps
