// Enclosure property of every interval operation, against MPFR at 200 bits.
//
// For each operation: 10 000 random boxes (fixed seed) centred on critical
// points (0, +-1, multiples of pi/2, domain edges, random magnitudes) with
// widths from 0 to huge. At sample points of each box (ends, middle, random
// interior points, the doubles next to multiples of pi/2 inside the box) the
// exact value f(p) is bracketed by MPFR (computed rounded down and rounded up,
// then converted to double in the same direction) and must lie in our
// enclosure of f over the box.
#include "core/interval.hpp"
#include "support/mpfr_reference.hpp"

#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <functional>
#include <random>
#include <string>
#include <vector>

using namespace ivm;

namespace {

constexpr int kBoxes = ivm::test::sampled(10000);
constexpr mpfr_prec_t kPrec = 200;
constexpr double kInf = Interval::inf();

// f(p) as a double interval [down, up] from MPFR; false if MPFR says NaN
// (outside the domain).
using MpfrUnary = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t);
using MpfrBinary = int (*)(mpfr_ptr, mpfr_srcptr, mpfr_srcptr, mpfr_rnd_t);

// f(p) bracketed by MPFR (see support/mpfr_reference.hpp).
bool eval_mpfr(const test::MpfrFunction& f, double x, double y, double& lo, double& hi) {
  return test::mpfr_bracket(f, x, y, lo, hi);
}

test::Random& rng() {
  static test::Random r(20240611);
  return r;
}
double uniform(double a, double b) { return rng().uniform(a, b); }
int pick(int n) { return rng().pick(n); }

// A centre near a critical point and a random width (0 .. huge).
double random_centre() {
  switch (pick(7)) {
    case 0: return 0.0;
    case 1: return pick(2) ? 1.0 : -1.0;
    case 2: return (pick(33) - 16) * (M_PI / 2);  // double near k pi/2
    case 3: return uniform(-10, 10);
    case 4: return (pick(2) ? 1 : -1) * std::pow(10.0, uniform(-300, 300));
    case 5: return (pick(2) ? 1 : -1) * std::pow(10.0, uniform(-5, 5));
    default: return std::nextafter((pick(9) - 4) * (M_PI / 2), pick(2) ? kInf : -kInf);
  }
}
double random_width() {
  static const double scales[] = {0, 1e-300, 1e-17, 1e-12, 1e-8, 1e-4, 0.01, 0.3, 1, 3, 10, 1e3, 1e8, 1e300};
  return scales[pick(14)] * uniform(0, 1);
}
Interval random_box() {
  const double c = random_centre();
  double lo = c - random_width(), hi = c + random_width();
  if (pick(40) == 0) lo = -kInf;
  if (pick(40) == 0) hi = kInf;
  if (!std::isfinite(lo) && !std::isfinite(hi) && pick(2)) hi = c;
  return Interval(std::min(lo, hi), std::max(lo, hi));
}

// Sample points of a box: ends (finite ones), middle, interior, and the
// doubles around multiples of pi/2 that fall inside.
std::vector<double> samples(const Interval& x) {
  std::vector<double> s;
  const double lo = std::isfinite(x.lo()) ? x.lo() : -1e300;
  const double hi = std::isfinite(x.hi()) ? x.hi() : 1e300;
  if (lo > hi) return s;
  s.push_back(lo);
  s.push_back(hi);
  s.push_back(x.mid());
  for (int i = 0; i < 3; ++i) s.push_back(std::clamp(lo + (hi - lo) * uniform(0, 1), lo, hi));
  if (hi - lo < 40 && std::fabs(lo) < 1e6) {
    for (double k = std::ceil(lo / (M_PI / 2)) - 1; k * (M_PI / 2) <= hi + 1; ++k) {
      const double c = k * (M_PI / 2);
      for (double p : {std::nextafter(c, -kInf), c, std::nextafter(c, kInf)})
        if (lo <= p && p <= hi) s.push_back(p);
    }
  }
  for (double p : {0.0, 1.0, -1.0})
    if (lo <= p && p <= hi) s.push_back(p);
  return s;
}

