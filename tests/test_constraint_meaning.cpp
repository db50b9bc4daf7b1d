// The meaning of a constraint (core/problem.hpp, core/constraint.cpp):
// side_holds, side_fails, has_side, failing_side, judge, negated_target,
// distance_beyond (certified_excess, certified_margin), on hand-built
// Constraints. These functions read only the kind, which bounds
// are present and their strictness, so the node ids are placeholders.
//
// Notation: e encloses the expression, L and H its lower and upper bounds over
// a box (wide when a bound depends on variables). A point of the box gives a
// real x in e, y in L or H; the upper side fails at it when x > y (x >= y if
// strict), the lower side when x < y (x <= y if strict).
#include "core/problem.hpp"
#include "support/mpfr_reference.hpp"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <algorithm>
#include <cfenv>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace ivm;

namespace {

constexpr NodeId kExpr = 0, kLo = 1, kHi = 2;  // any ids: only presence is read
constexpr double kInf = std::numeric_limits<double>::infinity();

// lo <= e <= hi with the chosen sides and strictness.
Constraint bounds(bool lower, bool upper, bool lo_strict = false, bool hi_strict = false) {
  Constraint c;
  c.kind = Constraint::Kind::Bounds;
  c.expr = kExpr;
  c.lo = lower ? kLo : kNoNode;
  c.hi = upper ? kHi : kNoNode;
  c.lo_strict = lo_strict;
  c.hi_strict = hi_strict;
  return c;
}
Constraint upper_only(bool strict = false) { return bounds(false, true, false, strict); }
Constraint lower_only(bool strict = false) { return bounds(true, false, strict, false); }
Constraint not_zero() {
  Constraint c;
  c.kind = Constraint::Kind::NotZero;
  c.expr = kExpr;
  return c;
}

// Does the side fail at the point value x of the expression, y of its bound?
bool fails_at(const Constraint& c, Side side, double x, double y) {
  if (!has_side(c, side)) return false;
  if (side == Side::Upper) return c.hi_strict ? x >= y : x > y;
  return c.lo_strict ? x <= y : x < y;
}
bool violated_at(const Constraint& c, double x, double yl, double yh) {
  if (c.kind == Constraint::Kind::NotZero) return x == 0.0;
  return fails_at(c, Side::Upper, x, yh) || fails_at(c, Side::Lower, x, yl);
}

std::string show(const Constraint& c, const Interval& e, const Interval& L, const Interval& H) {
  std::string s = "constraint ";
  if (c.kind == Constraint::Kind::NotZero) {
    s += "e != 0";
  } else {
    if (c.lo != kNoNode) s += std::string("L ") + (c.lo_strict ? "< " : "<= ");
    s += "e";
    if (c.hi != kNoNode) s += std::string(c.hi_strict ? " < " : " <= ") + "H";
  }
  return s + ", e = " + format_interval(e) + ", L = " + format_interval(L) + ", H = " + format_interval(H);
}

// A few values of an interval: its ends, its midpoint and random inner points.
std::vector<double> values_of(const Interval& x, test::Random& rnd) {
  std::vector<double> v{x.lo(), x.hi(), x.mid()};
  for (int i = 0; i < 3; ++i) v.push_back(rnd.uniform(x.lo(), x.hi()));
  return v;
}

// A random interval with ends on a coarse grid, so that ends of different
// intervals often coincide (the touching cases are where strictness matters).
Interval grid_interval(test::Random& rnd) {
  const double a = 0.5 * rnd.pick(9), b = 0.5 * rnd.pick(9);
  switch (rnd.pick(4)) {
    case 0: return Interval(a);  // a constant bound, or a point enclosure
    default: return Interval(std::min(a, b), std::max(a, b));
  }
}

// The exact a - b as an MPFR number (2200 bits hold the difference of any
// two finite doubles exactly).
struct Exact {
  mpfr_t v;
  Exact(double a, double b) {
    mpfr_init2(v, 2200);
    mpfr_set_d(v, a, MPFR_RNDN);
    mpfr_sub_d(v, v, b, MPFR_RNDN);
  }
  ~Exact() { mpfr_clear(v); }
  Exact(const Exact&) = delete;
  Exact& operator=(const Exact&) = delete;
};

// Is `r` the largest double not above the exact a - b?
::testing::AssertionResult rounded_down_difference(double r, double a, double b) {
  const Exact d(a, b);
  if (mpfr_cmp_d(d.v, r) < 0)
    return ::testing::AssertionFailure() << format_lower(r) << " is above the exact " << a << " - " << b;
  const double next = std::nextafter(r, kInf);
  if (mpfr_cmp_d(d.v, next) >= 0)
    return ::testing::AssertionFailure() << format_lower(r) << " is not the largest double below " << a << " - "
                                         << b << " (" << format_lower(next) << " is not above it)";
  return ::testing::AssertionSuccess();
}


// A double of either sign between 2^-60 and 2^60, its magnitude drawn
// uniformly in the exponent: the excess and margin properties run over
// doubles of very different sizes.
double signed_double_of_any_magnitude(test::Random& rnd) {
  const double m = rnd.uniform(0.5, 1.0) * (rnd.pick(2) ? 1 : -1);
  return std::ldexp(m, rnd.pick(120) - 60);
}

}  // namespace

