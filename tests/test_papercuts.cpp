// Small fixes of the spec language and of --fix, checked on the compiled
// Problem: parenthesised integer exponents, `unit` as a name, the predefined
// constant deg, constant expressions as --fix values, and the include chain of
// an error in an included file.
#include "core/problem.hpp"
#include "parser/spec.hpp"
#include "support/spec_errors.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <stdexcept>
#include <string>

using namespace ivm;

namespace {

using test::brief;
using test::spec_error;

const Constraint& constraint(const Problem& p, const std::string& name) {
  for (const Constraint& c : p.constraints)
    if (c.name == name) return c;
  throw std::runtime_error("no constraint " + name);
}

// The enclosure of a constant node.
Interval value_of(const Problem& p, NodeId n) {
  EXPECT_TRUE(p.dag.is_constant(n));
  return p.dag.node(n).value;
}

// pi / d bracketed by doubles (MPFR at 200 bits, rounded outward).
void pi_over(unsigned long d, double& lo, double& hi) {
  mpfr_t x;
  mpfr_init2(x, 200);
  mpfr_const_pi(x, MPFR_RNDD);
  mpfr_div_ui(x, x, d, MPFR_RNDD);
  lo = mpfr_get_d(x, MPFR_RNDD);
  mpfr_const_pi(x, MPFR_RNDU);
  mpfr_div_ui(x, x, d, MPFR_RNDU);
  hi = mpfr_get_d(x, MPFR_RNDU);
  mpfr_clear(x);
}

}  // namespace

// ---- 1. x^(-2), x^(0): a parenthesised integer exponent ---------------------

TEST(ParenthesisedExponent, CompilesToTheSameNodeAsTheBareInteger) {
  const Problem p = compile_spec(
      "uncertain x in [1, 2];\n"
      "constraints\n"
      "  a1: x^(-2) <= 1;   a2: x^-2 <= 1;\n"
      "  b1: x^(0) <= 1;    b2: x^0 <= 1;\n"
      "  c1: x^((-2)) <= 1; c2: x^-2 <= 1.5;\n"
      "  d1: x^( +3 ) <= 9; d2: x^3 <= 9;\n"
      "  e1: x^(\n  2 # two\n ) <= 9; e2: x^2 <= 9;\n"
      "  f1: -x^(2) <= 0;   f2: -x^2 <= 0;\n",
      "t.ivm");
  EXPECT_EQ(constraint(p, "a1").expr, constraint(p, "a2").expr);
  EXPECT_EQ(constraint(p, "b1").expr, constraint(p, "b2").expr);
  EXPECT_EQ(constraint(p, "c1").expr, constraint(p, "c2").expr);
  EXPECT_EQ(constraint(p, "d1").expr, constraint(p, "d2").expr);
  EXPECT_EQ(constraint(p, "e1").expr, constraint(p, "e2").expr);
  EXPECT_EQ(constraint(p, "f1").expr, constraint(p, "f2").expr);
  EXPECT_EQ(constraint(p, "a1").expr_text, "x^(-2)");
}

TEST(ParenthesisedExponent, ANonIntegerInParenthesesStillPointsToPow) {
  const std::string pow_hint = "expected an integer exponent after '^' (for a real exponent, write pow(x, y))";
  EXPECT_EQ(brief("constraints c: T^(0.5) <= 1;"), "1:18: " + pow_hint);
  EXPECT_EQ(brief("constants n = 2;\nconstraints c: T^(n) <= 1;"), "2:18: " + pow_hint);
  EXPECT_EQ(brief("constraints c: T^((-0.5)) <= 1;"), "1:18: " + pow_hint);
  EXPECT_EQ(brief("constraints c: T^(2+1) <= 1;"), "1:18: " + pow_hint);
  EXPECT_EQ(brief("constraints c: T^(-2 <= 1;"), "1:18: " + pow_hint);
  EXPECT_EQ(brief("constraints c: T^(2)^3 <= 1;"), "1:21: chained '^' is ambiguous: add parentheses, e.g. (x^2)^3");
  EXPECT_EQ(brief("constraints c: T^(-2000000) <= 1;"), "1:18: exponent too large (at most 1000000 in magnitude)");
}

// ---- 2. `unit` is a name, `unit "..."` an annotation ---------------------------

