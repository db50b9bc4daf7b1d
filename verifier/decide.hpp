// One decision of the search: what a cell is, given one constraint. The
// steps in order of cost: natural enclosure -> mean-value form, centred
// determinant and regularity, monotonicity -> witness candidates -> HC4 on
// the negated constraint (then decide again on what is left) -> on the first
// cell, shaving of the time range from both ends (then decide again) ->
// bisection; at a leaf, NLopt-refined witnesses and sign changes across the
// box.
//
// decide() has no side effect: everything it learnt is in the Decision it
// returns (the search records it). Unit tests: tests/verifier/test_decide.cpp.
#pragma once

#include "verifier/model.hpp"
#include "verifier/policy.hpp"
#include "verifier/witness.hpp"

#include <optional>

namespace ivm::steps {

struct DecideContext {
  const Problem& problem;
  const ConstraintModel& model;
  const SearchPolicy& policy;
  double resolution = 0;  // time width under which a cell is not split in time
  // The first cell of a run (the probe) is contracted harder than the
  // others, as Ibex's solver does its cells: HC4 rounds until nothing worth
  // deciding again is removed (up to SearchPolicy::first_cell_rounds), the
  // mean-value step on the negated constraint, and the time range shaved
  // from both ends in the manner of 3BCID, trying at most `shave_tests`
  // slabs (0: none). A question whose bound sits just above the true
  // extreme is then settled at once instead of over many boxes; on every
  // cell that would cost more than the boxes it saves.
  bool first_cell = false;
  int shave_tests = 0;
};

struct Decision {
  enum class Kind {
    Proven,     // the constraint holds on the whole cell
    Violated,   // `found` is a certified counterexample in the cell
    Undecided,  // neither, and the cell is not to be split (a leaf)
    Split,      // split `cell` at the midpoint of `var`
  };
  Kind kind = Kind::Undecided;
  // The cell as decided: its box is what contractions left of the input.
  Cell cell;
  std::optional<Found> found;
  // Violated: the constraint fails at every instant of the cell's time range
  // (for every T there, some uncertain value breaks it).
  bool proven_everywhere = false;
  // Violated: found at a leaf (the cell is not to be split any further).
  bool leaf = false;
  std::size_t var = 0;  // Split
  // For the reported range of the expression: an enclosure of the values at
  // the points contractions removed (always part of it), and the best
  // enclosure over the cell (part of it unless the cell is split).
  Interval removed = Interval::empty();
  Interval current = Interval::empty();
};

Decision decide(const DecideContext& ctx, Cell cell, Workspace& ws);

}  // namespace ivm::steps
