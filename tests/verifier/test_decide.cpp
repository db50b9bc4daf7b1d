// decide (verifier/decide.hpp): one decision on one cell, each of its four
// outcomes, on both sides of a bound, and no side effect (the same input
// gives the same decision whatever the workspace held before).
#include "verifier/decide.hpp"
#include "verifier/fixture.hpp"

#include <gtest/gtest.h>

using namespace ivm;
using namespace ivm::fixture;
using Kind = steps::Decision::Kind;

namespace {

steps::Decision decide_on(Spec& s, const Box& b, double resolution = 1e-6) {
  const steps::SearchPolicy policy;
  const steps::DecideContext ctx{s.p(), s.m(), policy, resolution};
  return steps::decide(ctx, steps::Cell{b}, s.ws());
}

}  // namespace

TEST(Decide, ProvenWhereTheConstraintHolds) {
  Spec s("uncertain u in [0, 1];\nconstraints\n  c: T + u <= 2;\n  d: T + u >= 0;\n", "c");
  EXPECT_EQ(decide_on(s, s.p().domain()).kind, Kind::Proven);
  Spec d("uncertain u in [0, 1];\nconstraints\n  d: T + u >= 0;\n", "d");
  EXPECT_EQ(decide_on(d, d.p().domain()).kind, Kind::Proven);
}

TEST(Decide, ViolatedAtTheEndOrTheStartOnEitherSide) {
  for (const auto& [text, t] : std::vector<std::pair<std::string, double>>{
           {"constraints\n  c: T <= 0.99;\n", 1.0}, {"constraints\n  c: T >= 0.01;\n", 0.0}}) {
    SCOPED_TRACE(text);
    Spec s(text, "c");
    const steps::Decision d = decide_on(s, s.p().domain());
    ASSERT_EQ(d.kind, Kind::Violated);
    ASSERT_TRUE(d.found);
    EXPECT_EQ(d.found->witness.point[0], Interval(t));
    EXPECT_FALSE(d.proven_everywhere);  // most instants of [0, 1] satisfy it
    EXPECT_FALSE(d.leaf);
    // On a cell where every instant fails: proven there.
    const steps::Decision e = decide_on(s, {t == 1.0 ? Interval(0.995, 1.0) : Interval(0.0, 0.005)});
    ASSERT_EQ(e.kind, Kind::Violated);
    EXPECT_TRUE(e.proven_everywhere);
  }
}

TEST(Decide, ViolatedEverywhereWhereNothingIsDefined) {
  Spec s("constraints\n  c: sqrt(T - 2) <= 1;\n", "c");
  const steps::Decision d = decide_on(s, s.p().domain());
  ASSERT_EQ(d.kind, Kind::Violated);
  EXPECT_TRUE(d.found->witness.undefined);
  EXPECT_TRUE(d.proven_everywhere);
}

TEST(Decide, ASignChangeIsAViolationOfNotZero) {
  Spec s("constraints\n  c: T - 0.3 != 0;\n", "c");
  const steps::Decision d = decide_on(s, s.p().domain());
  ASSERT_EQ(d.kind, Kind::Violated);
  ASSERT_TRUE(d.found->witness.other);
  EXPECT_FALSE(d.found->instants);  // the zero is somewhere in the cell
}

TEST(Decide, SplitsWhatItCannotDecide) {
  // T^2 - T <= 0 holds on [0, 1] with equality at both ends: no first-order
  // form proves it on the whole range.
  Spec s("constraints\n  c: T*T - T <= 0;\n", "c");
  const steps::Decision d = decide_on(s, s.p().domain());
  ASSERT_EQ(d.kind, Kind::Split);
  EXPECT_EQ(d.var, s.var("T"));
}

TEST(Decide, ContractionsShowInTheDecidedCell) {
  // T u - T^2 <= u^2 / 4 <= 1/4: safe; no first-order form shows it on the
  // whole domain, HC4 removes T, u < 0.3 (where T u - T^2 < 0.09 + 0).
  Spec s("uncertain u in [0, 1];\nconstraints\n  c: T*u - T*T <= 0.3;\n", "c");
  const steps::Decision d = decide_on(s, s.p().domain());
  ASSERT_EQ(d.kind, Kind::Split);
  EXPECT_GT(d.cell.box[s.var("T")].lo(), 0.3);
  EXPECT_GT(d.cell.box[s.var("u")].lo(), 0.3);
  EXPECT_EQ(d.cell.box[s.var("T")].hi(), 1.0);
  EXPECT_LE(d.removed.hi(), 0.3);  // the removed points satisfy it
}

TEST(Decide, UndecidedAtALeafWithNoCertainAnswer) {
  // (T - 1/3)^2 > 0 fails only at the real 1/3, which is no double: a cell
  // around it at the resolution can be neither proven nor refuted.
  Spec s("constraints\n  c: (T - 1/3)^2 > 0;\n", "c");
  const double third = 1.0 / 3;
  const steps::Decision d = decide_on(s, {Interval(third - 1e-9, third + 1e-9)}, 1e-6);
  EXPECT_EQ(d.kind, Kind::Undecided);
}

TEST(Decide, HasNoSideEffect) {
  const std::string text = "uncertain u in [-1, 1];\nconstraints\n  c: sin(3*T) * cos(u) + u <= 0.7;\n";
  Spec s(text, "c");
  test::Random rnd(5);
  for (int i = 0; i < 100; ++i) {
    const Box b = sub_box(s.p().domain(), rnd);
    const steps::Decision first = decide_on(s, b);
    decide_on(s, sub_box(s.p().domain(), rnd));  // leaves other values in the workspace
    Spec fresh(text, "c");
    const steps::Decision again = decide_on(fresh, b);
    ASSERT_EQ(first.kind, again.kind) << show(b);
    EXPECT_EQ(first.var, again.var);
    EXPECT_EQ(first.found.has_value(), again.found.has_value());
    if (first.found) {
      EXPECT_EQ(first.found->witness.point, again.found->witness.point);
    }
    for (std::size_t v = 0; v < b.size(); ++v) EXPECT_EQ(first.cell.box[v], again.cell.box[v]);
    EXPECT_EQ(first.current, again.current);
  }
}
