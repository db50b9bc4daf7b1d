// Elementary functions with IEEE 1788 set-based semantics.
//
// Everything here runs inside the caller's RoundingUpward guard: a + b and
// a * b round up, and the "down" helpers get the downward rounding by negation
// (-((-a) - b) is a - b rounded down). libm is called in round-to-nearest and
// its result is widened by more than glibc's documented error (see
// docs/rounding.md for the bounds and the margin).
#include "core/interval.hpp"

#include <cstdint>

namespace ivm {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMax = std::numeric_limits<double>::max();
// Enclosures of pi and pi/2 (checked against MPFR in the tests).
constexpr double kPiLo = 0x1.921fb54442d18p+1, kPiHi = 0x1.921fb54442d19p+1;
constexpr double kHalfPiLo = 0x1.921fb54442d18p+0, kHalfPiHi = 0x1.921fb54442d19p+0;
// pi/2 = kP1 + kP2 + p3 with p3 in [kP3Lo, kP3Hi]; kP1 and kP2 have 33
// significant bits, so k * kP1 and k * kP2 are exact for |k| < 2^20.
constexpr double kP1 = 0x1.921fb544p+0, kP2 = 0x1.0b4611a6p-34;
constexpr double kP3Lo = 0x1.3198a2e037073p-69, kP3Hi = 0x1.3198a2e037074p-69;
constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;

inline double sub_dn(double a, double b) { return -((-a) + b); }
inline double mul_dn(double a, double b) { return -((-a) * b); }
inline double div_dn(double a, double b) { return -((-a) / b); }

// Margin for a libm result r: 4 ulps of r (glibc documents at most 2 for the
// functions used here on x86_64) plus a few subnormal ulps for results near 0.
inline double margin(double r) { return std::fabs(r) * 0x1p-50 + 0x1p-1072; }
// Lower / upper bounds from a libm value. A libm overflow (inf) of a finite
// true value still has a finite lower bound.
inline double widen_dn(double r) {
  if (r == kInf) return kMax;
  if (r == -kInf) return -kInf;
  return -((-r) + margin(r));
}
inline double widen_up(double r) {
  if (r == -kInf) return -kMax;
  if (r == kInf) return kInf;
  return r + margin(r);
}

// Calls a libm function in round-to-nearest. `volatile` keeps the call from
// being moved across the mode switches.
template <class F>
inline double nearest(F f, double x) {
  RoundingNearest n;
  volatile double r = f(x);
  return r;
}
inline double nearest2(double (*f)(double, double), double a, double b) {
  RoundingNearest n;
  volatile double r = f(a, b);
  return r;
}

double lib_sin(double x) { return std::sin(x); }
double lib_cos(double x) { return std::cos(x); }
double lib_tan(double x) { return std::tan(x); }
double lib_exp(double x) { return std::exp(x); }
double lib_log(double x) { return std::log(x); }
double lib_asin(double x) { return std::asin(x); }
double lib_acos(double x) { return std::acos(x); }
double lib_atan(double x) { return std::atan(x); }
double lib_atan2(double y, double x) { return std::atan2(y, x); }
double lib_sinh(double x) { return std::sinh(x); }
double lib_asinh(double x) { return std::asinh(x); }
double lib_cosh(double x) { return std::cosh(x); }
double lib_acosh(double x) { return std::acosh(x); }
double lib_tanh(double x) { return std::tanh(x); }
double lib_atanh(double x) { return std::atanh(x); }
double lib_pow(double x, double y) { return std::pow(x, y); }

// Bounds of the quadrant number floor(t / (pi/2)) of a finite double t.
// Returns false if |t| is too large for the exact reduction (then the caller
// gives the trivially safe answer). The remainder t - k pi/2 is enclosed with
// interval arithmetic on the three-part pi/2, so the sign test is rigorous.
struct Quadrant { std::int64_t lo, hi; };
bool quadrant(double t, Quadrant& q) {
  if (!(std::fabs(t) < 0x1p+19)) return false;
  // Nearest integer to t / (pi/2), |error| <= 1/2 + tiny, so |r| < pi/2 below.
  // (floor does not depend on the rounding mode; nearbyint would.)
  const double k = std::floor(t * kTwoOverPi + 0.5);
  using R = detail::Raw;
  const R kk(k, k, true);
  R r = R(t, t, true) - kk * R(kP1, kP1, true);
  r -= kk * R(kP2, kP2, true);
  r -= kk * R(kP3Lo, kP3Hi, true);
  // r encloses t - k pi/2; |r| < pi/2 because k is the rounded quotient.
  const auto ki = static_cast<std::int64_t>(k);
  if (r.lower() >= 0) q = {ki, ki};
  else if (r.upper() < 0) q = {ki - 1, ki - 1};
  else q = {ki - 1, ki};
  return true;
}

inline std::int64_t mod4(std::int64_t j) { return ((j % 4) + 4) % 4; }
// Is there a quadrant boundary j with j = r (mod 4) and lo < j <= hi?
bool boundary_in(std::int64_t lo, std::int64_t hi, int r) {
  for (std::int64_t j = lo + 1; j <= hi; ++j)
    if (mod4(j) == r) return true;
  return false;
}

// Shared by sin and cos: `maxb` / `minb` are the quadrant boundaries (mod 4)
// where the function reaches +1 / -1.
Interval periodic(const Interval& x, double (*f)(double), int maxb, int minb) {
  if (x.is_empty()) return x;
  Quadrant qa, qb;
  if (!x.is_bounded() || !quadrant(x.lo(), qa) || !quadrant(x.hi(), qb) || qb.hi - qa.lo >= 4)
    return Interval(-1.0, 1.0);
  const double fa = nearest(f, x.lo()), fb = nearest(f, x.hi());
  // f(0) (0 or 1) is exact; every other libm value is widened.
  const bool ea = x.lo() == 0, eb = x.hi() == 0;
  double lo = std::min(ea ? fa : widen_dn(fa), eb ? fb : widen_dn(fb));
  double hi = std::max(ea ? fa : widen_up(fa), eb ? fb : widen_up(fb));
  if (boundary_in(qa.lo, qb.hi, maxb)) hi = 1.0;
  if (boundary_in(qa.lo, qb.hi, minb)) lo = -1.0;
  return Interval(std::max(lo, -1.0), std::min(hi, 1.0));
}

// Integer power of a non-negative double, rounded up / down (binary powering;
// every partial product is non-negative, so rounding each one in the same
// direction bounds the exact power).
double pow_up(double x, unsigned n) {
  double r = 1.0, b = x;
  while (n) { if (n & 1u) r = r * b; n >>= 1; if (n) b = b * b; }
  return r;
}
double pow_dn(double x, unsigned n) {
  double r = 1.0, b = x;
  while (n) { if (n & 1u) r = mul_dn(r, b); n >>= 1; if (n) b = mul_dn(b, b); }
  return r;
}

}  // namespace

