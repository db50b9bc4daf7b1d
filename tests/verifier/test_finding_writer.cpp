// The writers of a finding (cli/finding_writer.hpp): verify's entry, the
// phrases gcode's lines are made of, and the JSON, on findings written by
// hand (dyadic values: every number prints exactly) and on a real run.
#include "cli/finding_writer.hpp"
#include "parser/spec.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

using namespace ivm;
using namespace ivm::cli;

namespace {

const char* const kSpec = R"(uncertain
  e3x = 0 +- 1e-4 unit "m";
time T in [0, 1] unit "s";
constraints
  leg: T + e3x <= 0.95 unit "m";
  regular: T - 0.3 != 0 unit "m^3";
end
)";

class Writer : public ::testing::Test {
 protected:
  Writer() : p(compile_spec(kSpec, "writer.ivm")), text(p, spec_clock(p)) {}

  std::size_t var(const char* name) const { return static_cast<std::size_t>(p.find_var(name)); }

  // A point of the domain: T = t, e3x at the upper end of its range.
  Box point(double t) const {
    Box b = p.domain();
    b[p.time_var] = Interval(t);
    b[var("e3x")] = Interval(p.vars[var("e3x")].inner.hi());
    return b;
  }

  // leg over its upper bound 0.875 m by 0.0625 m at T = 1.
  Finding broken_leg() const {
    Finding f;
    f.name = "leg";
    f.unit = "m";
    f.text = "T + e3x <= 0.95";
    f.expression = "T + e3x";
    f.upper = Limit{true, false, Interval(0.875)};
    f.verdict = Verdict::Violated;
    f.range = Interval(0.0, 1.0);
    f.witness = Witness{point(1.0), Interval(1.0), false, false, std::nullopt, Interval()};
    f.broken = Side::Upper;
    f.bound = 0.875;
    f.excess = 0.0625;
    f.violated = {{0.875, 1.0}};
    f.proven_violated = {{0.9375, 1.0}};
    f.vars = {static_cast<std::uint32_t>(var("e3x"))};
    f.boxes = 40;
    f.max_boxes = 3000;
    return f;
  }

  Finding safe_leg() const {
    Finding f = broken_leg();
    f.verdict = Verdict::Safe;
    f.witness.reset();
    f.broken.reset();
    f.bound = std::nan("");
    f.excess = 0;
    f.violated.clear();
    f.proven_violated.clear();
    f.range = Interval(0.25, 0.5);
    f.lower = Limit{true, true, Interval(0.0)};
    f.margin = 0.25;
    return f;
  }

  // The texts of a clock that names what it is asked, to see which ranges
  // each phrase tells.
  static Clock naming_clock() {
    auto name = [](const std::vector<TimeRange>& r) {
      if (r.empty()) return std::string("<none>");
      return "<" + std::to_string(r.size()) + " from " + std::to_string(r[0].lo) + ">";
    };
    return Clock{[](double t) { return "<t " + std::to_string(t) + ">"; }, name,
                 [](const std::vector<TimeRange>& r) { return nlohmann::json(r.size()); }};
  }

  const std::string pad = std::string(14 + 13, ' ');
  Problem p;
  FindingText text;
};

std::set<std::string> keys(const nlohmann::json& j) {
  std::set<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.insert(it.key());
  return k;
}

}  // namespace

// ---- verify's entry -----------------------------------------------------------------

TEST_F(Writer, AViolationIsToldWithItsBoundWhereAndTheWitness) {
  EXPECT_EQ(text.entry(broken_leg(), 14),
            "  leg            VIOLATED  over its upper bound 0.875 m by at least 0.0625 m at T = 1 s\n" + pad +
                "violated somewhere in T in [0.875, 1] s\n" + pad +
                "violated at every instant of T in [0.9375, 1] s\n" + pad + "witness: e3x = 0.0001 m (upper end)\n");
}

