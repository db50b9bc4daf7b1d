// The witness finder: candidate points of a box (midpoint, first-order worst
// corners, time ends, NLopt-refined points), certified by interval evaluation
// at the point, and certified sign changes for `!= 0`. As Ibex's certifying
// loup finder wraps an unsafe one, the NLopt refiner only proposes points:
// nothing it returns counts until evaluate_point has certified it.
//
// Every function returns what it found as a value; nothing is recorded.
// Unit tests: tests/verifier/test_witness_finder.cpp.
#pragma once

#include "verifier/bounders.hpp"
#include "verifier/model.hpp"
#include "verifier/policy.hpp"
#include "verifier/verifier.hpp"

#include <optional>
#include <vector>

namespace ivm::steps {

// Certified evaluation at a point: `point` must be a degenerate box (a
// variable whose real domain is a single non-double keeps its enclosure).
struct PointValue {
  Enclosure at;
  Judgement judgement = Judgement::Undecided;  // Violated: a certified counterexample
  bool undefined = false;                      // the expression has no value there
  int sign = 0;                                // != 0: +1 / -1 when the value's sign is certain
};
PointValue evaluate_point(const Problem& p, const ConstraintModel& m, const Box& point, Workspace& ws);

// A certified counterexample and what it says.
struct Found {
  Witness witness;
  std::optional<Side> broken;  // the bound it breaks; none for `!= 0` / undefined
  double excess = 0;    // certified distance beyond that bound (inf when undefined)
  // Instants where the constraint is known to fail: the point's instant, or
  // the time range between a sign change's two points (which holds a zero).
  // Empty for a sign change inside a box: the box's time range holds the zero.
  std::optional<TimeRange> instants;
};

class WitnessFinder {
 public:
  WitnessFinder(const Problem& p, const ConstraintModel& m, const SearchPolicy& policy, Workspace& ws)
      : problem_(p), model_(m), constraint_(*m.c), policy_(policy), ws_(ws) {}

  // Certifies the point x (clamped into the inner domain). `value` and
  // `where` receive the point's evaluation and box, found or not.
  std::optional<Found> certify(const std::vector<double>& x, PointValue* value = nullptr, Box* where = nullptr);

  // The cheap candidates of a box: its midpoint, the time ends, the
  // first-order worst corners from the gradient `g` (over m.vars) on every
  // side the enclosure `en` leaves open; where some operation may be
  // undefined, the box's corners; for `!= 0`, a certified sign change
  // between two candidates on a box where the expression is continuous.
  std::optional<Found> at_candidates(const Box& box, const std::vector<double>& mid, const std::vector<Interval>& g,
                                     const Enclosure& en);

  // NLopt refinement of the worst point of a leaf box on each side of a
  // bound, then certification there.
  std::optional<Found> refined(const Box& box, const std::vector<Interval>& g);

  // `!= 0` on a box left at the resolution `resolution`: a zero may sit
  // exactly on one of its time ends, where no sign can be certified. The box
  // is widened in time beyond both ends; a sign change between the ends of
  // the widened box, where the expression is proven continuous, proves a
  // zero inside it.
  std::optional<Found> sign_change_across(const Box& box, double resolution);

  // `!= 0`: a certified sign change between the two ends of the whole time
  // range of `domain`, where the expression is proven continuous.
  std::optional<Found> sign_change_over(const Box& domain);

  // Is the constraint violated at every instant of the time range of `box`,
  // with the uncertain values of the witness point `point`? (Bounds only.)
  bool proven_on_slab(const Box& box, const Box& point);

  // The corner of `box` where the expression is largest (Upper) or smallest
  // (Lower) to first order; time stays at the midpoint unless `move_time`.
  std::vector<double> corner(const Box& box, const std::vector<Interval>& g, Side side, bool move_time) const;

  // Do both points of a sign change lie in `box` (where continuity was
  // proven)? A witness coordinate is clamped into the inner domain, which can
  // move it out of a box thinner than the gap between the inner and outer
  // domains; the segment between the points must stay in the box.
  static bool both_inside(const Box& a, const Box& b, const Box& box);

 private:
  std::size_t time_var() const { return problem_.time_var; }
  Interval time_domain() const;
  Interval witness_coordinate(std::size_t var, double x) const;
  Box witness_box(const std::vector<double>& x) const;
  std::optional<Found> sign_change_between(double a, double b, const Box& box);

  const Problem& problem_;
  const ConstraintModel& model_;
  const Constraint& constraint_;
  const SearchPolicy& policy_;
  Workspace& ws_;
};

}  // namespace ivm::steps