Interval sqr(const Interval& x) noexcept {
  if (x.is_empty()) return x;
  const double m = x.mig(), M = x.mag();
  return Interval(mul_dn(m, m), M * M);
}

Interval sqrt(const Interval& x) noexcept {
  if (x.is_empty() || x.hi() < 0) return Interval::empty();
  const double a = std::max(x.lo(), 0.0);
  // IEEE sqrt is correctly rounded in the current (upward) mode. For the lower
  // bound, the sign of fma(r, r, -a) is exactly the sign of r^2 - a.
  double lo = std::sqrt(a);
  if (std::fma(lo, lo, -a) > 0) lo = std::nextafter(lo, 0.0);
  return Interval(lo, std::sqrt(x.hi()));
}

Interval exp(const Interval& x) noexcept {
  if (x.is_empty()) return x;
  const double lo = x.lo() == 0 ? 1.0 : std::max(0.0, widen_dn(nearest(lib_exp, x.lo())));
  const double hi = x.hi() == 0 ? 1.0 : widen_up(nearest(lib_exp, x.hi()));
  return Interval(lo, hi);
}

Interval log(const Interval& x) noexcept {
  if (x.is_empty() || x.hi() <= 0) return Interval::empty();
  const double lo = x.lo() <= 0 ? -kInf : (x.lo() == 1 ? 0.0 : widen_dn(nearest(lib_log, x.lo())));
  const double hi = x.hi() == 1 ? 0.0 : widen_up(nearest(lib_log, x.hi()));
  return Interval(lo, hi);
}

