// The finding of a constraint (verifier/finding.hpp): the verdict rule, the
// margin of a safe constraint, and what make_findings reads off a run. (The
// distance of a range from a bound, whose ends are the excess and the
// margin: tests/test_constraint_meaning.cpp.)
#include "parser/spec.hpp"
#include "verifier/finding.hpp"
#include "verifier/report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

using namespace ivm;

namespace {

Witness at(double t) { return Witness{{Interval(t)}, Interval(1.0), false, false, std::nullopt, Interval()}; }

const Finding& named(const std::vector<Finding>& findings, const std::string& name) {
  for (const Finding& f : findings)
    if (f.name == name) return f;
  throw std::runtime_error("no finding " + name);
}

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

// ---- the margin of a safe constraint ----------------------------------------------

TEST(SafetyMargin, TheNearerSideCounts) {
  const Limit lo{true, false, Interval(0.0)}, hi{true, false, Interval(1.0)}, none{};
  using K = Constraint::Kind;
  EXPECT_EQ(safety_margin(K::Bounds, Interval(0.25, 0.5), lo, hi), 0.25);
  EXPECT_EQ(safety_margin(K::Bounds, Interval(0.5, 0.875), lo, hi), 0.125);
  EXPECT_EQ(safety_margin(K::Bounds, Interval(0.5, 0.875), none, hi), 0.125);
  EXPECT_EQ(safety_margin(K::Bounds, Interval(0.5, 0.875), lo, none), 0.5);
  // Not positive, or nothing to measure: no margin.
  EXPECT_TRUE(std::isnan(safety_margin(K::Bounds, Interval(0.0, 0.5), lo, hi)));
  EXPECT_TRUE(std::isnan(safety_margin(K::Bounds, Interval::empty(), lo, hi)));
  EXPECT_TRUE(std::isnan(safety_margin(K::Bounds, Interval(0.0, 0.5), none, none)));
  // A bound that is not finite over the domain gives no finite margin.
  EXPECT_TRUE(std::isnan(safety_margin(K::Bounds, Interval(0.0, 0.5), none, Limit{true, false, Interval::entire()})));
  // `!= 0`: the distance from zero.
  EXPECT_EQ(safety_margin(K::NotZero, Interval(-3.0, -2.0), none, none), 2.0);
  EXPECT_TRUE(std::isnan(safety_margin(K::NotZero, Interval(-1.0, 1.0), none, none)));
}

// ---- what make_findings reads off a run -------------------------------------------

TEST(MakeFindings, ABrokenBoundItsValueAndItsExcess) {
  const Problem p = compile_spec(
      "uncertain u in [0, 0.125];\nconstraints\n  up: T + u <= 0.8 unit \"m\";\n  down: T - u >= 0.2;\n"
      "  ok: T >= -1;\n",
      "findings.ivm");
  const VerifyReport r = verify(p, {});
  const std::vector<Finding> fs = make_findings(p, r);
  ASSERT_EQ(fs.size(), 3u);

  const Finding& up = named(fs, "up");
  EXPECT_EQ(up.verdict, Verdict::Violated);
  ASSERT_TRUE(up.witness);
  EXPECT_EQ(up.broken, Side::Upper);
  EXPECT_EQ(up.bound, enclose_decimal("0.8").hi());  // the end the excess is measured from
  EXPECT_EQ(up.excess, r.constraints[0].excess);
  EXPECT_GT(up.excess, 0.0);
  EXPECT_EQ(up.unit, "m");
  EXPECT_EQ(up.text, p.constraints[0].text);
  EXPECT_EQ(up.expression, p.constraints[0].expr_text);
  EXPECT_TRUE(up.upper.present);
  EXPECT_FALSE(up.lower.present);
  EXPECT_FALSE(up.violated.empty());
  EXPECT_TRUE(std::isnan(up.margin));  // a margin is a safe constraint's

  const Finding& down = named(fs, "down");
  EXPECT_EQ(down.broken, Side::Lower);
  EXPECT_EQ(down.bound, enclose_decimal("0.2").lo());
  EXPECT_EQ(down.unit, "");

  const Finding& ok = named(fs, "ok");
  EXPECT_EQ(ok.verdict, Verdict::Safe);
  EXPECT_FALSE(ok.witness);
  EXPECT_FALSE(ok.broken);
  EXPECT_TRUE(ok.lower.present);
  EXPECT_FALSE(ok.lower.strict);
  EXPECT_EQ(ok.lower.over_domain, Interval(-1.0));
  EXPECT_EQ(ok.margin, certified_margin(Side::Lower, ok.range, Interval(-1.0)));
  EXPECT_GE(ok.margin, 1.0);  // T >= 0 over the run
}

TEST(MakeFindings, ABoundThatDependsOnTheTimeIsTakenAtTheWitness) {
  // Two-sided: the bounds stay as written (one-sided, `a <= b` with
  // variables on both sides is compiled as a - b <= 0).
  const Problem p = compile_spec("time T in [0, 1];\nconstraints\n  c: -1 <= T <= 0.5*T + 0.25;\n", "moving.ivm");
  const std::vector<Finding> fs = make_findings(p, verify(p, {}));
  ASSERT_EQ(fs.size(), 1u);
  ASSERT_TRUE(fs[0].witness);
  const double t = fs[0].witness->point[p.time_var].mid();
  EXPECT_GT(t, 0.5);
  EXPECT_GE(fs[0].bound, 0.5 * t + 0.25);
  EXPECT_LE(fs[0].bound, std::nextafter(0.5 * t + 0.25, 2.0));
  // The limit over the domain is the bound's enclosure over [0, 1].
  EXPECT_EQ(fs[0].upper.over_domain, Interval(0.25, 0.75));
}

TEST(MakeFindings, NoSideForANotZeroOrAnUndefinedExpression) {
  const Problem p = compile_spec("time T in [0, 1];\nconstraints\n  z: T - 0.5 != 0;\n  l: log(T - 0.5) <= 10;\n",
                                 "sides.ivm");
  const std::vector<Finding> fs = make_findings(p, verify(p, {}));
  ASSERT_EQ(fs.size(), 2u);
  for (const Finding& f : fs) {
    EXPECT_EQ(f.verdict, Verdict::Violated) << f.name;
    EXPECT_FALSE(f.broken) << f.name;
    EXPECT_TRUE(std::isnan(f.bound)) << f.name;
  }
  ASSERT_TRUE(named(fs, "l").witness);
  EXPECT_TRUE(named(fs, "l").witness->undefined);
  EXPECT_EQ(named(fs, "z").kind, Constraint::Kind::NotZero);
}