struct Op {
  std::string name;
  int arity;
  std::function<Interval(const Interval&, const Interval&)> f;
  std::function<int(mpfr_ptr, mpfr_srcptr, mpfr_srcptr, mpfr_rnd_t)> ref;
  std::function<bool(double, double)> in_domain;
};

auto un(MpfrUnary g) {
  return [g](mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr, mpfr_rnd_t d) { return g(r, a, d); };
}
auto bin(MpfrBinary g) {
  return [g](mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr b, mpfr_rnd_t d) { return g(r, a, b, d); };
}
bool always(double, double) { return true; }

int mp_sqr(mpfr_ptr r, mpfr_srcptr a, mpfr_rnd_t d) { return mpfr_sqr(r, a, d); }
int mp_sign(mpfr_ptr r, mpfr_srcptr a, mpfr_rnd_t) { return mpfr_set_si(r, mpfr_sgn(a), MPFR_RNDN); }

std::vector<Op> operations() {
  std::vector<Op> ops = {
      {"add", 2, [](auto& a, auto& b) { return a + b; }, bin(mpfr_add), always},
      {"sub", 2, [](auto& a, auto& b) { return a - b; }, bin(mpfr_sub), always},
      {"mul", 2, [](auto& a, auto& b) { return a * b; }, bin(mpfr_mul), always},
      {"div", 2, [](auto& a, auto& b) { return a / b; }, bin(mpfr_div), [](double, double b) { return b != 0; }},
      {"neg", 1, [](auto& a, auto&) { return -a; }, un(mpfr_neg), always},
      {"sqr", 1, [](auto& a, auto&) { return sqr(a); }, un(mp_sqr), always},
      {"sqrt", 1, [](auto& a, auto&) { return sqrt(a); }, un(mpfr_sqrt), [](double a, double) { return a >= 0; }},
      {"exp", 1, [](auto& a, auto&) { return exp(a); }, un(mpfr_exp), always},
      {"log", 1, [](auto& a, auto&) { return log(a); }, un(mpfr_log), [](double a, double) { return a > 0; }},
      {"sin", 1, [](auto& a, auto&) { return sin(a); }, un(mpfr_sin), always},
      {"cos", 1, [](auto& a, auto&) { return cos(a); }, un(mpfr_cos), always},
      {"tan", 1, [](auto& a, auto&) { return tan(a); }, un(mpfr_tan), always},
      {"asin", 1, [](auto& a, auto&) { return asin(a); }, un(mpfr_asin), [](double a, double) { return std::fabs(a) <= 1; }},
      {"acos", 1, [](auto& a, auto&) { return acos(a); }, un(mpfr_acos), [](double a, double) { return std::fabs(a) <= 1; }},
      {"atan", 1, [](auto& a, auto&) { return atan(a); }, un(mpfr_atan), always},
      {"atan2", 2, [](auto& a, auto& b) { return atan2(a, b); }, bin(mpfr_atan2), [](double a, double b) { return a != 0 || b != 0; }},
      {"abs", 1, [](auto& a, auto&) { return abs(a); }, un(mpfr_abs), always},
      {"sign", 1, [](auto& a, auto&) { return sign(a); }, un(mp_sign), always},
      {"min", 2, [](auto& a, auto& b) { return min(a, b); }, bin(mpfr_min), always},
      {"max", 2, [](auto& a, auto& b) { return max(a, b); }, bin(mpfr_max), always},
      {"pow", 2, [](auto& a, auto& b) { return pow(a, b); }, bin(mpfr_pow), [](double a, double b) { return a > 0 || (a == 0 && b > 0); }},
  };
  // Huge exponents too: binary powering must stay an enclosure (and fast).
  for (int n : {-4, -3, -2, -1, 0, 2, 3, 5, 6, 999999, -1000000}) {
    ops.push_back({"pown" + std::to_string(n), 1, [n](auto& a, auto&) { return pown(a, n); },
                   [n](mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr, mpfr_rnd_t d) { return mpfr_pow_si(r, a, n, d); },
                   [n](double a, double) { return n >= 0 || a != 0; }});
  }
  // Added through the operator table (after the others: their random boxes
  // are drawn after the others', which keep theirs), with their inverses.
  ops.push_back({"sinh", 1, [](auto& a, auto&) { return sinh(a); }, un(mpfr_sinh), always});
  ops.push_back({"asinh", 1, [](auto& a, auto&) { return asinh(a); }, un(mpfr_asinh), always});
  ops.push_back({"cosh", 1, [](auto& a, auto&) { return cosh(a); }, un(mpfr_cosh), always});
  ops.push_back({"acosh", 1, [](auto& a, auto&) { return acosh(a); }, un(mpfr_acosh), [](double a, double) { return a >= 1; }});
  ops.push_back({"tanh", 1, [](auto& a, auto&) { return tanh(a); }, un(mpfr_tanh), always});
  ops.push_back({"atanh", 1, [](auto& a, auto&) { return atanh(a); }, un(mpfr_atanh), [](double a, double) { return std::fabs(a) < 1; }});
  return ops;
}

