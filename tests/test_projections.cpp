// Soundness of the backward projections: contraction must keep every point x
// of the argument box with f(x) in the target y.
//
// For each projection, 10 000 random cases (fixed seed): random argument
// boxes, a target y built around f at an anchor point of the box (widened by
// a random amount, sometimes a random target), then many sample points
// (ends, interior, mirror images -x, shifts by multiples of 2pi and pi for the
// periodic functions). A sample counts as a solution only when MPFR's
// bracket of f(x) lies inside y (the safe side); each solution must remain in
// the contracted box, and the projection may not report "empty".
#include "core/dag.hpp"
#include "core/projections.hpp"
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

constexpr int kCases = ivm::test::sampled(10000);
constexpr double kInf = Interval::inf();
using Ref = test::MpfrFunction;

// MPFR bracket [lo, hi] of f(x, y) (see support/mpfr_reference.hpp).
bool bracket(const Ref& f, double x, double y, double& lo, double& hi) { return test::mpfr_bracket(f, x, y, lo, hi); }

test::Random& rng() {
  static test::Random r(7301);
  return r;
}
double uniform(double a, double b) { return rng().uniform(a, b); }
int pick(int n) { return rng().pick(n); }

double random_centre() {
  switch (pick(6)) {
    case 0: return 0.0;
    case 1: return pick(2) ? 1.0 : -1.0;
    case 2: return (pick(17) - 8) * (M_PI / 2);
    case 3: return uniform(-10, 10);
    case 4: return (pick(2) ? 1 : -1) * std::pow(10.0, uniform(-8, 8));
    default: return uniform(-2, 2);
  }
}
double random_width() {
  static const double scales[] = {0, 1e-12, 1e-6, 0.01, 0.3, 1, 3, 10, 30, 1e4};
  return scales[pick(10)] * uniform(0, 1);
}
Interval random_box() {
  const double c = random_centre();
  const double lo = c - random_width(), hi = c + random_width();
  if (pick(50) == 0) return Interval(-kInf, hi);
  if (pick(50) == 0) return Interval(lo, kInf);
  return Interval(lo, hi);
}

std::vector<double> samples(const Interval& x, bool periodic, bool binary) {
  std::vector<double> s;
  const double lo = std::isfinite(x.lo()) ? x.lo() : -1e8;
  const double hi = std::isfinite(x.hi()) ? x.hi() : 1e8;
  s.push_back(lo);
  s.push_back(hi);
  s.push_back(x.mid());
  for (int i = 0; i < (binary ? 4 : 8); ++i) s.push_back(std::clamp(lo + (hi - lo) * uniform(0, 1), lo, hi));
  const std::size_t base = s.size();
  for (std::size_t i = 0; i < (binary ? 0 : base); ++i) {
    s.push_back(-s[i]);  // the other branch of even functions
    if (periodic)
      for (int k = -3; k <= 3; ++k)
        if (k != 0) s.push_back(s[i] + k * M_PI), s.push_back(-s[i] + k * M_PI);
  }
  for (double p : {0.0, 1.0, -1.0}) s.push_back(p);
  std::vector<double> in;
  for (double p : s)
    if (x.contains(p)) in.push_back(p);
  return in;
}

struct Proj {
  std::string name;
  int arity;
  std::function<bool(const Interval&, Interval&, Interval&)> bwd;  // inside RoundingUpward
  Ref ref;
  bool periodic = false;
};

template <class G>
Ref un(G g) {
  return [g](mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr, mpfr_rnd_t d) { return g(r, a, d); };
}
template <class G>
Ref bin(G g) {
  return [g](mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr b, mpfr_rnd_t d) { return g(r, a, b, d); };
}
int mp_sqr(mpfr_ptr r, mpfr_srcptr a, mpfr_rnd_t d) { return mpfr_sqr(r, a, d); }
int mp_sign(mpfr_ptr r, mpfr_srcptr a, mpfr_rnd_t) { return mpfr_set_si(r, mpfr_sgn(a), MPFR_RNDN); }
// Division and pow with the 1788 domains (MPFR would give inf for x/0).
int mp_div(mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr b, mpfr_rnd_t d) {
  if (mpfr_zero_p(b)) { mpfr_set_nan(r); return 0; }
  return mpfr_div(r, a, b, d);
}
int mp_pow(mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr b, mpfr_rnd_t d) {
  if (mpfr_sgn(a) < 0 || (mpfr_zero_p(a) && mpfr_sgn(b) <= 0)) { mpfr_set_nan(r); return 0; }
  return mpfr_pow(r, a, b, d);
}
int mp_atan2(mpfr_ptr r, mpfr_srcptr y, mpfr_srcptr x, mpfr_rnd_t d) {
  if (mpfr_zero_p(y) && mpfr_zero_p(x)) { mpfr_set_nan(r); return 0; }
  return mpfr_atan2(r, y, x, d);
}

