// The optimiser fuzzer's oracles, independent of the tool: the closed form
// (what the constraint families allow each free variable at one instant, in
// exact rationals, sin enclosed by MPFR), the specs feasible by
// construction, and the MPFR interval check of the constraints as written
// (a value admissible at an instant for every uncertain value refutes an
// "infeasible" claim). Used by tests/test_fuzz_optimize.cpp.
#pragma once

#include "support/optimize_spec.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ivm::test::optimize {

enum class Truth { Feasible, Infeasible, Unknown };

// What the closed form says at instant t; `witness` gets a value per free
// variable when feasible.
Truth closed_form(const Spec& s, const mpq_class& t, std::vector<mpq_class>& witness);

// An instant in [0, 1] where the closed form proves that no value is
// admissible (the walls' and pinches' centres, a few fixed instants), if any.
std::optional<mpq_class> known_infeasible_instant(const Spec& s);

// Feasible by construction: only bands (at most one per free variable,
// narrower than 2R once the uncertain shift is taken) and ordinary
// constraints, with room for both in [-1, 1], the domain at least [-1, 1],
// and a --max-rate (when given) at least the band's speed |A| W. The law
// x(T) = A sin(W T) + the middle of the shift then satisfies every
// constraint with a positive margin, and so does a fine enough table of it
// (its slopes are values of x' by the mean value theorem).
bool feasible_by_construction(const Spec& s, const std::optional<std::string>& max_rate);

enum class Status { Holds, Fails, Unclear };

// A constraint over the box last evaluated: holds (every link certainly),
// fails (some link certainly not), or unclear.
Status status(const Evaluator& ev, const Constraint& c);

// A point of free values at which every constraint provably holds at
// instant t for every uncertain value (the refutation of "infeasible at t").
std::optional<std::vector<Iv>> admissible_point(const Spec& s, double t, const std::vector<mpq_class>* witness);

}  // namespace ivm::test::optimize
