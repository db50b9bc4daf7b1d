// The time left of a long command (cli/time_left.hpp): from the recent rate
// of progress, so that a run that decides 75 % at once and the rest slowly
// is not promised the end in a second.
#include "cli/time_left.hpp"

#include <gtest/gtest.h>

using ivm::cli::TimeLeft;

TEST(TimeLeft, NothingUntilTheRecentPastIsLongEnough) {
  TimeLeft t;
  EXPECT_FALSE(t.estimate());
  t.add(0.0, 0.0);
  t.add(1.0, 0.5);
  EXPECT_FALSE(t.estimate());  // one second: shorter than the window
}

TEST(TimeLeft, ASteadyRunIsEstimatedExactly) {
  TimeLeft t;
  for (int s = 0; s <= 40; ++s) t.add(s, s / 100.0);  // 1 % a second
  ASSERT_TRUE(t.estimate());
  EXPECT_NEAR(*t.estimate(), 60.0, 1e-9);
}

// The run of `verify` on the milling example: 76 % after 1 s, then about
// 1.2 % a second to the end at 19 s. The average rate says 0.3 s left at
// 1 s and 1 s at 11 s; the recent rate is within a factor 2 of the truth.
TEST(TimeLeft, AFastStartDoesNotPromiseTheEnd) {
  TimeLeft t;
  t.add(0.0, 0.0);
  t.add(1.0, 0.76);
  for (double s = 1.2; s <= 11.0 + 1e-9; s += 0.2) t.add(s, 0.76 + (s - 1.0) * 0.012);
  ASSERT_TRUE(t.estimate());
  const double truth = 19.0 - 11.0;
  EXPECT_GT(*t.estimate(), truth / 2);
  EXPECT_LT(*t.estimate(), truth * 2);
}

TEST(TimeLeft, NothingMovedIsUnknownAndProgressNeverGoesBack) {
  TimeLeft t;
  for (int s = 0; s <= 10; ++s) t.add(s, 0.3);
  EXPECT_FALSE(t.estimate());
  TimeLeft u;
  u.add(0, 0.5);
  u.add(5, 0.2);  // read as 0.5
  u.add(10, 0.75);
  ASSERT_TRUE(u.estimate());
  EXPECT_NEAR(*u.estimate(), 0.25 / (0.25 / 5.0), 1e-9);
}

TEST(TimeLeft, AReportPerBlockIsEstimatedToo) {
  TimeLeft t;
  for (int i = 0; i <= 1000000; ++i) t.add(i * 1e-5, i * 1e-7);  // a report per block, 10 s
  ASSERT_TRUE(t.estimate());
  EXPECT_NEAR(*t.estimate(), 90.0, 0.5);
}
