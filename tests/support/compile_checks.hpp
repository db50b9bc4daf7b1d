// Checks on compiled specs shared by the compiler's tests: the constant of a
// node, the constraint expressions evaluated on a box, and whether an
// interval encloses a real (a quotient bracketed by MPFR, or a 256-bit
// reference) tightly. Used by tests/test_compile.cpp.
#pragma once

#include "core/problem.hpp"
#include "support/mpfr_real.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace ivm::test::compile {

// The constant a node folded to (a failure, and the empty interval, if none).
const Interval& konst(const Problem& p, NodeId n);

// Values of the constraint expressions on a box.
std::vector<Interval> eval_exprs(const Problem& p, const Box& box);

// Whether `x` contains the real a / b (MPFR gives the doubles just below
// and above it), and is at most `ulps` of those spacings wide.
::testing::AssertionResult encloses_quotient(const Interval& x, double a, double b, int ulps = 4);

// Whether `x` contains the real `r` (a 256-bit reference, exact for the
// small integers and dyadic numbers below) and is at most `width` wide.
::testing::AssertionResult encloses(const Interval& x, const Real& r, double width = 1e-12);

}  // namespace ivm::test::compile
