// Phase 1 of optimize: the steps. The time range is cut into uniform steps,
// each step gets its admissible set (optimizer/admissible.hpp), and a step
// with none is halved, down to the smallest step. A step left without
// admissible values at the smallest width is infeasible when one instant
// excludes every free value (a proof: no law passes there), else undecided;
// the other steps go on, so that a proof later in time is not hidden by a
// doubt earlier. Unit tests: tests/optimizer/test_steps.cpp.
#pragma once

#include "optimizer/admissible.hpp"
#include "optimizer/optimizer.hpp"
#include "optimizer/run.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace ivm::opt {

// `time` cut into ceil(width / dt) steps of equal width (at least one),
// the first starting at time.lo(), the last ending at time.hi().
std::vector<Interval> uniform_steps(const Interval& time, double dt);

// An instant of `step` at which every free value is excluded (and the
// constraints that exclude them), among the instants where the boxes of
// `set` were excluded and the step's ends and middle (16 at most), each
// clamped into the real time range: at such an instant no value, so no law,
// satisfies the constraints.
struct InstantSearch {
  std::optional<double> instant;
  std::vector<std::string> excluded_by;  // sorted, each once
  std::size_t boxes = 0;                 // the work of the admissible sets tried
};
InstantSearch infeasible_instant(const Problem& p, const Interval& step, const StepSet& set,
                                 const AdmissibleOptions& options);

// What becomes of a step given its admissible set: kept (its boxes merged),
// halved, or, when it is of the smallest width (its halves would be under
// min_dt, it cannot be split, or there are already more than 200000 steps:
// `steps_now`), infeasible at an instant or undecided over the step.
struct StepFate {
  enum class Kind { Kept, Halved, Infeasible, Undecided };
  Kind kind = Kind::Kept;
  std::vector<Box> admissible;  // Kept
  PhaseEnd end;                 // Infeasible, Undecided: where and why
  std::size_t boxes = 0;        // the work of the instants tried
};
StepFate step_fate(const Problem& p, const Interval& step, StepSet set, double min_dt, std::size_t steps_now,
                   const AdmissibleOptions& options);

// The phase: the steps of `time`, each with its admissible boxes, in time
// order. Ends infeasible (the first instant proven), else undecided (the
// first step undecided), else interrupted when the interrupt is seen after a
// round of admissible sets; `boxes` and `halved` count the work done until
// then.
struct StepsPhase {
  PhaseEnd end;
  std::vector<StepResult> steps;
  std::size_t boxes = 0;
  std::size_t halved = 0;
};
StepsPhase admissible_steps(const Run& run, const Interval& time, double dt, double min_dt,
                            const AdmissibleOptions& options);

// The two halves of a step, without sets or bounds yet.
std::vector<StepResult> halves(const StepResult& step);

// The steps a round of refinement halves (optimize, when the law is not
// decided to alpha): those whose certified bound lies above `above` (where
// the law's peak is) and whose halves are no narrower than min_dt, at most
// `at_most` of them (the highest bounds), in time order.
std::vector<std::size_t> steps_to_refine(const std::vector<StepResult>& steps, double above, double min_dt,
                                         std::size_t at_most);

// The steps with those of `which` (sorted) halved, the halves' admissible
// sets computed as in admissible_steps (a half without one is halved again,
// down to min_dt); `halved` counts every halving.
StepsPhase halve_steps(const Run& run, const std::vector<StepResult>& steps, const std::vector<std::size_t>& which,
                       double min_dt, const AdmissibleOptions& options);

}  // namespace ivm::opt
