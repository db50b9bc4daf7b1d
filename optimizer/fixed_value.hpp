// Phase 6 of optimize: the best fixed value, the yardstick of the law's
// gain. A value admissible on every step (in the intersection of all the
// steps' admissible boxes): first chosen by estimates (a lattice in the
// common boxes, then moved while that lowers its estimated peak) and
// certified like the law (per step coarsely), then improved and proven by a
// branch and bound on the fixed value (best_fixed_value), and its peak
// certified to alpha / 2 where it may be. Unit tests: tests/optimizer/test_fixed_value.cpp.
#pragma once

#include "optimizer/free_boxes.hpp"
#include "optimizer/optimizer.hpp"
#include "optimizer/run.hpp"

#include <cstddef>
#include <optional>
#include <vector>

namespace ivm::opt {

// The value with the smallest estimated peak over all `steps` among those
// inside `common` (estimate_maximum per step, 4 samples): the best of a
// lattice (16 per interval, 64 at most), then moved one variable at a time
// (from 1/64 of its range down to 1e-6 of it) while that lowers the
// estimate and stays inside `common`; with that estimate. Empty (and +inf)
// when `common` is.
struct FixedChoice {
  FreeValues value;
  double estimate = Interval::inf();
};
FixedChoice choose_fixed_value(const Run& run, const std::vector<StepResult>& steps, const std::vector<Box>& common);

// The phase: nothing (value nullopt) when no value is admissible on every
// step or there is no objective; else the best value found and its
// certified peak (alpha: `alpha_option`, or 1e-3 of the peak reached), and
// `lower`: no value admissible on every step (in the common boxes) peaks
// below it, proven by a branch and bound on the fixed value (the largest
// lower end of the objective over a box of values, at the real points where
// certified values peaked), which certifies the middle values of narrow
// boxes as it goes; within alpha of `peak` unless its budget ran out.
// Interrupted when the interrupt is seen once the peak is bounded.
struct FixedValue {
  PhaseEnd end;
  std::optional<FreeValues> value;
  double peak = Interval::inf();
  double lower = -Interval::inf();
  std::size_t boxes = 0;
};
FixedValue best_fixed_value(const Run& run, const std::vector<StepResult>& steps, double alpha_option);

}  // namespace ivm::opt
