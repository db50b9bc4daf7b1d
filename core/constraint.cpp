// The meaning of a constraint (declared in core/problem.hpp): when an
// enclosure proves it, refutes it, and what the negated constraint is.
#include "core/problem.hpp"

namespace ivm {

bool has_side(const Constraint& c, Side side) noexcept {
  if (c.kind != Constraint::Kind::Bounds) return false;
  return (side == Side::Upper ? c.hi : c.lo) != kNoNode;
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

Judgement judge(const Constraint& c, const Interval& e, const Interval& L, const Interval& H) noexcept {
  if (e.is_empty()) return Judgement::Undecided;
  if (c.kind == Constraint::Kind::NotZero) {
    if (!e.contains_zero()) return Judgement::Satisfied;
    if (e.lo() == 0.0 && e.hi() == 0.0) return Judgement::Violated;
    return Judgement::Undecided;
  }
  if (side_fails(c, Side::Upper, e, H) || side_fails(c, Side::Lower, e, L)) return Judgement::Violated;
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

double certified_excess(Side side, const Interval& e, const Interval& bound) noexcept {
  RoundingUpward up;
  // Interval subtraction rounds its lower end downward.
  const Interval d = side == Side::Upper ? Interval(e.lo()) - Interval(bound.hi())
                                         : Interval(bound.lo()) - Interval(e.hi());
  return d.lo();
}

}  // namespace ivm
