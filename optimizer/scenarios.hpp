// The uncertain values at which the planner estimates the objective's worst
// case (phases 2 and 3 of optimize). The plan is made of estimates in
// doubles; with the uncertain values at their middles alone, the law follows
// the best value for the nominal machine, which is not the best for the
// worst machine: where the peak sits on the crossing of two legs' forces,
// a tolerance on the cutting force moves the crossing, and a law on the
// nominal one peaks 0.3 % above the best (the milling example with +-10 % on
// the force). So each step gets a few scenarios: the middles, and for each
// term of the objective that comes near the largest, the corner of the
// uncertain ranges where its magnitude grows (by its gradient's signs; for a
// term in abs that changes sign over the uncertain ranges, both corners,
// since either sign may be the worst), found at the step's middle instant
// and the value best for the nominal objective in each admissible box. A
// cost is the largest over the scenarios of the steps that hold its
// instant: every scenario is a real point of the uncertain ranges, so a cost
// never exceeds the true worst case it estimates. The law is certified
// afterwards, whatever the estimates.
// Unit tests: tests/optimizer/test_scenarios.cpp.
#pragma once

#include "optimizer/free_boxes.hpp"
#include "optimizer/optimizer.hpp"

#include <cstddef>
#include <span>
#include <vector>

namespace ivm::opt {

struct Run;

class Scenarios {
 public:
  // One point of every variable (time and free values are overwritten when
  // a cost is estimated).
  using Point = std::vector<double>;

  Scenarios() = default;
  // The steps' ends (in time order) and their scenarios, one list per step.
  Scenarios(std::vector<Interval> times, std::vector<std::vector<Point>> per_step);

  // The scenarios of the steps whose time (ends included) holds t; none
  // outside every step.
  std::vector<std::span<const Point>> at(double t) const;
  std::size_t steps() const { return per_step_.size(); }
  const std::vector<Point>& of_step(std::size_t k) const { return per_step_[k]; }

 private:
  std::vector<Interval> times_;
  std::vector<std::vector<Point>> per_step_;
};

// The scenarios of each step (on the threads): the middles of the uncertain
// ranges, and the corners of the terms within 5 % of the largest at the
// step's middle instant and, in each admissible box, the value best for the
// objective at the middles (the best of a lattice of 32, refined by golden
// section); each corner at ends of the uncertain ranges' inner enclosures
// (real values).
// Without an objective or uncertain values: the middles alone.
Scenarios worst_scenarios(const Run& run, const std::vector<StepResult>& steps);

}  // namespace ivm::opt