// ---- has_side ------------------------------------------------------------------

TEST(ConstraintMeaning, HasSideReadsWhichBoundsArePresent) {
  EXPECT_TRUE(has_side(upper_only(), Side::Upper));
  EXPECT_FALSE(has_side(upper_only(), Side::Lower));
  EXPECT_TRUE(has_side(lower_only(), Side::Lower));
  EXPECT_FALSE(has_side(lower_only(), Side::Upper));
  EXPECT_TRUE(has_side(bounds(true, true), Side::Upper));
  EXPECT_TRUE(has_side(bounds(true, true), Side::Lower));
  // != 0 has no side even if its lo / hi fields were set.
  Constraint nz = not_zero();
  nz.lo = kLo;
  nz.hi = kHi;
  EXPECT_FALSE(has_side(nz, Side::Upper));
  EXPECT_FALSE(has_side(nz, Side::Lower));
}

// ---- side_holds / side_fails at the touching values ----------------------------

TEST(ConstraintMeaning, UpperNonStrictAtTouchingValues) {
  const Constraint c = upper_only(false);  // e <= H
  const Interval H(2.0, 3.0);
  // e.hi == H.lo: every x <= every y.
  EXPECT_TRUE(side_holds(c, Side::Upper, Interval(1.0, 2.0), H));
  EXPECT_FALSE(side_fails(c, Side::Upper, Interval(1.0, 2.0), H));
  // Just beyond: not proven.
  EXPECT_FALSE(side_holds(c, Side::Upper, Interval(1.0, std::nextafter(2.0, kInf)), H));
  // e.lo == H.hi: x = y = 3 satisfies x <= y, so it does not fail everywhere.
  EXPECT_FALSE(side_fails(c, Side::Upper, Interval(3.0, 4.0), H));
  EXPECT_FALSE(side_holds(c, Side::Upper, Interval(3.0, 4.0), H));
  // Strictly beyond H.hi: fails everywhere.
  EXPECT_TRUE(side_fails(c, Side::Upper, Interval(std::nextafter(3.0, kInf), 4.0), H));
  // Straddling: neither.
  EXPECT_FALSE(side_holds(c, Side::Upper, Interval(2.5, 2.5), H));
  EXPECT_FALSE(side_fails(c, Side::Upper, Interval(2.5, 2.5), H));
  // Point bound, point expression, equal: holds (non-strict).
  EXPECT_TRUE(side_holds(c, Side::Upper, Interval(2.0), Interval(2.0)));
  EXPECT_FALSE(side_fails(c, Side::Upper, Interval(2.0), Interval(2.0)));
}

TEST(ConstraintMeaning, UpperStrictAtTouchingValues) {
  const Constraint c = upper_only(true);  // e < H
  const Interval H(2.0, 3.0);
  // e.hi == H.lo: x = y = 2 breaks x < y: not proven.
  EXPECT_FALSE(side_holds(c, Side::Upper, Interval(1.0, 2.0), H));
  EXPECT_FALSE(side_fails(c, Side::Upper, Interval(1.0, 2.0), H));
  EXPECT_TRUE(side_holds(c, Side::Upper, Interval(1.0, std::nextafter(2.0, -kInf)), H));
  // e.lo == H.hi: every x >= every y, so x < y fails everywhere.
  EXPECT_TRUE(side_fails(c, Side::Upper, Interval(3.0, 4.0), H));
  EXPECT_FALSE(side_fails(c, Side::Upper, Interval(std::nextafter(3.0, -kInf), 4.0), H));
  // Point equality: fails.
  EXPECT_TRUE(side_fails(c, Side::Upper, Interval(2.0), Interval(2.0)));
  EXPECT_FALSE(side_holds(c, Side::Upper, Interval(2.0), Interval(2.0)));
}

