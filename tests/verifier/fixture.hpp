// What the unit tests of the verifier's parts share: a small MPFR real, a
// compiled spec with one of its constraints and its model (Spec), random
// sub-boxes. True values are computed with MPFR at 256 bits (far below the
// distance from any of the tested values to the enclosure ends that are not
// exact).
#pragma once

#include "parser/spec.hpp"
#include "support/mpfr_reference.hpp"
#include "verifier/bounders.hpp"
#include "verifier/model.hpp"
#include "verifier/witness.hpp"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace ivm::fixture {

using namespace ivm;

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- a small MPFR real ----------------------------------------------------------

class Real {
 public:
  static constexpr mpfr_prec_t kBits = 256;
  Real() { mpfr_init2(v_, kBits); mpfr_set_zero(v_, 1); }
  Real(double x) { mpfr_init2(v_, kBits); mpfr_set_d(v_, x, MPFR_RNDN); }  // NOLINT: exact
  // The real number spelled by a decimal literal ("0.3"), to 256 bits.
  static Real decimal(const char* text) {
    Real r;
    mpfr_set_str(r.v_, text, 10, MPFR_RNDN);
    return r;
  }
  Real(const Real& o) { mpfr_init2(v_, kBits); mpfr_set(v_, o.v_, MPFR_RNDN); }
  Real& operator=(const Real& o) { mpfr_set(v_, o.v_, MPFR_RNDN); return *this; }
  ~Real() { mpfr_clear(v_); }

  mpfr_ptr get() { return v_; }
  mpfr_srcptr get() const { return v_; }
  double approx() const { return mpfr_get_d(v_, MPFR_RNDN); }
  int sign() const { return mpfr_sgn(v_); }

  template <class F>
  static Real apply(const Real& a, F f) { Real r; f(r.v_, a.v_, MPFR_RNDN); return r; }
  template <class F>
  static Real apply(const Real& a, const Real& b, F f) { Real r; f(r.v_, a.v_, b.v_, MPFR_RNDN); return r; }

 private:
  mpfr_t v_;
};

inline Real operator+(const Real& a, const Real& b) { return Real::apply(a, b, mpfr_add); }
inline Real operator-(const Real& a, const Real& b) { return Real::apply(a, b, mpfr_sub); }
inline Real operator*(const Real& a, const Real& b) { return Real::apply(a, b, mpfr_mul); }
inline Real operator/(const Real& a, const Real& b) { return Real::apply(a, b, mpfr_div); }
inline Real operator-(const Real& a) { return Real::apply(a, mpfr_neg); }
inline Real sqr(const Real& a) { return Real::apply(a, mpfr_sqr); }
inline Real sin(const Real& a) { return Real::apply(a, mpfr_sin); }
inline Real cos(const Real& a) { return Real::apply(a, mpfr_cos); }
inline Real exp(const Real& a) { return Real::apply(a, mpfr_exp); }
inline Real log(const Real& a) { return Real::apply(a, mpfr_log); }
inline Real sqrt(const Real& a) { return Real::apply(a, mpfr_sqrt); }
inline Real atan(const Real& a) { return Real::apply(a, mpfr_atan); }
inline Real abs(const Real& a) { return Real::apply(a, mpfr_abs); }

// Is the real r in the interval x?
inline bool in(const Real& r, const Interval& x) {
  return !x.is_empty() && mpfr_cmp_d(r.get(), x.lo()) >= 0 && mpfr_cmp_d(r.get(), x.hi()) <= 0;
}
inline bool operator<(const Real& a, const Real& b) { return mpfr_less_p(a.get(), b.get()) != 0; }
inline bool below_or_at(const Real& r, double hi) { return mpfr_cmp_d(r.get(), hi) <= 0; }
inline bool above_or_at(const Real& r, double lo) { return mpfr_cmp_d(r.get(), lo) >= 0; }

// A real function of named variables.
using Values = std::map<std::string, Real>;
using RealFn = std::function<Real(const Values&)>;

// ---- a compiled spec and one of its constraints --------------------------------

class Spec {
 public:
  // `text` is a whole spec; the constraint is chosen by its name.
  Spec(const std::string& text, const std::string& constraint)
      : p_(compile_spec(text, "parts.ivm")), ws_(p_.dag) {
    for (const Constraint& c : p_.constraints)
      if (c.name == constraint) c_ = &c;
    if (c_ == nullptr) throw std::runtime_error("no constraint " + constraint);
    m_ = steps::make_model(p_, *c_);
  }
  Spec(const Spec&) = delete;
  Spec& operator=(const Spec&) = delete;

  const Problem& p() const { return p_; }
  const Constraint& c() const { return *c_; }
  const steps::ConstraintModel& m() const { return m_; }
  Workspace& ws() { return ws_; }

