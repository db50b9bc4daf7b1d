// The bisector (verifier/bisector.hpp): the variable of largest smear, time
// first without derivatives, tolerances only while they may still be split,
// and no split of time below the resolution.
#include "verifier/bisector.hpp"
#include "verifier/fixture.hpp"

#include <gtest/gtest.h>

using namespace ivm;
using namespace ivm::fixture;

namespace {

std::optional<std::size_t> choose(Spec& s, const steps::Cell& cell, double resolution,
                                  const steps::SearchPolicy& policy = {}) {
  std::vector<Interval> g;
  s.with_gradient(cell.box, g);
  return steps::choose_var(s.p(), s.m(), cell, g, resolution, policy);
}

}  // namespace

TEST(Bisector, ChoosesTheLargestSmear) {
  const std::string text = "uncertain u in [0, 1];\nconstraints\n  c: 10*u + T <= 100;\n  d: u + 10*T <= 100;\n";
  Spec c(text, "c"), d(text, "d");
  EXPECT_EQ(choose(c, {c.p().domain()}, 1e-6), c.var("u"));
  EXPECT_EQ(choose(d, {d.p().domain()}, 1e-6), d.var("T"));
}

TEST(Bisector, TimeFirstWithoutADerivative) {
  // sign has no derivative at 0: both partial derivatives are unbounded.
  Spec s("uncertain u in [-1, 1];\nconstraints\n  c: sign(u * T) <= 100;\n", "c");
  EXPECT_EQ(choose(s, {s.p().domain()}, 1e-6), s.var("T"));
}

TEST(Bisector, ALeafWhenTimeIsAtTheResolution) {
  Spec s("uncertain u in [0, 1];\nconstraints\n  c: u + 10*T <= 100;\n", "c");
  const steps::Cell cell{s.box({{"T", Interval(0.5, 0.5 + 1e-7)}})};
  steps::Cell thin = cell;
  thin.box[s.var("u")] = Interval(0.5, 0.5 + 1e-9);
  EXPECT_FALSE(choose(s, thin, 1e-6));
  EXPECT_EQ(choose(s, thin, 1e-8), s.var("T"));
}

TEST(Bisector, TolerancesStopAtTheirSplitLimitAndShare) {
  Spec s("uncertain u in [0, 1];\nconstraints\n  c: 10*u + T <= 100;\n", "c");
  const steps::SearchPolicy policy;
  steps::Cell cell{s.p().domain()};
  cell.uncertain_splits = policy.max_uncertain_splits;
  EXPECT_EQ(choose(s, cell, 1e-6), s.var("T"));
  steps::Cell narrow{s.box({{"u", Interval(0.5, 0.5 + policy.uncertain_min_share / 2)}})};
  EXPECT_EQ(choose(s, narrow, 1e-6), s.var("T"));
  // Nothing left to split: a leaf.
  steps::Cell both = narrow;
  both.box[s.var("T")] = Interval(0.25, 0.25 + 1e-9);
  EXPECT_FALSE(choose(s, both, 1e-6));
}

TEST(Bisector, BisectHalvesTheRangeAndTheWeight) {
  const steps::Cell cell{{Interval(0.0, 1.0), Interval(2.0, 4.0)}, 3, 0.5};
  const auto [l, r] = steps::bisect(cell, 1, 0);
  EXPECT_EQ(l.box[1], Interval(2.0, 3.0));
  EXPECT_EQ(r.box[1], Interval(3.0, 4.0));
  EXPECT_EQ(l.box[0], cell.box[0]);
  EXPECT_EQ(l.weight, 0.25);
  EXPECT_EQ(r.weight, 0.25);
  EXPECT_EQ(l.uncertain_splits, 4);  // a tolerance split counts on the path
  const auto [tl, tr] = steps::bisect(cell, 0, 0);
  EXPECT_EQ(tl.box[0], Interval(0.0, 0.5));
  EXPECT_EQ(tr.box[0], Interval(0.5, 1.0));
  EXPECT_EQ(tl.uncertain_splits, 3);  // a time split does not
}
