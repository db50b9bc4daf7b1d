// The search (verifier/search.hpp): depth-first over one root with its box
// budget; the ranges it reports against the true violation set of cases
// solved by hand, on both sides of a bound, and its budgets.
#include "verifier/fixture.hpp"
#include "verifier/search.hpp"

#include <gtest/gtest.h>

using namespace ivm;
using namespace ivm::fixture;

namespace {

struct Searcher {
  explicit Searcher(Spec& s, VerifyOptions o = {})
      : options(std::move(o)), run(s.p(), options), plan(steps::make_plan(s.p(), s.c(), 0, run.policy)), spec(s) {}
  steps::SliceResult search(const Box& root, std::size_t budget) {
    return steps::Search(run, plan, spec.ws()).run(root, budget);
  }
  // The first cell's probe over the whole domain.
  struct Probed {
    steps::SliceResult result;
    bool settled = false;
    Interval left;  // the time range it leaves to the slices
  };
  Probed probe() {
    Probed out;
    out.result = steps::Search(run, plan, spec.ws()).probe(spec.p().domain(), out.settled, out.left);
    return out;
  }
  VerifyOptions options;
  steps::RunState run;
  steps::ConstraintPlan plan;
  Spec& spec;
};

bool inside(const TimeRange& r, double lo, double hi) { return lo <= r.lo && r.hi <= hi; }
bool meets(const TimeRange& r, double lo, double hi) { return r.lo <= hi && lo <= r.hi; }

// Every reported range is honest about where the constraint fails: [lo, hi].
void check_ranges(const steps::SliceResult& r, double lo, double hi) {
  ASSERT_TRUE(r.witness);
  EXPECT_FALSE(r.proven_violated.empty());
  for (const TimeRange& p : r.proven_violated) EXPECT_TRUE(inside(p, lo, hi)) << p.lo << " " << p.hi;
  for (const TimeRange& v : r.violated) EXPECT_TRUE(meets(v, lo, hi)) << v.lo << " " << v.hi;
  // Violated or undecided: all of the true set, up to the mapping resolution.
  std::vector<TimeRange> all = r.violated;
  all.insert(all.end(), r.unknown.begin(), r.unknown.end());
  steps::merge_ranges(all);
  double covered = 0;
  for (const TimeRange& a : all) covered += std::max(0.0, std::min(a.hi, hi) - std::max(a.lo, lo));
  EXPECT_GT(covered, (hi - lo) - 2.0 / 8192);
}

}  // namespace

TEST(Search, MapsAnUpperBoundBrokenFromInsideToTheEnd) {
  Spec s("uncertain u in [0, 0.1];\nconstraints\n  c: T + u <= 0.8;\n", "c");
  Searcher k(s);
  const steps::SliceResult r = k.search(s.p().domain(), 100000);
  check_ranges(r, 0.7, 1.0);  // T + u > 0.8 for some u iff T > 0.7
  EXPECT_EQ(r.broken, Side::Upper);
  EXPECT_FALSE(r.budget_exhausted);
}

TEST(Search, MapsALowerBoundBrokenFromTheStart) {
  Spec s("uncertain u in [0, 0.1];\nconstraints\n  c: T - u >= 0.2;\n", "c");
  Searcher k(s);
  const steps::SliceResult r = k.search(s.p().domain(), 100000);
  check_ranges(r, 0.0, 0.3);  // T - u < 0.2 for some u iff T < 0.3
  EXPECT_EQ(r.broken, Side::Lower);
}

TEST(Search, ProvesASafeRootWithinItsBudget) {
  Spec s("constraints\n  c: T*T - T <= 0;\n", "c");
  Searcher k(s);
  const steps::SliceResult r = k.search(s.p().domain(), 100000);
  EXPECT_FALSE(r.witness);
  EXPECT_TRUE(r.unknown.empty());
  EXPECT_GT(r.boxes, 1u);
  // The reported range encloses the true one, [-1/4, 0], and not much more.
  EXPECT_LE(r.range.lo(), -0.25);
  EXPECT_GE(r.range.lo(), -0.5);
  EXPECT_GE(r.range.hi(), 0.0);
  EXPECT_LE(r.range.hi(), 0.01);
}