TEST_F(Writer, WhatIsLeftUndecidedOfAViolationAndItsBudget) {
  Finding f = broken_leg();
  f.proven_violated.clear();
  f.unknown = {{0.25, 0.5}};
  f.mapping_stopped = true;
  EXPECT_EQ(text.entry(f, 14),
            "  leg            VIOLATED  over its upper bound 0.875 m by at least 0.0625 m at T = 1 s\n" + pad +
                "violated somewhere in T in [0.875, 1] s\n" + pad + "witness: e3x = 0.0001 m (upper end)\n" + pad +
                "undecided for T in [0.25, 0.5] s (mapping of the violated ranges stopped at its budget)\n");
  f.unknown.clear();
  f.mapping_stopped = false;
  f.budget_exhausted = true;
  EXPECT_NE(text.entry(f, 14).find("\n" + pad + "undecided (box budget of 3000 exhausted: raise --max-boxes)\n"),
            std::string::npos)
      << text.entry(f, 14);
}

TEST_F(Writer, ASafeConstraintSaysItsLimitsAndItsMargin) {
  EXPECT_EQ(text.entry(safe_leg(), 14),
            "  leg            safe      range [0.25, 0.5] m; limits 0 < .. <= 0.875 m; margin 0.25 m\n");
  Finding f = safe_leg();
  f.lower = Limit{};
  f.margin = std::nan("");  // not certainly positive: not told
  EXPECT_EQ(text.entry(f, 14), "  leg            safe      range [0.25, 0.5] m; limit <= 0.875 m\n");
  f.upper = Limit{};
  f.lower = Limit{true, false, Interval(0.0, 0.5)};  // a limit that moves: its enclosure
  EXPECT_EQ(text.entry(f, 14), "  leg            safe      range [0.25, 0.5] m; limit >= [0, 0.5] m\n");
  f.kind = Constraint::Kind::NotZero;
  EXPECT_EQ(text.entry(f, 14), "  leg            safe      range [0.25, 0.5] m; limit != 0\n");  // zero has no unit
}

TEST_F(Writer, AnUndecidedConstraintSaysWhereAndItsBudget) {
  Finding f = safe_leg();
  f.verdict = Verdict::Unknown;
  f.unknown = {{0.25, 0.5}, {0.75, 1.0}};
  f.budget_exhausted = true;
  EXPECT_EQ(text.entry(f, 20),
            "  leg                  unknown   undecided for T in [0.25, 0.5], [0.75, 1] s; range [0.25, 0.5] m"
            " (box budget of 3000 exhausted: raise --max-boxes)\n");
}

TEST_F(Writer, NotZeroAndUndefinedWitnesses) {
  Finding f = broken_leg();
  f.name = "regular";
  f.kind = Constraint::Kind::NotZero;
  f.unit = "m^3";
  f.broken.reset();
  f.witness->value = Interval(-0.25);
  f.witness->other = point(0.75);
  f.witness->other_value = Interval(0.5);
  f.witness->point[p.time_var] = Interval(0.25);
  const std::string crossing = text.entry(f, 14);
  EXPECT_EQ(crossing.substr(0, crossing.find('\n')),
            "  regular        VIOLATED  crosses zero: [-0.25, -0.25] m^3 at T = 0.25 s, [0.5, 0.5] m^3 at T = 0.75 s");
  f.witness->other.reset();
  const std::string zero = text.entry(f, 14);
  EXPECT_EQ(zero.substr(0, zero.find('\n')), "  regular        VIOLATED  is zero at T = 0.25 s");
  f.witness->undefined = true;
  const std::string undefined = text.entry(f, 14);
  EXPECT_EQ(undefined.substr(0, undefined.find('\n')), "  regular        VIOLATED  expression undefined at T = 0.25 s");
  f.witness->undefined = false;
  f.kind = Constraint::Kind::Bounds;
  f.broken = Side::Lower;
  f.bound = 0.5;
  f.witness->maybe_undefined = true;
  const std::string maybe = text.entry(f, 14);
  EXPECT_EQ(maybe.substr(0, maybe.find('\n')),
            "  regular        VIOLATED  under its lower bound 0.5 m^3 by at least 0.0625 m^3 at T = 0.25 s"
            " (or undefined there)");
}

// ---- the phrases (gcode's lines are made of them) -------------------------------------

