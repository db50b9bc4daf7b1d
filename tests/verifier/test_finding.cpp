// The verdict rule (verifier/finding.hpp), for a constraint and for a run.
#include "parser/spec.hpp"
#include "verifier/finding.hpp"
#include "verifier/report.hpp"

#include <gtest/gtest.h>

#include <vector>

using namespace ivm;

namespace {

Witness at(double t) { return Witness{{Interval(t)}, Interval(1.0), false, false, std::nullopt, Interval()}; }

}  // namespace

// ---- the verdict rule -----------------------------------------------------------

TEST(VerdictRule, AViolationSettlesItWhateverIsUndecided) {
  EXPECT_EQ(verdict_of(false, false), Verdict::Safe);
  EXPECT_EQ(verdict_of(false, true), Verdict::Unknown);
  EXPECT_EQ(verdict_of(true, false), Verdict::Violated);
  EXPECT_EQ(verdict_of(true, true), Verdict::Violated);
}

TEST(VerdictRule, OfAConstraintFromItsWitnessAndItsUndecidedRanges) {
  ConstraintReport r;
  EXPECT_EQ(constraint_verdict(r), Verdict::Safe);
  r.unknown = {{0.5, 0.625}};
  EXPECT_EQ(constraint_verdict(r), Verdict::Unknown);
  r.witness = at(0.5);
  EXPECT_EQ(constraint_verdict(r), Verdict::Violated);
  r.unknown.clear();
  EXPECT_EQ(constraint_verdict(r), Verdict::Violated);
  // The verdict field itself is not read: the parts decide.
  r.witness.reset();
  r.verdict = Verdict::Violated;
  EXPECT_EQ(constraint_verdict(r), Verdict::Safe);
}

TEST(VerdictRule, OfARunFromItsConstraints) {
  std::vector<ConstraintReport> cs(3);
  EXPECT_EQ(run_verdict(cs), Verdict::Safe);
  EXPECT_EQ(run_verdict({}), Verdict::Safe);  // no constraint: nothing can fail
  cs[1].verdict = Verdict::Unknown;
  EXPECT_EQ(run_verdict(cs), Verdict::Unknown);
  cs[2].verdict = Verdict::Violated;
  EXPECT_EQ(run_verdict(cs), Verdict::Violated);
  cs[1].verdict = Verdict::Safe;
  EXPECT_EQ(run_verdict(cs), Verdict::Violated);
}

// The verifier, the aggregation of a constraint's searches and the merge of
// a law's segments all decide by the rule.
TEST(VerdictRule, TheVerifierAndTheMergeFollowIt) {
  const Problem p = compile_spec(
      "time T in [0, 1];\nconstraints\n  ok: T >= -1;\n  bad: T <= 0.75;\n  touch: (T - 0.3)*(0.3 - T) <= 0;\n",
      "rule.ivm");
  const VerifyReport r = verify(p, {});
  ASSERT_EQ(r.constraints.size(), 3u);
  EXPECT_EQ(r.constraints[0].verdict, Verdict::Safe);
  EXPECT_EQ(r.constraints[1].verdict, Verdict::Violated);
  EXPECT_EQ(r.constraints[2].verdict, Verdict::Unknown);  // 0.3 is no double: the zero cannot be certified
  for (const ConstraintReport& c : r.constraints) EXPECT_EQ(c.verdict, constraint_verdict(c)) << c.name;
  EXPECT_EQ(r.verdict, Verdict::Violated);
  const VerifyReport merged = merge_reports({r, r}, p.time_var);
  for (const ConstraintReport& c : merged.constraints) EXPECT_EQ(c.verdict, constraint_verdict(c)) << c.name;
  EXPECT_EQ(merged.verdict, run_verdict(merged.constraints));
}
