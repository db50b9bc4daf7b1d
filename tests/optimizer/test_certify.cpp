// Certifying the law (optimizer/certify.hpp): the table's texts, segments
// verified (a safe one, a violating one) and their maxima against the law's
// true peak, the replanning that bans unproven edges until the one safe law
// is left, and no law left to plan.
#include "optimizer/certify.hpp"
#include "optimizer/fixture.hpp"
#include "optimizer/steps.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace ivm;
using namespace ivm::opt_fixture;

namespace {

Decimal dec(const char* text) { return *decimal_number(text); }

// A law of p through (0, v0), (0.5, v1), (1, v2).
BoundLaw law3(const Question& q, const std::vector<opt::FreeValues>& rows) {
  return opt::spelled_law(q.p(), q.free_vars(), {dec("0"), dec("0.5"), dec("1")}, rows, {}, {});
}

std::vector<std::string> texts(const Law& law, std::size_t column) {
  std::vector<std::string> out;
  for (const auto& row : law.values) out.push_back(row[column].text);
  return out;
}

}  // namespace

TEST(Certify, TheTableTimesAndValuesAsDecimals) {
  const Question q(band());
  std::vector<opt::StepResult> steps;
  for (const Interval& s : opt::uniform_steps(Interval(0, 1), 0.1)) steps.push_back(step(s.lo(), s.hi(), {}));
  std::vector<std::string> times;
  for (const Decimal& d : opt::time_rows(q.p(), steps)) times.push_back(d.text);
  EXPECT_EQ(times, (std::vector<std::string>{"0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1"}));

  EXPECT_EQ(opt::value_text(0.1, Interval(-2, 2)), "0.1");
  EXPECT_EQ(opt::value_text(1.0 / 3, Interval(-2, 2)), "0.333333333333");
  // 12 digits of -pi (the double) read back below it: outside a domain
  // that starts there; then the shortest text of the double itself.
  EXPECT_EQ(opt::value_text(-std::numbers::pi, Interval(-std::numbers::pi, std::numbers::pi)), "-3.141592653589793");

  const BoundLaw law = opt::spelled_law(q.p(), q.free_vars(), {dec("0"), dec("0.5"), dec("1")},
                                        {{0.1}, {1.0 / 3}, {0.7}}, {"0.25"}, {"0.75"});
  EXPECT_EQ(law.vars, q.free_vars());
  EXPECT_EQ(law.law.names, std::vector<std::string>{"p"});
  EXPECT_EQ(texts(law.law, 0), (std::vector<std::string>{"0.25", "0.333333333333", "0.75"}));
  EXPECT_THROW(opt::spelled_law(q.p(), q.free_vars(), {dec("0"), dec("0"), dec("1")}, {{0}, {0}, {0}}, {}, {}),
               std::logic_error);
}

// The law 0 -> 0.5 -> -0.5 leaves the band at T = 1 (p - T = -1.5); on the
// segment 0 -> 0.5, |p| peaks at 0.5 (at T = 0.5).
TEST(Certify, SegmentsAreVerifiedAndBoundedOneByOne) {
  const Question q(band("abs(p)"));
  const BoundLaw law = law3(q, {{0}, {0.5}, {-0.5}});
  opt::LawMaxima maxima(q.p(), law);
  const opt::SegmentChecks c = opt::check_segments(q.run(2), law, 0.5, maxima);
  ASSERT_EQ(c.proven.size(), 2u);
  EXPECT_TRUE(c.proven[0]);
  EXPECT_FALSE(c.proven[1]);
  EXPECT_GE(c.upper[0], 0.5);
  EXPECT_LE(c.upper[0], 0.5 + opt::kCoarseShare * 0.5);
  EXPECT_EQ(c.upper[1], Interval::inf());
  EXPECT_GT(c.boxes, 0u);
  // What the maximum learnt: the law reaches its lower bound there, at T = 0.5.
  EXPECT_LE(maxima.peak_lower()[0], 0.5);
  EXPECT_GE(maxima.peak_lower()[0], 0.5 - opt::kCoarseShare * 0.5);
  ASSERT_EQ(maxima.peak_at()[0].size(), q.p().vars.size());
  EXPECT_NEAR(maxima.peak_at()[0][q.p().time_var].mid(), 0.5, 0.05);
}