std::vector<Proj> projections() {
  using I = Interval;
  std::vector<Proj> p = {
      {"add", 2, [](const I& y, I& a, I& b) { return bwd_add(y, a, b); }, bin(mpfr_add)},
      {"sub", 2, [](const I& y, I& a, I& b) { return bwd_sub(y, a, b); }, bin(mpfr_sub)},
      {"mul", 2, [](const I& y, I& a, I& b) { return bwd_mul(y, a, b); }, bin(mpfr_mul)},
      {"div", 2, [](const I& y, I& a, I& b) { return bwd_div(y, a, b); }, bin(mp_div)},
      {"neg", 1, [](const I& y, I& a, I&) { return bwd_neg(y, a); }, un(mpfr_neg)},
      {"sqr", 1, [](const I& y, I& a, I&) { return bwd_sqr(y, a); }, un(mp_sqr)},
      {"sqrt", 1, [](const I& y, I& a, I&) { return bwd_sqrt(y, a); }, un(mpfr_sqrt)},
      {"exp", 1, [](const I& y, I& a, I&) { return bwd_exp(y, a); }, un(mpfr_exp)},
      {"log", 1, [](const I& y, I& a, I&) { return bwd_log(y, a); }, un(mpfr_log)},
      {"sin", 1, [](const I& y, I& a, I&) { return bwd_sin(y, a); }, un(mpfr_sin), true},
      {"cos", 1, [](const I& y, I& a, I&) { return bwd_cos(y, a); }, un(mpfr_cos), true},
      {"tan", 1, [](const I& y, I& a, I&) { return bwd_tan(y, a); }, un(mpfr_tan), true},
      {"asin", 1, [](const I& y, I& a, I&) { return bwd_asin(y, a); }, un(mpfr_asin)},
      {"acos", 1, [](const I& y, I& a, I&) { return bwd_acos(y, a); }, un(mpfr_acos)},
      {"atan", 1, [](const I& y, I& a, I&) { return bwd_atan(y, a); }, un(mpfr_atan)},
      {"atan2", 2, [](const I& r, I& y, I& x) { return bwd_atan2(r, y, x); }, bin(mp_atan2)},
      {"abs", 1, [](const I& y, I& a, I&) { return bwd_abs(y, a); }, un(mpfr_abs)},
      {"sign", 1, [](const I& y, I& a, I&) { return bwd_sign(y, a); }, un(mp_sign)},
      {"min", 2, [](const I& y, I& a, I& b) { return bwd_min(y, a, b); }, bin(mpfr_min)},
      {"max", 2, [](const I& y, I& a, I& b) { return bwd_max(y, a, b); }, bin(mpfr_max)},
      {"pow", 2, [](const I& y, I& a, I& b) { return bwd_pow(y, a, b); }, bin(mp_pow)},
  };
  // Huge exponents too: the roots are checked by binary powering (O(log n)).
  for (int n : {-3, -2, -1, 0, 1, 2, 3, 4, 5, 1000000, -999999}) {
    p.push_back({"pown" + std::to_string(n), 1, [n](const I& y, I& a, I&) { return bwd_pown(y, a, n); },
                 [n](mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr, mpfr_rnd_t d) {
                   if (n < 0 && mpfr_zero_p(a)) { mpfr_set_nan(r); return 0; }
                   return mpfr_pow_si(r, a, n, d);
                 }});
  }
  // Added through the operator table (after the others, which keep their
  // random cases).
  p.push_back({"sinh", 1, [](const I& y, I& a, I&) { return bwd_sinh(y, a); }, un(mpfr_sinh)});
  p.push_back({"cosh", 1, [](const I& y, I& a, I&) { return bwd_cosh(y, a); }, un(mpfr_cosh)});
  p.push_back({"tanh", 1, [](const I& y, I& a, I&) { return bwd_tanh(y, a); }, un(mpfr_tanh)});
  return p;
}

