// The bisector: which range of a cell to split, and the two halves.
// Unit tests: tests/verifier/test_bisector.cpp.
#pragma once

#include "verifier/model.hpp"
#include "verifier/policy.hpp"

#include <optional>
#include <utility>
#include <vector>

namespace ivm::steps {

// The variable to split: the one whose contribution to the enclosure
// (smear: |derivative| x width, `gradient` over m.vars) is largest; without
// a derivative, time first (along it the constraint changes most), then the
// relatively widest range. Tolerances are eligible down to the policy's
// share of their domain and number of splits per path. nullopt when nothing
// can be split, or when the choice is time and time is at `resolution`: the
// cell is then a leaf (splitting the tolerances instead would help little
// and cost far more, so a coarser resolution is never slower).
std::optional<std::size_t> choose_var(const Problem& p, const ConstraintModel& m, const Cell& cell,
                                      const std::vector<Interval>& gradient, double resolution,
                                      const SearchPolicy& policy);

// The two halves of `cell` cut at the midpoint of variable `var` (each with
// half the weight; a split of a non-time range counts on the path).
std::pair<Cell, Cell> bisect(const Cell& cell, std::size_t var, std::size_t time_var);

}  // namespace ivm::steps
