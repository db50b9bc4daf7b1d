// Meaning of compiled specs: constraints, domains, decimal enclosures,
// hash-consing, vector / matrix semantics, includes (parser/compiler.cpp).
//
// The checks on compiled specs (konst, eval_exprs, encloses) are in
// tests/support/compile_checks.hpp.
#include "parser/spec.hpp"
#include "support/compile_checks.hpp"
#include "support/mpfr_real.hpp"
#include "support/mpfr_reference.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>

using namespace ivm;
using namespace ivm::test::compile;

namespace {

const char* const kSpecExample = R"(# Gough platform on the circle of the seed paper, section 6.1
constants
  R = 0.1;  zc = 0.7;
  rho_min = 0.55;  rho_max = 0.95;
  a1x = 0.5*cos(-pi/12);  a1y = 0.5*sin(-pi/12);   # base joint of leg 1
  b1x = 0.3*cos(-pi/18);  b1y = 0.3*sin(-pi/18);   # platform joint of leg 1

uncertain                       # bounded errors: every value in the range can occur
  dx in [-1e-4, 1e-4];          # control error
  e1x = 0 +- 1e-4;              # nominal +- tolerance, same as [-1e-4, 1e-4]

time T in [0, 1];               # the trajectory parameter; [0, 1] when the line is omitted

let                             # named sub-expressions, shared in the compiled DAG
  x = R*cos(2*pi*T) + dx;
  y = R*sin(2*pi*T);
  rho1_sq = sqr(x + b1x - a1x - e1x) + sqr(y + b1y - a1y) + sqr(zc);

constraints
  leg1: rho_min^2 <= rho1_sq <= rho_max^2;   # two-sided
  leg1_max: rho1_sq <= rho_max^2;            # one-sided: <=, <, >=, >
  leg1_in: rho1_sq in [0.3, 0.9];            # same as two-sided
  regular: x - 2 != 0;                       # must never vanish on the trajectory
end
)";

}  // namespace

TEST(Compile, SpecExample) {
  const Problem p = compile_spec(kSpecExample, "gough.ivm");
  EXPECT_EQ(p.file, "gough.ivm");
  ASSERT_EQ(p.vars.size(), 3u);
  EXPECT_EQ(p.time_var, 0u);
  EXPECT_EQ(p.vars[0].name, "T");
  EXPECT_EQ(p.vars[0].kind, VarKind::Time);
  EXPECT_EQ(p.vars[0].outer, Interval(0.0, 1.0));
  EXPECT_EQ(p.vars[1].name, "dx");
  EXPECT_EQ(p.vars[1].kind, VarKind::Uncertain);
  EXPECT_EQ(p.vars[2].name, "e1x");
  // 1e-4 is not a double: outer encloses the real range, inner lies inside it.
  EXPECT_LT(p.vars[1].outer.lo(), -1e-4 + 1e-20);
  EXPECT_TRUE(subset(p.vars[1].inner, p.vars[1].outer));
  EXPECT_LT(p.vars[1].outer.lo(), p.vars[1].inner.lo());
  EXPECT_TRUE(subset(p.vars[2].inner, p.vars[2].outer));
  EXPECT_TRUE(p.vars[2].outer.contains(1e-4) && p.vars[2].outer.contains(-1e-4));
  EXPECT_EQ(p.vars[1].where.line, 9);
  EXPECT_EQ(p.vars[1].where.column, 3);

  ASSERT_EQ(p.constraints.size(), 4u);
  const Constraint& leg1 = p.constraints[0];
  const Constraint& leg1_max = p.constraints[1];
  const Constraint& leg1_in = p.constraints[2];
  const Constraint& regular = p.constraints[3];
  EXPECT_EQ(leg1.name, "leg1");
  EXPECT_EQ(leg1.kind, Constraint::Kind::Bounds);
  EXPECT_EQ(leg1.text, "rho_min^2 <= rho1_sq <= rho_max^2");
  EXPECT_EQ(leg1.where.line, 20);
  EXPECT_EQ(leg1.where.column, 3);
  // rho_min^2 = 0.55^2 is the real 0.3025 = 121/400 (not a double), rho_max^2
  // = 0.95^2 the real 0.9025 = 361/400: enclosed, tightly.
  EXPECT_TRUE(encloses_quotient(konst(p, leg1.lo), 121, 400));
  EXPECT_TRUE(encloses_quotient(konst(p, leg1.hi), 361, 400));
  EXPECT_FALSE(leg1.lo_strict || leg1.hi_strict);
  // The same rho1_sq node everywhere (the let name is shared).
  EXPECT_EQ(leg1_max.expr, leg1.expr);
  EXPECT_EQ(leg1_in.expr, leg1.expr);
  EXPECT_EQ(leg1_max.lo, kNoNode);
  EXPECT_EQ(leg1_max.hi, leg1.hi);
  EXPECT_TRUE(konst(p, leg1_in.lo).contains(0.3) && konst(p, leg1_in.lo).lo() < konst(p, leg1_in.lo).hi());
  EXPECT_TRUE(konst(p, leg1_in.hi).contains(0.9) && konst(p, leg1_in.hi).lo() < konst(p, leg1_in.hi).hi());
  EXPECT_EQ(regular.kind, Constraint::Kind::NotZero);
  EXPECT_EQ(regular.name, "regular");
  EXPECT_EQ(regular.text, "x - 2 != 0");

  // Numerically: at T = 0.25, dx = e1x = 0.
  Box box{Interval(0.25), Interval(0.0), Interval(0.0)};
  const auto v = eval_exprs(p, box);
  using test::Real;
  const Real pi = Real::pi(), R("0.1"), x = R * cos(Real(2.0) * pi * Real(0.25)), y = R * sin(Real(2.0) * pi * Real(0.25));
  const Real a1x = Real(0.5) * cos(-pi / Real(12.0)), a1y = Real(0.5) * sin(-pi / Real(12.0));
  const Real b1x = Real("0.3") * cos(-pi / Real(18.0)), b1y = Real("0.3") * sin(-pi / Real(18.0));
  const Real rho = (x + b1x - a1x) * (x + b1x - a1x) + (y + b1y - a1y) * (y + b1y - a1y) + Real("0.49");
  EXPECT_TRUE(encloses(v[0], rho, 1e-12));
  EXPECT_TRUE(encloses(v[3], x - Real(2.0), 1e-12));
}