Interval box_for(const std::string& name, int arg) {
  Interval x = random_box();
  if (name == "pow" && arg == 0 && pick(4) != 0) x = abs(x);
  if ((name == "sqrt" || name == "log") && pick(4) != 0) x = abs(x);
  if ((name == "asin" || name == "acos") && pick(2)) x = intersect(x, Interval(-1.0, 1.0));
  if (x.is_empty()) x = Interval(0.5);
  return x;
}

}  // namespace

TEST(Projections, EveryProjectionKeepsEverySolution) {
  for (const Proj& p : projections()) {
    int solutions = 0, failures = 0, contracted = 0;
    for (int i = 0; i < kCases; ++i) {
      const Interval a = box_for(p.name, 0);
      const Interval b = p.arity == 2 ? box_for(p.name, 1) : Interval(0.0);
      const bool two = p.arity == 2;
      const auto sa = samples(a, p.periodic, two);
      const auto sb = two ? samples(b, false, true) : std::vector<double>{0.0};
      // Target: around f at an anchor point, widened randomly; sometimes random.
      Interval y;
      double lo, hi;
      const double ax = sa[pick(static_cast<int>(sa.size()))], bx = sb[pick(static_cast<int>(sb.size()))];
      if (pick(8) != 0 && bracket(p.ref, ax, bx, lo, hi)) {
        y = Interval(lo - random_width(), hi + random_width());
      } else {
        y = random_box();
      }
      Interval ca = a, cb = b;
      bool ok;
      {
        RoundingUpward up;
        ok = p.bwd(y, ca, cb);
      }
      if (!ok || ca != a || cb != b) ++contracted;  // narrowed or refuted
      for (double px : sa)
        for (double py : sb) {
          if (!bracket(p.ref, px, py, lo, hi) || !(y.lo() <= lo && hi <= y.hi())) continue;
          ++solutions;
          const bool kept = ok && ca.contains(px) && (p.arity == 1 || cb.contains(py));
          if (!kept && ++failures <= 5)
            ADD_FAILURE() << "bwd_" << p.name << " lost (" << px << ", " << py << ") with f in ["
                          << lo << ", " << hi << "], y=" << format_interval(y) << " a=" << format_interval(a)
                          << " b=" << format_interval(b) << " -> " << (ok ? "" : "EMPTY ")
                          << format_interval(ca) << " " << format_interval(cb);
        }
    }
    std::printf("bwd_%-7s %7d solutions checked, %5d boxes narrowed or refuted, %d lost\n", p.name.c_str(), solutions,
                contracted, failures);
    EXPECT_EQ(failures, 0) << p.name;
    EXPECT_GT(solutions, kCases / 2) << p.name;  // the test really found solutions
    EXPECT_GT(contracted, 0) << p.name;           // ... and the projection really contracts
  }
}

TEST(Projections, SinInverseOverSeveralPeriods) {
  RoundingUpward up;
  Interval a(-10.0, 10.0);
  ASSERT_TRUE(bwd_sin(Interval(0.5), a));
  // Solutions pi/6 + 2k pi and 5pi/6 + 2k pi: the extreme ones in [-10, 10]
  // are 5pi/6 - 4pi = -9.948... and 5pi/6 + 2pi = 8.901...
  EXPECT_LE(a.lo(), 5 * M_PI / 6 - 4 * M_PI);
  EXPECT_GT(a.lo(), 5 * M_PI / 6 - 4 * M_PI - 1e-9);
  EXPECT_GE(a.hi(), 5 * M_PI / 6 + 2 * M_PI);
  EXPECT_LT(a.hi(), 5 * M_PI / 6 + 2 * M_PI + 1e-9);
  // Between two solutions: nothing.
  Interval gap(1.0, 2.0);  // sin > 0.84 there
  EXPECT_FALSE(bwd_sin(Interval(0.5), gap));
  // A solution two periods away from the first one is kept.
  Interval c(0.6, 14.0);
  ASSERT_TRUE(bwd_cos(Interval(1.0), c));
  EXPECT_LE(c.lo(), 2 * M_PI);
  EXPECT_GE(c.hi(), 4 * M_PI);
  EXPECT_GT(c.lo(), 2 * M_PI - 1e-6);
}

