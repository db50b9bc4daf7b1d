// The meaning of a constraint (declared in core/problem.hpp): when an
// enclosure proves it, refutes it, and what the negated constraint is.
#include "core/problem.hpp"

namespace ivm {

bool has_side(const Constraint& c, Side side) noexcept {
  if (c.kind != Constraint::Kind::Bounds) return false;
  return bound_node(c, side) != kNoNode;
}

// Upper side: expr <= H (expr < H when strict). It holds over the box when
// the largest value of e is below the smallest of H; it fails everywhere when
// the smallest value of e is beyond the largest of H. The lower side mirrors
// it: L <= expr (L < expr).
bool side_holds(const Constraint& c, Side side, const Interval& e, const Interval& bound) noexcept {
  if (!has_side(c, side)) return true;
  if (e.is_empty() || bound.is_empty()) return false;
  if (side == Side::Upper) return c.hi_strict ? e.hi() < bound.lo() : e.hi() <= bound.lo();
  return c.lo_strict ? e.lo() > bound.hi() : e.lo() >= bound.hi();
}

bool side_fails(const Constraint& c, Side side, const Interval& e, const Interval& bound) noexcept {
  if (!has_side(c, side)) return false;
  if (e.is_empty() || bound.is_empty()) return false;
  if (side == Side::Upper) return c.hi_strict ? e.lo() >= bound.hi() : e.lo() > bound.hi();
  return c.lo_strict ? e.hi() <= bound.lo() : e.hi() < bound.lo();
}

std::optional<Side> failing_side(const Constraint& c, const Interval& e, const Interval& L,
                                 const Interval& H) noexcept {
  if (side_fails(c, Side::Upper, e, H)) return Side::Upper;
  if (side_fails(c, Side::Lower, e, L)) return Side::Lower;
  return std::nullopt;
}

Judgement judge(const Constraint& c, const Interval& e, const Interval& L, const Interval& H) noexcept {
  if (e.is_empty()) return Judgement::Undecided;
  if (c.kind == Constraint::Kind::NotZero) {
    if (!e.contains_zero()) return Judgement::Satisfied;
    if (e.lo() == 0.0 && e.hi() == 0.0) return Judgement::Violated;
    return Judgement::Undecided;
  }
  if (failing_side(c, e, L, H)) return Judgement::Violated;
  if (side_holds(c, Side::Upper, e, H) && side_holds(c, Side::Lower, e, L)) return Judgement::Satisfied;
  return Judgement::Undecided;
}

Interval negated_target(const Constraint& c, const Interval& e, const Interval& L, const Interval& H) noexcept {
  if (c.kind == Constraint::Kind::NotZero) return Interval(0.0);
  const bool upper_open = !side_holds(c, Side::Upper, e, H);
  const bool lower_open = !side_holds(c, Side::Lower, e, L);
  // Where the upper side fails, expr > H >= H.lo (>= for strict): the
  // closed ray [H.lo, +inf) keeps every such point. Likewise (-inf, L.hi].
  if (upper_open && !lower_open && !H.is_empty()) return Interval(H.lo(), Interval::inf());
  if (lower_open && !upper_open && !L.is_empty()) return Interval(-Interval::inf(), L.hi());
  return Interval::entire();
}

Distance distance_beyond(Side side, const Interval& e, const Interval& bound) noexcept {
  RoundingUpward up;
  // Each end is one difference of two doubles, taken as degenerate intervals:
  // interval subtraction rounds the lower end downward and the upper end
  // upward. (Not e - bound as a whole: an undefined end, inf - inf, must not
  // empty the other one.)
  const bool upper = side == Side::Upper;
  const Interval least = upper ? Interval(e.lo()) - Interval(bound.hi()) : Interval(bound.lo()) - Interval(e.hi());
  const Interval most = upper ? Interval(e.hi()) - Interval(bound.lo()) : Interval(bound.hi()) - Interval(e.lo());
  return {least.lo(), most.hi()};
}

}  // namespace ivm