TEST(UnitAsName, LabelConstantLetAndVariable) {
  const Problem p = compile_spec(
      "constants unit = 2 unit \"m\";\n"
      "uncertain units in [0, 1];\n"
      "let twice = 2*unit;\n"
      "constraints\n"
      "  unit: units*twice <= 4 unit \"m\";\n"
      "  other: unit*units <= 2;\n",
      "t.ivm");
  const Constraint& c = constraint(p, "unit");
  EXPECT_EQ(c.unit, "m");
  EXPECT_EQ(c.text, "units*twice <= 4");
  EXPECT_EQ(value_of(p, c.hi), Interval(4.0));
  EXPECT_EQ(constraint(p, "other").expr_text, "unit*units");

  const Problem q = compile_spec(
      "uncertain unit in [0, 1] unit \"s\";\n"
      "let unit2 = unit unit \"s\";\n"
      "constraints unit: unit <= 1;\n",
      "t.ivm");
  const int u = q.find_var("unit");
  ASSERT_GE(u, 0);
  EXPECT_EQ(q.vars[static_cast<std::size_t>(u)].unit, "s");
  EXPECT_EQ(constraint(q, "unit").unit, "s");  // the unit of the variable named unit

  const Problem r = compile_spec("let unit = T;\nconstraints c: unit <= 1;\n", "t.ivm");
  EXPECT_EQ(constraint(r, "c").expr_text, "unit");
}

TEST(UnitAsName, AnnotationsStillNeedTheirString) {
  EXPECT_EQ(brief("constraints\n  c: T <= 1 unit;"), "2:17: expected a unit in double quotes after 'unit', e.g. unit \"m\"");
  EXPECT_EQ(brief("constraints c: T <= unit \"s\";"), "1:21: expected expression");
  EXPECT_EQ(brief("constants unit = 1;\n unit = 2;\nconstraints c: T <= 1;"), "2:2: 'unit' is already defined (line 1)");
  // `unit` followed by a string is the annotation, even across a comment.
  const Problem p = compile_spec("constraints c: T <= 1 unit # the unit\n \"s\";\n", "t.ivm");
  EXPECT_EQ(p.constraints[0].unit, "s");
}

// ---- 3. deg = pi/180 --------------------------------------------------------------

TEST(Deg, IsPiOver180EnclosedRigorously) {
  const Problem p = compile_spec("constants k = deg;\nconstraints c: T <= k;\n", "t.ivm");
  double lo = 0, hi = 0;
  pi_over(180, lo, hi);
  const Interval v = value_of(p, p.constraints[0].hi);
  EXPECT_LE(v.lo(), lo);
  EXPECT_GE(v.hi(), hi);
  EXPECT_LE(v.hi() - v.lo(), 1e-17);  // a few ulps of 0.0175
  EXPECT_GT(v.hi(), v.lo());          // pi/180 is not a double

  const Problem q = compile_spec("constants k = 30*deg;\nconstraints c: T <= k;\n", "t.ivm");
  pi_over(6, lo, hi);
  const Interval w = value_of(q, q.constraints[0].hi);
  EXPECT_LE(w.lo(), lo);
  EXPECT_GE(w.hi(), hi);
  EXPECT_LE(w.hi() - w.lo(), 1e-15);
}

TEST(Deg, CannotBeRedefinedLikePi) {
  EXPECT_EQ(brief("constants deg = 1;\nconstraints c: T <= 1;"), "1:11: 'deg' is predefined");
  EXPECT_EQ(brief("uncertain deg in [0, 1];\nconstraints c: T <= 1;"), "1:11: 'deg' is predefined");
  EXPECT_EQ(brief("let deg = T;\nconstraints c: T <= 1;"), "1:5: 'deg' is predefined");
  EXPECT_EQ(brief("constants pi = 1;\nconstraints c: T <= 1;"), "1:11: 'pi' is predefined");
}

TEST(Deg, AnUnusedDegAddsNoNode) {
  const Problem used = compile_spec("constants k = deg;\nconstraints c: T <= k;\n", "t.ivm");
  const Interval deg = value_of(used, used.constraints[0].hi);
  auto has_deg = [&](const Problem& p) {
    for (const Node& n : p.dag.nodes())
      if (n.op == Op::Const && n.value == deg) return true;
    return false;
  };
  EXPECT_TRUE(has_deg(used));
  EXPECT_FALSE(has_deg(compile_spec("constraints c: T <= pi;\n", "t.ivm")));
}

// ---- 4. --fix NAME=EXPR ------------------------------------------------------------

