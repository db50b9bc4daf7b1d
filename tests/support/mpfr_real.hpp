// A real number at 256 bits (MPFR), for references that an enclosure must
// contain: decimals read exactly as the spec language reads them (to 256
// bits), arithmetic and the functions the robot models use, and the two
// doubles that bracket the value. Its own rounding (about 1e-77 relative)
// is far below any double's spacing, so `contained` checks containment.
#pragma once

#include "core/interval.hpp"

#include <mpfr.h>

#include <string>
#include <utility>

namespace ivm::test {

class Real {
 public:
  static constexpr mpfr_prec_t kBits = 256;
  Real() { mpfr_init2(v_, kBits); mpfr_set_zero(v_, 1); }
  Real(double x) : Real() { mpfr_set_d(v_, x, MPFR_RNDN); }  // NOLINT: exact
  explicit Real(const std::string& decimal) : Real() { mpfr_set_str(v_, decimal.c_str(), 10, MPFR_RNDN); }
  Real(const Real& o) : Real() { mpfr_set(v_, o.v_, MPFR_RNDN); }
  Real& operator=(const Real& o) {
    mpfr_set(v_, o.v_, MPFR_RNDN);
    return *this;
  }
  ~Real() { mpfr_clear(v_); }

  static Real pi() {
    Real r;
    mpfr_const_pi(r.v_, MPFR_RNDN);
    return r;
  }

  friend Real operator+(const Real& a, const Real& b) { return op(mpfr_add, a, b); }
  friend Real operator-(const Real& a, const Real& b) { return op(mpfr_sub, a, b); }
  friend Real operator*(const Real& a, const Real& b) { return op(mpfr_mul, a, b); }
  friend Real operator/(const Real& a, const Real& b) { return op(mpfr_div, a, b); }
  friend Real operator-(const Real& a) {
    Real r;
    mpfr_neg(r.v_, a.v_, MPFR_RNDN);
    return r;
  }
  Real& operator+=(const Real& o) { return *this = *this + o; }
  Real& operator-=(const Real& o) { return *this = *this - o; }
  Real& operator*=(const Real& o) { return *this = *this * o; }
  friend bool operator<(const Real& a, const Real& b) { return mpfr_less_p(a.v_, b.v_); }
  friend bool operator>(const Real& a, const Real& b) { return mpfr_greater_p(a.v_, b.v_); }

  friend Real sqrt(const Real& a) { return fn(mpfr_sqrt, a); }
  friend Real cos(const Real& a) { return fn(mpfr_cos, a); }
  friend Real sin(const Real& a) { return fn(mpfr_sin, a); }
  friend Real fabs(const Real& a) { return fn(mpfr_abs, a); }

  double lower() const { return mpfr_get_d(v_, MPFR_RNDD); }
  double upper() const { return mpfr_get_d(v_, MPFR_RNDU); }
  double nearest() const { return mpfr_get_d(v_, MPFR_RNDN); }

 private:
  template <class F>
  static Real op(F f, const Real& a, const Real& b) {
    Real r;
    f(r.v_, a.v_, b.v_, MPFR_RNDN);
    return r;
  }
  template <class F>
  static Real fn(F f, const Real& a) {
    Real r;
    f(r.v_, a.v_, MPFR_RNDN);
    return r;
  }
  mpfr_t v_;
};

// Does the enclosure `x` contain the real `r` (both doubles around it)?
inline bool contained(const Interval& x, const Real& r) {
  return !x.is_empty() && x.lo() <= r.lower() && r.upper() <= x.hi();
}

}  // namespace ivm::test