TEST(Projections, EvenPowersKeepBothBranches) {
  RoundingUpward up;
  Interval a(-5.0, 5.0);
  ASSERT_TRUE(bwd_sqr(Interval(4.0, 9.0), a));
  EXPECT_EQ(a, Interval(-3.0, 3.0));
  Interval b(-5.0, 2.5);
  ASSERT_TRUE(bwd_sqr(Interval(4.0, 9.0), b));
  EXPECT_EQ(b, Interval(-3.0, 2.5));
  Interval c(-1.0, 5.0);
  ASSERT_TRUE(bwd_sqr(Interval(4.0, 9.0), c));
  EXPECT_EQ(c, Interval(2.0, 3.0));
  Interval d(-1.0, 1.0);
  EXPECT_FALSE(bwd_sqr(Interval(4.0, 9.0), d));
  Interval e(-5.0, 5.0);
  ASSERT_TRUE(bwd_pown(Interval(16.0), e, 4));
  EXPECT_TRUE(e.contains(-2.0) && e.contains(2.0));
  EXPECT_LT(e.hi(), 2.0 + 1e-12);
  Interval f(-5.0, 5.0);
  ASSERT_TRUE(bwd_pown(Interval(0.25), f, -2));  // x^-2 = 1/4: x = +-2
  EXPECT_TRUE(f.contains(-2.0) && f.contains(2.0));
  EXPECT_LT(f.hi(), 2.0 + 1e-12);
  Interval g(-5.0, 5.0);
  ASSERT_TRUE(bwd_abs(Interval(1.0, 2.0), g));
  EXPECT_EQ(g, Interval(-2.0, 2.0));
  Interval h(0.0, 5.0);
  ASSERT_TRUE(bwd_abs(Interval(1.0, 2.0), h));
  EXPECT_EQ(h, Interval(1.0, 2.0));
}

TEST(Projections, CoshKeepsBothBranches) {
  RoundingUpward up;
  // cosh t in [2, 3]: |t| in [acosh 2, acosh 3] = [1.3169.., 1.7627..].
  const Interval y(2.0, 3.0);
  Interval a(-5.0, 5.0);
  ASSERT_TRUE(bwd_cosh(y, a));
  EXPECT_LE(a.lo(), -std::acosh(3.0));
  EXPECT_GT(a.lo(), -std::acosh(3.0) - 1e-12);
  EXPECT_GE(a.hi(), std::acosh(3.0));
  EXPECT_LT(a.hi(), std::acosh(3.0) + 1e-12);
  Interval b(0.0, 5.0);  // one side only: the tighter branch
  ASSERT_TRUE(bwd_cosh(y, b));
  EXPECT_LE(b.lo(), std::acosh(2.0));
  EXPECT_GT(b.lo(), std::acosh(2.0) - 1e-12);
  Interval c(-5.0, -1.5);
  ASSERT_TRUE(bwd_cosh(y, c));
  EXPECT_LE(c.lo(), -std::acosh(3.0));
  EXPECT_EQ(c.hi(), -1.5);
  Interval d(-1.0, 1.0);  // between the branches
  EXPECT_FALSE(bwd_cosh(y, d));
  Interval e(-5.0, 5.0);  // cosh >= 1
  EXPECT_FALSE(bwd_cosh(Interval(0.0, 0.5), e));
}

TEST(Projections, TanhAtItsAsymptotes) {
  RoundingUpward up;
  Interval a(-10.0, 10.0);
  ASSERT_TRUE(bwd_tanh(Interval(-0.5, 0.5), a));
  EXPECT_LE(a.hi(), std::atanh(0.5) + 1e-12);
  EXPECT_GE(a.hi(), std::atanh(0.5));
  Interval b(-10.0, 10.0);  // y reaching 1: the branch stays unbounded
  ASSERT_TRUE(bwd_tanh(Interval(0.5, 1.0), b));
  EXPECT_EQ(b.hi(), 10.0);
  EXPECT_LE(b.lo(), std::atanh(0.5));
  Interval c(-10.0, 10.0);
  ASSERT_TRUE(bwd_tanh(Interval(-1.0, 1.0), c));
  EXPECT_EQ(c, Interval(-10.0, 10.0));
  Interval d(-10.0, 10.0), e(-10.0, 10.0), f(-10.0, 10.0);  // tanh never reaches -1 or 1
  EXPECT_FALSE(bwd_tanh(Interval(1.0, 2.0), d));
  EXPECT_FALSE(bwd_tanh(Interval(-2.0, -1.0), e));
  EXPECT_FALSE(bwd_tanh(Interval(1.0), f));
}