// sin reaches +1 at the boundary into quadrant 1 (pi/2) and -1 at the one
// into quadrant 3 (-pi/2); cos at 0 (quadrant 0) and pi (quadrant 2).
Interval sin(const Interval& x) noexcept {
  if (x.lo() == 0 && x.hi() == 0) return Interval(0.0);
  return periodic(x, lib_sin, 1, 3);
}
Interval cos(const Interval& x) noexcept {
  if (x.lo() == 0 && x.hi() == 0) return Interval(1.0);
  return periodic(x, lib_cos, 0, 2);
}

Interval tan(const Interval& x) noexcept {
  if (x.is_empty()) return x;
  if (x.lo() == 0 && x.hi() == 0) return Interval(0.0);
  if (!inside_domain_tan(x)) return Interval::entire();
  // No pole inside: tan is increasing on x.
  const double lo = x.lo() == 0 ? 0.0 : widen_dn(nearest(lib_tan, x.lo()));
  const double hi = x.hi() == 0 ? 0.0 : widen_up(nearest(lib_tan, x.hi()));
  return Interval(lo, hi);
}

bool inside_domain_tan(const Interval& x) noexcept {
  if (x.is_empty() || !x.is_bounded()) return false;
  Quadrant qa, qb;
  if (!quadrant(x.lo(), qa) || !quadrant(x.hi(), qb)) return false;
  // Poles sit on the odd quadrant boundaries.
  return qb.hi - qa.lo < 2 && !boundary_in(qa.lo, qb.hi, 1) && !boundary_in(qa.lo, qb.hi, 3);
}

Interval asin(const Interval& x) noexcept {
  const Interval d = intersect(x, Interval(-1.0, 1.0));
  if (d.is_empty()) return d;
  const double lo = d.lo() == 0 ? 0.0 : widen_dn(nearest(lib_asin, d.lo()));
  const double hi = d.hi() == 0 ? 0.0 : widen_up(nearest(lib_asin, d.hi()));
  return Interval(std::max(lo, -kHalfPiHi), std::min(hi, kHalfPiHi));
}

Interval acos(const Interval& x) noexcept {
  const Interval d = intersect(x, Interval(-1.0, 1.0));
  if (d.is_empty()) return d;
  const double lo = d.hi() == 1 ? 0.0 : widen_dn(nearest(lib_acos, d.hi()));
  const double hi = d.lo() == 1 ? 0.0 : widen_up(nearest(lib_acos, d.lo()));
  return Interval(std::max(lo, 0.0), std::min(hi, kPiHi));
}

Interval atan(const Interval& x) noexcept {
  if (x.is_empty()) return x;
  const double lo = x.lo() == 0 ? 0.0 : widen_dn(nearest(lib_atan, x.lo()));
  const double hi = x.hi() == 0 ? 0.0 : widen_up(nearest(lib_atan, x.hi()));
  return Interval(std::max(lo, -kHalfPiHi), std::min(hi, kHalfPiHi));
}

// sinh and asinh are increasing and odd, 0 at 0 (exact); an overflowed
// libm sinh keeps a finite bound on the inner side (widen_dn / widen_up).
Interval sinh(const Interval& x) noexcept {
  if (x.is_empty()) return x;
  const double lo = x.lo() == 0 ? 0.0 : widen_dn(nearest(lib_sinh, x.lo()));
  const double hi = x.hi() == 0 ? 0.0 : widen_up(nearest(lib_sinh, x.hi()));
  return Interval(lo, hi);
}

