// The range of a safe constraint (verifier/range.hpp): where the search's
// range reaches a bound because HC4 removed slabs, the time slices enclose
// what the expression really takes, never less than it takes.
#include "verifier/fixture.hpp"
#include "verifier/range.hpp"

#include <gtest/gtest.h>

using namespace ivm;
using namespace ivm::fixture;

namespace {

// The value of the expression at the point box `b`, enclosed.
Interval at_point(Spec& s, const Box& b) { return s.natural(b).expr; }

}  // namespace

TEST(SafeRange, AConstantExpressionIsNotReportedAtItsLimit) {
  // 0.35 + (T - 0.5)^2 + T (1 - T) = 0.6 for every T; the search reports
  // [0.35, 0.9] when HC4 removes the slabs near the limit.
  Spec s("constraints\n  c: 0.3 <= 0.35 + sqr(T - 0.5) + T*(1 - T) <= 0.9;\n", "c");
  const Box domain = s.p().domain();
  const Interval clipped(0.35, 0.9);
  EXPECT_TRUE(steps::reaches_a_bound(s.p(), s.m(), domain, clipped, s.ws()));
  const Interval r = steps::tightened_range(s.p(), s.m(), domain, clipped, s.ws());
  EXPECT_TRUE(r.lo() <= 0.6 && 0.6 <= r.hi()) << r.lo() << " " << r.hi();
  EXPECT_LT(r.width(), 0.01) << r.lo() << " " << r.hi();
  // A range strictly inside the limits is not worked on again.
  EXPECT_FALSE(steps::reaches_a_bound(s.p(), s.m(), domain, Interval(0.5, 0.7), s.ws()));
}

TEST(SafeRange, TheTightenedRangeHoldsEveryValueTaken) {
  test::Random rnd(11);
  const char* specs[] = {
      "uncertain u in [-0.1, 0.2];\nconstraints\n  c: sin(3*T) + u*T <= 2;\n",
      "uncertain u in [0.5, 1];\nconstraints\n  c: -5 <= exp(T) - u/(1 + T) <= 5;\n",
      "uncertain u in [-1, 1];\nconstraints\n  c: abs(T - 0.3) + max(u, T) >= -3;\n",
  };
  for (const char* text : specs) {
    Spec s(text, "c");
    const Box domain = s.p().domain();
    const Interval r = steps::tightened_range(s.p(), s.m(), domain, Interval::entire(), s.ws());
    ASSERT_TRUE(r.is_bounded()) << text;
    for (int i = 0; i < 2000; ++i) {
      const Box b = s.point({{"T", rnd.uniform(0.0, 1.0)}, {"u", rnd.uniform(domain[s.var("u")].lo(), domain[s.var("u")].hi())}});
      const Interval v = at_point(s, b);
      EXPECT_FALSE(intersect(v, r).is_empty()) << text << " value " << v.lo() << " outside " << r.lo() << ", " << r.hi();
    }
    // The ends of the time range too.
    for (double t : {0.0, 1.0})
      EXPECT_FALSE(intersect(at_point(s, s.point({{"T", t}, {"u", domain[s.var("u")].lo()}})), r).is_empty()) << text;
  }
}

TEST(SafeRange, WhereTheExpressionMayBeUndefinedTheRangeStaysAsItWas) {
  Spec s("constraints\n  c: sqrt(T - 0.5) <= 3;\n", "c");
  const Interval given(0, 3);
  const Interval r = steps::tightened_range(s.p(), s.m(), s.p().domain(), given, s.ws());
  EXPECT_EQ(r.lo(), given.lo());
  EXPECT_EQ(r.hi(), given.hi());
}
