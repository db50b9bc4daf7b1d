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

// Lower bounds of the objective's worst case over the uncertain values,
// valid for every value of a box of free values at once: the worst case is
// at least each term's magnitude at any real point of the uncertain ranges.
// worst_corners picks, for each term, the corner of the uncertain values
// (inside their inner enclosures) where its magnitude grows at `point` (by
// the signs of its gradient there), and keeps the terms whose value there
// comes within `share` of the largest (only they can be the maximum nearby).
struct TermCorner {
  std::size_t term;  // index in ObjectiveModel::terms
  Box at;            // `point` with the term's uncertain values at their corner
};
std::vector<TermCorner> worst_corners(const Problem& p, const ObjectiveModel& m, const Box& point, double share,
                                      Workspace& ws);
// The largest lower bound of the terms at their corners, with the free
// variables over `free_box` (one interval per entry of free_vars); -inf when
// none can be enclosed.
double corner_lower(const Problem& p, const ObjectiveModel& m, const std::vector<TermCorner>& corners,
                    const std::vector<std::size_t>& free_vars, const Box& free_box, Workspace& ws);

// A cheap estimate of the maximum over `box` (not certified): double
// evaluation at its midpoint and at `samples` instants along time with the
// other variables at their midpoints.
double estimate_maximum(const Problem& p, const ObjectiveModel& m, const Box& box, int samples, Workspace& ws);

}  // namespace ivm::opt