// Box for an argument of `op`: pow's base and the domain-limited ones get
// boxes placed in (or near) their domain half the time.
Interval box_for(const std::string& name) {
  Interval x = random_box();
  if ((name == "asin" || name == "acos") && pick(2)) x = intersect(x, Interval(-1.0, 1.0));
  if ((name == "sqrt" || name == "log" || name == "pow") && pick(2)) x = abs(x);
  if (name == "acosh" && pick(2)) x = Interval(1 + x.mig(), 1 + x.mag());
  if (name == "atanh" && pick(2)) x = intersect(x, Interval(-1.0, 1.0));
  if (x.is_empty()) x = Interval(uniform(-1, 1));
  return x;
}

}  // namespace

TEST(IntervalMpfr, EveryOperationEnclosesTheTrueValues) {
  for (const Op& op : operations()) {
    int checked = 0, failures = 0;
    for (int i = 0; i < kBoxes; ++i) {
      const std::string& n = op.name;
      const Interval x = box_for(n);
      // pow's exponent and atan2's x use ordinary boxes.
      const Interval y = op.arity == 2 ? random_box() : Interval(0.0);
      Interval enc;
      {
        RoundingUpward up;
        enc = op.f(x, y);
      }
      const auto sx = samples(x);
      const auto sy = op.arity == 2 ? samples(y) : std::vector<double>{0.0};
      for (double px : sx)
        for (double py : sy) {
          if (!op.in_domain(px, py)) continue;
          double lo, hi;
          if (!eval_mpfr(op.ref, px, py, lo, hi)) continue;
          ++checked;
          if (enc.is_empty() || enc.lo() > lo || enc.hi() < hi) {
            if (++failures <= 5)
              ADD_FAILURE() << op.name << " over x=" << format_interval(x) << " y=" << format_interval(y)
                            << " at (" << px << ", " << py << "): true value in [" << lo << ", " << hi
                            << "], enclosure " << format_interval(enc);
          }
        }
    }
    std::printf("%-7s %7d points checked, %d failures\n", op.name.c_str(), checked, failures);
    EXPECT_EQ(failures, 0) << op.name;
    EXPECT_GT(checked, kBoxes) << op.name;  // the sampling really ran
  }
}

