// Phase 5 of optimize: proven lower bounds of the best worst case any law
// can have, and the seed's decision to alpha. At one instant of a step and
// one real point of the uncertain ranges, every law passes through some free
// value, so its worst case is at least the objective there: a best-first
// branch and bound over the boxes of free values gives the smallest such
// value over the boxes no constraint excludes at that point. With the law's
// certified peak P, the decision then tries to prove that no admissible law
// peaks below P - alpha (more instants, the worst corners of the uncertain
// values, a larger budget) on the steps whose bound reaches P - alpha.
// Unit tests: tests/optimizer/test_lower_bound.cpp.
#pragma once

#include "core/law.hpp"
#include "optimizer/objective.hpp"
#include "optimizer/optimizer.hpp"
#include "optimizer/run.hpp"

#include <cstddef>
#include <vector>

namespace ivm::opt {

// A point of the uncertain values where a constraint comes closest to
// failing near a law's value (each end of its range where its expression
// grows towards a bound it has): an admissible law must satisfy the
// constraint there too, so a box of free values that fails it there is no
// admissible law's.
struct ConstraintCorner {
  const steps::ConstraintModel* model;
  Box at;
};
std::vector<ConstraintCorner> constraint_corners(const Problem& p,
                                                 const std::vector<steps::ConstraintModel>& constraints,
                                                 const Box& point, Workspace& ws);

// A proven lower bound of the worst case of the objective for any law, at
// one instant and one set of uncertain values: `point` holds them (every
// variable but the free ones a single value). Any law passes through some
// free value at that instant, and its worst case over the uncertain values
// is at least its value at `point` (or at a term's corner, `corners`); a
// box Q of free values where some constraint fails at `point` (or at one of
// `exclusions`) is no admissible law's (+inf). The smallest lower end of the
// objective over the boxes Q, by best-first branch and bound (the box with
// the smallest bound is split until that bound reaches `target`, or comes
// within `tolerance` of the values seen (with `until_target`, a quarter of
// the gap to the target once a value below it is seen), or `max_boxes`),
// bounds every admissible law's worst case from below. 0 without an
// objective.
struct LowerSearch {
  double target = Interval::inf();
  double tolerance = 0;
  std::size_t max_boxes = 128;
  bool until_target = false;
};
double best_lower(const Run& run, const Box& point, const LowerSearch& search, const std::vector<TermCorner>& corners,
                  const std::vector<ConstraintCorner>& exclusions, Workspace& ws);

// A real value of variable v's domain: x, or the nearest end of its inner
// enclosure (a point of a maximum may sit on an outer bound, a rounding
// outside the domain, where no law is bound to anything).
Interval real_value(const Problem& p, std::size_t v, double x);

// The point of a step's lower bound: the instant and uncertain values where
// the law's own worst case was found on the step (`at`, from its certified
// maximum), or, without one, the step's middle instant with the uncertain
// values at their midpoints; each a real value. The free variables keep
// their domains.
Box lower_point(const Problem& p, const Interval& step, const Box& at);

// The seed paper's decision to alpha, for the law as a whole: with the
// steps' certified bounds' largest P as the running best bound, prove that
// no admissible law has a peak below P - alpha, i.e. that at some instant of
// some step every admissible free value gives at least P - alpha at some
// uncertain values. Only the steps whose bound reaches P - alpha can hold
// such an instant; on each (the highest bounds first), the law's worst
// instant, then the step's ends and inner points, with the uncertain values
// of the law's worst case at their terms' and constraints' worst corners,
// and a larger budget. Stops as soon as one reaches P - alpha. Returns the
// steps' lower bounds, which only grow.
std::vector<double> decide_to_alpha(const Run& run, double alpha, const BoundLaw& law,
                                    const std::vector<Box>& peak_at, const std::vector<StepResult>& steps);

// The phase: each step's lower bound (at lower_point, to alpha / 4 within
// 128 boxes, wanted up to its bound minus alpha), then decide_to_alpha.
// Interrupted when the interrupt is seen at the end.
struct LowerBounds {
  PhaseEnd end;
  std::vector<double> best_lower;  // per step
};
LowerBounds lower_bounds(const Run& run, const std::vector<StepResult>& steps, const std::vector<Box>& peak_at,
                         double alpha, const BoundLaw& law);

// The decision for the law as a whole: its peak (the largest of the steps'
// certified bounds), the proven bound no admissible law's peak is below (the
// largest of the steps' lower bounds), and whether they are within alpha.
struct PeakDecision {
  double peak_law = -Interval::inf();
  double best_peak_lower = -Interval::inf();
  bool decided = false;
};
PeakDecision decide_peak(const std::vector<StepResult>& steps, double alpha);
// Is peak - lower <= alpha (rounded up)?
bool decided_to_alpha(double peak, double lower, double alpha);

}  // namespace ivm::opt