// abs(p) under the band: every law has p(1) >= 0.4, the best peaks at 0.4.
// The certified law's peak lies at or above its true peak (linear segments:
// the largest |row|), by at most alpha.
TEST(Certify, TheLawIsCertifiedWithItsPeakToAlpha) {
  const Question q(band("abs(p)"));
  const opt::StepsPhase s = opt::admissible_steps(q.run(), Interval(0, 1), 0.5, 0.5 / 64, {});
  ASSERT_TRUE(s.end.goes_on());
  std::vector<std::vector<opt::FreeValues>> cand(3);
  for (std::size_t r = 0; r < 3; ++r)
    for (double x = -2; x <= 2; x += 1.0 / 16) cand[r].push_back({x});
  const opt::CertifiedLaw c = opt::certify_law(q.run(2), s.steps, cand, {});
  ASSERT_TRUE(c.end.goes_on()) << c.end.reason;
  ASSERT_EQ(c.law.law.rows(), 3u);
  double peak = 0;
  for (std::size_t r = 0; r < 3; ++r) {
    const double t = c.law.law.times[r].nearest, v = c.law.law.values[r][0].nearest;
    EXPECT_LE(std::fabs(v - t), 0.6) << r;  // in the band (linear: the segments too)
    peak = std::max(peak, std::fabs(v));
  }
  EXPECT_GE(peak, 0.4);
  EXPECT_LE(peak, 0.45);  // the admissible sets' resolution, 4 / 256, and the grid
  const double upper = *std::max_element(c.upper.begin(), c.upper.end());
  EXPECT_GT(c.alpha, 0);
  EXPECT_NEAR(c.alpha, 1e-3 * peak, 1e-3 * peak * 0.05);
  EXPECT_GE(upper, peak);
  EXPECT_LE(upper, peak + c.alpha);
  for (std::size_t k = 0; k < 2; ++k) EXPECT_LE(c.peak_lower[k], c.upper[k]) << k;
  EXPECT_EQ(c.replans, 0u);
}

// Admissible boxes that lie (all of [-2, 2]) and no objective: every path
// costs the same, and the only one whose segments stay in the band is
// 0 -> 0.5 -> 1; the others are verified, banned and replanned away.
TEST(Certify, UnprovenSegmentsAreBannedAndThePathPlannedAgain) {
  const Question q(band());
  const std::vector<opt::StepResult> steps{step(0, 0.5, {box1(-2, 2)}), step(0.5, 1, {box1(-2, 2)})};
  const std::vector<std::vector<opt::FreeValues>> cand{{{-1}, {0}}, {{-1}, {0.5}}, {{-1}, {1}}};
  const opt::CertifiedLaw c = opt::certify_law(q.run(), steps, cand, {});
  ASSERT_TRUE(c.end.goes_on()) << c.end.reason;
  EXPECT_EQ(texts(c.law.law, 0), (std::vector<std::string>{"0", "0.5", "1"}));
  EXPECT_GE(c.replans, 1u);
  // Rows too far apart for the rate: no law, undecided over the time range.
  opt::CertifyOptions slow;
  slow.max_rate = 0.1;
  const opt::CertifiedLaw none = opt::certify_law(q.run(), steps, {{{0}}, {{1}}, {{2}}}, slow);
  EXPECT_EQ(none.end.kind, opt::PhaseEnd::Kind::Undecided);
  EXPECT_EQ(none.end.where, Interval(0, 1));
  EXPECT_EQ(none.end.reason, "no law within the admissible values and the largest rate");
}

TEST(Certify, RefiningAPeakBoundsOnlyThePiecesThatMayHoldIt) {
  const Question q(band("abs(p)"));
  std::vector<std::size_t> asked;
  const opt::PieceMaximum piece = [&](std::size_t k, double tolerance, std::size_t) {
    asked.push_back(k);
    EXPECT_DOUBLE_EQ(tolerance, 0.5);
    opt::Maximum m;
    m.upper = 3.5;
    m.lower = 3;
    m.boxes = 7;
    return m;
  };
  // Reached 3 (alpha 1): the pieces whose bound exceeds 3.5 are refined.
  const opt::RefinedPeak r = opt::refine_peak(q.run(1), 1.0, {3, 1, 2}, {4, 3.2, 5}, piece, false);
  EXPECT_EQ(asked, (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(r.uppers, (std::vector<double>{3.5, 3.2, 3.5}));
  EXPECT_EQ(r.boxes, 14u);
  EXPECT_EQ(r.alpha, 1.0);
  // alpha by default: 1e-3 of the peak reached.
  EXPECT_DOUBLE_EQ(opt::refine_peak(q.run(1), 0, {3, 1, 2}, {3, 3, 3}, piece, false).alpha, 3e-3);
}
