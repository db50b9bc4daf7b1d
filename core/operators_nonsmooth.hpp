// The operator table (core/operators.hpp), the operators that are not
// differentiable everywhere: abs, sign, min and max, and kink and jump, which
// diff() builds for their derivatives (docs/language.md, "Kinks"). Include
// core/operators.hpp, not this header.
#pragma once

#include "core/interval.hpp"
#include "core/operator_base.hpp"
#include "core/projections.hpp"

#include <cmath>
#include <limits>

namespace ivm::ops {

struct Abs : UnaryOp {
  static constexpr const char* name = "abs";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.mul(d.unary(Op::Kink, a), da);  // the one-sided derivatives (Kink)
  }
  static Interval forward(const Interval& a) noexcept { return ivm::abs(a); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    fa = a.lo() > 0 ? Interval(1.0) : a.hi() < 0 ? -Interval(1.0) : Interval(-1.0, 1.0);
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_abs(y, a); }
  static double point(double a) noexcept { return std::fabs(a); }
};

// sign: -1, 0 or 1; jumps at 0.
struct Sign : UnaryOp {
  static constexpr const char* name = "sign";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.guard(d.cst(0.0), d.div(d.cst(1.0), a));  // 0, undefined at 0 where sign jumps
  }
  static Interval forward(const Interval& a) noexcept { return ivm::sign(a); }
  static bool continuous(const Interval& a) noexcept { return !a.contains_zero(); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    if (a.contains_zero()) return false;
    fa = Interval(0.0);  // zero derivative away from 0
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_sign(y, a); }
  static double point(double a) noexcept { return a > 0 ? 1.0 : a < 0 ? -1.0 : 0.0; }
};

// min and max: where neither argument certainly wins, the generalised
// derivative is a convex combination.
inline bool winner_partials(bool a_wins, bool b_wins, Interval& fa, Interval& fb) noexcept {
  if (a_wins) {
    fa = Interval(1.0);
    fb = Interval(0.0);
  } else if (b_wins) {
    fa = Interval(0.0);
    fb = Interval(1.0);
  } else {
    fa = Interval(0.0, 1.0);
    fb = Interval(0.0, 1.0);
  }
  return true;
}

struct Min : BinaryOp {
  static constexpr const char* name = "min";
  static constexpr Spelling spelling = Spelling::Fold;
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, [[maybe_unused]] N b, N da, N db) {
    return d.sub(d.mul(d.cst(0.5), d.add(da, db)),
                 d.mul(d.mul(d.cst(0.5), d.unary(Op::Kink, d.sub(a, b))), d.sub(da, db)));
  }
  static Interval forward(const Interval& a, const Interval& b) noexcept { return ivm::min(a, b); }
  static bool partials(const Interval& a, const Interval& b, const Interval&, Interval& fa, Interval& fb) noexcept {
    return winner_partials(a.hi() < b.lo(), b.hi() < a.lo(), fa, fb);
  }
  static bool backward(const Interval& y, Interval& a, Interval& b) noexcept { return bwd_min(y, a, b); }
  // fmin(a, b) as glibc computes it: b when a == b (min(0, -0) = -0), the
  // other argument when one is NaN; spelled out, since the compiler may swap
  // the arguments of the (commutative) std::fmin.
  static double point(double a, double b) noexcept { return a < b || std::isnan(b) ? a : b; }
};

struct Max : BinaryOp {
  static constexpr const char* name = "max";
  static constexpr Spelling spelling = Spelling::Fold;
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, [[maybe_unused]] N b, N da, N db) {
    return d.add(d.mul(d.cst(0.5), d.add(da, db)),
                 d.mul(d.mul(d.cst(0.5), d.unary(Op::Kink, d.sub(a, b))), d.sub(da, db)));
  }
  static Interval forward(const Interval& a, const Interval& b) noexcept { return ivm::max(a, b); }
  static bool partials(const Interval& a, const Interval& b, const Interval&, Interval& fa, Interval& fb) noexcept {
    return winner_partials(a.lo() > b.hi(), b.lo() > a.hi(), fa, fb);
  }
  static bool backward(const Interval& y, Interval& a, Interval& b) noexcept { return bwd_max(y, a, b); }
  static double point(double a, double b) noexcept { return a > b || std::isnan(b) ? a : b; }  // as Min's
};