TEST(ConstraintMeaning, LowerNonStrictAtTouchingValues) {
  const Constraint c = lower_only(false);  // L <= e
  const Interval L(2.0, 3.0);
  // e.lo == L.hi: every x >= every y.
  EXPECT_TRUE(side_holds(c, Side::Lower, Interval(3.0, 4.0), L));
  EXPECT_FALSE(side_fails(c, Side::Lower, Interval(3.0, 4.0), L));
  EXPECT_FALSE(side_holds(c, Side::Lower, Interval(std::nextafter(3.0, -kInf), 4.0), L));
  // e.hi == L.lo: x = y = 2 satisfies y <= x: does not fail everywhere.
  EXPECT_FALSE(side_fails(c, Side::Lower, Interval(1.0, 2.0), L));
  EXPECT_FALSE(side_holds(c, Side::Lower, Interval(1.0, 2.0), L));
  EXPECT_TRUE(side_fails(c, Side::Lower, Interval(1.0, std::nextafter(2.0, -kInf)), L));
  EXPECT_TRUE(side_holds(c, Side::Lower, Interval(2.0), Interval(2.0)));
  EXPECT_FALSE(side_fails(c, Side::Lower, Interval(2.0), Interval(2.0)));
}

TEST(ConstraintMeaning, LowerStrictAtTouchingValues) {
  const Constraint c = lower_only(true);  // L < e
  const Interval L(2.0, 3.0);
  // e.lo == L.hi: x = y = 3 breaks y < x.
  EXPECT_FALSE(side_holds(c, Side::Lower, Interval(3.0, 4.0), L));
  EXPECT_FALSE(side_fails(c, Side::Lower, Interval(3.0, 4.0), L));
  EXPECT_TRUE(side_holds(c, Side::Lower, Interval(std::nextafter(3.0, kInf), 4.0), L));
  // e.hi == L.lo: every x <= every y: fails everywhere.
  EXPECT_TRUE(side_fails(c, Side::Lower, Interval(1.0, 2.0), L));
  EXPECT_FALSE(side_fails(c, Side::Lower, Interval(1.0, std::nextafter(2.0, kInf)), L));
  EXPECT_TRUE(side_fails(c, Side::Lower, Interval(2.0), Interval(2.0)));
  EXPECT_FALSE(side_holds(c, Side::Lower, Interval(2.0), Interval(2.0)));
}

TEST(ConstraintMeaning, SidesDoNotReadTheOtherSidesStrictness) {
  // A strict upper side says nothing about the lower one, and back.
  const Constraint c = bounds(true, true, /*lo_strict=*/false, /*hi_strict=*/true);
  EXPECT_TRUE(side_holds(c, Side::Lower, Interval(2.0, 3.0), Interval(2.0)));
  EXPECT_FALSE(side_holds(c, Side::Upper, Interval(2.0, 3.0), Interval(3.0)));
  const Constraint d = bounds(true, true, /*lo_strict=*/true, /*hi_strict=*/false);
  EXPECT_FALSE(side_holds(d, Side::Lower, Interval(2.0, 3.0), Interval(2.0)));
  EXPECT_TRUE(side_holds(d, Side::Upper, Interval(2.0, 3.0), Interval(3.0)));
}

TEST(ConstraintMeaning, MissingSideAlwaysHoldsAndNeverFails) {
  const Interval far(100.0, 200.0);
  EXPECT_TRUE(side_holds(upper_only(), Side::Lower, far, Interval(1000.0)));
  EXPECT_FALSE(side_fails(upper_only(), Side::Lower, far, Interval(1000.0)));
  EXPECT_TRUE(side_holds(lower_only(), Side::Upper, far, Interval(0.0)));
  EXPECT_FALSE(side_fails(lower_only(), Side::Upper, far, Interval(0.0)));
  EXPECT_TRUE(side_holds(not_zero(), Side::Upper, Interval(0.0), Interval(-1.0)));
  EXPECT_FALSE(side_fails(not_zero(), Side::Lower, Interval(0.0), Interval(1.0)));
}

TEST(ConstraintMeaning, EmptyEnclosuresDecideNothing) {
  const Interval none = Interval::empty();
  for (bool strict : {false, true}) {
    const Constraint u = upper_only(strict), l = lower_only(strict);
    EXPECT_FALSE(side_holds(u, Side::Upper, none, Interval(1.0)));
    EXPECT_FALSE(side_fails(u, Side::Upper, none, Interval(1.0)));
    EXPECT_FALSE(side_holds(u, Side::Upper, Interval(0.0), none));
    EXPECT_FALSE(side_fails(u, Side::Upper, Interval(5.0), none));
    EXPECT_FALSE(side_holds(l, Side::Lower, none, Interval(1.0)));
    EXPECT_FALSE(side_fails(l, Side::Lower, none, Interval(1.0)));
    EXPECT_FALSE(side_holds(l, Side::Lower, Interval(5.0), none));
    EXPECT_FALSE(side_fails(l, Side::Lower, Interval(0.0), none));
    const Constraint b = bounds(true, true, strict, strict);
    EXPECT_EQ(judge(b, none, Interval(0.0), Interval(1.0)), Judgement::Undecided);
    // An empty bound proves nothing, even where the other side would hold.
    EXPECT_EQ(judge(b, Interval(0.5), Interval(0.0), none), Judgement::Undecided);
    EXPECT_EQ(judge(b, Interval(0.5), none, Interval(1.0)), Judgement::Undecided);
    EXPECT_EQ(judge(u, none, Interval::entire(), Interval(1.0)), Judgement::Undecided);
  }
  EXPECT_EQ(judge(not_zero(), none, Interval::entire(), Interval::entire()), Judgement::Undecided);
}

