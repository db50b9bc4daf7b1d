// The project's interval type: Boost.Interval with the policies chosen once.
//
// Rigour contract (see README "Rounding"):
//  * Arithmetic uses Boost's rounded_arith_opp policy, which assumes the FPU
//    rounds upward and obtains downward roundings by negation. It is therefore
//    only valid inside a RoundingUpward guard. Hot loops (DAG evaluation) take
//    one guard for a whole pass; the free functions of this header that are
//    documented "guarded" take their own.
//  * Empty intervals are represented as [NaN, NaN] (checking_base) and never
//    throw: contractors produce empty sets all the time.
//  * Elementary functions (exp, sin, ...) call glibc in round-to-nearest and
//    widen the result outward by more than glibc's documented error bound.
#pragma once

#include <boost/numeric/interval.hpp>

#include <cfenv>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

namespace ivm {

namespace detail {
// The rounding mode of double arithmetic. On x86-64, doubles live in SSE
// registers, so the mode is the MXCSR's rounding-control field: setting it
// directly costs a few cycles where glibc's fesetround (which also rewrites
// the x87 control word) costs tens. The x87 mode is never touched, so long
// double code keeps rounding to nearest. Elsewhere, fesetround.
#if defined(__x86_64__) && defined(__SSE2__)
inline unsigned read_mode() noexcept { return __builtin_ia32_stmxcsr(); }
inline void write_mode(unsigned csr) noexcept { __builtin_ia32_ldmxcsr(csr); }
inline unsigned with_upward(unsigned csr) noexcept { return (csr & ~0x6000u) | 0x4000u; }
inline unsigned with_nearest(unsigned csr) noexcept { return csr & ~0x6000u; }
inline bool is_upward(unsigned csr) noexcept { return (csr & 0x6000u) == 0x4000u; }
#else
inline unsigned read_mode() noexcept { return static_cast<unsigned>(std::fegetround()); }
inline void write_mode(unsigned mode) noexcept { std::fesetround(static_cast<int>(mode)); }
inline unsigned with_upward(unsigned) noexcept { return FE_UPWARD; }
inline unsigned with_nearest(unsigned) noexcept { return FE_TONEAREST; }
inline bool is_upward(unsigned mode) noexcept { return static_cast<int>(mode) == FE_UPWARD; }
#endif
}  // namespace detail

// RAII guard: double arithmetic rounds upward until it ends, then the
// previous mode is restored.
class RoundingUpward {
 public:
  RoundingUpward() noexcept : saved_(detail::read_mode()) { detail::write_mode(detail::with_upward(saved_)); }
  ~RoundingUpward() { detail::write_mode(saved_); }
  RoundingUpward(const RoundingUpward&) = delete;
  RoundingUpward& operator=(const RoundingUpward&) = delete;

 private:
  unsigned saved_;
};

// RAII guard for code that must run in round-to-nearest (libm, strtod, printf)
// while an outer RoundingUpward is active.
class RoundingNearest {
 public:
  RoundingNearest() noexcept : saved_(detail::read_mode()) { detail::write_mode(detail::with_nearest(saved_)); }
  ~RoundingNearest() { detail::write_mode(saved_); }
  RoundingNearest(const RoundingNearest&) = delete;
  RoundingNearest& operator=(const RoundingNearest&) = delete;

 private:
  unsigned saved_;
};

// True when double arithmetic currently rounds upward (for assertions).
inline bool rounding_is_upward() noexcept { return detail::is_upward(detail::read_mode()); }

// In builds with IVM_CHECK_ROUNDING (the sanitizer build of the tests), a
// function that is only sound in upward rounding aborts when called outside
// a RoundingUpward guard: such a call is a soundness bug, not a slow path.
#if IVM_CHECK_ROUNDING
#define IVM_EXPECT_UPWARD()                                                                     \
  do {                                                                                          \
    if (!::ivm::rounding_is_upward()) ::ivm::detail::rounding_not_upward(__FILE__, __LINE__, __func__); \
  } while (0)
namespace detail {
[[noreturn]] void rounding_not_upward(const char* file, int line, const char* function) noexcept;
}
#else
#define IVM_EXPECT_UPWARD() \
  do {                      \
  } while (0)
#endif

namespace detail {
namespace bil = boost::numeric::interval_lib;
using Policies = bil::policies<bil::rounded_arith_opp<double>, bil::checking_base<double>>;
using Raw = boost::numeric::interval<double, Policies>;
}  // namespace detail

class Interval {
 public:
  using Raw = detail::Raw;

