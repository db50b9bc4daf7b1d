#include "core/interval.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace ivm {

#if IVM_CHECK_ROUNDING
void detail::rounding_not_upward(const char* file, int line, const char* function) noexcept {
  std::fprintf(stderr, "%s:%d: %s called outside a RoundingUpward guard\n", file, line, function);
  std::abort();
}
#endif

double Interval::width() const noexcept {
  if (is_empty()) return 0.0;
  RoundingUpward up;
  volatile double w = hi() - lo();
  return w;
}

double Interval::mid() const noexcept {
  const double l = lo(), h = hi();
  if (is_empty()) return std::numeric_limits<double>::quiet_NaN();
  if (l == -inf() && h == inf()) return 0.0;
  if (l == -inf()) return -std::numeric_limits<double>::max();
  if (h == inf()) return std::numeric_limits<double>::max();
  // Halving first avoids overflow; the result is clamped into [l, h] so that
  // it is always a point of the interval whatever the rounding mode.
  double m = 0.5 * l + 0.5 * h;
  if (m < l) m = l;
  if (m > h) m = h;
  return m;
}

// IEEE 1788 division (set-based, the hull of the quotient set). Boost's
// operator/ returns the whole line for [0, b] denominators; 1788 keeps the
// sign information, e.g. [1, 2] / [0, 3] = [1/3, inf]. Inside RoundingUpward:
// a / b rounds up, dn(a, b) rounds down.
Interval operator/(const Interval& a, const Interval& b) noexcept {
  constexpr double inf = Interval::inf();
  if (a.is_empty() || b.is_empty()) return Interval::empty();
  if (b.lo() == 0.0 && b.hi() == 0.0) return Interval::empty();
  auto dn = [](double x, double y) { return -((-x) / y); };
  const double al = a.lo(), ah = a.hi(), bl = b.lo(), bh = b.hi();
  if (al == 0.0 && ah == 0.0) return Interval(0.0);
  if (bl > 0.0) {
    if (al >= 0.0) return Interval(dn(al, bh), ah / bl);
    if (ah <= 0.0) return Interval(dn(al, bl), ah / bh);
    return Interval(dn(al, bl), ah / bl);
  }
  if (bh < 0.0) {
    if (al >= 0.0) return Interval(dn(ah, bh), al / bl);
    if (ah <= 0.0) return Interval(dn(ah, bl), al / bh);
    return Interval(dn(ah, bh), al / bh);
  }
  // 0 in b: the quotient set is unbounded, one- or two-sided.
  const bool a_pos = al >= 0.0, a_neg = ah <= 0.0;
  if (bl < 0.0 && bh > 0.0) return Interval::entire();
  if (!a_pos && !a_neg) return Interval::entire();
  if (bl == 0.0) {  // b = [0, bh], bh > 0
    return a_pos ? Interval(dn(al, bh), inf) : Interval(-inf, ah / bh);
  }
  // b = [bl, 0], bl < 0
  return a_pos ? Interval(-inf, al / bl) : Interval(dn(ah, bl), inf);
}

Interval hull(const Interval& a, const Interval& b) noexcept {
  if (a.is_empty()) return b;
  if (b.is_empty()) return a;
  return Interval(std::min(a.lo(), b.lo()), std::max(a.hi(), b.hi()));
}

Interval intersect(const Interval& a, const Interval& b) noexcept {
  if (a.is_empty() || b.is_empty()) return Interval::empty();
  return Interval(std::max(a.lo(), b.lo()), std::min(a.hi(), b.hi()));
}

bool subset(const Interval& a, const Interval& b) noexcept {
  if (a.is_empty()) return true;
  if (b.is_empty()) return false;
  return b.lo() <= a.lo() && a.hi() <= b.hi();
}

bool interior(const Interval& a, const Interval& b) noexcept {
  if (a.is_empty()) return true;
  if (b.is_empty()) return false;
  const bool lo_ok = b.lo() < a.lo() || (b.lo() == -Interval::inf() && a.lo() == -Interval::inf());
  const bool hi_ok = a.hi() < b.hi() || (b.hi() == Interval::inf() && a.hi() == Interval::inf());
  return lo_ok && hi_ok;
}

Interval pi() noexcept {
  // 0x1.921fb54442d18p+1 < pi < 0x1.921fb54442d19p+1
  return Interval(0x1.921fb54442d18p+1, 0x1.921fb54442d19p+1);
}

namespace {
// Validates the decimal syntax of the spec language: digits, optional point,
// optional exponent; at least one digit in the mantissa.
bool is_decimal_literal(std::string_view s) {
  std::size_t i = 0, n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  std::size_t digits = 0;
  while (i < n && s[i] >= '0' && s[i] <= '9') { ++i; ++digits; }
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && s[i] >= '0' && s[i] <= '9') { ++i; ++digits; }
  }
  if (digits == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    std::size_t ed = 0;
    while (i < n && s[i] >= '0' && s[i] <= '9') { ++i; ++ed; }
    if (ed == 0) return false;
  }
  return i == n;
}

double strtod_in_mode(const std::string& s, int mode) {
  // The whole environment is saved: a RoundingUpward guard may have set the
  // SSE mode only, which fegetround would not report.
  std::fenv_t saved;
  std::fegetenv(&saved);
  std::fesetround(mode);
  // glibc's strtod is correctly rounded in the current rounding mode.
  volatile double v = std::strtod(s.c_str(), nullptr);
  std::fesetenv(&saved);
  return v;
}
}  // namespace

Interval enclose_decimal(std::string_view text) {
  if (!is_decimal_literal(text)) return Interval::empty();
  const std::string s(text);
  const double lo = strtod_in_mode(s, FE_DOWNWARD);
  const double hi = strtod_in_mode(s, FE_UPWARD);
  return Interval(lo, hi);
}

}  // namespace ivm
