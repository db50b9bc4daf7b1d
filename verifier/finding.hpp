// What a run found of each constraint, as values: the verdict, the bound a
// witness breaks, by how much and where, or how far a safe constraint stays
// inside its limits; the time ranges, the witness, the budget notes. Every
// report is written from these (cli/finding_writer.hpp: the text of
// `verify` and `gcode`, their JSON), so each quantity is computed once, here.
// And the one rule that makes a verdict of its parts.
//
// Unit tests: tests/verifier/test_finding.cpp.
#pragma once

#include "core/problem.hpp"
#include "verifier/verifier.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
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

// One bound of a constraint as written, with its enclosure over the whole
// domain (a bound may depend on the time and on uncertain names).
struct Limit {
  bool present = false;
  bool strict = false;
  Interval over_domain = Interval::entire();
};

struct Finding {
  // The constraint as the spec writes it.
  std::string name;
  Constraint::Kind kind = Constraint::Kind::Bounds;
  std::string unit;        // informative, "" for none
  std::string text;        // the constraint as written
  std::string expression;  // its constrained expression as written
  Limit lower, upper;

  Verdict verdict = Verdict::Safe;
  Interval range = Interval::empty();  // hull of the expression's enclosures over the run

  // Safe: a certified lower bound of how far the range stays inside its
  // limits (the nearer side; for `!= 0`, from zero); NaN when none is
  // positive (the limits are not certainly apart from the range).
  double margin = std::nan("");

  // Violated: the witness, the bound it breaks (none for `!= 0` and for an
  // undefined expression), that bound's value at the witness (the end of its
  // enclosure the excess is measured from: the upper end of an upper bound,
  // the lower end of a lower one) and the certified excess beyond it.
  std::optional<Witness> witness;
  std::optional<Side> broken;
  double bound = std::nan("");
  double excess = 0;

  // Time ranges: holding a counterexample somewhere, violated at every
  // instant, undecided (verifier.hpp, ConstraintReport).
  std::vector<TimeRange> violated, proven_violated, unknown;

  // The variables the constraint depends on (the witness is told by them).
  std::vector<std::uint32_t> vars;

  // The effort and its notes: boxes used, the budget it had, whether the
  // budget ran out (what is left is undecided) or the mapping of the
  // violated ranges stopped at its own budget (the verdict is certain).
  std::size_t boxes = 0, max_boxes = 0;
  bool budget_exhausted = false, mapping_stopped = false;
};

// The findings of a run of `problem`: one per constraint, in the order of
// problem.constraints (which report.constraints follows).
std::vector<Finding> make_findings(const Problem& problem, const VerifyReport& report);

// The certified margin of a range that satisfies a constraint with limits
// `lower` and `upper` (NaN when not positive), as Finding::margin.
double safety_margin(Constraint::Kind kind, const Interval& range, const Limit& lower, const Limit& upper) noexcept;

}  // namespace ivm