TEST(ConstraintMeaning, UnboundedEnclosures) {
  const Constraint c = bounds(true, true);
  EXPECT_EQ(judge(c, Interval::entire(), Interval(0.0), Interval(1.0)), Judgement::Undecided);
  EXPECT_EQ(judge(c, Interval(2.0, kInf), Interval(0.0), Interval(1.0)), Judgement::Violated);
  EXPECT_EQ(judge(c, Interval(-kInf, -1.0), Interval(0.0), Interval(1.0)), Judgement::Violated);
  // A bound whose enclosure is unbounded on the far side does not prevent a proof.
  EXPECT_EQ(judge(c, Interval(0.5), Interval(-kInf, 0.0), Interval(1.0, kInf)), Judgement::Satisfied);
  EXPECT_EQ(judge(c, Interval(0.5), Interval(-kInf, 0.75), Interval(1.0, kInf)), Judgement::Undecided);
}

// ---- wide bounds (bounds that depend on variables) -------------------------------

TEST(ConstraintMeaning, WideUpperBound) {
  const Interval H(1.0, 2.0);  // e.g. 1 + u, u in [0, 1]
  const Constraint le = upper_only(false), lt = upper_only(true);
  EXPECT_EQ(judge(le, Interval(0.0, 1.0), Interval::entire(), H), Judgement::Satisfied);
  EXPECT_EQ(judge(lt, Interval(0.0, 1.0), Interval::entire(), H), Judgement::Undecided);
  EXPECT_EQ(judge(le, Interval(0.0, 1.5), Interval::entire(), H), Judgement::Undecided);
  EXPECT_EQ(judge(le, Interval(1.5), Interval::entire(), H), Judgement::Undecided);  // holds for u > 0.5 only
  EXPECT_EQ(judge(le, Interval(2.0, 3.0), Interval::entire(), H), Judgement::Undecided);
  EXPECT_EQ(judge(lt, Interval(2.0, 3.0), Interval::entire(), H), Judgement::Violated);
  EXPECT_EQ(judge(le, Interval(2.5, 3.0), Interval::entire(), H), Judgement::Violated);
}

TEST(ConstraintMeaning, WideLowerBound) {
  const Interval L(1.0, 2.0);
  const Constraint ge = lower_only(false), gt = lower_only(true);
  EXPECT_EQ(judge(ge, Interval(2.0, 3.0), L, Interval::entire()), Judgement::Satisfied);
  EXPECT_EQ(judge(gt, Interval(2.0, 3.0), L, Interval::entire()), Judgement::Undecided);
  EXPECT_EQ(judge(ge, Interval(1.5), L, Interval::entire()), Judgement::Undecided);
  EXPECT_EQ(judge(ge, Interval(0.0, 1.0), L, Interval::entire()), Judgement::Undecided);
  EXPECT_EQ(judge(gt, Interval(0.0, 1.0), L, Interval::entire()), Judgement::Violated);
  EXPECT_EQ(judge(ge, Interval(0.0, 0.5), L, Interval::entire()), Judgement::Violated);
}

// ---- judge ----------------------------------------------------------------------

TEST(ConstraintMeaning, JudgeTwoSided) {
  const Constraint c = bounds(true, true);  // 1 <= e <= 2
  const Interval L(1.0), H(2.0);
  EXPECT_EQ(judge(c, Interval(1.0, 2.0), L, H), Judgement::Satisfied);
  EXPECT_EQ(judge(c, Interval(1.25, 1.5), L, H), Judgement::Satisfied);
  EXPECT_EQ(judge(c, Interval(0.5, 1.5), L, H), Judgement::Undecided);
  EXPECT_EQ(judge(c, Interval(1.5, 2.5), L, H), Judgement::Undecided);
  EXPECT_EQ(judge(c, Interval(0.0, 3.0), L, H), Judgement::Undecided);
  EXPECT_EQ(judge(c, Interval(2.5, 3.0), L, H), Judgement::Violated);
  EXPECT_EQ(judge(c, Interval(0.0, 0.5), L, H), Judgement::Violated);
  // Both sides strict: the ends themselves are violations.
  const Constraint s = bounds(true, true, true, true);  // 1 < e < 2
  EXPECT_EQ(judge(s, Interval(1.0, 2.0), L, H), Judgement::Undecided);
  EXPECT_EQ(judge(s, Interval(1.0), L, H), Judgement::Violated);
  EXPECT_EQ(judge(s, Interval(2.0), L, H), Judgement::Violated);
  EXPECT_EQ(judge(s, Interval(1.25, 1.75), L, H), Judgement::Satisfied);
  // Contradictory bounds (L above H): every value fails one side or the other,
  // but judge only reports Violated when one side alone fails everywhere.
  EXPECT_EQ(judge(c, Interval(3.0), Interval(2.0), Interval(1.0)), Judgement::Violated);
  EXPECT_NE(judge(c, Interval(1.5), Interval(2.0), Interval(1.0)), Judgement::Satisfied);
}

