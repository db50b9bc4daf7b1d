// The verifier's decision steps (verifier/steps.hpp), each one alone, on
// small specs compiled with compile_spec: boxes where a step must conclude and
// boxes where it must not, on the upper and on the lower side. True values are
// computed with MPFR at 256 bits (far below the distance from any of these
// values to the enclosure ends that are not exact).
#include "parser/spec.hpp"
#include "support/mpfr_reference.hpp"
#include "verifier/bounders.hpp"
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

using namespace ivm;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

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

Real operator+(const Real& a, const Real& b) { return Real::apply(a, b, mpfr_add); }
Real operator-(const Real& a, const Real& b) { return Real::apply(a, b, mpfr_sub); }
Real operator*(const Real& a, const Real& b) { return Real::apply(a, b, mpfr_mul); }
Real operator/(const Real& a, const Real& b) { return Real::apply(a, b, mpfr_div); }
Real operator-(const Real& a) { return Real::apply(a, mpfr_neg); }
Real sqr(const Real& a) { return Real::apply(a, mpfr_sqr); }
Real sin(const Real& a) { return Real::apply(a, mpfr_sin); }
Real cos(const Real& a) { return Real::apply(a, mpfr_cos); }
Real exp(const Real& a) { return Real::apply(a, mpfr_exp); }
Real log(const Real& a) { return Real::apply(a, mpfr_log); }
Real sqrt(const Real& a) { return Real::apply(a, mpfr_sqrt); }
Real atan(const Real& a) { return Real::apply(a, mpfr_atan); }
Real abs(const Real& a) { return Real::apply(a, mpfr_abs); }

// Is the real r in the interval x?
bool in(const Real& r, const Interval& x) {
  return !x.is_empty() && mpfr_cmp_d(r.get(), x.lo()) >= 0 && mpfr_cmp_d(r.get(), x.hi()) <= 0;
}
bool operator<(const Real& a, const Real& b) { return mpfr_less_p(a.get(), b.get()) != 0; }
bool below_or_at(const Real& r, double hi) { return mpfr_cmp_d(r.get(), hi) <= 0; }
bool above_or_at(const Real& r, double lo) { return mpfr_cmp_d(r.get(), lo) >= 0; }

// A real function of named variables.
using Values = std::map<std::string, Real>;
using RealFn = std::function<Real(const Values&)>;

// ---- a compiled spec and one of its constraints --------------------------------