// Functions added through the operator table: callable by name in the
// language, componentwise on vectors, enclosing the true value (MPFR), folded
// to a constant on a constant argument.
namespace {
struct TableFunction {
  const char* name;
  test::MpfrFunction ref;
};
const TableFunction kTableFunctions[] = {
    {"sinh", [](mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr, mpfr_rnd_t d) { return mpfr_sinh(r, a, d); }},
    {"cosh", [](mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr, mpfr_rnd_t d) { return mpfr_cosh(r, a, d); }},
    {"tanh", [](mpfr_ptr r, mpfr_srcptr a, mpfr_srcptr, mpfr_rnd_t d) { return mpfr_tanh(r, a, d); }},
};
}  // namespace

TEST(Compile, TableFunctionsCompileEvaluateAndFold) {
  for (const TableFunction& f : kTableFunctions) {
    const std::string n = f.name;
    SCOPED_TRACE(n);
    const Problem p = compile_spec("time T in [0, 1];\nconstraints\n  c: " + n + "(T) <= 100;\n  v: " + n +
                                       "([T, 2*T])[2] <= 100;\n  k: " + n + "(1) + T <= 100;\n",
                                   "t.ivm");
    ASSERT_EQ(p.constraints.size(), 3u);
    EXPECT_EQ(p.dag.node(p.constraints[0].expr).op, function_op(n));
    for (double t : {0.0, 0.25, 1.0}) {
      const std::vector<Interval> v = eval_exprs(p, Box{Interval(t)});
      for (int i : {0, 1}) {
        double lo = 0, hi = 0;
        ASSERT_TRUE(test::mpfr_bracket(f.ref, (i + 1) * t, 0.0, lo, hi));
        EXPECT_TRUE(v[i].lo() <= lo && hi <= v[i].hi()) << format_interval(v[i]) << " at T = " << t;
        EXPECT_LE(v[i].width(), 1e-12 * std::max(1.0, std::fabs(hi)));
      }
    }
    // f(1) + T: a folded constant enclosing f(1), plus T.
    const Node& k = p.dag.node(p.constraints[2].expr);
    ASSERT_EQ(k.op, Op::Add);
    const Interval* c = p.dag.constant(k.a) ? p.dag.constant(k.a) : p.dag.constant(k.b);
    ASSERT_NE(c, nullptr);
    double lo = 0, hi = 0;
    ASSERT_TRUE(test::mpfr_bracket(f.ref, 1.0, 0.0, lo, hi));
    EXPECT_TRUE(c->lo() <= lo && hi <= c->hi()) << format_interval(*c);
    // One argument, and the name is the operator's.
    try {
      compile_spec("constraints\n  c: " + n + "(T, T) <= 1;\n", "t.ivm");
      ADD_FAILURE() << "no error for two arguments";
    } catch (const SpecError& e) {
      EXPECT_NE(e.format().find(n + " expects 1 argument, got 2"), std::string::npos) << e.format();
    }
  }
}