TEST(ConstraintMeaning, JudgeOneSided) {
  EXPECT_EQ(judge(upper_only(), Interval(-1e300, 1.0), Interval::empty(), Interval(1.0)), Judgement::Satisfied);
  EXPECT_EQ(judge(upper_only(), Interval(-kInf, 1.0), Interval::empty(), Interval(1.0)), Judgement::Satisfied);
  EXPECT_EQ(judge(upper_only(true), Interval(-kInf, 1.0), Interval::empty(), Interval(1.0)), Judgement::Undecided);
  EXPECT_EQ(judge(lower_only(), Interval(1.0, kInf), Interval(1.0), Interval::empty()), Judgement::Satisfied);
  EXPECT_EQ(judge(lower_only(true), Interval(1.0, kInf), Interval(1.0), Interval::empty()), Judgement::Undecided);
  EXPECT_EQ(judge(lower_only(true), Interval(1.0), Interval(1.0), Interval::empty()), Judgement::Violated);
}

TEST(ConstraintMeaning, JudgeNotZero) {
  const Constraint c = not_zero();
  const Interval any = Interval::entire();
  EXPECT_EQ(judge(c, Interval(1e-300, 1.0), any, any), Judgement::Satisfied);
  EXPECT_EQ(judge(c, Interval(-1.0, -std::numeric_limits<double>::denorm_min()), any, any), Judgement::Satisfied);
  EXPECT_EQ(judge(c, Interval(0.0), any, any), Judgement::Violated);
  EXPECT_EQ(judge(c, Interval(-0.0), any, any), Judgement::Violated);
  EXPECT_EQ(judge(c, Interval(-0.0, 0.0), any, any), Judgement::Violated);
  EXPECT_EQ(judge(c, Interval(0.0, 1.0), any, any), Judgement::Undecided);
  EXPECT_EQ(judge(c, Interval(-1.0, 0.0), any, any), Judgement::Undecided);
  EXPECT_EQ(judge(c, Interval(-1.0, 1.0), any, any), Judgement::Undecided);
  EXPECT_EQ(judge(c, any, any, any), Judgement::Undecided);
  EXPECT_EQ(negated_target(c, Interval(-1.0, 1.0), any, any), Interval(0.0));
}

// judge is exact for the box semantics: Satisfied iff the worst point (the
// largest x against the smallest upper bound, the smallest x against the
// largest lower bound) satisfies both sides; Violated iff some side fails even
// at its most favourable point. Checked on grid intervals (ends often touch)
// against point evaluation, for every combination of sides and strictness.
TEST(ConstraintMeaning, JudgeAgreesWithPointSemanticsOnTouchingGrids) {
  test::Random rnd(20240611);
  int satisfied = 0, violated = 0, undecided = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    const bool lower = rnd.pick(2) != 0, upper = rnd.pick(2) != 0;
    const Constraint c = bounds(lower, upper, rnd.pick(2) != 0, rnd.pick(2) != 0);
    const Interval e = grid_interval(rnd), L = grid_interval(rnd), H = grid_interval(rnd);
    const Judgement j = judge(c, e, L, H);
    SCOPED_TRACE(show(c, e, L, H));
    // Sound: a proof is true at every sampled point, a refutation false at every one.
    for (double x : values_of(e, rnd))
      for (double yl : values_of(L, rnd))
        for (double yh : values_of(H, rnd)) {
          if (j == Judgement::Satisfied) {
            ASSERT_FALSE(violated_at(c, x, yl, yh)) << x << " " << yl << " " << yh;
          }
          if (j == Judgement::Violated) {
            ASSERT_TRUE(violated_at(c, x, yl, yh)) << x << " " << yl << " " << yh;
          }
        }
    // Sharp, side by side.
    const bool upper_worst_ok = !fails_at(c, Side::Upper, e.hi(), H.lo());
    const bool lower_worst_ok = !fails_at(c, Side::Lower, e.lo(), L.hi());
    const bool upper_best_fails = fails_at(c, Side::Upper, e.lo(), H.hi());
    const bool lower_best_fails = fails_at(c, Side::Lower, e.hi(), L.lo());
    ASSERT_EQ(side_holds(c, Side::Upper, e, H), upper_worst_ok);
    ASSERT_EQ(side_holds(c, Side::Lower, e, L), lower_worst_ok);
    ASSERT_EQ(side_fails(c, Side::Upper, e, H), upper_best_fails);
    ASSERT_EQ(side_fails(c, Side::Lower, e, L), lower_best_fails);
    const Judgement expected = upper_best_fails || lower_best_fails ? Judgement::Violated
                               : upper_worst_ok && lower_worst_ok   ? Judgement::Satisfied
                                                                    : Judgement::Undecided;
    ASSERT_EQ(j, expected);
    (j == Judgement::Satisfied ? satisfied : j == Judgement::Violated ? violated : undecided)++;
  }
  // The generator reaches every verdict often.
  EXPECT_GT(satisfied, 2000);
  EXPECT_GT(violated, 2000);
  EXPECT_GT(undecided, 2000);
}