TEST(IntervalMpfr, OutsideTheDomainIsEmpty) {
  RoundingUpward up;
  EXPECT_TRUE(sqrt(Interval(-2.0, -1.0)).is_empty());
  EXPECT_TRUE(log(Interval(-2.0, 0.0)).is_empty());
  EXPECT_TRUE(asin(Interval(1.5, 2.0)).is_empty());
  EXPECT_TRUE(acos(Interval(-3.0, -1.5)).is_empty());
  EXPECT_TRUE(atan2(Interval(0.0), Interval(0.0)).is_empty());
  EXPECT_TRUE(pow(Interval(-2.0, -1.0), Interval(2.0)).is_empty());
  EXPECT_TRUE(pow(Interval(0.0), Interval(-2.0, 0.0)).is_empty());
  EXPECT_TRUE(pown(Interval(0.0), -2).is_empty());
  EXPECT_EQ(pow(Interval(0.0), Interval(1.0, 2.0)), Interval(0.0));
  // Partly outside: the defined part only.
  EXPECT_EQ(sqrt(Interval(-4.0, 4.0)), Interval(0.0, 2.0));
  EXPECT_EQ(log(Interval(-1.0, 1.0)), Interval(-kInf, 0.0));
}

TEST(IntervalMpfr, HyperbolicSpecialValues) {
  RoundingUpward up;
  const double max = std::numeric_limits<double>::max();
  // Empty stays empty; exact values are not widened.
  EXPECT_TRUE(sinh(Interval::empty()).is_empty());
  EXPECT_TRUE(asinh(Interval::empty()).is_empty());
  EXPECT_EQ(sinh(Interval(0.0)), Interval(0.0));
  EXPECT_EQ(asinh(Interval(0.0)), Interval(0.0));
  EXPECT_EQ(sinh(Interval::entire()), Interval::entire());
  EXPECT_EQ(asinh(Interval::entire()), Interval::entire());
  // libm overflows (inf) beyond about 710: the bound on the inner side stays finite.
  EXPECT_EQ(sinh(Interval(1000.0, 1001.0)), Interval(max, kInf));
  EXPECT_EQ(sinh(Interval(-1001.0, -1000.0)), Interval(-kInf, -max));
  EXPECT_EQ(sinh(Interval(-1.0, 1000.0)).hi(), kInf);
  EXPECT_LT(sinh(Interval(-1.0, 1000.0)).lo(), -1.175);
  EXPECT_TRUE(cosh(Interval::empty()).is_empty());
  EXPECT_EQ(cosh(Interval(0.0)), Interval(1.0));
  EXPECT_EQ(cosh(Interval::entire()), Interval(1.0, kInf));
  EXPECT_EQ(cosh(Interval(-2.0, 3.0)).lo(), 1.0);  // the minimum at 0, exactly
  EXPECT_EQ(cosh(Interval(1000.0, 1001.0)), Interval(max, kInf));
  EXPECT_EQ(cosh(Interval(-1001.0, -1000.0)), Interval(max, kInf));
  EXPECT_EQ(acosh(Interval(-kInf, 1.0)), Interval(0.0));  // the domain's edge only
  EXPECT_TRUE(acosh(Interval(-1.0, 0.5)).is_empty());
  EXPECT_EQ(acosh(Interval::entire()), Interval(0.0, kInf));
  EXPECT_TRUE(tanh(Interval::empty()).is_empty());
  EXPECT_EQ(tanh(Interval(0.0)), Interval(0.0));
  EXPECT_EQ(tanh(Interval::entire()), Interval(-1.0, 1.0));
  EXPECT_EQ(tanh(Interval(20.0, 30.0)).hi(), 1.0);  // the closure of (-1, 1)
  EXPECT_LT(tanh(Interval(20.0, 30.0)).lo(), 1.0);  // tanh < 1 at every real
  EXPECT_EQ(tanh(Interval(-30.0, -20.0)).lo(), -1.0);
  EXPECT_EQ(atanh(Interval(-1.0, 1.0)), Interval::entire());
  EXPECT_EQ(atanh(Interval(0.5, 1.0)).hi(), kInf);
  EXPECT_TRUE(atanh(Interval(1.0)).is_empty());  // atanh(1) is undefined
  EXPECT_TRUE(atanh(Interval(-3.0, -1.0)).is_empty());
}