TEST(Compile, DecimalLiteralsAreEnclosed) {
  const Problem p = compile_spec("constants a = 0.1;\nconstraints c: T <= a;", "t.ivm");
  const Interval& tenth = konst(p, p.constraints[0].hi);
  EXPECT_LT(tenth.lo(), tenth.hi());
  EXPECT_EQ(tenth.hi(), std::nextafter(tenth.lo(), 1.0));
  EXPECT_TRUE(tenth.contains(0.1));  // the double nearest to one tenth is one of the bounds
  // 0.5 and 3. are doubles: degenerate enclosures.
  const Problem q = compile_spec("constraints c: .5 <= T <= 3.;", "t.ivm");
  EXPECT_EQ(konst(q, q.constraints[0].lo), Interval(0.5));
  EXPECT_EQ(konst(q, q.constraints[0].hi), Interval(3.0));
}

TEST(Compile, HashConsingSharesRepeatedSubexpressions) {
  const Problem p = compile_spec("constraints c: sin(T)*sin(T) + sin(T) <= 1;\n d: sqr(T + 1) >= sqr(T + 1) - 1;",
                                 "t.ivm");
  EXPECT_LT(p.dag.size(), p.dag.requested());
  // T, sin(T), sin*sin, +: 4 distinct nodes for c; d reuses T.
  const Node& top = p.dag.node(p.constraints[0].expr);
  EXPECT_EQ(top.op, Op::Add);
  EXPECT_EQ(p.dag.node(top.a).a, p.dag.node(top.a).b);  // sin(T) * sin(T): one sin node
}

TEST(Compile, ExpressionSideSelection) {
  const Problem p = compile_spec(
      "constraints\n a: 3 >= T;\n b: T <= sin(T);\n c: T > 0.5;\n d: 2 >= T >= 0;\n e: 1 < T;\n f: 2 >= 1;\n"
      " g: T^2 != T;\n",
      "t.ivm");
  ASSERT_EQ(p.constraints.size(), 7u);
  const auto& c = p.constraints;
  EXPECT_EQ(p.dag.node(c[0].expr).op, Op::Var);
  EXPECT_EQ(c[0].lo, kNoNode);
  EXPECT_EQ(konst(p, c[0].hi), Interval(3.0));
  EXPECT_EQ(p.dag.node(c[1].expr).op, Op::Sub);  // both sides depend on T
  EXPECT_EQ(konst(p, c[1].hi), Interval(0.0));
  EXPECT_EQ(c[1].lo, kNoNode);
  EXPECT_TRUE(c[2].lo_strict);
  EXPECT_FALSE(c[2].hi_strict);
  EXPECT_EQ(c[2].hi, kNoNode);
  EXPECT_EQ(konst(p, c[3].lo), Interval(0.0));
  EXPECT_EQ(konst(p, c[3].hi), Interval(2.0));
  EXPECT_EQ(p.dag.node(c[4].expr).op, Op::Var);
  EXPECT_TRUE(c[4].lo_strict);
  EXPECT_EQ(konst(p, c[4].lo), Interval(1.0));
  EXPECT_EQ(konst(p, c[5].expr), Interval(1.0));  // 2 - 1, neither side depends
  EXPECT_EQ(konst(p, c[5].lo), Interval(0.0));
  EXPECT_EQ(c[6].kind, Constraint::Kind::NotZero);
  EXPECT_EQ(p.dag.node(c[6].expr).op, Op::Sub);
}