// ---- negated_target -----------------------------------------------------------------

TEST(ConstraintMeaning, NegatedTargetOneOpenSide) {
  // Upper side open, lower proven (or absent): the violations have x > y >= H.lo.
  const Interval H(2.0, 3.0), L(0.0);
  EXPECT_EQ(negated_target(upper_only(), Interval(0.0, 5.0), Interval::entire(), H), Interval(2.0, kInf));
  EXPECT_EQ(negated_target(bounds(true, true), Interval(1.0, 5.0), L, H), Interval(2.0, kInf));
  EXPECT_EQ(negated_target(upper_only(true), Interval(0.0, 2.0), Interval::entire(), H), Interval(2.0, kInf));
  // Lower side open: (-inf, L.hi].
  const Interval L2(1.0, 1.5);
  EXPECT_EQ(negated_target(lower_only(), Interval(0.0, 5.0), L2, Interval::entire()), Interval(-kInf, 1.5));
  EXPECT_EQ(negated_target(bounds(true, true), Interval(0.0, 4.0), L2, Interval(4.0)), Interval(-kInf, 1.5));
  EXPECT_EQ(negated_target(lower_only(true), Interval(1.5, 5.0), L2, Interval::entire()), Interval(-kInf, 1.5));
}

TEST(ConstraintMeaning, NegatedTargetIsEntireWhenBothSidesAreOpen) {
  const Constraint c = bounds(true, true);
  EXPECT_EQ(negated_target(c, Interval(0.0, 10.0), Interval(1.0), Interval(2.0)), Interval::entire());
  EXPECT_EQ(negated_target(bounds(true, true, true, true), Interval(1.0, 2.0), Interval(1.0), Interval(2.0)),
            Interval::entire());
  // Nothing is open (already proven): contracting is pointless, entire.
  EXPECT_EQ(negated_target(c, Interval(1.5), Interval(1.0), Interval(2.0)), Interval::entire());
}

// Property: negated_target keeps every violating value. For random e, L, H
// (wide, often touching) and random point values x of e, y of the bounds: if
// the constraint fails at (x, y), x lies in the target. Only then may HC4 on
// the target remove what lies outside it as proven.
TEST(ConstraintMeaning, NegatedTargetKeepsEveryViolatingValue) {
  test::Random rnd(777);
  int finite_targets = 0, checked = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    const bool lower = rnd.pick(2) != 0, upper = rnd.pick(2) != 0;
    const Constraint c = bounds(lower, upper, rnd.pick(2) != 0, rnd.pick(2) != 0);
    Interval e = grid_interval(rnd), L = grid_interval(rnd), H = grid_interval(rnd);
    if (rnd.pick(5) == 0) {  // and some continuous, non-grid intervals
      const double a = rnd.uniform(-2, 2), b = rnd.uniform(-2, 2);
      H = Interval(std::min(a, b), std::max(a, b));
    }
    const Interval t = negated_target(c, e, L, H);
    ASSERT_FALSE(t.is_empty());
    if (std::isfinite(t.lo()) || std::isfinite(t.hi())) ++finite_targets;
    SCOPED_TRACE(show(c, e, L, H) + ", target " + format_interval(t));
    for (double x : values_of(e, rnd))
      for (double yl : values_of(L, rnd))
        for (double yh : values_of(H, rnd))
          if (violated_at(c, x, yl, yh)) {
            ++checked;
            ASSERT_TRUE(t.contains(x)) << "x = " << x << " violates at yl = " << yl << ", yh = " << yh;
          }
  }
  EXPECT_GT(finite_targets, 5000);
  EXPECT_GT(checked, 50000);
}

