// The witness finder (verifier/witness.hpp): certification at a point, the
// candidates of a box, NLopt-refined points and sign changes; each found
// counterexample is checked by hand (its side, its excess, its instants), and
// each "not found" where a proof of a zero would be wrong.
#include "verifier/fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

using namespace ivm;
using namespace ivm::fixture;

// ---- evaluate_point ---------------------------------------------------------------------------

TEST(WitnessFinder, EvaluatePointTwoSided) {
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

TEST(WitnessFinder, EvaluatePointStrictBoundsAtEquality) {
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

TEST(WitnessFinder, EvaluatePointWithBoundsThatAreNotDoubles) {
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

TEST(WitnessFinder, EvaluatePointWithABoundOnAVariable) {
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

TEST(WitnessFinder, EvaluatePointUndefinedIsViolated) {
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

TEST(WitnessFinder, EvaluatePointNotZeroSign) {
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

// ---- the finder ------------------------------------------------------------------------------

namespace {

struct Finder {
  explicit Finder(Spec& s) : spec(s), find(s.p(), s.m(), policy, s.ws()) {}
  // Candidates of box b, with its enclosure and gradient as the search has them.
  std::optional<steps::Found> candidates(const Box& b) {
    std::vector<Interval> g;
    const steps::Enclosure en = steps::natural_with_gradient(spec.p(), spec.m(), b, spec.ws(), g);
    return find.at_candidates(b, steps::midpoint(b), g, en);
  }
  std::optional<steps::Found> refined(const Box& b) {
    std::vector<Interval> g;
    steps::natural_with_gradient(spec.p(), spec.m(), b, spec.ws(), g);
    return find.refined(b, g);
  }
  Spec& spec;
  steps::SearchPolicy policy;
  steps::WitnessFinder find;
};

}  // namespace

TEST(WitnessFinder, CertifyGivesTheBrokenSideAndACertifiedExcess) {
  Spec s("constraints\n  c: 0.25 <= T <= 0.75;\n", "c");
  Finder f(s);
  const auto above = f.find.certify({0.9});
  ASSERT_TRUE(above);
  EXPECT_EQ(above->broken, Side::Upper);
  EXPECT_GT(above->excess, 0.149);
  EXPECT_FALSE(Real(0.9) - Real(0.75) < Real(above->excess));  // a lower bound of the true excess
  ASSERT_TRUE(above->instants);
  EXPECT_EQ(above->instants->lo, 0.9);
  EXPECT_EQ(above->instants->hi, 0.9);
  const auto below = f.find.certify({0.05});
  ASSERT_TRUE(below);
  EXPECT_EQ(below->broken, Side::Lower);
  EXPECT_GT(below->excess, 0.199);
  EXPECT_FALSE(Real(0.25) - Real(0.05) < Real(below->excess));
  EXPECT_FALSE(f.find.certify({0.5}));
  EXPECT_FALSE(f.find.certify({0.75}));  // on the bound: holds
}

TEST(WitnessFinder, CertifyClampsIntoTheDomainAndFlagsUndefinedPoints) {
  Spec s("constraints\n  l: log(T) >= -100;\n", "l");
  Finder f(s);
  const auto at0 = f.find.certify({-3.0});  // clamped to T = 0, where log has no value
  ASSERT_TRUE(at0);
  EXPECT_EQ(at0->witness.point[0], Interval(0.0));
  EXPECT_TRUE(at0->witness.undefined);
  EXPECT_EQ(at0->excess, kInf);
}

TEST(WitnessFinder, CandidatesFindViolationsAtTheStartAndTheEndOfTime) {
  for (const auto& [text, t] : std::vector<std::pair<std::string, double>>{
           {"constraints\n  c: T <= 0.99;\n", 1.0}, {"constraints\n  c: T >= 0.01;\n", 0.0},
           {"constraints\n  c: T > 0;\n", 0.0}, {"constraints\n  c: -T > -1;\n", 1.0}}) {
    SCOPED_TRACE(text);
    Spec s(text, "c");
    Finder f(s);
    const auto found = f.candidates(s.p().domain());
    ASSERT_TRUE(found);
    EXPECT_EQ(found->witness.point[s.var("T")], Interval(t));
  }
  Spec safe("constraints\n  c: 0 <= T <= 1;\n", "c");
  Finder g(safe);
  EXPECT_FALSE(g.candidates(safe.p().domain()));
}

TEST(WitnessFinder, CandidatesFindAToleranceCornerOnEitherSide) {
  // Violated only near the corner T = 1, u = 1 (upper) or T = 0, u = 0 (lower):
  // neither the midpoint nor a time end with u at its midpoint breaks it.
  const std::string text =
      "uncertain u in [0, 1];\nconstraints\n  up: T + u <= 1.95;\n  lo: T + u >= 0.05;\n";
  Spec up(text, "up");
  Finder fu(up);
  const auto a = fu.candidates(up.box({{"T", Interval(0.9, 1.0)}}));
  ASSERT_TRUE(a);
  EXPECT_EQ(a->broken, Side::Upper);
  EXPECT_EQ(a->witness.point[up.var("u")], Interval(1.0));
  Spec lo(text, "lo");
  Finder fl(lo);
  const auto b = fl.candidates(lo.box({{"T", Interval(0.0, 0.01)}}));
  ASSERT_TRUE(b);
  EXPECT_EQ(b->broken, Side::Lower);
  EXPECT_EQ(b->witness.point[lo.var("u")], Interval(0.0));
}

TEST(WitnessFinder, RefinedFindsAPeakThatNoCandidateHits) {
  Spec s("uncertain u in [0, 1];\nconstraints\n  c: -(T - 0.37)^2 - (u - 0.61)^2 <= -0.0001;\n", "c");
  Finder f(s);
  const Box box = s.p().domain();
  EXPECT_FALSE(f.candidates(box));
  const auto found = f.refined(box);
  ASSERT_TRUE(found);
  EXPECT_NEAR(found->witness.point[s.var("T")].mid(), 0.37, 0.01);
  EXPECT_NEAR(found->witness.point[s.var("u")].mid(), 0.61, 0.01);
  EXPECT_EQ(found->broken, Side::Upper);
}

TEST(WitnessFinder, SignChangeOverTheWholeRangeProvesAZero) {
  Spec s("constraints\n  c: T - 0.3 != 0;\n  p: 1 / (T - 0.3) != 0;\n  n: T*T + 1 != 0;\n", "c");
  Finder f(s);
  const auto found = f.find.sign_change_over(s.p().domain());
  ASSERT_TRUE(found);
  ASSERT_TRUE(found->witness.other);
  EXPECT_LT(found->witness.value.hi() * found->witness.other_value.lo(), 0.0);
  ASSERT_TRUE(found->instants);
  EXPECT_EQ(found->instants->lo, 0.0);
  EXPECT_EQ(found->instants->hi, 1.0);
  // Across a pole the sign changes too, but there is no zero: not proven.
  Spec p("constraints\n  c: T - 0.3 != 0;\n  p: 1 / (T - 0.3) != 0;\n", "p");
  Finder fp(p);
  EXPECT_FALSE(fp.find.sign_change_over(p.p().domain()));
  Spec n("constraints\n  n: T*T + 1 != 0;\n", "n");
  Finder fn(n);
  EXPECT_FALSE(fn.find.sign_change_over(n.p().domain()));
}

TEST(WitnessFinder, SignChangeAcrossAZeroNoPointCanShow) {
  // The real 0.1 is no double: at the doubles around it, T - 0.1 has no
  // certain sign, so no point is a witness; widening the box in time finds
  // points of certain, opposite signs around it.
  Spec s("constraints\n  c: T - 0.1 != 0;\n", "c");
  Finder f(s);
  const double b = 0.1, a = b - std::ldexp(1.0, -40);
  const Box box = s.box({{"T", Interval(a, b)}});
  EXPECT_FALSE(f.candidates(box));
  const auto found = f.find.sign_change_across(box, 1e-6);
  ASSERT_TRUE(found);
  ASSERT_TRUE(found->instants);
  EXPECT_LT(found->instants->lo, a);
  EXPECT_GT(found->instants->hi, b);
  EXPECT_TRUE(Real(found->instants->lo) < Real::decimal("0.1"));
  EXPECT_TRUE(Real::decimal("0.1") < Real(found->instants->hi));
}

TEST(WitnessFinder, ProvenOnSlabOnlyWhereEveryInstantFails) {
  Spec s("uncertain u in [0, 1];\nconstraints\n  c: T + u <= 1.5;\n  z: T + u - 1.5 != 0;\n", "c");
  Finder f(s);
  const Box point = s.point({{"T", 0.9}, {"u", 1.0}});
  EXPECT_TRUE(f.find.proven_on_slab(s.box({{"T", Interval(0.8, 1.0)}}), point));
  EXPECT_FALSE(f.find.proven_on_slab(s.p().domain(), point));  // T = 0, u = 1 holds
  Spec z("uncertain u in [0, 1];\nconstraints\n  z: T + u - 1.5 != 0;\n", "z");
  Finder fz(z);
  EXPECT_FALSE(fz.find.proven_on_slab(z.box({{"T", Interval(0.8, 1.0)}}), point));  // bounds only
}

TEST(WitnessFinder, BothInsideNeedsEachPointInTheBox) {
  const Box box{Interval(0.0, 1.0), Interval(2.0, 3.0)};
  EXPECT_TRUE(steps::WitnessFinder::both_inside({Interval(0.0), Interval(3.0)}, {Interval(1.0), Interval(2.5)}, box));
  EXPECT_FALSE(steps::WitnessFinder::both_inside({Interval(0.0), Interval(3.0)}, {Interval(1.5), Interval(2.5)}, box));
  EXPECT_FALSE(steps::WitnessFinder::both_inside({Interval(0.0, 1.5), Interval(3.0)}, {Interval(1.0), Interval(2.5)}, box));
}
