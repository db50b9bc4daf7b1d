// Backward projections (HC4Revise). Every function contracts its arguments
// to a superset of { x in x : f(x) in y } using only rigorous forward
// operations (elementary.cpp) and outward-rounded arithmetic, so soundness
// reduces to the soundness of those. All run inside RoundingUpward.
#include "core/projections.hpp"

#include <algorithm>

namespace ivm {
namespace {

constexpr double kInf = Interval::inf();
constexpr double kPiHi = 0x1.921fb54442d19p+1, kPiLo = 0x1.921fb54442d18p+1;
constexpr double kHalfPiHi = 0x1.921fb54442d19p+0, kHalfPiLo = 0x1.921fb54442d18p+0;
// A periodic inverse is only unrolled over this many periods; wider arguments
// are kept whole (sound, and such boxes are bisected anyway).
constexpr double kMaxPeriods = 8;

bool keep(const Interval& a) { return !a.is_empty(); }

// a ∩ { t : t * b in y for some b in b } (1788 mulRevToPair, then the hull of
// the two pieces intersected with a).
Interval mul_rev(const Interval& b, const Interval& y, const Interval& a) {
  if (a.is_empty() || b.is_empty() || y.is_empty()) return Interval::empty();
  if (y.contains_zero() && b.contains_zero()) return a;  // t * 0 = 0 is in y for any t
  if (!b.contains_zero()) return intersect(a, y / b);
  // 0 in b but not in y: b = 0 gives nothing, the two signs give two pieces.
  Interval r = Interval::empty();
  if (b.lo() < 0) r = hull(r, intersect(a, y / Interval(b.lo(), 0.0)));
  if (b.hi() > 0) r = hull(r, intersect(a, y / Interval(0.0, b.hi())));
  return r;
}

// Lower / upper bounds of the m-th root of t >= 0 (m >= 1), each checked by
// a directed power so that a libm estimate never decides soundness.
// x^m for x >= 0 by binary powering (O(log m) products), rounded up / down:
// every partial product is non-negative, so rounding each one in the same
// direction bounds the exact power (as pown in elementary.cpp).
double pow_up_d(double x, unsigned m) {
  double r = 1.0, b = x;
  for (unsigned n = m; n != 0;) {
    if (n & 1u) r = r * b;
    n >>= 1;
    if (n) b = b * b;
  }
  return r;
}
double pow_dn_d(double x, unsigned m) {
  double r = 1.0, b = x;
  for (unsigned n = m; n != 0;) {
    if (n & 1u) r = -((-r) * b);
    n >>= 1;
    if (n) b = -((-b) * b);
  }
  return r;
}
double root_estimate(double t, unsigned m) {
  RoundingNearest n;
  volatile double r = std::pow(t, 1.0 / static_cast<double>(m));
  return r;
}
double root_dn(double t, unsigned m) {
  if (t <= 0) return 0.0;
  if (t == kInf) return kInf;
  double r = root_estimate(t, m), step = std::max(std::fabs(r) * 0x1p-50, 0x1p-1074);
  for (int i = 0; i < 64; ++i) {
    const double c = -((-r) + step);
    if (c <= 0) return 0.0;
    if (pow_up_d(c, m) <= t) return c;  // c^m <= t, so c <= t^(1/m)
    step = step * 2;
  }
  return 0.0;
}
double root_up(double t, unsigned m) {
  if (t <= 0) return 0.0;
  if (t == kInf) return kInf;
  double r = root_estimate(t, m), step = std::max(std::fabs(r) * 0x1p-50, 0x1p-1074);
  for (int i = 0; i < 64; ++i) {
    const double c = r + step;
    if (c == kInf) return kInf;
    if (pow_dn_d(c, m) >= t) return c;  // c^m >= t
    step = step * 2;
  }
  return kInf;
}

// a ∩ { t : t^m in y } for m >= 1 (both branches when m is even).
Interval pown_rev_pos(const Interval& y, const Interval& a, unsigned m) {
  if (m == 1) return intersect(a, y);
  if (m % 2 == 0) {
    const Interval yy = intersect(y, Interval(0.0, kInf));
    if (yy.is_empty()) return yy;
    const double lo = root_dn(yy.lo(), m), hi = root_up(yy.hi(), m);
    return hull(intersect(a, Interval(-hi, -lo)), intersect(a, Interval(lo, hi)));
  }
  if (y.is_empty()) return y;
  // odd: t -> t^m is increasing and odd
  const double lo = y.lo() >= 0 ? root_dn(y.lo(), m) : -root_up(-y.lo(), m);
  const double hi = y.hi() >= 0 ? root_up(y.hi(), m) : -root_dn(-y.hi(), m);
  return intersect(a, Interval(lo, hi));
}

// Hull over k of a ∩ (base + k * period), for the k that can meet a.
// Returns a unchanged when a is unbounded or spans too many periods.
Interval unroll(const Interval& a, const Interval& base, const Interval& period) {
  if (a.is_empty() || base.is_empty()) return Interval::empty();
  if (!a.is_bounded() || std::fabs(a.lo()) > 0x1p+40 || std::fabs(a.hi()) > 0x1p+40) return a;
  const double p = period.lo();
  if (a.width() > kMaxPeriods * p) return a;
  // Generous range of k: one extra period on each side covers every rounding.
  const double k0 = std::floor((a.lo() - base.hi()) / p) - 1;
  const double k1 = std::floor((a.hi() - base.lo()) / p) + 1;
  Interval r = Interval::empty();
  for (double k = k0; k <= k1; k = k + 1) r = hull(r, intersect(a, base + Interval(k) * period));
  return r;
}

Interval two_pi() { return Interval(2 * kPiLo, 2 * kPiHi); }

}  // namespace

bool bwd_add(const Interval& y, Interval& a, Interval& b) noexcept {
  a = intersect(a, y - b);
  b = intersect(b, y - a);
  return keep(a) && keep(b);
}

bool bwd_sub(const Interval& y, Interval& a, Interval& b) noexcept {
  a = intersect(a, y + b);
  b = intersect(b, a - y);
  return keep(a) && keep(b);
}

bool bwd_mul(const Interval& y, Interval& a, Interval& b) noexcept {
  a = mul_rev(b, y, a);
  b = mul_rev(a, y, b);
  return keep(a) && keep(b);
}

bool bwd_div(const Interval& y, Interval& a, Interval& b) noexcept {
  // y = a / b with b != 0: a = y * b, and b * y = a.
  if (y.is_empty() || b.is_empty()) { a = Interval::empty(); return false; }
  a = intersect(a, y * b);
  b = mul_rev(y, a, b);
  if (keep(b) && b.lo() == 0 && b.hi() == 0) b = Interval::empty();  // b = 0 is outside the domain
  return keep(a) && keep(b);
}

bool bwd_neg(const Interval& y, Interval& a) noexcept {
  a = intersect(a, -y);
  return keep(a);
}

bool bwd_sqr(const Interval& y, Interval& a) noexcept {
  const Interval r = sqrt(y);  // empty when y < 0
  if (r.is_empty()) { a = r; return false; }
  a = hull(intersect(a, -r), intersect(a, r));
  return keep(a);
}

bool bwd_pown(const Interval& y, Interval& a, int n) noexcept {
  if (n == 0) {
    if (!y.contains(1.0)) a = Interval::empty();
    return keep(a);
  }
  if (n > 0) {
    a = pown_rev_pos(y, a, static_cast<unsigned>(n));
    return keep(a);
  }
  // a^n = 1 / a^m: a^m lies in { z : z * y = 1 }, up to two pieces.
  const unsigned m = 0u - static_cast<unsigned>(n);  // |n|, also for INT_MIN
  const Interval one(1.0);
  Interval r = Interval::empty();
  if (!y.contains_zero()) {
    r = pown_rev_pos(one / y, a, m);
  } else {
    if (y.lo() < 0) r = hull(r, pown_rev_pos(one / Interval(y.lo(), 0.0), a, m));
    if (y.hi() > 0) r = hull(r, pown_rev_pos(one / Interval(0.0, y.hi()), a, m));
  }
  if (keep(r) && r.lo() == 0 && r.hi() == 0) r = Interval::empty();  // 0^n undefined for n < 0
  a = r;
  return keep(a);
}

bool bwd_sqrt(const Interval& y, Interval& a) noexcept {
  const Interval yy = intersect(y, Interval(0.0, kInf));
  a = intersect(a, sqr(yy));  // sqr(empty) is empty
  return keep(a);
}

bool bwd_exp(const Interval& y, Interval& a) noexcept {
  a = intersect(a, log(y));  // log is empty for y <= 0
  return keep(a);
}

bool bwd_log(const Interval& y, Interval& a) noexcept {
  a = intersect(a, exp(y));
  return keep(a);
}

bool bwd_sin(const Interval& y, Interval& a) noexcept {
  // sin t in y  <=>  t in asin(y) + 2k pi  or  t in pi - asin(y) + 2k pi.
  const Interval s = asin(y);
  if (s.is_empty()) { a = s; return false; }
  const Interval p = pi();
  a = hull(unroll(a, s, two_pi()), unroll(a, p - s, two_pi()));
  return keep(a);
}

bool bwd_cos(const Interval& y, Interval& a) noexcept {
  // cos t in y  <=>  t in +-acos(y) + 2k pi.
  const Interval c = acos(y);
  if (c.is_empty()) { a = c; return false; }
  a = hull(unroll(a, c, two_pi()), unroll(a, -c, two_pi()));
  return keep(a);
}

bool bwd_tan(const Interval& y, Interval& a) noexcept {
  // tan t in y  <=>  t in atan(y) + k pi (poles excluded, kept in the closure).
  const Interval t = atan(y);
  if (t.is_empty()) { a = t; return false; }
  a = unroll(a, t, pi());
  return keep(a);
}

bool bwd_asin(const Interval& y, Interval& a) noexcept {
  const Interval yy = intersect(y, Interval(-kHalfPiHi, kHalfPiHi));
  // sin is increasing on [-pi/2, pi/2], and sin(yy) encloses it rigorously.
  a = intersect(intersect(a, Interval(-1.0, 1.0)), sin(yy));
  return keep(a);
}

bool bwd_acos(const Interval& y, Interval& a) noexcept {
  const Interval yy = intersect(y, Interval(0.0, kPiHi));
  a = intersect(intersect(a, Interval(-1.0, 1.0)), cos(yy));
  return keep(a);
}

bool bwd_atan(const Interval& y, Interval& a) noexcept {
  const Interval yy = intersect(y, Interval(-kHalfPiHi, kHalfPiHi));
  if (yy.is_empty()) { a = yy; return false; }
  // tan is increasing on (-pi/2, pi/2); near +-pi/2 the bound is infinite.
  const double lo = yy.lo() <= -kHalfPiLo ? -kInf : tan(Interval(yy.lo())).lo();
  const double hi = yy.hi() >= kHalfPiLo ? kInf : tan(Interval(yy.hi())).hi();
  a = intersect(a, Interval(lo, hi));
  return keep(a);
}

bool bwd_sinh(const Interval& y, Interval& a) noexcept {
  a = intersect(a, asinh(y));  // sinh is a bijection of the reals
  return keep(a);
}

bool bwd_cosh(const Interval& y, Interval& a) noexcept {
  // cosh t in y  <=>  |t| in acosh(y) (empty for y < 1): both branches, as for sqr.
  const Interval r = acosh(y);
  if (r.is_empty()) { a = r; return false; }
  a = hull(intersect(a, -r), intersect(a, r));
  return keep(a);
}

bool bwd_tanh(const Interval& y, Interval& a) noexcept {
  // tanh t in y  <=>  t in atanh(y ∩ (-1, 1)): empty when y misses (-1, 1),
  // unbounded on the side where y reaches -1 or 1.
  a = intersect(a, atanh(y));
  return keep(a);
}

bool bwd_atan2(const Interval& r, Interval& y, Interval& x) noexcept {
  const Interval rr = intersect(r, Interval(-kPiHi, kPiHi));
  if (rr.is_empty() || y.is_empty() || x.is_empty()) {
    y = x = Interval::empty();
    return false;
  }
  // Sign information from the angle (closed supersets of the open sets).
  if (rr.lo() > 0 && rr.hi() < kPiLo) y = intersect(y, Interval(0.0, kInf));
  if (rr.hi() < 0) y = intersect(y, Interval(-kInf, 0.0));
  if (rr.lo() > -kHalfPiLo && rr.hi() < kHalfPiLo) {
    x = intersect(x, Interval(0.0, kInf));
    // x > 0 there, and y = x tan(angle).
    const Interval t = tan(rr);
    y = intersect(y, x * t);
    x = mul_rev(t, y, x);
  }
  if (rr.lo() > kHalfPiHi || rr.hi() < -kHalfPiHi) x = intersect(x, Interval(-kInf, 0.0));
  if (!keep(x) || !keep(y) || (x == Interval(0.0) && y == Interval(0.0))) {
    y = x = Interval::empty();
    return false;
  }
  // Nothing left if the forward enclosure misses the target.
  if (intersect(atan2(y, x), rr).is_empty()) {
    y = x = Interval::empty();
    return false;
  }
  return true;
}

bool bwd_abs(const Interval& y, Interval& a) noexcept {
  const Interval yy = intersect(y, Interval(0.0, kInf));
  a = hull(intersect(a, yy), intersect(a, -yy));
  return keep(a);
}

bool bwd_sign(const Interval& y, Interval& a) noexcept {
  Interval allowed = Interval::empty();
  if (y.contains(1.0)) allowed = hull(allowed, Interval(0.0, kInf));  // closure of a > 0
  if (y.contains(0.0)) allowed = hull(allowed, Interval(0.0));
  if (y.contains(-1.0)) allowed = hull(allowed, Interval(-kInf, 0.0));
  a = intersect(a, allowed);
  return keep(a);
}

bool bwd_min(const Interval& y, Interval& a, Interval& b) noexcept {
  // min(a, b) in y: both are >= y.lo, and the one that is the min lies in y.
  if (y.is_empty()) { a = b = Interval::empty(); return false; }
  a = intersect(a, Interval(y.lo(), kInf));
  b = intersect(b, Interval(y.lo(), kInf));
  if (intersect(a, y).is_empty()) b = intersect(b, y);
  if (intersect(b, y).is_empty()) a = intersect(a, y);
  return keep(a) && keep(b);
}

bool bwd_max(const Interval& y, Interval& a, Interval& b) noexcept {
  if (y.is_empty()) { a = b = Interval::empty(); return false; }
  a = intersect(a, Interval(-kInf, y.hi()));
  b = intersect(b, Interval(-kInf, y.hi()));
  if (intersect(a, y).is_empty()) b = intersect(b, y);
  if (intersect(b, y).is_empty()) a = intersect(a, y);
  return keep(a) && keep(b);
}

bool bwd_pow(const Interval& y, Interval& a, Interval& b) noexcept {
  // y = a^b on a >= 0 (a = 0 only with b > 0, giving y = 0).
  a = intersect(a, Interval(0.0, kInf));
  const Interval yy = intersect(y, Interval(0.0, kInf));
  if (a.is_empty() || b.is_empty() || yy.is_empty()) {
    a = b = Interval::empty();
    return false;
  }
  const bool zero_case = yy.lo() == 0 && a.lo() == 0 && b.hi() > 0;  // 0^b = 0
  if (yy.hi() == 0) {
    if (!zero_case) { a = b = Interval::empty(); return false; }
    a = Interval(0.0);
    b = intersect(b, Interval(0.0, kInf));
    return keep(b);
  }
  // For a > 0: log y = b log a.
  const Interval ly = log(yy), la = log(a);
  Interval nb = la.is_empty() ? la : mul_rev(la, ly, b);
  if (zero_case) nb = hull(nb, intersect(b, Interval(0.0, kInf)));
  // log a in { t : t * b in log y }, then a = exp of it (hull of the pieces).
  Interval na = intersect(a, exp(mul_rev(b, ly, Interval::entire())));
  if (zero_case) na = hull(na, Interval(0.0));
  a = na;
  b = nb;
  return keep(a) && keep(b);
}

}  // namespace ivm