TEST(IntervalMpfr, PiEnclosureIsTheTwoDoublesAroundPi) {
  mpfr_t p;
  mpfr_init2(p, kPrec);
  mpfr_const_pi(p, MPFR_RNDN);
  EXPECT_EQ(pi().lo(), mpfr_get_d(p, MPFR_RNDD));
  EXPECT_EQ(pi().hi(), mpfr_get_d(p, MPFR_RNDU));
  mpfr_clear(p);
}

TEST(IntervalMpfr, TrigonometryNearExtremaAndPoles) {
  RoundingUpward up;
  const double h = M_PI / 2;  // a double just below pi/2
  // sin reaches 1 between the doubles around pi/2.
  EXPECT_EQ(sin(Interval(h, std::nextafter(h, 4.0))).hi(), 1.0);
  EXPECT_EQ(sin(Interval(1.0, 2.0)).hi(), 1.0);
  EXPECT_EQ(cos(Interval(3.0, 3.3)).lo(), -1.0);
  EXPECT_LT(sin(Interval(1.0, 1.5)).hi(), 1.0);  // no maximum inside: tight
  // tan has a pole in [h, next(h)] but not in [0, h].
  EXPECT_FALSE(inside_domain_tan(Interval(h, std::nextafter(h, 4.0))));
  EXPECT_TRUE(inside_domain_tan(Interval(0.0, h)));
  EXPECT_EQ(tan(Interval(h, std::nextafter(h, 4.0))), Interval::entire());
  EXPECT_TRUE(tan(Interval(0.0, h)).is_bounded());
  EXPECT_FALSE(inside_domain_tan(Interval(-1.0, 1e7)));  // many poles
  EXPECT_FALSE(inside_domain_tan(Interval(1e30)));       // beyond the exact reduction: conservative
  // Clamped to the range.
  EXPECT_LE(sin(Interval(-1e300, 1e300)).hi(), 1.0);
  EXPECT_GE(exp(Interval(-1e300, 0.0)).lo(), 0.0);
  EXPECT_LE(atan(Interval::entire()).hi(), 0x1.921fb54442d19p+0);
  // atan2 across the branch cut: the whole [-pi, pi].
  const Interval a = atan2(Interval(-1.0, 1.0), Interval(-2.0, -1.0));
  EXPECT_EQ(a, Interval(-pi().hi(), pi().hi()));
}

TEST(IntervalMpfr, SeedPaperExampleXcosXPlusYsinY) {
  // x cos x + y sin y on [0,1] x [1,2]: natural evaluation gives [sin 1, 3].
  RoundingUpward up;
  const Interval X(0.0, 1.0), Y(1.0, 2.0);
  const Interval f = X * cos(X) + Y * sin(Y);
  // True range by dense sampling (the exact minimum sin 1 is at (0, 1)).
  double tmin = kInf, tmax = -kInf;
  {
    RoundingNearest n;
    for (int i = 0; i <= 400; ++i)
      for (int j = 0; j <= 400; ++j) {
        const double x = i / 400.0, y = 1 + j / 400.0;
        const double v = x * std::cos(x) + y * std::sin(y);
        tmin = std::min(tmin, v);
        tmax = std::max(tmax, v);
      }
  }
  // (sampled in doubles, so allow their rounding error; the rigorous
  // enclosure property is the MPFR test above)
  EXPECT_LE(f.lo(), tmin + 1e-15);
  EXPECT_GE(f.hi(), tmax - 1e-15);
  EXPECT_GT(tmax, 2.3);  // the sampling found the real maximum region
  EXPECT_GE(f.lo(), std::sin(1.0) - 1e-14);
  EXPECT_LE(f.hi(), 3.0 + 1e-14);
}