TEST_F(Writer, ThePhrasesTellTimesByTheirClock) {
  const FindingText t(p, naming_clock());
  Finding f = broken_leg();
  EXPECT_EQ(t.bound_broken(f, "its"), " over its upper bound 0.875 m");
  EXPECT_EQ(t.bound_broken(f, "their"), " over their upper bound 0.875 m");
  EXPECT_EQ(t.excess(f), " by at least 0.0625 m");
  EXPECT_EQ(t.at_witness(f), " at <t 1.000000>");
  EXPECT_EQ(t.somewhere(f), "violated somewhere in <1 from 0.875000>");
  EXPECT_EQ(t.everywhere(f), "violated at every instant of <1 from 0.937500>");
  EXPECT_EQ(t.undecided(f), "undecided");
  f.unknown = {{0.25, 0.5}, {0.75, 1.0}};
  EXPECT_EQ(t.undecided(f), "undecided for <2 from 0.250000>");
  f.broken = Side::Lower;
  f.bound = -0.5;
  f.unit = "";
  EXPECT_EQ(t.bound_broken(f, "its"), " under its lower bound -0.5");
  f.broken.reset();
  EXPECT_EQ(t.bound_broken(f, "its"), "");  // no bound broken: nothing to say
  f.witness.reset();
  EXPECT_EQ(t.at_witness(f), "");
}

TEST_F(Writer, TheBudgetNoteOfOneConstraintOrOfAGroup) {
  Finding f = broken_leg();
  EXPECT_EQ(text.budget_note(f), "");
  f.mapping_stopped = true;
  EXPECT_EQ(text.budget_note(f), " (mapping of the violated ranges stopped at its budget)");
  f.budget_exhausted = true;  // the exhausted budget is what counts
  EXPECT_EQ(text.budget_note(f), " (box budget of 3000 exhausted: raise --max-boxes)");
  EXPECT_EQ(text.budget_note(f, FindingText::Budget::Shared), " (box budget exhausted: raise --max-boxes)");
}

TEST_F(Writer, TheSpecClockTellsTheTimeVariableAndItsUnit) {
  const Clock c = spec_clock(p);
  EXPECT_EQ(c.instant(0.5), "T = 0.5 s");
  EXPECT_EQ(c.ranges({{0.0, 0.5}}), "T in [0, 0.5] s");
  // At most four ranges shown.
  EXPECT_EQ(c.ranges({{0.0, 0.125}, {0.25, 0.375}, {0.5, 0.625}, {0.75, 0.875}, {0.9375, 1.0}}),
            "T in [0, 0.125], [0.25, 0.375], [0.5, 0.625], [0.75, 0.875] and 1 more s");
  // Each end rounded outward at 8 digits: 1/3 is no decimal.
  EXPECT_EQ(c.ranges({{1.0 / 3, 2.0 / 3}}), "T in [0.33333333, 0.66666667] s");
  EXPECT_EQ(c.ranges_json({{0.0, 0.5}}), nlohmann::json::parse("[[0, 0.5]]"));
}

// ---- the JSON ---------------------------------------------------------------------------

TEST_F(Writer, TheJsonOfAViolationBriefAndWithTheRun) {
  const Finding f = broken_leg();
  const nlohmann::json brief = finding_json(p, f, spec_clock(p), JsonDetail::Brief);
  EXPECT_EQ(keys(brief), (std::set<std::string>{"name", "verdict", "range", "unit", "bound", "excess", "violated",
                                                 "proven_violated"}));
  EXPECT_EQ(brief["verdict"], "violated");
  EXPECT_EQ(brief["bound"], "upper");
  EXPECT_EQ(brief["excess"], 0.0625);
  EXPECT_EQ(brief["unit"], "m");
  EXPECT_EQ(brief["range"], nlohmann::json::parse("[0, 1]"));
  EXPECT_EQ(brief["proven_violated"], nlohmann::json::parse("[[0.9375, 1]]"));

  const nlohmann::json run = finding_json(p, f, spec_clock(p), JsonDetail::Run);
  EXPECT_EQ(keys(run), (std::set<std::string>{"name", "verdict", "range", "unit", "bound", "excess", "violated",
                                               "proven_violated", "boxes", "text", "expression", "max_boxes",
                                               "witness", "witness_value"}));
  EXPECT_EQ(run["witness"]["T"], 1.0);
  EXPECT_EQ(run["witness"]["e3x"], p.vars[var("e3x")].inner.hi());
  EXPECT_EQ(run["text"], "T + e3x <= 0.95");
  EXPECT_EQ(run["boxes"], 40);
  EXPECT_EQ(run["max_boxes"], 3000);
}

