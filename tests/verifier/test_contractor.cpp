// The contractor (verifier/contractor.hpp): HC4 on the negated constraint
// keeps every violating point of the box, on either side of a bound, and
// proves what it removes.
#include "verifier/contractor.hpp"
#include "verifier/fixture.hpp"

#include <gtest/gtest.h>

using namespace ivm;
using namespace ivm::fixture;

namespace {

steps::Contraction contract_on(Spec& s, const Box& b) {
  const steps::Enclosure en = s.natural(b);
  return steps::contract_negation(s.p(), s.m(), b, en, steps::SearchPolicy{}.shrink_ratio, s.ws());
}

}  // namespace

TEST(Contractor, KeepsTheViolatingPartOfEitherSide) {
  const std::string text = "uncertain u in [0, 1];\nconstraints\n  up: T + u <= 1.5;\n  lo: T + u >= 0.5;\n";
  Spec up(text, "up");
  const steps::Contraction a = contract_on(up, up.p().domain());
  ASSERT_EQ(a.result, steps::Contraction::Result::Shrunk);
  // T + u > 1.5 needs T > 0.5 and u > 0.5.
  EXPECT_GE(a.box[up.var("T")].lo(), 0.49);
  EXPECT_LE(a.box[up.var("T")].lo(), 0.5);
  EXPECT_EQ(a.box[up.var("T")].hi(), 1.0);
  // The removed points satisfy the constraint: their values are <= 1.5.
  EXPECT_LE(a.removed.hi(), 1.5);
  Spec lo(text, "lo");
  const steps::Contraction b = contract_on(lo, lo.p().domain());
  ASSERT_EQ(b.result, steps::Contraction::Result::Shrunk);
  EXPECT_EQ(b.box[lo.var("T")].lo(), 0.0);
  EXPECT_GE(b.box[lo.var("T")].hi(), 0.5);
  EXPECT_LE(b.box[lo.var("T")].hi(), 0.51);
  EXPECT_GE(b.removed.lo(), 0.5);
}

TEST(Contractor, ProvesABoxWithNoViolatingPoint) {
  // Given a loose enclosure (as a bounder may give), the negation T^2 >= 2
  // has no point in T in [0, 1].
  Spec s("constraints\n  c: T^2 <= 2;\n", "c");
  const Box b = s.p().domain();
  steps::Enclosure loose = s.natural(b);
  loose.expr = Interval(0.0, 5.0);
  const steps::Contraction k = steps::contract_negation(s.p(), s.m(), b, loose, 0.9, s.ws());
  EXPECT_EQ(k.result, steps::Contraction::Result::Proven);
  EXPECT_EQ(k.removed, Interval(0.0, 2.0));  // the values left out of the target [2, inf)
}

TEST(Contractor, LeavesABoxWherePointsMayBeUndefined) {
  // At T < 0.5 sqrt has no value: those points violate the constraint, and
  // a projection would drop them.
  Spec s("constraints\n  c: sqrt(T - 0.5) <= 2;\n", "c");
  const steps::Contraction k = contract_on(s, s.p().domain());
  EXPECT_EQ(k.result, steps::Contraction::Result::Unchanged);
  EXPECT_TRUE(k.removed.is_empty());
}

namespace {

steps::Contraction mean_value_on(Spec& s, const Box& b) {
  std::vector<Interval> g;
  const steps::Enclosure en = s.with_gradient(b, g);
  return steps::contract_mean_value(s.p(), s.m(), b, en, g, steps::SearchPolicy{}.shrink_ratio, s.ws());
}

// How often a contraction shrank and proved the random boxes.
struct Tally {
  int shrunk = 0, proven = 0;
};

// The property of a contraction, on 300 random sub-boxes of each named
// constraint of `text`: every violating point of 20 random ones is kept (a
// box with one is never proven, and a shrunk box holds it).
Tally keeps_every_violating_point(const std::string& text, std::initializer_list<const char*> names, unsigned seed,
                                  steps::Contraction (*contract)(Spec&, const Box&)) {
  test::Random rnd(seed);
  Tally tally;
  for (const char* name : names) {
    Spec s(text, name);
    SCOPED_TRACE(name);
    for (int trial = 0; trial < 300; ++trial) {
      const Box b = sub_box(s.p().domain(), rnd);
      const steps::Contraction k = contract(s, b);
      tally.shrunk += k.result == steps::Contraction::Result::Shrunk;
      tally.proven += k.result == steps::Contraction::Result::Proven;
      for (int i = 0; i < 20; ++i) {
        Box x(b.size());
        for (std::size_t v = 0; v < b.size(); ++v) x[v] = Interval(rnd.uniform(b[v].lo(), b[v].hi()));
        if (s.evaluate_point(x).judgement != Judgement::Violated) continue;
        EXPECT_NE(k.result, steps::Contraction::Result::Proven) << show(b) << " loses " << show(x);
        if (k.result == steps::Contraction::Result::Shrunk) {
          for (std::size_t v = 0; v < b.size(); ++v) EXPECT_TRUE(subset(x[v], k.box[v])) << show(x);
        }
      }
    }
  }
  return tally;
}

const char* kRandomText =
    "uncertain u in [-1, 1];\nconstraints\n  a: sin(3*T) * cos(u) + u <= 0.7;\n"
    "  b: exp(T - u) / (2 + u) >= 0.6;\n  c: 0.1 <= T*u - T^2 <= 0.3;\n  d: T*(1 - T) + 0.1*u*T <= 0.24;\n";

}  // namespace

TEST(Contractor, KeepsEveryViolatingPointOfRandomBoxes) {
  keeps_every_violating_point(kRandomText, {"a", "b", "c"}, 11, contract_on);
}

// T - u + u > 0.9 only for T > 0.9: HC4 sees two independent u and removes
// nothing, the mean-value step sees that u cancels (its partial derivative
// is 0) and keeps T >= 0.9 only.
TEST(Contractor, TheMeanValueStepContractsWhereHC4CannotSeeTheDependency) {
  Spec s("uncertain u in [-1, 1];\nconstraints\n  c: T - u + u <= 0.9;\n", "c");
  const Box b = s.p().domain();
  EXPECT_EQ(contract_on(s, b).result, steps::Contraction::Result::Unchanged);
  const steps::Contraction k = mean_value_on(s, b);
  ASSERT_EQ(k.result, steps::Contraction::Result::Shrunk);
  EXPECT_LE(k.box[s.var("T")].lo(), 0.9);
  EXPECT_GE(k.box[s.var("T")].lo(), 0.899);
  EXPECT_EQ(k.box[s.var("T")].hi(), 1.0);
  EXPECT_LE(k.removed.hi(), 0.9);
  // Below the range of T, nothing fails: proven.
  Spec lower("uncertain u in [-1, 1];\nconstraints\n  c: T - u + u <= 1.25;\n", "c");
  EXPECT_EQ(mean_value_on(lower, lower.p().domain()).result, steps::Contraction::Result::Proven);
}

TEST(Contractor, TheMeanValueStepKeepsEveryViolatingPointOfRandomBoxes) {
  const Tally t = keeps_every_violating_point(kRandomText, {"a", "b", "c", "d"}, 12, mean_value_on);
  // The property is not vacuous: the step contracts and proves boxes.
  EXPECT_GT(t.shrunk, 20);
  EXPECT_GT(t.proven, 5);
}