TEST(Search, StopsAtItsBudgetAndSaysSo) {
  Spec s("constraints\n  c: T*T - T <= 0;\n", "c");
  Searcher k(s);
  const steps::SliceResult r = k.search(s.p().domain(), 2);
  EXPECT_EQ(r.boxes, 2u);
  EXPECT_TRUE(r.budget_exhausted);
  EXPECT_FALSE(r.unknown.empty());
}

TEST(Search, MappingAfterTheFirstWitnessHasItsOwnBudget) {
  Spec s("uncertain u in [0, 0.1];\nconstraints\n  c: sin(40*T) + u <= 0.9;\n", "c");
  Searcher k(s);
  const steps::SliceResult r = k.search(s.p().domain(), 1000000);
  ASSERT_TRUE(r.witness);
  EXPECT_LE(r.boxes, k.plan.mapping_budget + 1000);
}

TEST(Search, ProbeSettlesOnlyWhatItsFirstBoxDecides) {
  Spec easy("constraints\n  c: T <= 2;\n", "c");
  EXPECT_TRUE(Searcher(easy).probe().settled);
  // Broken where sin(40 T) > 0.999, near the peaks 40 T = pi/2 + 2 pi k
  // (first near T = 0.0393, last near 0.9817): the probe's box is split, and
  // what it leaves of the time range holds every peak.
  Spec hard("constraints\n  c: sin(40*T) <= 0.999;\n", "c");
  const Searcher::Probed b = Searcher(hard).probe();
  EXPECT_FALSE(b.settled);
  EXPECT_EQ(b.result.boxes, 1u);
  EXPECT_LE(b.left.lo(), (std::acos(-1.0) / 2 - std::acos(0.999)) / 40);
  EXPECT_GE(b.left.hi(), (std::acos(-1.0) / 2 + 12 * std::acos(-1.0) + std::acos(0.999)) / 40);
}

// A bound just above the true maximum (0.25 at T = 0.5, and 0.25 + 1e-9 at
// the corner u = 1e-9): the shaved probe proves it in its one box.
TEST(Search, TheShavedProbeProvesABoundJustAboveTheMaximum) {
  Spec s("uncertain u in [-1e-9, 1e-9];\nconstraints\n  c: T*(1 - T) + u <= 0.25 + 2e-9;\n", "c");
  const Searcher::Probed k = Searcher(s).probe();
  const steps::SliceResult& r = k.result;
  EXPECT_TRUE(k.settled);
  EXPECT_EQ(r.boxes, 1u);
  EXPECT_TRUE(r.unknown.empty());
  EXPECT_FALSE(r.witness);
  // Its range holds the true one, [-1e-9, 0.25 + 1e-9].
  EXPECT_LE(r.range.lo(), -1e-9);
  EXPECT_GE(r.range.hi(), 0.25 + 1e-9);
}

// Past the true maximum (1e-9 at T = 0.3, u = 1e-9, above the bound 5e-10,
// away from every point the witness candidates try): the shaving removes
// only what holds; what it leaves holds every violating instant, 0.3 +-
// sqrt(5e-10) = 0.3 +- 2.23e-5.
TEST(Search, TheShavedProbeLeavesEveryViolatingInstant) {
  Spec s("uncertain u in [-1e-9, 1e-9];\nconstraints\n  c: -(T - 0.3)^2 + u <= 5e-10;\n", "c");
  const Searcher::Probed k = Searcher(s).probe();
  EXPECT_FALSE(k.settled && !k.result.witness);
  EXPECT_LE(k.left.lo(), 0.3 - 2.23e-5);
  EXPECT_GE(k.left.hi(), 0.3 + 2.23e-5);
  EXPECT_LT(k.left.width(), 0.01);  // and little more
}

TEST(Search, FirstViolationStopsTheRun) {
  Spec s("constraints\n  c: T <= 0.5;\n", "c");
  VerifyOptions o;
  o.first_violation = true;
  Searcher k(s, o);
  const steps::SliceResult r = k.search(s.p().domain(), 100000);
  EXPECT_TRUE(r.witness);
  EXPECT_TRUE(k.run.control.stopped());
  EXPECT_EQ(k.run.control.stop_reason(), "first violation found (--first)");
}
