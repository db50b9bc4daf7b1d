// Certified bounds of the objective over boxes, from the verifier's
// bounders: the worst case (maximum) over a box of time x uncertain values,
// and lower bounds of the best worst case over boxes of free values.
#pragma once

#include "verifier/model.hpp"
#include "verifier/policy.hpp"

#include <cstddef>
#include <memory>
#include <vector>

namespace ivm::opt {

// The objective as a model the bounders take: a constraint `objective <= +inf`
// that is never judged, only enclosed.
// (Not copyable: the model points at its own constraint.) Without an
// objective in the problem, every bound is 0.
struct ObjectiveModel {
  explicit ObjectiveModel(const Problem& p);
  ObjectiveModel(const ObjectiveModel&) = delete;
  ObjectiveModel& operator=(const ObjectiveModel&) = delete;
  Constraint constraint;  // kind Bounds, no bound
  steps::ConstraintModel model;
  // The objective as the largest of smooth terms, max(t1, abs(t2), ...)
  // read off its top `max` and `abs` nodes (one term, the objective itself,
  // otherwise). A max over a box is the largest of the terms' maxima, and
  // each term has a tight gradient where the whole has only the hull of its
  // branches' (the largest leg force changes leg along a path).
  struct Term {
    Constraint constraint;  // the term's expression, inside its abs
    steps::ConstraintModel model;
    bool abs = false;
  };
  std::vector<std::unique_ptr<Term>> terms;
};

// The maximum of the objective over `box`: `upper` is a certified upper bound
// (every value at every point of the box is <= it), `lower` a certified lower
// bound (the value at some point, `at`, is >= it). Best-first branch and
// bound until upper - lower <= tolerance (0: 1e-3 of |lower|) or `max_boxes`
// boxes. Where the
// objective may be undefined, upper is +inf.
struct Maximum {
  double upper = Interval::inf();
  double lower = -Interval::inf();
  Box at;
  std::size_t boxes = 0;
};
Maximum maximise(const Problem& p, const ObjectiveModel& m, const Box& box, double tolerance, std::size_t max_boxes,
                 Workspace& ws);

// An enclosure of the objective over `box`, term by term, sharp on its lower
// side (entire where it may be undefined).
Interval enclose_objective(const Problem& p, const ObjectiveModel& m, const Box& box, Workspace& ws);

// A cheap estimate of the maximum over `box` (not certified): double
// evaluation at its midpoint and at `samples` instants along time with the
// other variables at their midpoints.
double estimate_maximum(const Problem& p, const ObjectiveModel& m, const Box& box, int samples, Workspace& ws);

}  // namespace ivm::opt