Interval asinh(const Interval& x) noexcept {
  if (x.is_empty()) return x;
  const double lo = x.lo() == 0 ? 0.0 : widen_dn(nearest(lib_asinh, x.lo()));
  const double hi = x.hi() == 0 ? 0.0 : widen_up(nearest(lib_asinh, x.hi()));
  return Interval(lo, hi);
}

// cosh is even, decreasing then increasing, with its minimum cosh(0) = 1:
// [cosh(mig x), cosh(mag x)], never below 1.
Interval cosh(const Interval& x) noexcept {
  if (x.is_empty()) return x;
  const double m = x.mig(), M = x.mag();
  const double lo = m == 0 ? 1.0 : std::max(1.0, widen_dn(nearest(lib_cosh, m)));
  const double hi = M == 0 ? 1.0 : widen_up(nearest(lib_cosh, M));
  return Interval(lo, hi);
}

// acosh on the part of x in [1, inf): increasing, acosh(1) = 0.
Interval acosh(const Interval& x) noexcept {
  const Interval d = intersect(x, Interval(1.0, kInf));
  if (d.is_empty()) return d;
  const double lo = d.lo() == 1 ? 0.0 : std::max(0.0, widen_dn(nearest(lib_acosh, d.lo())));
  const double hi = d.hi() == 1 ? 0.0 : widen_up(nearest(lib_acosh, d.hi()));
  return Interval(lo, hi);
}

// tanh is increasing and odd, 0 at 0 (exact), with values in (-1, 1):
// clamped to [-1, 1], the closure (tanh over [0, inf] is [0, 1]).
Interval tanh(const Interval& x) noexcept {
  if (x.is_empty()) return x;
  const double lo = x.lo() == 0 ? 0.0 : std::max(-1.0, widen_dn(nearest(lib_tanh, x.lo())));
  const double hi = x.hi() == 0 ? 0.0 : std::min(1.0, widen_up(nearest(lib_tanh, x.hi())));
  return Interval(lo, hi);
}

// atanh on the part of x in (-1, 1): increasing, unbounded towards -1 and 1,
// empty when x has no point inside (atanh(+-1) is undefined).
Interval atanh(const Interval& x) noexcept {
  if (x.is_empty() || x.hi() <= -1 || x.lo() >= 1) return Interval::empty();
  const double lo = x.lo() <= -1 ? -kInf : x.lo() == 0 ? 0.0 : widen_dn(nearest(lib_atanh, x.lo()));
  const double hi = x.hi() >= 1 ? kInf : x.hi() == 0 ? 0.0 : widen_up(nearest(lib_atanh, x.hi()));
  return Interval(lo, hi);
}

namespace {
// atan2 over one closed quadrant piece [ylo, yhi] x [xlo, xhi] whose zero
// bounds carry the piece's sign (so libm picks the right side of the cut).
// On each quadrant atan2 is monotone in y and in x, so the extremes are at
// two corners; if a corner is the excluded origin, the piece is a segment of
// an axis and its other end gives the (constant) angle.
// Enclosure of atan2 at one corner; the axis angles are known exactly.
Interval corner(double y, double x) {
  const Interval pi_i(kPiLo, kPiHi), half(kHalfPiLo, kHalfPiHi);
  if (y == 0) return std::signbit(x) ? (std::signbit(y) ? -pi_i : pi_i) : Interval(0.0);
  if (x == 0) return y > 0 ? half : -half;
  const double a = nearest2(lib_atan2, y, x);
  return Interval(std::max(widen_dn(a), -kPiHi), std::min(widen_up(a), kPiHi));
}

Interval atan2_piece(double ylo, double yhi, double xlo, double xhi, bool ypos, bool xpos) {
  const bool y0 = ylo == 0 && yhi == 0, x0 = xlo == 0 && xhi == 0;
  if (y0 && x0) return Interval::empty();
  double miny, minx, maxy, maxx;
  if (ypos && xpos) { miny = ylo; minx = xhi; maxy = yhi; maxx = xlo; }
  else if (ypos) { miny = yhi; minx = xhi; maxy = ylo; maxx = xlo; }
  else if (!xpos) { miny = yhi; minx = xlo; maxy = ylo; maxx = xhi; }
  else { miny = ylo; minx = xlo; maxy = yhi; maxx = xhi; }
  auto fix = [&](double& cy, double& cx) {
    if (cy == 0 && cx == 0) {  // origin corner: move along the non-degenerate axis
      if (x0) cy = (cy == ylo) ? yhi : ylo;
      else cx = (cx == xlo) ? xhi : xlo;
    }
  };
  fix(miny, minx);
  fix(maxy, maxx);
  return Interval(corner(miny, minx).lo(), corner(maxy, maxx).hi());
}
}  // namespace