namespace {

const char* const kFixSpec =
    "constants\n  tol = 1e-4;\n  v = [1, 2, 3];\n  q = 0.3 - 3*0.1;\n  r = sqrt(q - 1e-20);\n"
    "free\n"
    "  phi in [-pi, pi];\n"
    "  z in [0, pi/4];\n"
    "  x in [0, 0.1];\n"
    "  y = 0 +- tol;\n"
    "let l = 2*phi;\n"
    "constraints\n  c: phi + z + x + y + T <= 10;\n";

// "" when accepted (then `fixed` is the variable's new domain), else the message.
std::string fix(const std::string& name, const std::string& value, Interval* fixed = nullptr) {
  Problem p = compile_spec(kFixSpec, "t.ivm");
  try {
    fix_variable(p, name, value);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  const Variable& v = p.vars[static_cast<std::size_t>(p.find_var(name))];
  if (fixed) *fixed = v.outer;
  return "";
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST(FixExpression, ConstantExpressionsAreEnclosed) {
  Interval got;
  ASSERT_EQ(fix("phi", "pi/4", &got), "");
  double lo = 0, hi = 0;
  pi_over(4, lo, hi);
  EXPECT_LE(got.lo(), lo);
  EXPECT_GE(got.hi(), hi);
  EXPECT_LE(got.hi() - got.lo(), 2e-16);

  ASSERT_EQ(fix("phi", "30*deg", &got), "");
  pi_over(6, lo, hi);
  EXPECT_LE(got.lo(), lo);
  EXPECT_GE(got.hi(), hi);

  ASSERT_EQ(fix("phi", "-pi/2 + 2*tol", &got), "");
  EXPECT_LT(got.lo(), -1.5705);  // -pi/2 + 2e-4 = -1.57059...
  EXPECT_GT(got.hi(), -1.5706);
  ASSERT_EQ(fix("phi", "v[2]^(-1)", &got), "");
  EXPECT_EQ(got, Interval(0.5));
  ASSERT_EQ(fix("phi", "atan2(1, 1) - sin(0)", &got), "");
  EXPECT_TRUE(got.contains(0.7853981633974483));
  ASSERT_EQ(fix("y", "tol/2", &got), "");
  EXPECT_TRUE(got.contains(5e-5));
}

TEST(FixExpression, TheEnclosureMustLieInsideTheInnerDomain) {
  EXPECT_EQ(fix("z", "pi/8"), "");
  EXPECT_TRUE(has(fix("z", "pi/4"), "cannot be shown to lie inside the domain of 'z'"));  // the bound itself
  EXPECT_TRUE(has(fix("z", "45*deg"), "cannot be shown to lie inside"));
  EXPECT_TRUE(has(fix("z", "pi"), "lies outside the domain of 'z'"));
  EXPECT_TRUE(has(fix("z", "-pi/8"), "lies outside the domain of 'z'"));
  EXPECT_TRUE(has(fix("phi", "pi"), "cannot be shown to lie inside"));
  // An expression is known by its enclosure only, even against decimal bounds:
  // 1/10 is not the double 0.1, and [0, 0.1]'s inner enclosure stops below 0.1.
  EXPECT_TRUE(has(fix("x", "1/10"), "cannot be shown to lie inside"));
  EXPECT_EQ(fix("x", "1/20"), "");
  EXPECT_TRUE(has(fix("y", "tol"), "cannot be shown to lie inside"));
  EXPECT_TRUE(has(fix("x", "2/10"), "lies outside"));
}

TEST(FixExpression, PlainDecimalsAreStillComparedExactly) {
  EXPECT_EQ(fix("x", "0.1"), "");
  EXPECT_EQ(fix("y", "1e-4"), "");
  EXPECT_EQ(fix("y", "-0.0001"), "");
  EXPECT_TRUE(has(fix("x", "0.10000000000000000001"), "lies outside"));
  EXPECT_TRUE(has(fix("x", "1e999"), "'1e999' is not a finite decimal number"));
}

TEST(FixExpression, BadExpressionsAreBadInput) {
  const std::string bad = "is not a finite decimal number or constant expression: ";
  EXPECT_EQ(fix("phi", "l"), "--fix phi=l: 'l' " + bad +
                                 "'l' is not a constant (only the spec's constants, numbers, pi and deg can be used here)");
  EXPECT_TRUE(has(fix("phi", "x/2"), bad + "'x' is not a constant"));
  EXPECT_TRUE(has(fix("phi", "T"), bad + "'T' is the time parameter, not a constant"));
  EXPECT_TRUE(has(fix("phi", "nosuch"), bad + "unknown name 'nosuch'"));
  EXPECT_TRUE(has(fix("phi", "1 +"), bad + "expected"));
  EXPECT_TRUE(has(fix("phi", "pi/4x"), bad + "malformed number (at column 5)"));
  EXPECT_TRUE(has(fix("phi", "sqrt(-1)"), bad + "the value is undefined"));
  EXPECT_TRUE(has(fix("phi", "1/0"), bad + "the value is undefined"));
  EXPECT_TRUE(has(fix("phi", "1e308*10"), bad + "the value is not finite"));
  EXPECT_TRUE(has(fix("phi", "1/(0.3 - 3*0.1)"), bad + "the value may be undefined"));
  EXPECT_TRUE(has(fix("phi", "r"), bad + "constant 'r' may be undefined"));
  EXPECT_TRUE(has(fix("phi", "v"), bad + "the value must be a scalar, got a 3-vector"));
  EXPECT_TRUE(has(fix("phi", "sin"), bad + "'sin' is a function"));
  EXPECT_TRUE(has(fix("phi", "x^(0.5)"), bad + "expected an integer exponent after '^' (for a real exponent, write pow(x, y)) (at column 3)"));
  EXPECT_TRUE(has(fix("phi", ""), bad));
}

TEST(FixExpression, WithoutTheSpecContextOnlyDecimals) {
  Problem p = compile_spec(kFixSpec, "t.ivm");
  p.enclose_constant = nullptr;
  try {
    fix_variable(p, "phi", "pi/4");
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--fix phi=pi/4: 'pi/4' is not a finite decimal number");
  }
  EXPECT_NO_THROW(fix_variable(p, "phi", "0.5"));
}

TEST(FixExpression, ADegenerateEnclosureIsKnownExactly) {
  Problem p = compile_spec(kFixSpec, "t.ivm");
  fix_variable(p, "phi", "1/2");
  const Variable& v = p.vars[static_cast<std::size_t>(p.find_var("phi"))];
  EXPECT_EQ(v.outer, Interval(0.5));
  EXPECT_EQ(v.inner, Interval(0.5));
  EXPECT_EQ(v.lo_exact, "5e-1");
  EXPECT_NO_THROW(fix_variable(p, "phi", "0.5"));  // compared exactly with the fixed value
  EXPECT_THROW(fix_variable(p, "phi", "0.50000000000000000001"), std::invalid_argument);
}

// ---- 6. errors in an included file say where it was included from -----------------

TEST(IncludeChain, ErrorsInIncludedFilesListTheIncludes) {
  using ivm::test::write_temp;
  write_temp("pc_inner.ivm", "constants\n  r = sqrt(;\n");
  write_temp("pc_middle.ivm", "constants q = 1;\n\n  include \"pc_inner.ivm\";\n");
  const std::string top = write_temp("pc_top.ivm", "constants a = 1;\ninclude \"pc_middle.ivm\";\nconstraints c: T <= a;\n");
  const std::string dir = top.substr(0, top.rfind('/') + 1);
  try {
    compile_spec_file(top);
    FAIL() << "no error";
  } catch (const SpecError& e) {
    ASSERT_EQ(e.included_from().size(), 2u);
    EXPECT_EQ(e.included_from()[0].file, dir + "pc_middle.ivm");
    EXPECT_EQ(e.included_from()[0].where.line, 3);
    EXPECT_EQ(e.included_from()[0].where.column, 3);
    EXPECT_EQ(e.included_from()[1].file, top);
    EXPECT_EQ(e.format(), dir + "pc_inner.ivm:2:12: error: expected ')'\n  r = sqrt(;\n           ^\n"
                              "  included from " + dir + "pc_middle.ivm:3:3\n"
                              "  included from " + top + ":2:1\n");
  }
}

TEST(IncludeChain, SemanticAndIncludeErrorsToo) {
  using ivm::test::write_temp;
  write_temp("pc_sem_inner.ivm", "constraints\n  bad: T <= nosuch;\n");
  const std::string top = write_temp("pc_sem_top.ivm", "include \"pc_sem_inner.ivm\";\n");
  const SpecError e = [&] {
    try {
      compile_spec_file(top);
    } catch (const SpecError& x) {
      return x;
    }
    return SpecError("", {}, "", "");
  }();
  EXPECT_STREQ(e.what(), "unknown name 'nosuch'");
  ASSERT_EQ(e.included_from().size(), 1u);
  EXPECT_EQ(e.included_from()[0].file, top);
  EXPECT_EQ(e.included_from()[0].where.line, 1);

  // A missing file two levels down: the error is at the include in the
  // middle file, which was itself included from the top one.
  write_temp("pc_miss_middle.ivm", "include \"pc_nowhere.ivm\";\n");
  const std::string top2 = write_temp("pc_miss_top.ivm", "\n\ninclude \"pc_miss_middle.ivm\";\n");
  try {
    compile_spec_file(top2);
    FAIL() << "no error";
  } catch (const SpecError& x) {
    EXPECT_EQ(x.where().line, 1);
    EXPECT_EQ(x.where().column, 9);
    ASSERT_EQ(x.included_from().size(), 1u);
    EXPECT_EQ(x.included_from()[0].where.line, 3);
    EXPECT_NE(x.format().find("\n  included from " + top2 + ":3:1\n"), std::string::npos);
  }
  // An error in the top-level file has no include lines.
  try {
    compile_spec("constraints c: T <= ;", "t.ivm");
  } catch (const SpecError& x) {
    EXPECT_TRUE(x.included_from().empty());
    EXPECT_EQ(x.format().find("included from"), std::string::npos);
  }
}
