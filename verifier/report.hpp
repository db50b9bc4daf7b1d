// What the searches of one constraint found, and how it becomes the
// constraint's report: time ranges, the best witness, the verdict.
// Unit tests: tests/verifier/test_report.cpp.
#pragma once

#include "verifier/verifier.hpp"

#include <optional>
#include <span>
#include <vector>

namespace ivm::steps {

// The result of one search (a constraint over a time slice, or a probe).
struct SliceResult {
  std::vector<TimeRange> violated, proven_violated, unknown;
  std::optional<Witness> witness;
  double excess = -Interval::inf();
  std::optional<Side> broken;  // the bound the witness breaks (witness.hpp, Found)
  Interval range = Interval::empty();
  std::size_t boxes = 0;
  bool budget_exhausted = false;
  bool mapping_stopped = false;
};

// Appends [lo, hi] to `v`, joined with the last range when they touch.
void add_range(std::vector<TimeRange>& v, double lo, double hi);
// Sorts the ranges and joins those that touch.
void merge_ranges(std::vector<TimeRange>& v);

// Which of two witnesses a report keeps: the one farthest beyond its bound;
// among sign changes (excess 0), the one whose two points are closest in
// time (it says best where the zero is).
bool better_witness(const Witness& a, double excess_a, const Witness& b, double excess_b, std::size_t time_var);

// The report of constraint `name` from the results of its searches (`parts`:
// its slices and its probe) and, when none of them holds a witness, of its
// sign change over the whole time range (`whole`).
ConstraintReport aggregate(const std::string& name, std::span<const SliceResult* const> parts,
                           const SliceResult& whole, std::size_t time_var);

}  // namespace ivm::steps

namespace ivm {

// The report of one question run in parts (the segments of a law: the same
// constraints over consecutive time ranges): per constraint, the union of
// the ranges, the best witness, the sums of boxes; the verdicts combined as
// for the constraints of one run. `time_var` indexes the time in witnesses.
VerifyReport merge_reports(const std::vector<VerifyReport>& parts, std::size_t time_var);

}  // namespace ivm