Interval atan2(const Interval& y, const Interval& x) noexcept {
  if (x.is_empty() || y.is_empty()) return Interval::empty();
  Interval r = Interval::empty();
  // The set y = 0 belongs to the upper pieces (atan2(0, x < 0) = pi); the
  // lower pieces take y < 0 only, approached as y -> -0 (angles near -pi).
  const bool has_yp = y.hi() >= 0, has_yn = y.lo() < 0;
  const bool has_xp = x.hi() >= 0, has_xn = x.lo() <= 0;
  const double ypl = std::max(y.lo(), 0.0), yph = y.hi();
  const double ynl = y.lo(), ynh = std::min(y.hi(), -0.0);
  const double xpl = std::max(x.lo(), 0.0), xph = x.hi();
  const double xnl = x.lo(), xnh = std::min(x.hi(), -0.0);
  auto nz = [](double v) { return v == 0 ? -0.0 : v; };  // force -0 on negative pieces
  auto pz = [](double v) { return v == 0 ? 0.0 : v; };
  if (has_yp && has_xp) r = hull(r, atan2_piece(pz(ypl), pz(yph), pz(xpl), pz(xph), true, true));
  if (has_yp && has_xn) r = hull(r, atan2_piece(pz(ypl), pz(yph), nz(xnl), nz(xnh), true, false));
  if (has_yn && has_xn) r = hull(r, atan2_piece(nz(ynl), nz(ynh), nz(xnl), nz(xnh), false, false));
  if (has_yn && has_xp) r = hull(r, atan2_piece(nz(ynl), nz(ynh), pz(xpl), pz(xph), false, true));
  return r;
}

Interval abs(const Interval& x) noexcept {
  if (x.is_empty()) return x;
  return Interval(x.mig(), x.mag());
}

Interval min(const Interval& a, const Interval& b) noexcept {
  if (a.is_empty() || b.is_empty()) return Interval::empty();
  return Interval(std::min(a.lo(), b.lo()), std::min(a.hi(), b.hi()));
}

Interval max(const Interval& a, const Interval& b) noexcept {
  if (a.is_empty() || b.is_empty()) return Interval::empty();
  return Interval(std::max(a.lo(), b.lo()), std::max(a.hi(), b.hi()));
}

