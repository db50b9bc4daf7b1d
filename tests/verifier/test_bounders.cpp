// The bounders (verifier/bounders.hpp), each one alone, on small specs: boxes
// where a bounder must conclude and boxes where it must not, on the upper and
// on the lower side, and enclosures checked against MPFR on random boxes.
#include "verifier/fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

using namespace ivm;
using namespace ivm::fixture;

// ---- natural --------------------------------------------------------------------------

// The natural enclosure contains the true value at sampled points of random
// boxes, for the expression and for bounds that depend on variables.
TEST(Bounders, NaturalEnclosesSampledValues) {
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

TEST(Bounders, NaturalMissingBoundsAreEntire) {
  Spec s("constraints\n  c: T^2 <= 0.5;\n", "c");
  const steps::Enclosure en = s.natural(s.box({{"T", Interval(0.25, 0.5)}}));
  EXPECT_EQ(en.lo, Interval::entire());
  EXPECT_TRUE(en.hi.contains(0.5));
  EXPECT_LE(en.expr.lo(), 0.0625);
  EXPECT_GE(en.expr.hi(), 0.25);
}

TEST(Bounders, NaturalDomainFlags) {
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

TEST(Bounders, NaturalWithGradientEnclosesTheDerivative) {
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

TEST(Bounders, MidpointLiesInEachCoordinate) {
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

TEST(Bounders, MeanValueContainsTheTrueRangeOnRandomBoxes) {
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

TEST(Bounders, MeanValueBeatsNaturalOnTheDependencyCase) {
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

TEST(Bounders, MeanValueFallsBackToNatural) {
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

TEST(Bounders, MonotoneIncreasingInTime) {
  check_monotone_case({"T", [](const Values& v) { return v.at("T"); }, 0.0625, 0.0});
}

TEST(Bounders, MonotoneDecreasingInTime) {
  check_monotone_case({"-T", [](const Values& v) { return -v.at("T"); }, 0.0, -0.0625});
}

TEST(Bounders, MonotoneWithAnUncertainVariable) {
  // Increasing in T, decreasing in u; then the reverse.
  check_monotone_case({"T - 2*u", [](const Values& v) { return v.at("T") - Real(2) * v.at("u"); }, 0.2625, -0.2});
  check_monotone_case({"4*u - 8*T", [](const Values& v) { return Real(4) * v.at("u") - Real(8) * v.at("T"); }, 0.4, -0.9});
  // Non-linear, increasing in both: exp(T) * (u + 1).
  const double e16 = std::exp(0.0625);
  check_monotone_case({"exp(T) * (u + 1)", [](const Values& v) { return exp(v.at("T")) * (v.at("u") + Real(1)); },
                       e16 * 1.1, 0.9});
}

TEST(Bounders, MonotoneCatchesASideMixUpOnOneSidedConstraints) {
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

TEST(Bounders, MonotoneConstantInAVariable) {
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

TEST(Bounders, MonotoneNonMonotoneVariableIsNotPinned) {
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
TEST(Bounders, MonotoneIsValidOnRandomBoxes) {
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

TEST(Bounders, CentredRegularProvesARegularMatrix) {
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

TEST(Bounders, CentredRegularRefusesABoxWithASingularMatrix) {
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
TEST(Bounders, CentredRegularRefusesASingularEndOfTheBox) {
  Spec s("time T in [0, 2];\nconstraints\n  s: det([[T, 1], [1, T]]) != 0;\n", "s");
  const Box b = s.box({{"T", Interval(1.0, 1.0625)}});
  EXPECT_FALSE(s.centred_regular(b)) << "det([[T, 1], [1, T]]) = 0 at T = 1";
}

TEST(Bounders, CentredRegularRefusesASingularEndOfTheBoxInUpwardRounding) {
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
TEST(Bounders, CentredRegularIsSoundOnRandomBoxes) {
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

TEST(Bounders, CentredDetEnclosesTheDeterminantAndItsWrappings) {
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

TEST(Bounders, CentredDetSignsOfTheWrappings) {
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

TEST(Bounders, CentredDetIsEntireForOtherExpressions) {
  Spec o(kDet3, "o");
  EXPECT_EQ(o.centred_det(o.p().domain()), Interval::entire());
  Spec e("uncertain u in [-0.1, 0.1];\nconstraints\n  e: det([[1 + u, T], [T, 2]]) + 1 <= 5;\n"
         "  q: sqr(det([[1 + u, T], [T, 2]])) <= 5;\n", "e");
  EXPECT_EQ(e.centred_det(e.p().domain()), Interval::entire());
  Spec q("uncertain u in [-0.1, 0.1];\nconstraints\n  e: det([[1 + u, T], [T, 2]]) + 1 <= 5;\n"
         "  q: sqr(det([[1 + u, T], [T, 2]])) <= 5;\n", "q");
  EXPECT_EQ(q.centred_det(q.p().domain()), Interval::entire());
}