TEST(Compile, PrecedenceAndPowers) {
  const Problem p = compile_spec(
      "constraints\n a: -T^2 <= 0;\n b: 2*T^-1 <= 9;\n c: 2 - 3 - T <= 0;\n d: T / 2 / 4 <= 1;\n e: - -T <= 1;\n"
      " f: T^3 <= 1;\n",
      "t.ivm");
  const auto v = eval_exprs(p, Box{Interval(2.0)});
  EXPECT_TRUE(encloses(v[0], -4.0));
  EXPECT_TRUE(encloses(v[1], 1.0));
  EXPECT_TRUE(encloses(v[2], -3.0));
  EXPECT_TRUE(encloses(v[3], 0.25));
  EXPECT_TRUE(encloses(v[4], 2.0));
  EXPECT_TRUE(encloses(v[5], 8.0));
}

TEST(Compile, VectorsAndMatrices) {
  const Problem p = compile_spec(R"(
let
  u = [T, 2, 3];
  w = [4, 5, 6];
  M = [[T, 2, 3], [4, 5, 6], [7, 8, 10]];
constraints
  cr: cross(u, w) in [-100, 100];  # in: the expression is never rewritten as a - b
  dt: det(M) in [-100, 100];  # in: the expression is never rewritten as a - b
  dp: dot(u, w) in [-100, 100];  # in: the expression is never rewritten as a - b
  nm: norm([3*T, 4]) in [-100, 100];  # in: the expression is never rewritten as a - b
  mv: ([[1, 2], [3, 4]] * [T, 1])[2] in [-100, 100];  # in: the expression is never rewritten as a - b
  tr: transpose(M)[1, 2] in [-100, 100];  # in: the expression is never rewritten as a - b
  row: M[2] in [-100, 100];  # in: the expression is never rewritten as a - b
  mx: max(abs([T, -2*T, 0.5])) in [-100, 100];  # in: the expression is never rewritten as a - b
  mn: min([T, -2*T, 0.5]) in [-100, 100];  # in: the expression is never rewritten as a - b
  m2: max(T, 3) in [-100, 100];  # in: the expression is never rewritten as a - b
  sv: solve([[2*T, 0], [0, 4]], [2, 8]) in [-100, 100];  # in: the expression is never rewritten as a - b
  sc: u / 2 + 0.5 * w - w * 0.5 in [-100, 100];  # in: the expression is never rewritten as a - b
  sq: sqr(u)[3] in [-100, 100];  # in: the expression is never rewritten as a - b
  mm: [[T, 0], [0, 1]] * [[1, 2], [3, 4]] in [-100, 100];  # in: the expression is never rewritten as a - b
)",
                                 "t.ivm");
  std::vector<std::string> names;
  for (const auto& c : p.constraints) names.push_back(c.name);
  const std::vector<std::string> expected = {
      "cr[1]", "cr[2]", "cr[3]", "dt", "dp", "nm", "mv", "tr", "row[1]", "row[2]", "row[3]", "mx", "mn", "m2",
      "sv[1]", "sv[2]", "sc[1]", "sc[2]", "sc[3]", "sq", "mm[1,1]", "mm[1,2]", "mm[2,1]", "mm[2,2]"};
  ASSERT_EQ(names, expected);
  const auto v = eval_exprs(p, Box{Interval(1.0)});
  EXPECT_TRUE(encloses(v[0], -3.0));  // cross([1,2,3],[4,5,6]) = [-3, 6, -3]
  EXPECT_TRUE(encloses(v[1], 6.0));
  EXPECT_TRUE(encloses(v[2], -3.0));
  EXPECT_TRUE(v[3].contains(-3.0)) << format_interval(v[3]);  // det
  EXPECT_LT(v[3].width(), 1e-9);
  EXPECT_TRUE(encloses(v[4], 32.0));
  EXPECT_TRUE(encloses(v[5], 5.0));
  EXPECT_TRUE(encloses(v[6], 7.0));
  EXPECT_TRUE(encloses(v[7], 4.0));  // transpose(M)[1,2] = M[2,1]
  EXPECT_TRUE(encloses(v[8], 4.0));
  EXPECT_TRUE(encloses(v[10], 6.0));
  EXPECT_TRUE(encloses(v[11], 2.0));
  EXPECT_TRUE(encloses(v[12], -2.0));
  EXPECT_TRUE(encloses(v[13], 3.0));
  EXPECT_TRUE(v[14].contains(1.0) && v[14].width() < 1e-9) << format_interval(v[14]);
  EXPECT_TRUE(v[15].contains(2.0) && v[15].width() < 1e-9) << format_interval(v[15]);
  EXPECT_TRUE(encloses(v[16], 0.5));
  EXPECT_TRUE(encloses(v[18], 1.5));
  EXPECT_TRUE(encloses(v[19], 9.0));
  EXPECT_TRUE(encloses(v[20], 1.0));
  EXPECT_TRUE(encloses(v[21], 2.0));
  EXPECT_TRUE(encloses(v[22], 3.0));
  EXPECT_TRUE(encloses(v[23], 4.0));
}

