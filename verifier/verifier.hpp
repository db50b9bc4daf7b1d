// The generic motion verifier (seed paper, section 6): branch and bound over
// time x uncertain x free ranges, one decision per constraint and box.
#pragma once

#include "core/problem.hpp"
#include "verifier/policy.hpp"

#include <atomic>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ivm {

enum class Verdict { Safe, Violated, Unknown };
const char* verdict_name(Verdict v) noexcept;

struct VerifyProgress {
  double fraction_done = 0;  // share of (constraints x time range) decided
  std::size_t boxes = 0;
  double seconds = 0;
};

struct VerifyOptions {
  // Time width under which an undecided box is left undecided. 0 means
  // 1e-6 of the time range.
  double resolution = 0;
  unsigned threads = 0;     // 0: all cores
  double time_limit = 0;    // seconds, 0: none
  // Boxes one constraint may process before it gives up (what is left is
  // unknown); shared equally by its time slices, never raised. 0 means the
  // default: 1e6 for a constraint of about 100 nodes over 10 variables,
  // scaled down for costlier ones (a 6x6 determinant over 40 tolerances
  // costs fifty times more per box). This is what bounds the run time of a
  // hard question; memory is bounded anyway by the depth-first search.
  std::size_t max_boxes_per_constraint = 0;
  // When not empty, the box budget of each constraint for this run, by
  // index, in place of the above (verify_law shares one constraint's budget
  // among the segments of a law).
  std::vector<std::size_t> box_budgets;
  // --first: stop the run at the first certified violation (the verdict is
  // then known); what was not decided is reported unknown.
  bool first_violation = false;
  const std::atomic<bool>* interrupt = nullptr;  // set to stop early (Ctrl-C)
  // Called about every 0.2 s from a monitoring thread while the run lasts.
  std::function<void(const VerifyProgress&)> progress;
  // The search's tuning constants (effort only, never soundness).
  steps::SearchPolicy policy;
};

// A certified counterexample. `point` is a box that is degenerate in every
// variable whose domain has double points; a variable whose real domain is a
// single non-double (e.g. fixed to 0.1) keeps its enclosure.
struct Witness {
  Box point;
  Interval value;          // enclosure of the constraint's expression there
  bool undefined = false;  // the expression has no value there
  // Some operation is only partly defined at the point (its argument's
  // enclosure straddles a domain edge): the constraint fails there, whether
  // the expression is undefined or takes a value beyond the bound.
  bool maybe_undefined = false;
  // `!= 0`: the second point of a certified sign change (value of the other sign).
  std::optional<Box> other;
  Interval other_value;
};

struct TimeRange {
  double lo, hi;
};

struct ConstraintReport {
  std::string name;
  Verdict verdict = Verdict::Safe;
  std::optional<Witness> witness;  // the worst one found
  // How far the witness lies beyond the bound it breaks (certified lower
  // bound), and which bound: none for `!= 0` and an undefined expression.
  double excess = 0;
  std::optional<Side> broken_bound;
  // Time ranges of the boxes that hold a certified witness: somewhere in each
  // there is a counterexample (the witness instants are inside them).
  std::vector<TimeRange> violated;
  // Time ranges where the violation is proven at every instant: for every T
  // there, some uncertain value breaks the constraint. Inside `violated`.
  std::vector<TimeRange> proven_violated;
  std::vector<TimeRange> unknown;   // undecided time ranges
  Interval range = Interval::empty();  // hull of the expression's enclosures over the run
  std::size_t boxes = 0;
  std::vector<std::uint32_t> vars;  // the variables the constraint depends on
  bool budget_exhausted = false;    // it gave up on some boxes (see VerifyOptions)
  // Violated: the mapping of the violated time ranges stopped at its own
  // budget (the boxes left are reported unknown; the verdict is certain).
  bool mapping_stopped = false;
  std::size_t max_boxes = 0;        // the box budget it had
};

struct VerifyReport {
  Verdict verdict = Verdict::Safe;
  std::vector<ConstraintReport> constraints;
  std::size_t boxes = 0;
  double seconds = 0;
  bool stopped = false;     // time limit, box budget or interrupt
  std::string stop_reason;  // why, when stopped
};

VerifyReport verify(const Problem& problem, const VerifyOptions& options);

}  // namespace ivm
