// The report aggregation (verifier/report.hpp): time ranges joined, the
// witness kept, the verdict of a constraint from its parts.
#include "verifier/report.hpp"

#include <gtest/gtest.h>

using namespace ivm;
using steps::SliceResult;

namespace {

Witness at(double t) { return Witness{{Interval(t)}, Interval(1.0), false, false, std::nullopt, Interval()}; }

ConstraintReport of(std::vector<const SliceResult*> parts, const SliceResult& whole = {}) {
  return steps::aggregate("c", parts, whole, 0);
}

}  // namespace

TEST(Report, RangesAreJoinedWhereTheyTouch) {
  std::vector<TimeRange> v;
  steps::add_range(v, 0.0, 0.25);
  steps::add_range(v, 0.25, 0.5);
  steps::add_range(v, 0.75, 1.0);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].hi, 0.5);
  std::vector<TimeRange> w{{0.75, 0.8}, {0.1, 0.2}, {0.2, 0.3}, {0.5, 0.9}};
  steps::merge_ranges(w);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].lo, 0.1);
  EXPECT_EQ(w[0].hi, 0.3);
  EXPECT_EQ(w[1].lo, 0.5);
  EXPECT_EQ(w[1].hi, 0.9);
}

TEST(Report, TheWitnessFarthestBeyondItsBoundIsKept) {
  EXPECT_TRUE(steps::better_witness(at(0.1), 2.0, at(0.2), 1.0, 0));
  EXPECT_FALSE(steps::better_witness(at(0.1), 1.0, at(0.2), 2.0, 0));
  // Sign changes (excess 0): the narrower pair says best where the zero is.
  Witness narrow = at(0.5), wide = at(0.0);
  narrow.other = Box{Interval(0.51)};
  wide.other = Box{Interval(1.0)};
  EXPECT_TRUE(steps::better_witness(narrow, 0.0, wide, 0.0, 0));
  EXPECT_FALSE(steps::better_witness(wide, 0.0, narrow, 0.0, 0));
}

TEST(Report, VerdictFromTheParts) {
  SliceResult safe;
  safe.boxes = 3;
  safe.range = Interval(0.0, 1.0);
  EXPECT_EQ(of({&safe}).verdict, Verdict::Safe);
  SliceResult open = safe;
  open.unknown = {{0.5, 0.6}};
  open.budget_exhausted = true;
  const ConstraintReport u = of({&safe, &open});
  EXPECT_EQ(u.verdict, Verdict::Unknown);
  EXPECT_TRUE(u.budget_exhausted);
  EXPECT_EQ(u.boxes, 6u);
  SliceResult bad = safe;
  bad.witness = at(0.9);
  bad.excess = 0.25;
  bad.broken = Side::Upper;
  bad.violated = {{0.875, 1.0}};
  const ConstraintReport v = of({&safe, &open, &bad});
  EXPECT_EQ(v.verdict, Verdict::Violated);  // a witness settles it, whatever is unknown
  EXPECT_EQ(v.excess, 0.25);
  EXPECT_EQ(v.broken_bound, Side::Upper);
  ASSERT_EQ(v.violated.size(), 1u);
  EXPECT_EQ(v.violated[0].lo, 0.875);
}

TEST(Report, AWitnessAlwaysHasAViolatedRange) {
  // A witness whose box was split for mapping with nothing settled: its
  // own instants; a sign change: the instants between its two points.
  SliceResult r;
  r.witness = at(0.3);
  const ConstraintReport a = of({&r});
  ASSERT_EQ(a.violated.size(), 1u);
  EXPECT_EQ(a.violated[0].lo, 0.3);
  EXPECT_EQ(a.violated[0].hi, 0.3);
  SliceResult s;
  s.witness = at(0.7);
  s.witness->other = Box{Interval(0.2)};
  const ConstraintReport b = of({&s});
  ASSERT_EQ(b.violated.size(), 1u);
  EXPECT_EQ(b.violated[0].lo, 0.2);
  EXPECT_EQ(b.violated[0].hi, 0.7);
}

TEST(Report, TheWholeRangeSignChangeCountsOnlyWithoutOtherWitness) {
  SliceResult none, whole;
  whole.witness = at(0.0);
  whole.witness->other = Box{Interval(1.0)};
  whole.violated = {{0.0, 1.0}};
  EXPECT_EQ(of({&none}, whole).verdict, Verdict::Violated);
  SliceResult mine;
  mine.witness = at(0.4);
  mine.violated = {{0.4, 0.4}};
  const ConstraintReport r = of({&mine}, whole);
  EXPECT_EQ(r.witness->point[0], Interval(0.4));
  ASSERT_EQ(r.violated.size(), 1u);
  EXPECT_EQ(r.violated[0].hi, 0.4);
}