Interval pow(const Interval& x, const Interval& y) noexcept {
  const Interval xs = intersect(x, Interval(0.0, kInf));
  if (xs.is_empty() || y.is_empty()) return Interval::empty();
  if (xs.hi() == 0) {  // only x = 0, defined for y > 0
    return y.hi() > 0 ? Interval(0.0) : Interval::empty();
  }
  if (y.lo() == 0 && y.hi() == 0) return Interval(1.0);
  // y log x is bilinear in (y, log x): the extremes of x^y are at the corners
  // (libm's pow(0, y) and pow(inf, y) give the right limits there).
  double lo = kInf, hi = -kInf;
  // +0, never -0: libm gives pow(-0, -1) = -inf.
  const double xlo = xs.lo() == 0 ? 0.0 : xs.lo();
  for (double xc : {xlo, xs.hi()})
    for (double yc : {y.lo(), y.hi()}) {
      const double v = nearest2(lib_pow, xc, yc);
      // Exactly known: 0^y, inf^y, 1^y, x^0, x^1 and the limits at y = +-inf.
      const bool exact = xc == 0 || xc == kInf || xc == 1 || yc == 0 || yc == 1 || std::isinf(yc);
      lo = std::min(lo, exact ? (v == kInf ? kMax : v) : widen_dn(v));
      hi = std::max(hi, exact ? v : widen_up(v));
    }
  // 0 at x = 0 only counts if some y > 0 (it is in the closure anyway).
  return Interval(std::max(lo, 0.0), hi);
}

// The domain pow implements: x > 0, or x = 0 with y > 0 (0^y = 0).
bool inside_domain_pow(const Interval& x, const Interval& y) noexcept {
  if (x.is_empty() || y.is_empty()) return false;
  return x.lo() > 0 || (x.lo() >= 0 && y.lo() > 0);
}

Interval pown(const Interval& x, int n) noexcept {
  if (x.is_empty()) return x;
  if (n == 0) return Interval(1.0);
  if (n == 1) return x;
  const unsigned m = n > 0 ? static_cast<unsigned>(n) : 0u - static_cast<unsigned>(n);
  const bool even = (m % 2u) == 0;
  if (n > 0) {
    if (even) return Interval(pow_dn(x.mig(), m), pow_up(x.mag(), m));
    // odd: increasing; (-a)^m = -(a^m)
    const double lo = x.lo() >= 0 ? pow_dn(x.lo(), m) : -pow_up(-x.lo(), m);
    const double hi = x.hi() >= 0 ? pow_up(x.hi(), m) : -pow_dn(-x.hi(), m);
    return Interval(lo, hi);
  }
  // n < 0: x^n = 1 / x^m over x without 0. Both 1/(x^m) and (1/x)^m are
  // rigorous bounds; the first is tighter in general (fewer roundings), the
  // second does not stop at 1/DBL_MAX when x^m overflows. Take the better.
  if (x.lo() == 0 && x.hi() == 0) return Interval::empty();
  auto inv_up = [m](double p) {  // p >= 0
    return p == 0 ? kInf : std::min(1.0 / pow_dn(p, m), pow_up(1.0 / p, m));
  };
  auto inv_dn = [m](double p) {
    return std::max(div_dn(1.0, pow_up(p, m)), pow_dn(div_dn(1.0, p), m));
  };
  if (even) return Interval(inv_dn(x.mag()), inv_up(x.mig()));
  if (x.lo() < 0 && x.hi() > 0) return Interval::entire();
  if (x.lo() >= 0) return Interval(inv_dn(x.hi()), inv_up(x.lo()));  // decreasing
  // x <= 0: x^n = -(1/|x|)^m, decreasing in x
  return Interval(-inv_up(-x.hi()), -inv_dn(-x.lo()));
}

Interval sign(const Interval& x) noexcept {
  if (x.is_empty()) return x;
  const double lo = x.lo() > 0 ? 1.0 : (x.lo() < 0 ? -1.0 : 0.0);
  const double hi = x.hi() < 0 ? -1.0 : (x.hi() > 0 ? 1.0 : 0.0);
  return Interval(lo, hi);
}

bool inside_domain_sqrt(const Interval& x) noexcept { return x.lo() >= 0; }
bool inside_domain_log(const Interval& x) noexcept { return x.lo() > 0; }
bool inside_domain_asin(const Interval& x) noexcept { return x.lo() >= -1 && x.hi() <= 1; }
bool inside_domain_div(const Interval& d) noexcept { return !d.is_empty() && !d.contains_zero(); }

}  // namespace ivm