  Interval() noexcept : v_(0.0, 0.0, true) {}
  Interval(double x) noexcept : v_(x, x, true) {}  // NOLINT: a double is a degenerate interval
  Interval(double lo, double hi) noexcept : v_(make(lo, hi)) {}
  explicit Interval(const Raw& r) noexcept : v_(r) {}

  static Interval empty() noexcept { return Interval(Raw::empty()); }
  static Interval entire() noexcept { return Interval(-inf(), inf()); }
  static constexpr double inf() noexcept { return std::numeric_limits<double>::infinity(); }

  double lo() const noexcept { return v_.lower(); }
  double hi() const noexcept { return v_.upper(); }
  const Raw& raw() const noexcept { return v_; }

  bool is_empty() const noexcept { return !(v_.lower() <= v_.upper()); }
  bool is_bounded() const noexcept { return std::isfinite(lo()) && std::isfinite(hi()); }
  bool is_degenerate() const noexcept { return lo() == hi(); }
  bool contains(double x) const noexcept { return lo() <= x && x <= hi(); }
  bool contains_zero() const noexcept { return lo() <= 0.0 && 0.0 <= hi(); }
  // Upper bound of the width, rounded upward (guarded).
  double width() const noexcept;
  // A double inside the interval, near its midpoint; finite for non-empty input.
  double mid() const noexcept;
  // Largest absolute value (magnitude) and smallest (mignitude).
  double mag() const noexcept { return std::max(std::fabs(lo()), std::fabs(hi())); }
  double mig() const noexcept { return contains_zero() ? 0.0 : std::min(std::fabs(lo()), std::fabs(hi())); }

  // Arithmetic: valid only inside RoundingUpward.
  Interval& operator+=(const Interval& o) noexcept { v_ += o.v_; return *this; }
  Interval& operator-=(const Interval& o) noexcept { v_ -= o.v_; return *this; }
  Interval& operator*=(const Interval& o) noexcept { v_ *= o.v_; return *this; }
  Interval& operator/=(const Interval& o) noexcept;

  friend bool operator==(const Interval& a, const Interval& b) noexcept {
    if (a.is_empty() || b.is_empty()) return a.is_empty() && b.is_empty();
    return a.lo() == b.lo() && a.hi() == b.hi();
  }
  friend bool operator!=(const Interval& a, const Interval& b) noexcept { return !(a == b); }