TEST(Projections, MulByZeroContainingInterval) {
  RoundingUpward up;
  // a * b in [1, 2] with b in [-1, 1]: |a| >= 1.
  Interval a(0.5, 10.0), b(-1.0, 1.0);
  ASSERT_TRUE(bwd_mul(Interval(1.0, 2.0), a, b));
  EXPECT_EQ(a.lo(), 1.0);
  EXPECT_EQ(a.hi(), 10.0);
  Interval a2(-0.5, 0.5), b2(-1.0, 1.0);
  EXPECT_FALSE(bwd_mul(Interval(1.0, 2.0), a2, b2));
  // 0 in the target and in b: a is unconstrained.
  Interval a3(-7.0, 3.0), b3(-1.0, 1.0);
  ASSERT_TRUE(bwd_mul(Interval(-1.0, 2.0), a3, b3));
  EXPECT_EQ(a3, Interval(-7.0, 3.0));
  // Division: a / b in [1, 2] with b in [-1, 1]: b = a / y, two pieces.
  Interval n(1.0, 1.0), d(-1.0, 1.0);
  ASSERT_TRUE(bwd_div(Interval(1.0, 2.0), n, d));
  EXPECT_EQ(d, Interval(0.5, 1.0));
}

TEST(Projections, SeedPaperSection31Filter) {
  // (x-1)^2 + (y-4)^2 + z^2 = 10 with x in [3, 4], y and z in [1, 2]: the
  // paper's filter reduces x to [3, 1 + sqrt 5] and z to [1, sqrt 2].
  DagBuilder bld(3);
  const NodeId x = bld.variable(0), y = bld.variable(1), z = bld.variable(2);
  const NodeId one = bld.constant(Interval(1.0)), four = bld.constant(Interval(4.0));
  const NodeId f = bld.binary(
      Op::Add,
      bld.binary(Op::Add, bld.unary(Op::Sqr, bld.binary(Op::Sub, x, one)),
                 bld.unary(Op::Sqr, bld.binary(Op::Sub, y, four))),
      bld.unary(Op::Sqr, z));
  Dag dag = bld.finish();
  Workspace ws(dag);
  Box box{Interval(3.0, 4.0), Interval(1.0, 2.0), Interval(1.0, 2.0)};
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(contract(dag, f, Interval(10.0), box, ws));
  // x = 1 + sqrt 5 (at y = 2, z = 1) and z = sqrt 2 (at x = 3, y = 2) are
  // solutions, and neither is a double: the contracted box must reach the
  // double just above each real (MPFR, rounded upwards), not merely come
  // close to it. Within 1e-12 above it: the filter does reduce.
  double xs_lo = 0, xs = 0, zs_lo = 0, zs = 0;
  ASSERT_TRUE(bracket([](mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr b, mpfr_rnd_t rnd) {
                        mpfr_sqrt(r, a, rnd);  // both roundings upwards (resp. downwards): still a bound
                        return mpfr_add(r, r, b, rnd);
                      },
                      5.0, 1.0, xs_lo, xs));
  ASSERT_TRUE(bracket([](mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr, mpfr_rnd_t rnd) { return mpfr_sqrt(r, a, rnd); }, 2.0,
                      0.0, zs_lo, zs));
  ASSERT_LT(xs_lo, xs);
  ASSERT_LT(zs_lo, zs);
  EXPECT_EQ(box[0].lo(), 3.0);
  EXPECT_GE(box[0].hi(), xs) << format_interval(box[0]);  // contains the real 1 + sqrt 5
  EXPECT_LE(box[0].hi(), xs + 1e-12);
  EXPECT_EQ(box[2].lo(), 1.0);
  EXPECT_GE(box[2].hi(), zs) << format_interval(box[2]);  // contains the real sqrt 2
  EXPECT_LE(box[2].hi(), zs + 1e-12);
  // And a target out of reach is refuted.
  Box far{Interval(3.0, 4.0), Interval(1.0, 2.0), Interval(1.0, 2.0)};
  EXPECT_FALSE(contract(dag, f, Interval(100.0), far, ws));
}
