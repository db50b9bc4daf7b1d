// The constraint model and its plan (verifier/model.hpp): what is collected
// once per run, and the box budgets that --max-boxes and the policy give.
#include "verifier/fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

using namespace ivm;
using namespace ivm::fixture;

// ---- make_model ---------------------------------------------------------------------

TEST(Model, MakeModelCollectsVariablesAndDet) {
  const std::string text =
      "uncertain u in [0, 1]; v in [0, 1]; w in [0, 1];\n"
      "constraints\n  a: u <= T + 1 <= v + 2;\n  b: det([[1 + u, T], [T, 2]]) != 0;\n"
      "  c: abs(det([[1 + u, T], [T, 2]])) >= 0.1;\n  d: -det([[1 + u, T], [T, 2]]) <= 0.1;\n"
      "  e: det([[1 + u, T], [T, 2]]) + 1 <= 5;\n";
  Spec a(text, "a");
  std::vector<std::uint32_t> expect{static_cast<std::uint32_t>(a.var("T")), static_cast<std::uint32_t>(a.var("u")),
                                    static_cast<std::uint32_t>(a.var("v"))};
  std::sort(expect.begin(), expect.end());
  EXPECT_EQ(a.m().vars, expect);  // the bounds' variables too, not w
  EXPECT_EQ(a.m().det, kNoNode);
  Spec b(text, "b"), c(text, "c"), d(text, "d"), e(text, "e");
  EXPECT_EQ(b.m().det, b.c().expr);
  EXPECT_EQ(b.m().det_wrap, Op::Const);
  ASSERT_NE(c.m().det, kNoNode);
  EXPECT_EQ(c.m().det_wrap, Op::Abs);
  ASSERT_NE(d.m().det, kNoNode);
  EXPECT_EQ(d.m().det_wrap, Op::Neg);
  EXPECT_EQ(e.m().det, kNoNode);
}


// ---- make_plan --------------------------------------------------------------------------

TEST(Model, ExplicitMaxBoxesIsTheBudgetAsGiven) {
  Spec s("uncertain u in [0, 1];\nconstraints\n  a: u*T <= 2;\n", "a");
  const steps::SearchPolicy policy;
  for (std::size_t n : {1u, 7u, 16u, 1000u, 123457u}) {
    const steps::ConstraintPlan plan = steps::make_plan(s.p(), s.c(), n, policy);
    EXPECT_EQ(plan.max_boxes, n);
    // The slices share it exactly: none is added, none lost.
    std::size_t sum = 0;
    for (std::size_t k = 0; k < 16; ++k) sum += plan.slice_budget(k, 16);
    EXPECT_EQ(sum, n);
  }
}

TEST(Model, DefaultBudgetShrinksWithTheCostOfABoxDownToItsFloor) {
  const steps::SearchPolicy policy;
  Spec small("uncertain u in [0, 1];\nconstraints\n  a: u*T <= 2;\n", "a");
  const steps::ConstraintPlan cheap = steps::make_plan(small.p(), small.c(), 0, policy);
  EXPECT_EQ(cheap.max_boxes, static_cast<std::size_t>(policy.default_max_boxes));
  // A costly constraint: many nodes over many variables.
  std::string text = "uncertain\n";
  std::string sum = "0";
  for (int i = 0; i < 40; ++i) {
    text += "  u" + std::to_string(i) + " in [0, 1];\n";
    sum += " + sin(u" + std::to_string(i) + " * T) * cos(T + u" + std::to_string(i) + ")";
  }
  text += "constraints\n  big: " + sum + " <= 100;\n";
  Spec big(text, "big");
  const steps::ConstraintPlan dear = steps::make_plan(big.p(), big.c(), 0, policy);
  EXPECT_LT(dear.max_boxes, cheap.max_boxes);
  EXPECT_GE(dear.max_boxes, policy.min_boxes_per_slice * policy.time_slices);
  EXPECT_GE(dear.mapping_budget, policy.min_mapping_boxes);
  // The policy's constants are the ones used.
  steps::SearchPolicy other = policy;
  other.default_max_boxes = 5e6;
  EXPECT_EQ(steps::make_plan(small.p(), small.c(), 0, other).max_boxes, 5000000u);
  other.min_boxes_per_slice = 100000;
  EXPECT_EQ(steps::make_plan(big.p(), big.c(), 0, other).max_boxes, 100000u * other.time_slices);
}
