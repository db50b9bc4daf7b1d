#include "verifier/contractor.hpp"

#include "core/projections.hpp"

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

// What a contraction of `box` to `reduced` (or to nothing: !left_over)
// says: proven, shrunk by more than the ratio, or unchanged; with the values
// of the removed points.
Contraction outcome(const Box& box, Box reduced, bool left_over, const Interval& expr, const Interval& target,
                    double shrink_ratio) {
  Contraction out;
  const bool narrower = left_over && shrunk(box, reduced, shrink_ratio);
  if (!left_over || narrower) out.removed = intersect(expr, outside(target));
  if (!left_over) {
    out.result = Contraction::Result::Proven;
  } else if (narrower) {
    out.result = Contraction::Result::Shrunk;
    out.box = std::move(reduced);
  }
  return out;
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
  return outcome(box, std::move(reduced), left_over, en.expr, target, shrink_ratio);
}

Contraction contract_mean_value(const Problem& p, const ConstraintModel& m, const Box& box, const Enclosure& en,
                                const std::vector<Interval>& gradient, double shrink_ratio, Workspace& ws) {
  Contraction out;
  if (!en.defined || !en.continuous || gradient.size() != m.vars.size()) return out;
  const Constraint& c = *m.c;
  const Interval target = negated_target(c, en.expr, en.lo, en.hi);
  if (!std::isfinite(target.lo()) && !std::isfinite(target.hi())) return out;
  const std::vector<double> mid = midpoint(box);
  Box centre(mid.size());
  for (std::size_t i = 0; i < mid.size(); ++i) centre[i] = Interval(mid[i]);
  const Enclosure at_mid = natural(p, m, centre, ws);
  if (!at_mid.defined || at_mid.expr.is_empty()) return out;
  Box reduced = box;
  bool left_over = true;
  {
    RoundingUpward up;
    // d_j = x_j - c_j over the box, and the sum of g_j d_j.
    std::vector<Interval> d(m.vars.size());
    for (std::size_t j = 0; j < m.vars.size(); ++j) d[j] = box[m.vars[j]] - Interval(mid[m.vars[j]]);
    for (std::size_t k = 0; k < m.vars.size() && left_over; ++k) {
      if (box[m.vars[k]].is_degenerate() || gradient[k].is_empty()) continue;
      // g_k d_k must lie in target - f(c) - sum_{j != k} g_j d_j.
      Interval rest = target - at_mid.expr;
      for (std::size_t j = 0; j < m.vars.size(); ++j)
        if (j != k) rest = rest - gradient[j] * d[j];
      Interval g = gradient[k];
      if (!bwd_mul(rest, g, d[k])) {
        left_over = false;
        break;
      }
      Interval& x = reduced[m.vars[k]];
      x = intersect(x, d[k] + Interval(mid[m.vars[k]]));
      if (x.is_empty()) left_over = false;
    }
  }
  return outcome(box, std::move(reduced), left_over, en.expr, target, shrink_ratio);
}

}  // namespace ivm::steps