TEST(Compile, Rotations) {
  const Problem p = compile_spec(R"(
uncertain a in [0, 0];
constraints
  id: euler(a, a, a) in [-2, 2];
  rz: rotz(pi/2 + a) * [1, 0, 0] in [-2, 2];
  rx: rotx(pi/2 + a) * [0, 1, 0] in [-2, 2];
  ry: roty(pi/2 + a) * [0, 0, 1] in [-2, 2];
)",
                                 "t.ivm");
  ASSERT_EQ(p.constraints.size(), 18u);
  EXPECT_EQ(p.constraints[1].name, "id[1,2]");
  const auto v = eval_exprs(p, p.domain());
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(encloses(v[i], i % 4 == 0 ? 1.0 : 0.0)) << i;
  const double rz[3] = {0, 1, 0}, rx[3] = {0, 0, 1}, ry[3] = {1, 0, 0};
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(v[9 + i].contains(rz[i]) && v[9 + i].width() < 1e-12) << format_interval(v[9 + i]);
    EXPECT_TRUE(v[12 + i].contains(rx[i]) && v[12 + i].width() < 1e-12) << format_interval(v[12 + i]);
    EXPECT_TRUE(v[15 + i].contains(ry[i]) && v[15 + i].width() < 1e-12) << format_interval(v[15 + i]);
  }
  // Euler z-x-z at general angles against the seed paper's formula.
  const Problem q = compile_spec("constraints R: euler(T, 2*T, -3*T) in [-2, 2];", "t.ivm");
  const double t = 0.3;
  using test::Real;
  const Real ps(t), th = Real(2.0) * Real(t), ph = Real(-3.0) * Real(t);
  const Real cps = cos(ps), sps = sin(ps), cth = cos(th), sth = sin(th), cph = cos(ph), sph = sin(ph);
  const Real R[9] = {cps * cph - sps * cth * sph, -(cps * sph) - sps * cth * cph, sps * sth,
                     sps * cph + cps * cth * sph, -(sps * sph) + cps * cth * cph, -(cps * sth),
                     sth * sph,                   sth * cph,                      cth};
  const auto w = eval_exprs(q, Box{Interval(t)});
  for (int i = 0; i < 9; ++i) EXPECT_TRUE(encloses(w[i], R[i], 1e-12)) << i;
}

TEST(Compile, DomainsAndNames) {
  const Problem p = compile_spec(R"(
constants c = 0.5; v = [1, 2];
free phi in [-pi, pi];
uncertain x in [0.1, 0.2];
          y = c +- 0.25;
time s in [0, 2*c];
constraints
  s + x + y + phi <= v[2];
  s <= 1; s >= 0;
objective minimize max(abs([phi, s]));
)",
                                 "t.ivm");
  // The time, phi and two uncertain, then phi's two hidden time derivatives.
  ASSERT_EQ(p.vars.size(), 6u);
  EXPECT_EQ(p.vars[4].name, "phi'");
  EXPECT_EQ(p.vars[4].derivative_of, 1u);
  EXPECT_EQ(p.vars[1].rate, 4u);
  EXPECT_EQ(p.vars[5].derivative_of, 4u);
  EXPECT_TRUE(p.vars[5].hidden());
  EXPECT_EQ(p.vars[5].outer, Interval(0.0));
  EXPECT_EQ(p.vars[0].name, "s");
  EXPECT_EQ(p.vars[0].kind, VarKind::Time);
  EXPECT_EQ(p.vars[0].outer, Interval(0.0, 1.0));
  EXPECT_EQ(p.vars[1].name, "phi");
  EXPECT_EQ(p.vars[1].kind, VarKind::Free);
  EXPECT_TRUE(p.vars[1].outer.contains(M_PI) && p.vars[1].outer.contains(-M_PI));
  EXPECT_EQ(p.find_var("x"), 2);
  const Variable& x = p.vars[2];
  EXPECT_LT(x.outer.lo(), x.inner.lo());
  EXPECT_LT(x.inner.hi(), x.outer.hi());
  EXPECT_TRUE(x.inner.contains(0.15));
  EXPECT_EQ(p.vars[3].outer, Interval(0.25, 0.75));
  // Unnamed constraints are named after their line (column when shared).
  ASSERT_EQ(p.constraints.size(), 3u);
  EXPECT_EQ(p.constraints[0].name, "c8");
  EXPECT_EQ(p.constraints[1].name, "c9");
  EXPECT_EQ(p.constraints[2].name, "c9_11");
  ASSERT_TRUE(p.objective.has_value());
  EXPECT_EQ(p.objective->text, "max(abs([phi, s]))");
  EXPECT_EQ(p.dag.node(p.objective->expr).op, Op::Max);
}