class Spec {
 public:
  // `text` is a whole spec; the constraint is chosen by its name.
  Spec(const std::string& text, const std::string& constraint)
      : p_(compile_spec(text, "steps.ivm")), ws_(p_.dag) {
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
Interval sub_interval(const Interval& x, test::Random& rnd) {
  const double scale = std::ldexp(1.0, -rnd.pick(12));
  const double w = (x.hi() - x.lo()) * scale * rnd.uniform(0.0, 1.0);
  const double a = rnd.uniform(x.lo(), x.hi() - w);
  return Interval(a, a + w);
}
Box sub_box(const Box& b, test::Random& rnd) {
  Box s(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) s[i] = sub_interval(b[i], rnd);
  return s;
}

std::string show(const Box& b) {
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
const std::vector<Smooth>& smooth_expressions() {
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
std::string smooth_spec() {
  std::string s = "uncertain u in [-1, 1];\nconstraints\n";
  for (const Smooth& e : smooth_expressions()) s += std::string("  ") + e.name + ": " + e.text + " <= 100;\n";
  return s;
}

}  // namespace

// ---- make_model ---------------------------------------------------------------------

TEST(VerifierSteps, MakeModelCollectsVariablesAndDet) {
  const std::string text =
      "uncertain u in [0, 1]; v in [0, 1]; w in [0, 1];\n"
      "constraints\n  a: u <= T + 1 <= v + 2;\n  b: det([[1 + u, T], [T, 2]]) != 0;\n"
      "  c: abs(det([[1 + u, T], [T, 2]])) >= 0.1;\n  d: -det([[1 + u, T], [T, 2]]) <= 0.1;\n"
      "  e: det([[1 + u, T], [T, 2]]) + 1 <= 5;\n";
  Spec a(text, "a");
  std::vector<std::uint32_t> expect{static_cast<std::uint32_t>(a.var("T")), static_cast<std::uint32_t>(a.var("u")),
                                    static_cast<std::uint32_t>(a.var("v"))};
  std::sort(expect.begin(), expect.end());
  EXPECT_EQ(a.m().vars, expect);  // the bounds' variables too, not w
  EXPECT_EQ(a.m().det, kNoNode);
  Spec b(text, "b"), c(text, "c"), d(text, "d"), e(text, "e");
  EXPECT_EQ(b.m().det, b.c().expr);
  EXPECT_EQ(b.m().det_wrap, Op::Const);
  ASSERT_NE(c.m().det, kNoNode);
  EXPECT_EQ(c.m().det_wrap, Op::Abs);
  ASSERT_NE(d.m().det, kNoNode);
  EXPECT_EQ(d.m().det_wrap, Op::Neg);
  EXPECT_EQ(e.m().det, kNoNode);
}

// ---- natural --------------------------------------------------------------------------

// The natural enclosure contains the true value at sampled points of random
// boxes, for the expression and for bounds that depend on variables.
TEST(VerifierSteps, NaturalEnclosesSampledValues) {
  const std::string text = "uncertain u in [-1, 1];\nconstraints\n  c: u - 1 <= sin(3*T) * exp(u) - sqr(u - T) / (2 + cos(u)) <= T*u + 2;\n";
  Spec s(text, "c");
  const RealFn f = [](const Values& v) {
    const Real& T = v.at("T"); const Real& u = v.at("u");
    return sin(Real(3) * T) * exp(u) - sqr(u - T) / (Real(2) + cos(u));
  };
  const RealFn lo = [](const Values& v) { return v.at("u") - Real(1); };
  const RealFn hi = [](const Values& v) { return v.at("T") * v.at("u") + Real(2); };
  test::Random rnd(1);
  for (int iter = 0; iter < 300; ++iter) {
    const Box b = sub_box(s.p().domain(), rnd);
    const steps::Enclosure en = s.natural(b);
    SCOPED_TRACE(show(b));
    EXPECT_TRUE(en.defined);
    EXPECT_TRUE(en.continuous);
    EXPECT_FALSE(en.undefined);
    for (const Values& v : s.samples(b, rnd, 20)) {
      ASSERT_TRUE(in(f(v), en.expr)) << format_interval(en.expr) << " misses " << f(v).approx();
      ASSERT_TRUE(in(lo(v), en.lo)) << format_interval(en.lo);
      ASSERT_TRUE(in(hi(v), en.hi)) << format_interval(en.hi);
    }
  }
}

TEST(VerifierSteps, NaturalMissingBoundsAreEntire) {
  Spec s("constraints\n  c: T^2 <= 0.5;\n", "c");
  const steps::Enclosure en = s.natural(s.box({{"T", Interval(0.25, 0.5)}}));
  EXPECT_EQ(en.lo, Interval::entire());
  EXPECT_TRUE(en.hi.contains(0.5));
  EXPECT_LE(en.expr.lo(), 0.0625);
  EXPECT_GE(en.expr.hi(), 0.25);
}

TEST(VerifierSteps, NaturalDomainFlags) {
  const std::string text =
      "uncertain x in [-2, 2];\nconstraints\n  r: sqrt(x) <= 10;\n  l: log(x) <= 10;\n  d: 1/x <= 10;\n"
      "  s: sign(x) <= 10;\n  a: abs(x) <= 10;\n";
  Spec r(text, "r"), l(text, "l"), d(text, "d"), s(text, "s"), a(text, "a");
  const Interval partly(-1.0, 1.0), wholly(-2.0, -1.0), inside(0.5, 1.0);
  for (Spec* spec : {&r, &l, &d}) {
    SCOPED_TRACE(spec->c().name);
    const steps::Enclosure p = spec->natural(spec->box({{"x", partly}}));
    EXPECT_FALSE(p.defined);
    EXPECT_FALSE(p.continuous);
    EXPECT_FALSE(p.undefined);  // defined at some points of the box
    const steps::Enclosure ok = spec->natural(spec->box({{"x", inside}}));
    EXPECT_TRUE(ok.defined);
    EXPECT_TRUE(ok.continuous);
    EXPECT_FALSE(ok.undefined);
  }
  for (Spec* spec : {&r, &l}) {  // undefined at every point
    SCOPED_TRACE(spec->c().name);
    const steps::Enclosure w = spec->natural(spec->box({{"x", wholly}}));
    EXPECT_TRUE(w.undefined);
    EXPECT_FALSE(w.defined);
    EXPECT_FALSE(w.continuous);
  }
  // sqrt on [0, 1] is defined (0 is in its domain), log there is not.
  EXPECT_TRUE(r.natural(r.box({{"x", Interval(0.0, 1.0)}})).defined);
  EXPECT_FALSE(l.natural(l.box({{"x", Interval(0.0, 1.0)}})).defined);
  // sign is defined everywhere but jumps at 0.
  const steps::Enclosure sg = s.natural(s.box({{"x", partly}}));
  EXPECT_TRUE(sg.defined);
  EXPECT_FALSE(sg.continuous);
  EXPECT_FALSE(sg.undefined);
  EXPECT_TRUE(s.natural(s.box({{"x", inside}})).continuous);
  // abs is continuous across 0.
  const steps::Enclosure ab = a.natural(a.box({{"x", partly}}));
  EXPECT_TRUE(ab.defined);
  EXPECT_TRUE(ab.continuous);
}

TEST(VerifierSteps, NaturalWithGradientEnclosesTheDerivative) {
  Spec s("uncertain u in [-1, 1];\nconstraints\n  c: sin(T*u) + T^3 <= 5;\n", "c");
  const std::size_t iT = s.var("T"), iu = s.var("u");
  ASSERT_EQ(s.m().vars.size(), 2u);
  const std::size_t jT = s.m().vars[0] == iT ? 0 : 1, ju = 1 - jT;
  test::Random rnd(2);
  for (int iter = 0; iter < 200; ++iter) {
    const Box b = sub_box(s.p().domain(), rnd);
    std::vector<Interval> g;
    const steps::Enclosure en = s.with_gradient(b, g);
    ASSERT_EQ(g.size(), 2u);
    EXPECT_TRUE(en.continuous);
    for (const Values& v : s.samples(b, rnd, 10)) {
      const Real& T = v.at("T"); const Real& u = v.at("u");
      const Real dT = u * cos(T * u) + Real(3) * sqr(T), du = T * cos(T * u);
      ASSERT_TRUE(in(dT, g[jT])) << show(b) << format_interval(g[jT]);
      ASSERT_TRUE(in(du, g[ju])) << show(b) << format_interval(g[ju]);
      ASSERT_TRUE(in(sin(T * u) + T * sqr(T), en.expr));
    }
    (void)iu;
  }
}

// ---- midpoint ------------------------------------------------------------------------

TEST(VerifierSteps, MidpointLiesInEachCoordinate) {
  const Box b{Interval(0.0, 1.0), Interval(-3.0, -3.0), Interval(1e300, 1.7e308), Interval(-1e-300, 5e-324)};
  const std::vector<double> m = steps::midpoint(b);
  ASSERT_EQ(m.size(), b.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_TRUE(b[i].contains(m[i])) << i;
    EXPECT_TRUE(std::isfinite(m[i]));
  }
  EXPECT_EQ(m[0], 0.5);
  EXPECT_EQ(m[1], -3.0);
}

// ---- mean_value ------------------------------------------------------------------------

TEST(VerifierSteps, MeanValueContainsTheTrueRangeOnRandomBoxes) {
  const std::string text = smooth_spec();
  test::Random rnd(3);
  for (const Smooth& e : smooth_expressions()) {
    Spec s(text, e.name);
    SCOPED_TRACE(e.name);
    for (int iter = 0; iter < 200; ++iter) {
      const Box b = sub_box(s.p().domain(), rnd);
      std::vector<Interval> g;
      const steps::Enclosure en = s.with_gradient(b, g);
      ASSERT_TRUE(en.continuous) << show(b);
      // At the midpoint and at a random point of the box.
      std::vector<double> c = steps::midpoint(b);
      for (int k = 0; k < 2; ++k) {
        const Interval mv = steps::mean_value(s.p(), s.m(), b, c, g, en.expr, s.ws());
        ASSERT_FALSE(mv.is_empty());
        EXPECT_TRUE(subset(mv, en.expr)) << format_interval(mv) << " vs natural " << format_interval(en.expr);
        for (const Values& v : s.samples(b, rnd, 15))
          ASSERT_TRUE(in(e.f(v), mv)) << show(b) << ": " << format_interval(mv) << " misses " << e.f(v).approx();
        for (std::size_t i = 0; i < c.size(); ++i) c[i] = rnd.uniform(b[i].lo(), b[i].hi());
      }
    }
  }
}

TEST(VerifierSteps, MeanValueBeatsNaturalOnTheDependencyCase) {
  // x - x^2 on [0.4, 0.6]: natural [0.4 - 0.36, 0.6 - 0.16] = [0.04, 0.44];
  // mean value 0.25 + [-0.2, 0.2] * [-0.1, 0.1] = [0.23, 0.27]; true [0.24, 0.25].
  Spec s("uncertain x in [0, 1];\nconstraints\n  c: x - x^2 <= 0.3;\n", "c");
  const Box b = s.box({{"x", Interval(0.4, 0.6)}});
  const steps::Enclosure nat = s.natural(b);
  const Interval mv = s.mean_value(b);
  EXPECT_NEAR(nat.expr.lo(), 0.04, 1e-12);
  EXPECT_NEAR(nat.expr.hi(), 0.44, 1e-12);
  EXPECT_NEAR(mv.lo(), 0.23, 1e-12);
  EXPECT_NEAR(mv.hi(), 0.27, 1e-12);
  EXPECT_LE(mv.lo(), 0.24);
  EXPECT_GE(mv.hi(), 0.25);
  // Only the mean-value form proves x - x^2 <= 0.3 there.
  EXPECT_NE(judge(s.c(), nat.expr, nat.lo, nat.hi), Judgement::Satisfied);
  EXPECT_EQ(judge(s.c(), mv, nat.lo, nat.hi), Judgement::Satisfied);
}

TEST(VerifierSteps, MeanValueFallsBackToNatural) {
  Spec s("uncertain x in [0, 1];\nconstraints\n  c: x - x^2 <= 0.3;\n", "c");
  const Box b = s.box({{"x", Interval(0.4, 0.6)}});
  const Interval nat(0.0, 1.0);
  // No gradient (size mismatch): the natural enclosure unchanged.
  EXPECT_EQ(steps::mean_value(s.p(), s.m(), b, steps::midpoint(b), {}, nat, s.ws()), nat);
  // An unusable value at c: sqrt of a negative number.
  Spec r("uncertain x in [-1, 1];\nconstraints\n  c: sqrt(x) <= 3;\n", "c");
  const Box rb = r.box({{"x", Interval(0.0, 1.0)}});
  const std::vector<double> outside(rb.size(), -0.5);
  const std::vector<Interval> g{Interval(0.0, 10.0)};
  EXPECT_EQ(steps::mean_value(r.p(), r.m(), rb, outside, g, nat, r.ws()), nat);
}

// ---- monotone ---------------------------------------------------------------------------
//
// Upper must give [-inf, M] with M >= the true max (and close to it), Lower
// [m, +inf] with m <= the true min. f = T on [0, 1/16]: the max is 1/16 at
// T = 1/16, the min 0 at T = 0. Pinning T at the end where f is largest for the
// lower side (the fixed bug) gives m = 1/16, above the true min.

namespace {

struct MonotoneCase {
  const char* expr;  // an expression of T in [0, 1/16] and u in [-0.1, 0.1]
  RealFn f;
  double max, min;  // true extremes over the box
};

void check_monotone_case(const MonotoneCase& k) {
  const std::string text = std::string("uncertain u in [-0.1, 0.1];\nconstraints\n  c: -10 <= ") + k.expr + " <= 10;\n";
  Spec s(text, "c");
  SCOPED_TRACE(k.expr);
  const Box b = s.box({{"T", Interval(0.0, 0.0625)}, {"u", Interval(-0.1, 0.1)}});
  const Interval up = s.monotone(b, Side::Upper);
  const Interval lo = s.monotone(b, Side::Lower);
  EXPECT_EQ(up.lo(), -kInf);
  EXPECT_GE(up.hi(), k.max);
  EXPECT_LE(up.hi(), k.max + 1e-12) << "upper bound not sharp";
  EXPECT_EQ(lo.hi(), kInf);
  EXPECT_LE(lo.lo(), k.min);
  EXPECT_GE(lo.lo(), k.min - 1e-12) << "lower bound not sharp";
  // And against sampled true values.
  test::Random rnd(5);
  for (const Values& v : s.samples(b, rnd, 50)) {
    ASSERT_TRUE(below_or_at(k.f(v), up.hi()));
    ASSERT_TRUE(above_or_at(k.f(v), lo.lo()));
  }
}

}  // namespace

TEST(VerifierSteps, MonotoneIncreasingInTime) {
  check_monotone_case({"T", [](const Values& v) { return v.at("T"); }, 0.0625, 0.0});
}

TEST(VerifierSteps, MonotoneDecreasingInTime) {
  check_monotone_case({"-T", [](const Values& v) { return -v.at("T"); }, 0.0, -0.0625});
}

TEST(VerifierSteps, MonotoneWithAnUncertainVariable) {
  // Increasing in T, decreasing in u; then the reverse.
  check_monotone_case({"T - 2*u", [](const Values& v) { return v.at("T") - Real(2) * v.at("u"); }, 0.2625, -0.2});
  check_monotone_case({"4*u - 8*T", [](const Values& v) { return Real(4) * v.at("u") - Real(8) * v.at("T"); }, 0.4, -0.9});
  // Non-linear, increasing in both: exp(T) * (u + 1).
  const double e16 = std::exp(0.0625);
  check_monotone_case({"exp(T) * (u + 1)", [](const Values& v) { return exp(v.at("T")) * (v.at("u") + Real(1)); },
                       e16 * 1.1, 0.9});
}

TEST(VerifierSteps, MonotoneCatchesASideMixUpOnOneSidedConstraints) {
  // The same question as the verifier asks it: `T >= 0.01` on [0, 1/16] is
  // violated at T = 0, so the Lower enclosure must reach below 0.01.
  Spec s("constraints\n  c: T >= 0.01;\n", "c");
  const Box b = s.box({{"T", Interval(0.0, 0.0625)}});
  std::vector<Interval> g;
  const steps::Enclosure en = s.with_gradient(b, g);
  const Interval lo = steps::monotone(s.p(), s.m(), b, g, Side::Lower, s.ws());
  EXPECT_LE(lo.lo(), 0.0);
  EXPECT_FALSE(side_holds(s.c(), Side::Lower, intersect(en.expr, lo), en.lo));
  // `-T <= -0.01`, the same constraint written decreasing.
  Spec d("constraints\n  c: -T <= -0.01;\n", "c");
  std::vector<Interval> gd;
  const steps::Enclosure ed = d.with_gradient(b, gd);
  const Interval up = steps::monotone(d.p(), d.m(), b, gd, Side::Upper, d.ws());
  EXPECT_GE(up.hi(), 0.0);
  EXPECT_FALSE(side_holds(d.c(), Side::Upper, intersect(ed.expr, up), ed.hi));
}

TEST(VerifierSteps, MonotoneConstantInAVariable) {
  // The bounds depend on u, the expression does not: its partial in u is 0,
  // u may be pinned anywhere. T is not monotone (sqr(T - 0.25) on [0, 1]).
  Spec s("uncertain u in [-1, 1];\nconstraints\n  c: u - 1 <= sqr(T - 0.25) <= u + 2;\n", "c");
  ASSERT_EQ(s.m().vars.size(), 2u);
  const Box b = s.p().domain();  // T in [0, 1]: max 0.5625 at T = 1, min 0 at T = 0.25
  const Interval up = s.monotone(b, Side::Upper), lo = s.monotone(b, Side::Lower);
  EXPECT_EQ(up.lo(), -kInf);
  EXPECT_TRUE(std::isfinite(up.hi())) << "u has a zero partial: it is pinned";
  EXPECT_GE(up.hi(), 0.5625);
  EXPECT_EQ(lo.hi(), kInf);
  EXPECT_TRUE(std::isfinite(lo.lo()));
  EXPECT_LE(lo.lo(), 0.0);
  // The expression itself with a zero partial in u: T + u - u on [0, 1/16].
  check_monotone_case({"T + u - u", [](const Values& v) { return v.at("T"); }, 0.0625, 0.0});
  check_monotone_case({"u - u - T", [](const Values& v) { return -v.at("T"); }, 0.0, -0.0625});
}

TEST(VerifierSteps, MonotoneNonMonotoneVariableIsNotPinned) {
  Spec s("constraints\n  c: -1 <= sqr(T - 0.5) <= 0.2;\n", "c");
  const Box b = s.box({{"T", Interval(0.0, 1.0)}});
  for (Side side : {Side::Upper, Side::Lower}) {
    const Interval r = s.monotone(b, side);
    // Nothing to pin: entire (or at least valid: max 0.25, min 0).
    EXPECT_EQ(r, Interval::entire());
    EXPECT_GE(r.hi(), 0.25);
    EXPECT_LE(r.lo(), 0.0);
  }
  // One monotone variable, one not: T + sqr(u) on [0, 1/16] x [-1, 1].
  Spec m("uncertain u in [-1, 1];\nconstraints\n  c: T + sqr(u) <= 1;\n", "c");
  const Box mb = m.box({{"T", Interval(0.0, 0.0625)}, {"u", Interval(-1.0, 1.0)}});
  const Interval up = m.monotone(mb, Side::Upper), lo = m.monotone(mb, Side::Lower);
  EXPECT_GE(up.hi(), 1.0625);
  EXPECT_LE(up.hi(), 1.0625 + 1e-12);
  EXPECT_LE(lo.lo(), 0.0);
  EXPECT_GE(lo.lo(), -1e-12);
  // A degenerate variable is never "pinned": the result is entire.
  const Box pt = m.box({{"T", Interval(0.03125)}, {"u", Interval(-1.0, 1.0)}});
  EXPECT_EQ(m.monotone(pt, Side::Upper), Interval::entire());
  // No gradient: entire.
  EXPECT_EQ(steps::monotone(m.p(), m.m(), mb, {}, Side::Lower, m.ws()), Interval::entire());
}

// Property: on random boxes of the smooth expressions, the Upper result is
// above every sampled value, the Lower result below, the far side open.
TEST(VerifierSteps, MonotoneIsValidOnRandomBoxes) {
  const std::string text = smooth_spec();
  test::Random rnd(6);
  int pinned = 0;
  for (const Smooth& e : smooth_expressions()) {
    Spec s(text, e.name);
    SCOPED_TRACE(e.name);
    for (int iter = 0; iter < 300; ++iter) {
      const Box b = sub_box(s.p().domain(), rnd);
      std::vector<Interval> g;
      const steps::Enclosure en = s.with_gradient(b, g);
      ASSERT_TRUE(en.continuous);
      const Interval up = steps::monotone(s.p(), s.m(), b, g, Side::Upper, s.ws());
      const Interval lo = steps::monotone(s.p(), s.m(), b, g, Side::Lower, s.ws());
      ASSERT_EQ(up.lo(), -kInf);
      ASSERT_EQ(lo.hi(), kInf);
      if (std::isfinite(up.hi())) ++pinned;
      for (const Values& v : s.samples(b, rnd, 15)) {
        const Real y = e.f(v);
        ASSERT_TRUE(below_or_at(y, up.hi())) << show(b) << ": max " << up.hi() << " < " << y.approx();
        ASSERT_TRUE(above_or_at(y, lo.lo())) << show(b) << ": min " << lo.lo() << " > " << y.approx();
      }
    }
  }
  EXPECT_GT(pinned, 500);  // most small boxes are monotone in some variable
}

// ---- centred_regular ----------------------------------------------------------------------

namespace {

// det = 2 - 2 T^2 - u^2: singular on the ellipse T^2 + u^2 / 2 = 1.
const char* const kDet3 =
    "uncertain u in [-0.5, 0.5];\ntime T in [0, 1.25];\n"
    "constraints\n  s: det([[1, T, u], [T, 1, 0], [u, 0, 2]]) != 0;\n"
    "  d: det([[1, T, u], [T, 1, 0], [u, 0, 2]]) <= 10;\n"
    "  a: abs(det([[1, T, u], [T, 1, 0], [u, 0, 2]])) >= 0.01;\n"
    "  n: -det([[1, T, u], [T, 1, 0], [u, 0, 2]]) <= 10;\n"
    "  o: T*u <= 10;\n";
Real det3(const Values& v) {
  const Real& T = v.at("T"); const Real& u = v.at("u");
  return Real(2) - Real(2) * sqr(T) - sqr(u);
}
// Its exact range over a box: it decreases in |T| and |u|.
void det3_range(const Box& b, std::size_t iT, std::size_t iu, double& lo, double& hi) {
  auto small = [](const Interval& x) { return x.contains_zero() ? 0.0 : std::min(std::fabs(x.lo()), std::fabs(x.hi())); };
  const double Tmax = b[iT].mag(), umax = b[iu].mag(), Tmin = small(b[iT]), umin = small(b[iu]);
  lo = 2 - 2 * Tmax * Tmax - umax * umax;  // rounded: used with a margin
  hi = 2 - 2 * Tmin * Tmin - umin * umin;
}

}  // namespace

TEST(VerifierSteps, CentredRegularProvesARegularMatrix) {
  // 2x2: det = (1 + u)(2 + T) - v w >= 0.9 * 2 - 0.01 > 0 on the box.
  Spec s("uncertain u in [-0.1, 0.1]; v in [-0.1, 0.1]; w in [-0.1, 0.1];\n"
         "constraints\n  s: det([[1 + u, v], [w, 2 + T]]) != 0;\n", "s");
  EXPECT_TRUE(s.centred_regular(s.p().domain()));
  // 3x3 around T = 0.3, u = 0 (det about 1.82).
  Spec t(kDet3, "s");
  EXPECT_TRUE(t.centred_regular(t.box({{"T", Interval(0.25, 0.35)}, {"u", Interval(-0.05, 0.05)}})));
  // Negative determinant, T in [1.1, 1.2] (det about -0.4 to -0.9).
  EXPECT_TRUE(t.centred_regular(t.box({{"T", Interval(1.1, 1.15)}, {"u", Interval(-0.05, 0.05)}})));
  // A rotation: det 1 everywhere.
  Spec r("constraints\n  s: det(rotz(T)) != 0;\n", "s");
  EXPECT_TRUE(r.centred_regular(r.box({{"T", Interval(0.0, 0.125)}})));
}

TEST(VerifierSteps, CentredRegularRefusesABoxWithASingularMatrix) {
  Spec s("time T in [0, 2];\nconstraints\n  s: det([[T, 1], [1, T]]) != 0;\n", "s");
  EXPECT_FALSE(s.centred_regular(s.box({{"T", Interval(0.9, 1.1)}})));      // T = 1 inside
  EXPECT_FALSE(s.centred_regular(s.box({{"T", Interval(1.0, 1.0)}})));      // singular point
  EXPECT_FALSE(s.centred_regular(s.box({{"T", Interval(0.5, 1.0)}})));      // touching
  EXPECT_FALSE(s.centred_regular(s.box({{"T", Interval(0.9375, 1.0)}})));
  EXPECT_TRUE(s.centred_regular(s.box({{"T", Interval(0.0, 0.25)}})));      // det in [-1, -0.94]
  Spec t(kDet3, "s");
  EXPECT_FALSE(t.centred_regular(t.box({{"T", Interval(0.95, 1.05)}, {"u", Interval(-0.1, 0.1)}})));
  EXPECT_FALSE(t.centred_regular(t.box({{"T", Interval(1.0)}, {"u", Interval(0.0)}})));
  // Only `det(K) != 0` itself: not a bound on det, not abs(det) != 0.
  Spec d(kDet3, "d");
  EXPECT_FALSE(d.centred_regular(d.box({{"T", Interval(0.25, 0.35)}, {"u", Interval(-0.05, 0.05)}})));
  Spec a("uncertain u in [-0.1, 0.1];\nconstraints\n  s: abs(det([[1 + u, T], [T, 2]])) != 0;\n", "s");
  EXPECT_FALSE(a.centred_regular(a.box({{"T", Interval(0.0, 0.1)}})));
}

// A regression: steps::centred_regular once called is_regular_centered after
// the guard of centred_matrix had ended, so the regularity test ran in
// round-to-nearest. On T in [1, 1.0625], K = [[T, 1], [1, T]] is singular at
// T = 1 and the contraction factor of the preconditioned test is exactly 1
// there: rounded to nearest it came out below 1 and the box was "proven"
// regular (`verify` answered safe). Called here without any guard, as the
// verifier calls it.
TEST(VerifierSteps, CentredRegularRefusesASingularEndOfTheBox) {
  Spec s("time T in [0, 2];\nconstraints\n  s: det([[T, 1], [1, T]]) != 0;\n", "s");
  const Box b = s.box({{"T", Interval(1.0, 1.0625)}});
  EXPECT_FALSE(s.centred_regular(b)) << "det([[T, 1], [1, T]]) = 0 at T = 1";
}

TEST(VerifierSteps, CentredRegularRefusesASingularEndOfTheBoxInUpwardRounding) {
  // The same question inside a RoundingUpward guard (what the linear algebra
  // requires): refused, as it must be.
  Spec s("time T in [0, 2];\nconstraints\n  s: det([[T, 1], [1, T]]) != 0;\n", "s");
  RoundingUpward up;
  EXPECT_FALSE(s.centred_regular(s.box({{"T", Interval(1.0, 1.0625)}})));
  EXPECT_FALSE(s.centred_regular(s.box({{"T", Interval(0.9375, 1.0)}})));
}

// Property: on random boxes of the 3x3, centred_regular is never true on a box
// that contains a singular matrix, and when true the sampled determinants all
// have one non-zero sign. It does conclude on many boxes.
TEST(VerifierSteps, CentredRegularIsSoundOnRandomBoxes) {
  Spec s(kDet3, "s");
  const std::size_t iT = s.var("T"), iu = s.var("u");
  test::Random rnd(7);
  int proven = 0, singular = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    const Box b = sub_box(s.p().domain(), rnd);
    double lo = 0, hi = 0;
    det3_range(b, iT, iu, lo, hi);
    // (a margin for the double evaluation of the range; boxes closer than it
    // to singular are only checked by sampling)
    const bool contains_singular = lo <= -1e-9 && hi >= 1e-9;
    const bool regular = s.centred_regular(b);
    if (contains_singular) {
      ++singular;
      ASSERT_FALSE(regular) << show(b);
    }
    if (regular) {
      ++proven;
      int sign = 0;
      for (const Values& v : s.samples(b, rnd, 10)) {
        const int sg = det3(v).sign();
        ASSERT_NE(sg, 0) << show(b);
        if (sign == 0) sign = sg;
        ASSERT_EQ(sg, sign) << show(b);
      }
    }
  }
  EXPECT_GT(proven, 1000);
  EXPECT_GT(singular, 50);
}

// ---- centred_det ----------------------------------------------------------------------------

TEST(VerifierSteps, CentredDetEnclosesTheDeterminantAndItsWrappings) {
  Spec d(kDet3, "d"), a(kDet3, "a"), n(kDet3, "n");
  test::Random rnd(8);
  int positive = 0, negative = 0, mixed = 0;
  for (int iter = 0; iter < 1000; ++iter) {
    const Box b = sub_box(d.p().domain(), rnd);
    const Interval rd = d.centred_det(b), ra = a.centred_det(b), rn = n.centred_det(b);
    SCOPED_TRACE(show(b));
    ASSERT_FALSE(rd.is_empty());
    ASSERT_TRUE(rd.is_bounded());
    // The wrappings are exactly the same enclosure, wrapped.
    Interval abs_rd, neg_rd;
    {
      RoundingUpward up;
      abs_rd = abs(rd);
      neg_rd = -rd;
    }
    ASSERT_EQ(ra, abs_rd) << format_interval(ra) << " vs " << format_interval(rd);
    ASSERT_EQ(rn, neg_rd) << format_interval(rn) << " vs " << format_interval(rd);
    ASSERT_GE(ra.lo(), 0.0);
    for (const Values& v : d.samples(b, rnd, 15)) {
      const Real x = det3(v);
      ASSERT_TRUE(in(x, rd)) << format_interval(rd) << " misses " << x.approx();
      ASSERT_TRUE(in(abs(x), ra)) << format_interval(ra);
      ASSERT_TRUE(in(-x, rn)) << format_interval(rn);
    }
    (rd.lo() > 0 ? positive : rd.hi() < 0 ? negative : mixed)++;
  }
  EXPECT_GT(positive, 100);
  EXPECT_GT(negative, 50);
  EXPECT_GT(mixed, 20);
}

TEST(VerifierSteps, CentredDetSignsOfTheWrappings) {
  // det = 2 - 2 T^2 - u^2 is about -0.9 on T in [1.15, 1.2], u in [0, 0.01].
  Spec d(kDet3, "d"), a(kDet3, "a"), n(kDet3, "n");
  const Box b = d.box({{"T", Interval(1.15, 1.2)}, {"u", Interval(0.0, 0.01)}});
  const Interval rd = d.centred_det(b), ra = a.centred_det(b), rn = n.centred_det(b);
  // True range [2 - 2*1.44 - 1e-4, 2 - 2*1.3225] = [-0.8801, -0.645].
  EXPECT_LE(rd.lo(), -0.8801);
  EXPECT_GE(rd.hi(), -0.645);
  EXPECT_LT(rd.hi(), 0.0);
  EXPECT_GT(ra.lo(), 0.0);
  EXPECT_GE(ra.hi(), 0.8801);
  EXPECT_GT(rn.lo(), 0.0);
  EXPECT_GE(rn.hi(), 0.8801);
  EXPECT_LE(rn.lo(), 0.645);
}

TEST(VerifierSteps, CentredDetIsEntireForOtherExpressions) {
  Spec o(kDet3, "o");
  EXPECT_EQ(o.centred_det(o.p().domain()), Interval::entire());
  Spec e("uncertain u in [-0.1, 0.1];\nconstraints\n  e: det([[1 + u, T], [T, 2]]) + 1 <= 5;\n"
         "  q: sqr(det([[1 + u, T], [T, 2]])) <= 5;\n", "e");
  EXPECT_EQ(e.centred_det(e.p().domain()), Interval::entire());
  Spec q("uncertain u in [-0.1, 0.1];\nconstraints\n  e: det([[1 + u, T], [T, 2]]) + 1 <= 5;\n"
         "  q: sqr(det([[1 + u, T], [T, 2]])) <= 5;\n", "q");
  EXPECT_EQ(q.centred_det(q.p().domain()), Interval::entire());
}

// ---- evaluate_point ---------------------------------------------------------------------------

TEST(VerifierSteps, EvaluatePointTwoSided) {
  Spec s("constraints\n  c: 0.25 <= T <= 0.75;\n", "c");
  auto at = [&s](double t) { return s.evaluate_point(s.point({{"T", t}})); };
  const steps::PointValue above = at(0.8);
  EXPECT_EQ(above.judgement, Judgement::Violated);
  EXPECT_FALSE(above.undefined);
  EXPECT_TRUE(side_fails(s.c(), Side::Upper, above.at.expr, above.at.hi));
  EXPECT_FALSE(side_fails(s.c(), Side::Lower, above.at.expr, above.at.lo));
  const steps::PointValue below = at(0.1);
  EXPECT_EQ(below.judgement, Judgement::Violated);
  EXPECT_TRUE(side_fails(s.c(), Side::Lower, below.at.expr, below.at.lo));
  EXPECT_FALSE(side_fails(s.c(), Side::Upper, below.at.expr, below.at.hi));
  EXPECT_EQ(at(0.5).judgement, Judgement::Satisfied);
  // Exactly on the non-strict bounds: not violated.
  EXPECT_EQ(at(0.75).judgement, Judgement::Satisfied);
  EXPECT_EQ(at(0.25).judgement, Judgement::Satisfied);
  EXPECT_EQ(at(std::nextafter(0.75, 1.0)).judgement, Judgement::Violated);
  EXPECT_EQ(at(std::nextafter(0.25, 0.0)).judgement, Judgement::Violated);
}

TEST(VerifierSteps, EvaluatePointStrictBoundsAtEquality) {
  Spec s("constraints\n  c: 0.25 < T < 0.75;\n", "c");
  auto at = [&s](double t) { return s.evaluate_point(s.point({{"T", t}})); };
  const steps::PointValue hi = at(0.75);
  EXPECT_EQ(hi.judgement, Judgement::Violated);
  EXPECT_TRUE(side_fails(s.c(), Side::Upper, hi.at.expr, hi.at.hi));
  EXPECT_FALSE(side_fails(s.c(), Side::Lower, hi.at.expr, hi.at.lo));
  const steps::PointValue lo = at(0.25);
  EXPECT_EQ(lo.judgement, Judgement::Violated);
  EXPECT_TRUE(side_fails(s.c(), Side::Lower, lo.at.expr, lo.at.lo));
  EXPECT_FALSE(side_fails(s.c(), Side::Upper, lo.at.expr, lo.at.hi));
  EXPECT_EQ(at(0.5).judgement, Judgement::Satisfied);
  EXPECT_EQ(at(std::nextafter(0.75, 0.0)).judgement, Judgement::Satisfied);
}

TEST(VerifierSteps, EvaluatePointWithBoundsThatAreNotDoubles) {
  // 0.7 is not a double: at the double nearest to it, T <= 0.7 may or may not
  // hold, so nothing is certain.
  Spec s("constraints\n  c: T <= 0.7;\n", "c");
  const double below = 0.7, above = std::nextafter(0.7, 1.0);  // the doubles around the real 0.7
  ASSERT_TRUE(Real(below) < Real::decimal("0.7") && Real::decimal("0.7") < Real(above));
  // Below the real 0.7: holds, and the enclosure of 0.7 shows it.
  EXPECT_EQ(s.evaluate_point(s.point({{"T", below}})).judgement, Judgement::Satisfied);
  // Above it: fails, but the enclosure of 0.7 reaches `above`: not certain.
  EXPECT_EQ(s.evaluate_point(s.point({{"T", above}})).judgement, Judgement::Undecided);
  EXPECT_EQ(s.evaluate_point(s.point({{"T", std::nextafter(above, 1.0)}})).judgement, Judgement::Violated);
  // The real 0.1 + 0.9 is 1; its enclosure is wide. At T = 1, T < 1 fails,
  // but the enclosure cannot show it; it must never be called satisfied.
  Spec d("constraints\n  d: T < 0.1 + 0.9;\n", "d");
  EXPECT_NE(d.evaluate_point(d.point({{"T", 1.0}})).judgement, Judgement::Satisfied);
  Spec f("constraints\n  f: T < max(1, 0.1 + 0.9);\n", "f");
  const steps::PointValue vf = f.evaluate_point(f.point({{"T", 1.0}}));
  EXPECT_NE(vf.judgement, Judgement::Satisfied) << format_interval(vf.at.hi);
  Spec e("constraints\n  e: T <= max(1, 0.1 + 0.9);\n", "e");
  EXPECT_EQ(e.evaluate_point(e.point({{"T", 1.0}})).judgement, Judgement::Satisfied);
}

TEST(VerifierSteps, EvaluatePointWithABoundOnAVariable) {
  Spec s("uncertain u in [0, 1];\nconstraints\n  c: u - 0.5 <= T <= u;\n", "c");
  EXPECT_EQ(s.evaluate_point(s.point({{"T", 0.5}, {"u", 0.5}})).judgement, Judgement::Satisfied);
  EXPECT_EQ(s.evaluate_point(s.point({{"T", 0.0}, {"u", 0.5}})).judgement, Judgement::Satisfied);
  const steps::PointValue hi = s.evaluate_point(s.point({{"T", 0.75}, {"u", 0.5}}));
  EXPECT_EQ(hi.judgement, Judgement::Violated);
  EXPECT_TRUE(side_fails(s.c(), Side::Upper, hi.at.expr, hi.at.hi));
  const steps::PointValue lo = s.evaluate_point(s.point({{"T", 0.25}, {"u", 1.0}}));
  EXPECT_EQ(lo.judgement, Judgement::Violated);
  EXPECT_TRUE(side_fails(s.c(), Side::Lower, lo.at.expr, lo.at.lo));
  EXPECT_FALSE(side_fails(s.c(), Side::Upper, lo.at.expr, lo.at.hi));
}

TEST(VerifierSteps, EvaluatePointUndefinedIsViolated) {
  const std::string text =
      "constraints\n  l: log(T) >= -100;\n  d: 1/(T - 0.5) <= 100;\n  r: sqrt(T - 1) >= 0;\n"
      "  ok: sqrt(T) >= 0;\n";
  // (constraint, a point where it is undefined, one where it is defined)
  const std::vector<std::tuple<std::string, double, double>> cases{{"l", 0.0, 0.75}, {"d", 0.5, 0.75}, {"r", 0.0, 1.0}};
  for (const auto& [name, t, defined] : cases) {
    Spec s(text, name);
    SCOPED_TRACE(name);
    const steps::PointValue v = s.evaluate_point(s.point({{"T", t}}));
    EXPECT_TRUE(v.undefined);
    EXPECT_EQ(v.judgement, Judgement::Violated);
    // Defined elsewhere: not undefined.
    const steps::PointValue w = s.evaluate_point(s.point({{"T", defined}}));
    EXPECT_FALSE(w.undefined);
    EXPECT_NE(w.judgement, Judgement::Violated);
  }
  Spec ok(text, "ok");
  const steps::PointValue z = ok.evaluate_point(ok.point({{"T", 0.0}}));
  EXPECT_FALSE(z.undefined);
  EXPECT_EQ(z.judgement, Judgement::Satisfied);
}

TEST(VerifierSteps, EvaluatePointNotZeroSign) {
  const std::string text = "constraints\n  c: T - 0.5 != 0;\n  d: T - 0.1 != 0;\n";
  Spec s(text, "c");
  const steps::PointValue pos = s.evaluate_point(s.point({{"T", 0.75}}));
  EXPECT_EQ(pos.sign, 1);
  EXPECT_EQ(pos.judgement, Judgement::Satisfied);
  const steps::PointValue neg = s.evaluate_point(s.point({{"T", 0.25}}));
  EXPECT_EQ(neg.sign, -1);
  EXPECT_EQ(neg.judgement, Judgement::Satisfied);
  const steps::PointValue zero = s.evaluate_point(s.point({{"T", 0.5}}));
  EXPECT_EQ(zero.sign, 0);
  EXPECT_EQ(zero.judgement, Judgement::Violated);
  EXPECT_FALSE(zero.undefined);
  // The double 0.1 is not the real 0.1: T - 0.1 is not certainly zero there,
  // and its sign is not certain either.
  Spec d(text, "d");
  const steps::PointValue near = d.evaluate_point(d.point({{"T", 0.1}}));
  EXPECT_EQ(near.sign, 0);
  EXPECT_EQ(near.judgement, Judgement::Undecided);
  // Bounds constraints report no sign.
  Spec b("constraints\n  c: T - 0.5 <= 1;\n", "c");
  EXPECT_EQ(b.evaluate_point(b.point({{"T", 0.75}})).sign, 0);
}