TEST_F(Writer, TheJsonTellsRangesByTheClock) {
  Finding f = broken_leg();
  f.unknown = {{0.25, 0.5}, {0.75, 1.0}};
  const nlohmann::json j = finding_json(p, f, naming_clock(), JsonDetail::Brief);
  EXPECT_EQ(j["violated"], 1);
  EXPECT_EQ(j["proven_violated"], 1);
  EXPECT_EQ(j["unknown"], 2);
}

TEST_F(Writer, TheJsonOfSafeUndecidedAndOddWitnesses) {
  const nlohmann::json safe = finding_json(p, safe_leg(), spec_clock(p), JsonDetail::Run);
  EXPECT_EQ(safe["margin"], 0.25);
  EXPECT_FALSE(safe.contains("witness"));
  EXPECT_FALSE(safe.contains("bound"));
  EXPECT_FALSE(finding_json(p, safe_leg(), spec_clock(p), JsonDetail::Brief).contains("margin"));
  Finding none = safe_leg();
  none.margin = std::nan("");
  EXPECT_FALSE(finding_json(p, none, spec_clock(p), JsonDetail::Run).contains("margin"));

  Finding u = safe_leg();
  u.verdict = Verdict::Unknown;
  u.unknown = {{0.25, 0.5}};
  u.budget_exhausted = true;
  const nlohmann::json unknown = finding_json(p, u, spec_clock(p), JsonDetail::Run);
  EXPECT_EQ(unknown["verdict"], "unknown");
  EXPECT_EQ(unknown["unknown"], nlohmann::json::parse("[[0.25, 0.5]]"));
  EXPECT_EQ(unknown["budget_exhausted"], true);
  EXPECT_FALSE(unknown.contains("margin"));  // a margin is a safe constraint's
  EXPECT_FALSE(finding_json(p, u, spec_clock(p), JsonDetail::Brief).contains("budget_exhausted"));

  Finding w = broken_leg();
  w.broken.reset();  // `!= 0`, or undefined: no bound, no excess
  w.witness->undefined = true;
  w.witness->other = point(0.5);
  w.witness->other_value = Interval(-1.0);
  w.unit = "";
  const nlohmann::json odd = finding_json(p, w, spec_clock(p), JsonDetail::Run);
  EXPECT_FALSE(odd.contains("bound"));
  EXPECT_FALSE(odd.contains("excess"));
  EXPECT_EQ(odd["undefined"], true);
  EXPECT_EQ(odd["witness_other"]["T"], 0.5);
  EXPECT_EQ(odd["witness_other_value"], nlohmann::json::parse("[-1, -1]"));
  EXPECT_TRUE(odd["unit"].is_null());
}

// ---- on a real run ------------------------------------------------------------------------

TEST_F(Writer, EveryConstraintOfARunHasItsEntryAndItsJson) {
  const VerifyReport r = verify(p, {});
  const std::vector<Finding> fs = make_findings(p, r);
  ASSERT_EQ(fs.size(), 2u);
  const std::string leg = text.entry(fs[0], 14);
  EXPECT_EQ(leg.rfind("  leg            VIOLATED  over its upper bound 0.95 m by at least ", 0), 0u) << leg;
  const nlohmann::json j = finding_json(p, fs[0], spec_clock(p), JsonDetail::Run);
  EXPECT_EQ(j["excess"], r.constraints[0].excess);
  EXPECT_EQ(j["bound"], "upper");
  EXPECT_EQ(j["witness"]["T"], r.constraints[0].witness->point[p.time_var].mid());
}