TEST(Compile, Includes) {
  const std::string dir = test::temp_dir() + "/inc";
  std::filesystem::create_directories(dir + "/robots");
  test::write_temp("inc/robots/robot.ivm", "constants\n  L = 2;\n  base = [1, 2, 3];\n");
  const std::string main_path =
      test::write_temp("inc/traj.ivm", "include \"robots/robot.ivm\";\nconstraints c: T*L <= base[3];\n");
  const Problem p = compile_spec_file(main_path);
  ASSERT_EQ(p.constraints.size(), 1u);
  EXPECT_EQ(konst(p, p.constraints[0].hi), Interval(3.0));

  // An error inside the included file names it, with its own line and column.
  test::write_temp("inc/robots/bad.ivm", "constants\n  L = 2;\n  M = L +* 3;\n");
  const std::string bad_main = test::write_temp("inc/bad_main.ivm", "include \"robots/bad.ivm\";\n");
  try {
    compile_spec_file(bad_main);
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.file(), dir + "/robots/bad.ivm");
    EXPECT_EQ(e.where().line, 3);
    EXPECT_EQ(e.where().column, 10);
    EXPECT_EQ(e.line_text(), "  M = L +* 3;");
  }
  // Names defined in the included file are known; defining them again is an error.
  const std::string twice =
      test::write_temp("inc/twice.ivm", "include \"robots/robot.ivm\";\nconstants L = 3;\nconstraints c: T <= L;\n");
  try {
    compile_spec_file(twice);
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.file(), twice);
    EXPECT_EQ(std::string(e.what()), "'L' is already defined (" + dir + "/robots/robot.ivm:2)");
  }
  // Missing file, cycle, depth.
  const std::string missing = test::write_temp("inc/missing.ivm", "include \"nope.ivm\";\n");
  try {
    compile_spec_file(missing);
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.where().column, 9);
    EXPECT_NE(std::string(e.what()).find("cannot open included file 'nope.ivm'"), std::string::npos);
  }
  test::write_temp("inc/a.ivm", "include \"b.ivm\";\nconstraints c: T <= 1;\n");
  test::write_temp("inc/b.ivm", "include \"a.ivm\";\n");
  try {
    compile_spec_file(dir + "/a.ivm");
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.file(), dir + "/b.ivm");
    EXPECT_EQ(std::string(e.what()), "include cycle: 'a.ivm' is already being included");
  }
  for (int i = 0; i < 20; ++i)
    test::write_temp("inc/d" + std::to_string(i) + ".ivm", "include \"d" + std::to_string(i + 1) + ".ivm\";\n");
  test::write_temp("inc/d20.ivm", "constraints c: T <= 1;\n");
  try {
    compile_spec_file(dir + "/d0.ivm");
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_EQ(std::string(e.what()), "includes nested deeper than 16");
    EXPECT_EQ(e.file(), dir + "/d16.ivm");
  }
  // Depth 16 itself is fine.
  EXPECT_NO_THROW(compile_spec_file(dir + "/d4.ivm"));
}