// ---- kinks: the derivatives of abs, min and max --------------------------------------
// Not functions of the spec language: diff() builds them. Where x = 0 the
// derivative of abs(x) has two one-sided values, -x' and x', and a bound on
// it must hold for both (docs/language.md, "Kinks"). kink(x) is the sign
// that gives them, "seen from within" a box: over a box where x >= 0 it is
// 1, even where x = 0 at the box's end (abs(x) = x on the box, so x' is the
// one-sided derivative there from inside the box; the other side's is the
// neighbouring box's, where x <= 0), likewise -1 where x <= 0, and [-1, 1]
// where x takes both signs or is 0 at a single point. At a point where x = 0
// exactly both one-sided values are in the enclosure; where the enclosure of
// a point is [0, e] (a rounding) 1 gives x' either way: the derivative if
// x > 0, one of the two one-sided ones if x = 0. So a witness is always a
// one-sided value, never the mean of two (which may satisfy a bound, such as
// |x'| >= 0.5, that neither one-sided value breaks).
inline Interval kink_sign(const Interval& x) noexcept {
  if (x.is_empty()) return x;
  if (x.lo() >= 0 && x.hi() > 0) return Interval(1.0);
  if (x.hi() <= 0 && x.lo() < 0) return Interval(-1.0);
  return Interval(-1.0, 1.0);
}
// Is kink(x) one sign over the whole box (seen from within)?
inline bool kink_constant(const Interval& x) noexcept {
  return (x.lo() >= 0 && x.hi() > 0) || (x.hi() <= 0 && x.lo() < 0);
}

struct Kink : UnaryOp {
  static constexpr const char* name = "kink";
  static constexpr Spelling spelling = Spelling::Syntax;
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, N a, N da) {
    return d.binary(Op::Jump, a, da);  // 0, undefined where the first derivative jumps
  }
  static Interval forward(const Interval& a) noexcept { return kink_sign(a); }
  static bool continuous(const Interval& a) noexcept { return kink_constant(a); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    if (!kink_constant(a)) return false;
    fa = Interval(0.0);
    return true;
  }
  // Its values are -1 and 1: a target without 1 leaves the points where
  // x <= 0, one without -1 those where x >= 0 (x = 0 has both).
  static bool backward(const Interval& y, Interval& a) noexcept {
    const bool plus = y.contains(1.0), minus = y.contains(-1.0);
    if (!plus && !minus) return false;
    if (!plus) a = intersect(a, Interval(-Interval::inf(), 0.0));
    if (!minus) a = intersect(a, Interval(0.0, Interval::inf()));
    return !a.is_empty();
  }
  static double point(double a) noexcept { return a > 0 ? 1.0 : a < 0 ? -1.0 : 0.0; }
};

// jump(x, x'): the derivative of kink(x) times what it multiplies, the term
// of a second derivative that a kink adds: 0 where the first derivative does
// not jump, undefined where it does (x = 0 and x' != 0: the speed changes at
// an instant, the acceleration there is no number). Unlike kink this is a
// property of the instant, not of a side: a box whose end is such an
// instant holds it, so the term is 0 only where x cannot vanish, or where
// x' = 0 (x touches 0 without crossing); elsewhere it is [0, 0] and partly
// undefined: nothing is proven there, and a witness needs a point where the
// jump is certain (x = [0, 0], x' away from 0).
inline bool jump_defined(const Interval& x, const Interval& dx) noexcept {
  return !x.contains_zero() || (dx.lo() == 0 && dx.hi() == 0);
}
struct Jump : BinaryOp {
  static constexpr const char* name = "jump";
  static constexpr Spelling spelling = Spelling::Syntax;
  template <class D, class N>
  static N derive(D& d, N y, [[maybe_unused]] N a, [[maybe_unused]] N b, [[maybe_unused]] N da,
                  [[maybe_unused]] N db) {
    return d.guard(d.cst(0.0), y);  // 0 where it is defined
  }
  static Interval forward(const Interval& a, const Interval& b) noexcept {
    if (a.is_empty() || b.is_empty()) return Interval::empty();
    if (a.lo() == 0 && a.hi() == 0 && !b.contains_zero()) return Interval::empty();
    return Interval(0.0);
  }
  static bool defined(const Interval& a, const Interval& b) noexcept { return jump_defined(a, b); }
  static bool continuous(const Interval& a, const Interval& b) noexcept { return jump_defined(a, b); }
  static bool partials(const Interval& a, const Interval& b, const Interval&, Interval& fa, Interval& fb) noexcept {
    if (!jump_defined(a, b)) return false;
    fa = fb = Interval(0.0);
    return true;
  }
  static bool backward(const Interval& y, Interval& a, Interval& b) noexcept {
    return y.contains_zero() && !forward(a, b).is_empty();
  }
  static double point(double a, double b) noexcept {
    return a == 0 && b != 0 ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  }
};

}  // namespace ivm::ops
