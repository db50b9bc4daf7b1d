#include "verifier/contractor.hpp"

#include <cmath>

namespace ivm::steps {

namespace {

// The values of the expression where HC4 removed points: those points
// satisfy the constraint, so their values lie outside the negated target.
Interval outside(const Interval& target) {
  if (std::isfinite(target.lo()) && !std::isfinite(target.hi())) return Interval(-Interval::inf(), target.lo());
  if (!std::isfinite(target.lo()) && std::isfinite(target.hi())) return Interval(target.hi(), Interval::inf());
  return Interval::entire();
}

bool shrunk(const Box& before, const Box& after, double ratio) {
  for (std::size_t i = 0; i < before.size(); ++i) {
    const double wb = before[i].width(), wa = after[i].width();
    if (wa < ratio * wb) return true;
  }
  return false;
}

}  // namespace

Contraction contract_negation(const Problem& p, const ConstraintModel& m, const Box& box, const Enclosure& en,
                              double shrink_ratio, Workspace& ws) {
  Contraction out;
  if (!en.defined) return out;
  const Constraint& c = *m.c;
  const Interval target = negated_target(c, en.expr, en.lo, en.hi);
  if (!std::isfinite(target.lo()) && !std::isfinite(target.hi())) return out;
  Box reduced = box;
  const bool left_over = contract(p.dag, c.expr, target, reduced, ws, m.expr_cone);
  const bool narrower = left_over && shrunk(box, reduced, shrink_ratio);
  if (!left_over || narrower) out.removed = intersect(en.expr, outside(target));
  if (!left_over) {
    out.result = Contraction::Result::Proven;
  } else if (narrower) {
    out.result = Contraction::Result::Shrunk;
    out.box = std::move(reduced);
  }
  return out;
}

}  // namespace ivm::steps
