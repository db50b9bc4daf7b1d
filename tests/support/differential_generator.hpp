// The differential fuzzer's random specs, generated as TEXT (so that the
// parser and the compiler are exercised too): 1 to 4 variables (time,
// uncertain, free) with short decimal domains, 1 to 3 constraints of every
// form on random expression trees or on families with known extremes, their
// bounds just inside or just outside the sampled extremes. Used by
// tests/test_verify_differential.cpp.
#pragma once

#include "support/differential_spec.hpp"
#include "support/mpfr_reference.hpp"

namespace ivm::test::differential {

// A random spec: 1 to 4 variables (time, uncertain, free), 1 to 3 constraints.
// Everything is drawn from `r`, so a spec is reproduced by its seed alone.
Spec random_spec(Random& r);

}  // namespace ivm::test::differential