TEST(Compile, MatrixRowsMayBeRowVectors) {
  const Problem p = compile_spec("constraints m: [transpose([1, T]), [3, 4]] in [-9, 9];", "t.ivm");
  ASSERT_EQ(p.constraints.size(), 4u);
  EXPECT_EQ(p.constraints[1].name, "m[1,2]");
  EXPECT_EQ(p.dag.node(p.constraints[1].expr).op, Op::Var);
  EXPECT_EQ(konst(p, p.constraints[2].expr), Interval(3.0));
}

TEST(Compile, HostileSizesAreErrors) {
  std::string ones = "1";
  for (int i = 0; i < 1999; ++i) ones += ",1";
  try {
    compile_spec("let v = [" + ones + "];\n    M = v * transpose(v);\nconstraints c: M * M <= 1;", "t.ivm");
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_EQ(std::string(e.what()), "matrix product too large");
    EXPECT_EQ(e.where().line, 2);
  }
  try {
    compile_spec("include \"/dev/null\";\nconstraints c: T <= 1;", "t.ivm");
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot include '/dev/null': not a regular file");
  }
}

TEST(Compile, FileErrors) {
  try {
    compile_spec_file("/nonexistent/x.ivm");
    FAIL() << "no error";
  } catch (const SpecError& e) {
    // An error about the file itself: no line, and the system's reason.
    EXPECT_EQ(e.where().line, 0);
    EXPECT_EQ(std::string(e.what()), "cannot open file: No such file or directory");
    EXPECT_EQ(e.format(), "/nonexistent/x.ivm: error: cannot open file: No such file or directory\n");
  }
  try {
    compile_spec_file("/tmp");
    FAIL() << "no error";
  } catch (const SpecError& e) {
    EXPECT_EQ(e.format(), "/tmp: error: cannot read file: it is a directory\n");
  }
}

TEST(Compile, BinaryLinesArePrintedReadably) {
  try {
    compile_spec(std::string("constants\n  a = 1 \x01\x02;\n"), "t.ivm");
    FAIL() << "no error";
  } catch (const SpecError& e) {
    const std::string f = e.format();
    EXPECT_EQ(f.find('\x01'), std::string::npos) << f;
    EXPECT_NE(f.find("  a = 1 ??;"), std::string::npos) << f;
  }
}

