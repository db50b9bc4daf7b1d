#include "verifier/range.hpp"

namespace ivm::steps {

bool reaches_a_bound(const Problem& p, const ConstraintModel& m, const Box& domain, const Interval& range,
                     Workspace& ws) {
  if (range.is_empty() || m.c->kind != Constraint::Kind::Bounds) return false;
  // Most bounds are constants: read them from the Dag rather than evaluate
  // the constraint again (a block of a G-code program is often decided in
  // one box, and this would double its work).
  const Constraint& c = *m.c;
  auto constant = [&](NodeId n) { return n != kNoNode && p.dag.node(n).op == Op::Const; };
  Interval lo = constant(c.lo) ? p.dag.node(c.lo).value : Interval::entire();
  Interval hi = constant(c.hi) ? p.dag.node(c.hi).value : Interval::entire();
  if ((c.lo != kNoNode && !constant(c.lo)) || (c.hi != kNoNode && !constant(c.hi))) {
    const Enclosure en = natural(p, m, domain, ws);
    if (!constant(c.lo)) lo = en.lo;
    if (!constant(c.hi)) hi = en.hi;
  }
  const bool upper = c.hi != kNoNode && !(range.hi() < hi.lo());
  const bool lower = c.lo != kNoNode && !(range.lo() > lo.hi());
  return upper || lower;
}

Interval tightened_range(const Problem& p, const ConstraintModel& m, const Box& domain, const Interval& range,
                         Workspace& ws, int slices) {
  const Interval time = domain[p.time_var];
  if (range.is_empty() || time.is_empty() || !time.is_bounded() || slices < 1) return range;
  Interval hull_of_slices = Interval::empty();
  std::vector<Interval> g;
  Box box = domain;
  double lo = time.lo();
  for (int k = 1; k <= slices; ++k) {
    // Consecutive slices share their ends, the first starts at the range's
    // start and the last ends at its end: together they cover it.
    const double hi = k == slices ? time.hi() : time.lo() + (time.hi() - time.lo()) * k / slices;
    box[p.time_var] = Interval(lo, std::max(lo, hi));
    lo = std::max(lo, hi);
    const Enclosure en = natural_with_gradient(p, m, box, ws, g);
    if (!en.defined || en.expr.is_empty()) return range;
    const Interval e = en.continuous ? mean_value(p, m, box, midpoint(box), g, en.expr, ws) : en.expr;
    hull_of_slices = hull(hull_of_slices, e);
  }
  const Interval tight = intersect(range, hull_of_slices);
  return tight.is_empty() ? range : tight;  // both enclose the same values: never empty unless rounding lies
}

}  // namespace ivm::steps
