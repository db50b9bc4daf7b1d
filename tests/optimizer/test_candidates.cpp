// The candidates (optimizer/candidates.hpp) on steps made by hand: inside
// the admissible sets of both steps a row joins, the lattice and the value
// best for the objective at the row's instant, pinned rows alone (or
// refused), rows without any candidate, values carried on within the rate.
#include "optimizer/candidates.hpp"
#include "optimizer/fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

using namespace ivm;
using namespace ivm::opt_fixture;

namespace {

// The band's admissible sets on [0, 0.5] and [0.5, 1], exactly.
std::vector<opt::StepResult> band_steps() {
  return {step(0, 0.5, {box1(-0.1, 0.6)}), step(0.5, 1, {box1(0.4, 1.1)})};
}

bool has_near(const std::vector<opt::FreeValues>& c, double x, double within) {
  return std::any_of(c.begin(), c.end(), [&](const opt::FreeValues& v) { return std::fabs(v[0] - x) <= within; });
}

}  // namespace

TEST(Candidates, EachRowInTheSetsOfBothStepsItJoins) {
  const Question q(band("abs(p - T)"));
  const opt::CandidatesPhase c = opt::candidate_rows(q.run(), band_steps(), {});
  ASSERT_TRUE(c.end.goes_on()) << c.end.reason;
  ASSERT_EQ(c.rows.size(), 3u);
  const double lo[] = {-0.1, 0.4, 0.4}, hi[] = {0.6, 0.6, 1.1};
  for (std::size_t r = 0; r < 3; ++r) {
    ASSERT_FALSE(c.rows[r].empty()) << r;
    EXPECT_LE(c.rows[r].size(), 64u);
    for (const opt::FreeValues& x : c.rows[r]) {
      EXPECT_GE(x[0], lo[r]) << r;
      EXPECT_LE(x[0], hi[r]) << r;
    }
  }
  // The first 8 of row 0: the lattice of [-0.1, 0.6].
  ASSERT_GE(c.rows[0].size(), 8u);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(c.rows[0][i][0], -0.1 + 0.7 * (i + 0.5) / 8, 1e-15) << i;
  // The best value at each row's instant, p = T, to a 64-point grid of its box.
  EXPECT_TRUE(has_near(c.rows[0], 0.0, 0.7 / 64));
  EXPECT_TRUE(has_near(c.rows[1], 0.5, 0.2 / 64));
  EXPECT_TRUE(has_near(c.rows[2], 1.0, 0.7 / 64));
}

TEST(Candidates, APinnedRowHasItsValueOnlyIfAdmissible) {
  const Question q(band("abs(p - T)"));
  opt::CandidateOptions o;
  o.first = opt::FreeValues{0.3};
  opt::CandidatesPhase c = opt::candidate_rows(q.run(), band_steps(), o);
  ASSERT_TRUE(c.end.goes_on()) << c.end.reason;
  EXPECT_EQ(c.rows[0], std::vector<opt::FreeValues>{{0.3}});
  EXPECT_GT(c.rows[1].size(), 1u);

  o.first = opt::FreeValues{0.7};  // outside [-0.1, 0.6]
  c = opt::candidate_rows(q.run(), band_steps(), o);
  EXPECT_EQ(c.end.kind, opt::PhaseEnd::Kind::Undecided);
  EXPECT_EQ(c.end.where, Interval(0, 0.5));
  EXPECT_EQ(c.end.reason, "the law's start value is not admissible on the first step");

  o.first.reset();
  o.last = opt::FreeValues{0.3};  // outside [0.4, 1.1]
  c = opt::candidate_rows(q.run(), band_steps(), o);
  EXPECT_EQ(c.end.kind, opt::PhaseEnd::Kind::Undecided);
  EXPECT_EQ(c.end.where, Interval(0.5, 1));
  EXPECT_EQ(c.end.reason, "the law's end value is not admissible on the last step");

  o.last = opt::FreeValues{1.0};
  c = opt::candidate_rows(q.run(), band_steps(), o);
  ASSERT_TRUE(c.end.goes_on());
  EXPECT_EQ(c.rows[2], std::vector<opt::FreeValues>{{1.0}});  // nothing carried onto it
}

TEST(Candidates, StepsWhoseSetsDoNotOverlapLeaveNoContinuousLaw) {
  const Question q(band());
  const opt::CandidatesPhase c =
      opt::candidate_rows(q.run(), {step(0, 0.5, {box1(0, 0.3)}), step(0.5, 1, {box1(0.5, 1)})}, {});
  EXPECT_EQ(c.end.kind, opt::PhaseEnd::Kind::Undecided);
  EXPECT_EQ(c.end.where, Interval(0.5));
  EXPECT_NE(c.end.reason.find("do not overlap"), std::string::npos) << c.end.reason;
}

// From a pinned 0.3, with --max-rate 0.1 over steps of 0.5: the value
// itself and 0.3 +- 0.1 * 0.5 * 0.999 are carried onto the next row, and
// come first there (a law from the pinned start reaches them).
TEST(Candidates, ValuesAreCarriedOnWithinTheRate) {
  const Question q(band());
  opt::CandidateOptions o;
  o.first = opt::FreeValues{0.3};
  o.max_rate = 0.1;
  const std::vector<opt::StepResult> steps{step(0, 0.5, {box1(0, 1)}), step(0.5, 1, {box1(0, 1)})};
  const opt::CandidatesPhase c = opt::candidate_rows(q.run(), steps, o);
  ASSERT_TRUE(c.end.goes_on()) << c.end.reason;
  const double move = 0.1 * 0.5 * 0.999;
  for (std::size_t r = 1; r < 3; ++r) {
    const std::vector<opt::FreeValues>& row = c.rows[r];
    EXPECT_TRUE(std::find(row.begin(), row.end(), opt::FreeValues{0.3}) != row.end()) << r;
    EXPECT_TRUE(has_near(row, 0.3 - move, 1e-15)) << r;
    EXPECT_TRUE(has_near(row, 0.3 + move, 1e-15)) << r;
  }
  // Without an objective, row 1's own candidates are the lattice: 8 values.
  ASSERT_GE(c.rows[1].size(), 11u);
  EXPECT_EQ(c.rows[1][8], opt::FreeValues{0.3});
  // Row 2: from 0.3 - move, 0.3 - 2 move is reachable too.
  EXPECT_TRUE(has_near(c.rows[2], 0.3 - 2 * move, 1e-15));
}

TEST(Candidates, PinnedRowsAreReadFromTheirDecimals) {
  EXPECT_FALSE(opt::pinned_row({}, 1, "start"));
  EXPECT_EQ(*opt::pinned_row({"0.25", "-1"}, 2, "start"), (opt::FreeValues{0.25, -1}));
  EXPECT_THROW(opt::pinned_row({"0.25"}, 2, "start"), std::invalid_argument);
  EXPECT_THROW(opt::pinned_row({"abc"}, 1, "end"), std::invalid_argument);
}