TEST(Compile, UnitsAreStoredOnVariablesAndConstraints) {
  const Problem p = compile_spec(R"(
constants
  rho_min = 0.55;
  rho_max = 0.95 unit "m";
  tol = 1e-4 unit "m";
  len_mm = 500 unit "mm";
uncertain
  w = 0 +- tol;                    # the unit of its tolerance
  w2 in [tol, rho_max];            # of its bounds
  w3 in [tol, len_mm];             # they disagree: none
  dx = 0 +- 1e-5 unit "m";
  e1x in [-1e-4, 1e-4] unit "m";   # comment
  q in [0, 1];
time T in [0, 1] unit "s";
free phi in [-pi, pi] unit "rad";
let
  rho1 = sqrt(sqr(0.5 + dx + e1x) + sqr(0.7)) unit "m";
  rho = [rho1, rho1 + q] unit "m";
  detJ = rho1 * rho1 * rho1;
constraints
  leg1: rho_min <= rho1 <= rho_max unit "m";
  leg2: rho1 <= rho_max unit "mm";          # its own unit wins
  regular: detJ != 0 unit "m^3";
  legs: rho_min <= rho <= rho_max;          # inherited by each component
  low: rho_max >= rho1;                     # the expression is the right side
  inside: rho1 in [0.5, 1];
  angle: phi <= 3;
  nope: rho1 - dx <= 1;                     # an expression, not a single name
  diff: rho1 <= dx;                         # a - b: no single name
  bound_only: rho1 * 2 <= rho_max;          # else the unit of its bounds
  mixed: 2 * rho1 in [rho_max, len_mm];     # they disagree: none
  by_w: w <= 1;                             # inherited by the declaration, passed on
  nz: rho1 != 0.1;
  q1: q <= 1;
end
)",
                                 "t.ivm");
  ASSERT_EQ(p.vars.size(), 8u + 2u);  // with the free variable's two hidden derivatives
  EXPECT_EQ(p.vars[p.find_var("w")].unit, "m");
  EXPECT_EQ(p.vars[p.find_var("w2")].unit, "m");
  EXPECT_EQ(p.vars[p.find_var("w3")].unit, "");
  EXPECT_EQ(p.vars[p.time_var].unit, "s");
  EXPECT_EQ(p.vars[p.find_var("dx")].unit, "m");
  EXPECT_EQ(p.vars[p.find_var("e1x")].unit, "m");
  EXPECT_EQ(p.vars[p.find_var("q")].unit, "");
  EXPECT_EQ(p.vars[p.find_var("phi")].unit, "rad");
  // Domains are unchanged by the annotation.
  EXPECT_EQ(p.vars[p.find_var("e1x")].outer.lo(), Interval(-1e-4).lo());
  std::map<std::string, const Constraint*> by;
  for (const Constraint& c : p.constraints) by[c.name] = &c;
  ASSERT_EQ(by.size(), p.constraints.size());
  auto unit = [&](const char* n) { return by.count(n) ? by[n]->unit : std::string("<missing>"); };
  auto expr = [&](const char* n) { return by.count(n) ? by[n]->expr_text : std::string("<missing>"); };
  EXPECT_EQ(unit("leg1"), "m");
  EXPECT_EQ(unit("leg2"), "mm");
  EXPECT_EQ(unit("regular"), "m^3");
  EXPECT_EQ(unit("legs[1]"), "m");
  EXPECT_EQ(unit("legs[2]"), "m");
  EXPECT_EQ(unit("low"), "m");
  EXPECT_EQ(unit("inside"), "m");
  EXPECT_EQ(unit("angle"), "rad");
  EXPECT_EQ(unit("nope"), "");
  EXPECT_EQ(unit("diff"), "");
  EXPECT_EQ(unit("bound_only"), "m");
  EXPECT_EQ(unit("mixed"), "");
  EXPECT_EQ(unit("by_w"), "m");
  EXPECT_EQ(unit("nz"), "");  // rho1 - 0.1
  EXPECT_EQ(unit("q1"), "");
  // The text of a constraint stops before its unit.
  EXPECT_EQ(by["leg1"]->text, "rho_min <= rho1 <= rho_max");
  EXPECT_EQ(by["regular"]->text, "detJ != 0");
  // The constrained expression as written.
  EXPECT_EQ(expr("leg1"), "rho1");
  EXPECT_EQ(expr("legs[2]"), "rho[2]");
  EXPECT_EQ(expr("low"), "rho1");
  EXPECT_EQ(expr("nope"), "rho1 - dx");
  EXPECT_EQ(expr("diff"), "rho1 - dx");
  EXPECT_EQ(expr("bound_only"), "rho1 * 2");
  EXPECT_EQ(expr("nz"), "rho1 - 0.1");
  EXPECT_EQ(expr("regular"), "detJ");
}

TEST(Compile, UnitsOnVectorsAndThroughIncludes) {
  const std::string dir = test::temp_dir() + "/unitinc";
  std::filesystem::create_directories(dir);
  test::write_temp("unitinc/robot.ivm", "constants\n  rho_max = 2 unit \"in\";\nlet\n  L = [T, 2*T] unit \"in\";\n");
  const std::string main_path = test::write_temp(
      "unitinc/main.ivm",
      "time T in [0, 1] unit \"s\";\ninclude \"robot.ivm\";\nconstraints\n  legs: L <= rho_max;\n"
      "  both: [T, T] - L <= [1, 1] unit \"in\";\n  sum: [T, T] + L >= 0;\n  v: [T, 2*T] != 0;\n");
  const Problem p = compile_spec_file(main_path);
  ASSERT_EQ(p.constraints.size(), 8u);
  EXPECT_EQ(p.vars[p.time_var].unit, "s");
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.constraints[i].unit, "in") << p.constraints[i].name;
  for (int i = 4; i < 8; ++i) EXPECT_EQ(p.constraints[i].unit, "") << p.constraints[i].name;
  EXPECT_EQ(p.constraints[1].expr_text, "L[2]");
  EXPECT_EQ(p.constraints[3].expr_text, "([T, T] - L)[2]");
  EXPECT_EQ(p.constraints[5].expr_text, "([T, T] + L)[2]");
  EXPECT_EQ(p.constraints[7].expr_text, "[T, 2*T][2]");
  // Without a time line, T has no unit.
  const Problem q = compile_spec("constraints c: T <= 1;", "t.ivm");
  EXPECT_EQ(q.vars[q.time_var].unit, "");
  EXPECT_EQ(q.constraints[0].unit, "");
}