// ---- certified_excess ------------------------------------------------------------

TEST(ConstraintMeaning, CertifiedExcessOnSimpleValues) {
  EXPECT_EQ(certified_excess(Side::Upper, Interval(3.0, 4.0), Interval(1.0, 2.0)), 1.0);
  EXPECT_EQ(certified_excess(Side::Lower, Interval(-1.0, 0.5), Interval(2.0, 3.0)), 1.5);
  EXPECT_EQ(certified_excess(Side::Upper, Interval(2.0), Interval(2.0)), 0.0);
}

TEST(ConstraintMeaning, CertifiedExcessRoundsDownward) {
  // 1 - 2^-60 is not a double; round-to-nearest gives 1, above the real excess.
  const double tiny = std::ldexp(1.0, -60);
  const double up = certified_excess(Side::Upper, Interval(1.0, 2.0), Interval(-1.0, tiny));
  EXPECT_LT(up, 1.0);
  EXPECT_EQ(up, std::nextafter(1.0, 0.0));
  EXPECT_TRUE(rounded_down_difference(up, 1.0, tiny));
  const double lo = certified_excess(Side::Lower, Interval(-1.0, tiny), Interval(1.0, 5.0));
  EXPECT_EQ(lo, std::nextafter(1.0, 0.0));
  // The same in an upward rounding context (the function takes its own guard).
  {
    RoundingUpward up_mode;
    const double v = certified_excess(Side::Upper, Interval(1.0, 2.0), Interval(-1.0, tiny));
    EXPECT_EQ(v, std::nextafter(1.0, 0.0));
  }
  // And it leaves round-to-nearest in place afterwards.
  volatile double one = 1.0, small = tiny;
  EXPECT_EQ(one + small, 1.0);
  EXPECT_EQ(one - small, 1.0);
}

// Property: certified_excess is the largest double not above the real excess
// over the box (e.lo - H.hi, L.lo - e.hi), checked exactly with MPFR, over
// doubles of very different magnitudes; it is > 0 whenever a non-strict side
// fails and >= 0 whenever a strict one does.
TEST(ConstraintMeaning, CertifiedExcessIsTheRoundedDownRealExcess) {
  test::Random rnd(4242);
  auto random_double = [&rnd] { return signed_double_of_any_magnitude(rnd); };
  for (int iter = 0; iter < 20000; ++iter) {
    const double a = random_double(), b = random_double(), w1 = std::fabs(random_double()),
                 w2 = std::fabs(random_double());
    // Upper: e = [a, a + w1], H = [b - w2, b].
    const Interval e(a, a + w1), H(b - w2, b);
    const double up = certified_excess(Side::Upper, e, H);
    ASSERT_TRUE(rounded_down_difference(up, e.lo(), H.hi()));
    if (side_fails(upper_only(false), Side::Upper, e, H)) {
      ASSERT_GT(up, 0.0);
    }
    if (side_fails(upper_only(true), Side::Upper, e, H)) {
      ASSERT_GE(up, 0.0);
    }
    // Lower: e = [b - w2, b], L = [a, a + w1].
    const Interval e2(b - w2, b), L(a, a + w1);
    const double lo = certified_excess(Side::Lower, e2, L);
    ASSERT_TRUE(rounded_down_difference(lo, L.lo(), e2.hi()));
    if (side_fails(lower_only(false), Side::Lower, e2, L)) {
      ASSERT_GT(lo, 0.0);
    }
    if (side_fails(lower_only(true), Side::Lower, e2, L)) {
      ASSERT_GE(lo, 0.0);
    }
  }
}

// ---- failing_side, and a side's bound ----------------------------------------------

TEST(ConstraintMeaning, FailingSideNamesTheSideThatFails) {
  const Constraint both = bounds(true, true, false, false);
  const Interval L(0.0), H(1.0);
  EXPECT_EQ(failing_side(both, Interval(1.5, 2.0), L, H), Side::Upper);
  EXPECT_EQ(failing_side(both, Interval(-2.0, -1.0), L, H), Side::Lower);
  EXPECT_FALSE(failing_side(both, Interval(0.5), L, H));      // holds
  EXPECT_FALSE(failing_side(both, Interval(0.5, 1.5), L, H));  // undecided
  EXPECT_FALSE(failing_side(upper_only(), Interval(-2.0, -1.0), L, H));  // no lower bound to fail
  EXPECT_EQ(failing_side(upper_only(true), Interval(1.0), L, H), Side::Upper);  // strict: e = H fails
  EXPECT_FALSE(failing_side(upper_only(false), Interval(1.0), L, H));
  // Both sides fail (bounds that cross): the upper one is named.
  EXPECT_EQ(failing_side(both, Interval(0.5), Interval(1.0), Interval(0.0)), Side::Upper);
  EXPECT_FALSE(failing_side(not_zero(), Interval(0.0), L, H));
  // It is what judge calls violated.
  for (const Interval& e : {Interval(1.5, 2.0), Interval(-2.0, -1.0), Interval(0.5), Interval(0.5, 1.5)})
    EXPECT_EQ(failing_side(both, e, L, H).has_value(), judge(both, e, L, H) == Judgement::Violated);
}