 private:
  static Raw make(double lo, double hi) noexcept {
    if (!(lo <= hi)) return Raw::empty();
    return Raw(lo, hi, true);
  }
  Raw v_;
};

// ---- arithmetic (inside RoundingUpward) ------------------------------------
inline Interval operator+(const Interval& a, const Interval& b) noexcept { return Interval(a.raw() + b.raw()); }
inline Interval operator-(const Interval& a, const Interval& b) noexcept { return Interval(a.raw() - b.raw()); }
inline Interval operator*(const Interval& a, const Interval& b) noexcept { return Interval(a.raw() * b.raw()); }
Interval operator/(const Interval& a, const Interval& b) noexcept;
inline Interval operator-(const Interval& a) noexcept { return Interval(-a.raw()); }
inline Interval operator+(const Interval& a) noexcept { return a; }
inline Interval& Interval::operator/=(const Interval& o) noexcept { return *this = *this / o; }

// ---- set operations ----------------------------------------------------------
Interval hull(const Interval& a, const Interval& b) noexcept;
Interval intersect(const Interval& a, const Interval& b) noexcept;
bool subset(const Interval& a, const Interval& b) noexcept;  // a ⊆ b
bool interior(const Interval& a, const Interval& b) noexcept;  // a ⊆ int(b)

// ---- certain and possible comparisons (false on empty operands) ---------------
inline bool certainly_lt(const Interval& a, const Interval& b) noexcept { return a.hi() < b.lo(); }
inline bool certainly_le(const Interval& a, const Interval& b) noexcept { return a.hi() <= b.lo(); }
inline bool certainly_gt(const Interval& a, const Interval& b) noexcept { return a.lo() > b.hi(); }
inline bool certainly_ge(const Interval& a, const Interval& b) noexcept { return a.lo() >= b.hi(); }
inline bool possibly_lt(const Interval& a, const Interval& b) noexcept { return a.lo() < b.hi(); }
inline bool possibly_le(const Interval& a, const Interval& b) noexcept { return a.lo() <= b.hi(); }
inline bool possibly_gt(const Interval& a, const Interval& b) noexcept { return a.hi() > b.lo(); }
inline bool possibly_ge(const Interval& a, const Interval& b) noexcept { return a.hi() >= b.lo(); }

// ---- elementary functions (inside RoundingUpward) ------------------------------
// Set-based semantics (IEEE 1788): the result encloses f(x) for x in the
// argument intersected with the natural domain of f; empty if that is empty.
Interval sqr(const Interval& x) noexcept;
Interval sqrt(const Interval& x) noexcept;
Interval exp(const Interval& x) noexcept;
Interval log(const Interval& x) noexcept;
Interval sin(const Interval& x) noexcept;
Interval cos(const Interval& x) noexcept;
Interval tan(const Interval& x) noexcept;
Interval asin(const Interval& x) noexcept;
Interval acos(const Interval& x) noexcept;
Interval atan(const Interval& x) noexcept;
Interval sinh(const Interval& x) noexcept;
Interval asinh(const Interval& x) noexcept;  // for sinh's projection
Interval cosh(const Interval& x) noexcept;
Interval acosh(const Interval& x) noexcept;  // x >= 1 part; for cosh's projection
Interval tanh(const Interval& x) noexcept;
Interval atanh(const Interval& x) noexcept;  // -1 < x < 1 part; for tanh's projection
Interval atan2(const Interval& y, const Interval& x) noexcept;
Interval abs(const Interval& x) noexcept;
Interval min(const Interval& a, const Interval& b) noexcept;
Interval max(const Interval& a, const Interval& b) noexcept;
Interval pow(const Interval& x, const Interval& y) noexcept;  // x^y = exp(y log x), x > 0 part
Interval pown(const Interval& x, int n) noexcept;             // integer power, n may be <= 0
Interval sign(const Interval& x) noexcept;                    // {-1, 0, 1} hull

// Does f's natural domain contain all of x? (the verifier refuses to prove
// anything on a box where an operation is only partly defined)
bool inside_domain_sqrt(const Interval& x) noexcept;   // x >= 0
bool inside_domain_log(const Interval& x) noexcept;    // x > 0
bool inside_domain_asin(const Interval& x) noexcept;   // -1 <= x <= 1 (acos too)
bool inside_domain_div(const Interval& den) noexcept;  // 0 not in den
bool inside_domain_tan(const Interval& x) noexcept;    // no pole of tan in x
bool inside_domain_pow(const Interval& x, const Interval& y) noexcept;  // x > 0, or x >= 0 and y > 0 (pow's domain)

// ---- constants -------------------------------------------------------------
Interval pi() noexcept;  // the two doubles around pi

// ---- decimal text ----------------------------------------------------------------
// The tightest interval containing the real number spelled by a decimal literal
// (e.g. "0.1", "1e-4", ".5", "3."). Returns empty if the text is not a number.
// Infinite results (overflow) are returned as unbounded; callers reject them.
// Guarded: may be called in any rounding mode.
Interval enclose_decimal(std::string_view text);

// Decimal text of a bound, rounded outward so that the printed number is
// <= lo (resp. >= hi): printing never shrinks an enclosure. `digits`
// significant digits. Guarded.
std::string format_lower(double lo, int digits = 17);
std::string format_upper(double hi, int digits = 17);
// "[lo, hi]" with outward rounding, "[empty]" for the empty set.
std::string format_interval(const Interval& x, int digits = 17);

}  // namespace ivm
