// What a run found of each constraint, as values, and the one rule that makes
// a verdict of its parts.
//
// Unit tests: tests/verifier/test_finding.cpp.
#pragma once

#include "core/problem.hpp"
#include "verifier/verifier.hpp"

#include <vector>

namespace ivm {

// The verdict rule, for a constraint and for a run alike: violated when
// something is violated (a certified witness, a violated constraint), else
// unknown when something is undecided, else safe. A violation settles the
// verdict whatever is left undecided: it is a proof on its own.
Verdict verdict_of(bool violated, bool undecided) noexcept;

// The verdict of a constraint from its report's parts (its witness and its
// undecided time ranges), and of a run from its constraints' verdicts.
Verdict constraint_verdict(const ConstraintReport& r) noexcept;
Verdict run_verdict(const std::vector<ConstraintReport>& constraints) noexcept;

}  // namespace ivm