TEST(ConstraintMeaning, TheBoundOfASide) {
  const Constraint both = bounds(true, true, false, false);
  EXPECT_EQ(bound_node(both, Side::Upper), kHi);
  EXPECT_EQ(bound_node(both, Side::Lower), kLo);
  EXPECT_EQ(bound_node(upper_only(), Side::Lower), kNoNode);
  const Interval L(0.0), H(1.0);
  EXPECT_EQ(&bound_of(Side::Upper, L, H), &H);
  EXPECT_EQ(&bound_of(Side::Lower, L, H), &L);
  EXPECT_EQ(direction(Side::Upper), 1.0);
  EXPECT_EQ(direction(Side::Lower), -1.0);
}

// ---- distance_beyond: the excess and the margin ------------------------------------

TEST(ConstraintMeaning, DistanceBeyondOnSimpleValues) {
  const Distance up = distance_beyond(Side::Upper, Interval(3.0, 4.0), Interval(1.0, 2.0));
  EXPECT_EQ(up.least, 1.0);  // 3 - 2
  EXPECT_EQ(up.most, 3.0);   // 4 - 1
  const Distance down = distance_beyond(Side::Lower, Interval(-1.0, 0.5), Interval(2.0, 3.0));
  EXPECT_EQ(down.least, 1.5);  // 2 - 0.5
  EXPECT_EQ(down.most, 4.0);   // 3 - (-1)
  EXPECT_EQ(certified_excess(Side::Upper, Interval(3.0, 4.0), Interval(1.0, 2.0)), up.least);
  EXPECT_EQ(certified_margin(Side::Upper, Interval(0.0, 0.5), Interval(1.0)), 0.5);   // H - e
  EXPECT_EQ(certified_margin(Side::Lower, Interval(0.25, 1.0), Interval(0.0)), 0.25);  // e - L
  EXPECT_LT(certified_margin(Side::Upper, Interval(0.0, 2.0), Interval(1.0)), 0.0);   // crosses it
  // Unbounded: no margin at all; an undefined end (inf - inf) is NaN and
  // leaves the other end as it is.
  EXPECT_EQ(certified_margin(Side::Upper, Interval(0.0, 1.0), Interval::entire()), -kInf);
  EXPECT_EQ(certified_margin(Side::Upper, Interval(0.0, kInf), Interval(1.0)), -kInf);
  const Distance undefined = distance_beyond(Side::Upper, Interval(0.0, kInf), Interval(kInf));
  EXPECT_TRUE(std::isnan(undefined.most));
  EXPECT_EQ(undefined.least, -kInf);
}

// Property: the margin is the largest double not above the real margin over
// the box (H.lo - e.hi, e.lo - L.hi), checked exactly with MPFR as the excess
// is above; it is > 0 whenever a non-strict side holds with room to spare.
TEST(ConstraintMeaning, CertifiedMarginIsTheRoundedDownRealMargin) {
  test::Random rnd(2612);
  auto random_double = [&rnd] { return signed_double_of_any_magnitude(rnd); };
  for (int iter = 0; iter < 20000; ++iter) {
    const double a = random_double(), b = random_double(), w1 = std::fabs(random_double()),
                 w2 = std::fabs(random_double());
    const Interval e(a, a + w1), bound(b - w2, b);
    const double up = certified_margin(Side::Upper, e, bound);
    ASSERT_TRUE(rounded_down_difference(up, bound.lo(), e.hi()));
    if (e.hi() < bound.lo()) {
      ASSERT_GT(up, 0.0);
    }
    const double lo = certified_margin(Side::Lower, e, bound);
    ASSERT_TRUE(rounded_down_difference(lo, e.lo(), bound.hi()));
    if (e.lo() > bound.hi()) {
      ASSERT_GT(lo, 0.0);
    }
    // The two ends of one distance.
    ASSERT_EQ(up, -distance_beyond(Side::Upper, e, bound).most);
    ASSERT_EQ(certified_excess(Side::Upper, e, bound), distance_beyond(Side::Upper, e, bound).least);
  }
}