  std::size_t var(const std::string& name) const {
    const int i = p_.find_var(name);
    if (i < 0) throw std::runtime_error("no variable " + name);
    return static_cast<std::size_t>(i);
  }
  // The domain with the named variables replaced.
  Box box(const std::map<std::string, Interval>& ranges) const {
    Box b = p_.domain();
    for (const auto& [name, range] : ranges) b[var(name)] = range;
    return b;
  }
  Box point(const std::map<std::string, double>& values) const {
    Box b = p_.domain();
    for (const auto& [name, x] : values) b[var(name)] = Interval(x);
    return b;
  }

  // The steps, with this spec's problem, model and workspace.
  steps::Enclosure natural(const Box& b) { return steps::natural(p_, m_, b, ws_); }
  steps::Enclosure with_gradient(const Box& b, std::vector<Interval>& g) {
    return steps::natural_with_gradient(p_, m_, b, ws_, g);
  }
  Interval mean_value(const Box& b) {
    std::vector<Interval> g;
    const steps::Enclosure en = with_gradient(b, g);
    return steps::mean_value(p_, m_, b, steps::midpoint(b), g, en.expr, ws_);
  }
  Interval monotone(const Box& b, Side side) {
    std::vector<Interval> g;
    with_gradient(b, g);
    return steps::monotone(p_, m_, b, g, side, ws_);
  }
  bool centred_regular(const Box& b) { return steps::centred_regular(p_, m_, b, ws_); }
  Interval centred_det(const Box& b) { return steps::centred_det(p_, m_, b, ws_); }
  steps::PointValue evaluate_point(const Box& b) { return steps::evaluate_point(p_, m_, b, ws_); }

  // Random points of a box (doubles inside each coordinate), its corners
  // first, as name -> value maps for a RealFn.
  std::vector<Values> samples(const Box& b, test::Random& rnd, int count) const {
    std::vector<std::vector<double>> pts;
    const std::size_t n = b.size();
    if (n <= 6)
      for (unsigned mask = 0; mask < (1u << n); ++mask) {
        std::vector<double> x(n);
        for (std::size_t i = 0; i < n; ++i) x[i] = (mask >> i) & 1u ? b[i].hi() : b[i].lo();
        pts.push_back(x);
      }
    for (int k = 0; k < count; ++k) {
      std::vector<double> x(n);
      for (std::size_t i = 0; i < n; ++i) x[i] = rnd.uniform(b[i].lo(), b[i].hi());
      pts.push_back(x);
    }
    std::vector<Values> out;
    for (const auto& x : pts) {
      Values v;
      for (std::size_t i = 0; i < n; ++i) v.emplace(p_.vars[i].name, Real(x[i]));
      out.push_back(std::move(v));
    }
    return out;
  }

 private:
  Problem p_;
  const Constraint* c_ = nullptr;
  steps::ConstraintModel m_;
  Workspace ws_;
};

// A random sub-interval of x: its width a random fraction (sometimes tiny,
// sometimes all) of x's.
inline Interval sub_interval(const Interval& x, test::Random& rnd) {
  const double scale = std::ldexp(1.0, -rnd.pick(12));
  const double w = (x.hi() - x.lo()) * scale * rnd.uniform(0.0, 1.0);
  const double a = rnd.uniform(x.lo(), x.hi() - w);
  return Interval(a, a + w);
}
inline Box sub_box(const Box& b, test::Random& rnd) {
  Box s(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) s[i] = sub_interval(b[i], rnd);
  return s;
}

inline std::string show(const Box& b) {
  std::string s;
  for (const Interval& x : b) s += format_interval(x) + " ";
  return s;
}

// Several smooth expressions of T in [0, 1] and u in [-1, 1] with their real
// counterparts, as constraints `name: EXPR <= 100` of one spec.
struct Smooth {
  const char* name;
  const char* text;
  RealFn f;
};
inline const std::vector<Smooth>& smooth_expressions() {
  static const std::vector<Smooth> list{
      {"poly", "T - T^2 + 3*u*T", [](const Values& v) { const Real& T = v.at("T"); return T - sqr(T) + Real(3) * v.at("u") * T; }},
      {"trig", "sin(3*T) * cos(u) + u", [](const Values& v) { return sin(Real(3) * v.at("T")) * cos(v.at("u")) + v.at("u"); }},
      {"expo", "exp(T - u) / (2 + u)", [](const Values& v) { return exp(v.at("T") - v.at("u")) / (Real(2) + v.at("u")); }},
      {"logs", "log(1.5 + u) * sqrt(T + 0.25)",
       [](const Values& v) { return log(Real(1.5) + v.at("u")) * sqrt(v.at("T") + Real(0.25)); }},
      {"ratio", "(T*u - 1) / (T^2 + 1) - atan(u*T)",
       [](const Values& v) {
         const Real& T = v.at("T"); const Real& u = v.at("u");
         return (T * u - Real(1)) / (sqr(T) + Real(1)) - atan(u * T);
       }},
  };
  return list;
}
inline std::string smooth_spec() {
  std::string s = "uncertain u in [-1, 1];\nconstraints\n";
  for (const Smooth& e : smooth_expressions()) s += std::string("  ") + e.name + ": " + e.text + " <= 100;\n";
  return s;
}

}  // namespace ivm::fixture
