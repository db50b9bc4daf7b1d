// diff(e, T): symbolic time derivatives on the DAG (core/derivative.cpp),
// checked against analytic derivatives (point values and interval
// enclosures over small boxes), central finite differences on a Gough leg,
// the domain rules (undefined where e is, at sqrt(0), at sign's jump), the
// compile errors and the command line end to end.
#include "core/derivative.hpp"
#include "parser/spec.hpp"
#include "support/spec_errors.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

using namespace ivm;
using ivm::test::brief;
using ivm::test::run_ivmotion;
using ivm::test::write_temp;

namespace {

using Real = long double;

// The node of the constraint named `name`.
NodeId expr_of(const Problem& p, const std::string& name) {
  for (const Constraint& c : p.constraints)
    if (c.name == name) return c.expr;
  ADD_FAILURE() << "no constraint " << name;
  return 0;
}

// A one-variable spec: `d: -1e300 <= diff(E, T) <= 1e300;` on T in [lo, hi].
Problem derivative_spec(const std::string& e, double lo, double hi) {
  const std::string text = "time T in [" + std::to_string(lo) + ", " + std::to_string(hi) + "];\nlet e = " + e +
                           ";\nconstraints\n  d: -1e300 <= diff(e, T) <= 1e300;\n  v: -1e300 <= e <= 1e300;\n";
  return compile_spec(text, "t.ivm");
}

double point_value(const Problem& p, NodeId n, double t) {
  Workspace ws(p.dag);
  std::vector<double> x(p.dag.num_vars(), 0.0);
  for (std::size_t i = 0; i < p.vars.size() && i < x.size(); ++i) x[i] = p.vars[i].outer.mid();
  x[p.time_var] = t;
  forward_point(p.dag, x, ws);
  return ws.point[n];
}

struct Case {
  const char* expr;
  double lo, hi;
  std::function<Real(Real)> d;  // the analytic derivative
};

Real sgn(Real x) { return x > 0 ? 1 : x < 0 ? -1 : 0; }

std::vector<Case> cases() {
  return {
      {"T*T + 3*T", -2, 2, [](Real t) { return 2 * t + 3; }},
      {"(T - 2) / (T + 3)", 0, 1, [](Real t) { return 5 / ((t + 3) * (t + 3)); }},
      {"-sin(T)", -3, 3, [](Real t) { return -std::cos(t); }},
      {"sqr(sin(T))", -3, 3, [](Real t) { return 2 * std::sin(t) * std::cos(t); }},
      {"sqrt(T + 1)", 0, 2, [](Real t) { return 1 / (2 * std::sqrt(t + 1)); }},
      {"pow(T + 1, T)", 0, 2, [](Real t) { return std::pow(t + 1, t) * (std::log(t + 1) + t / (t + 1)); }},
      {"pow(T + 1, 2.5)", 0, 2, [](Real t) { return 2.5L * std::pow(t + 1, 1.5L); }},
      {"(T + 1)^-3", 0, 2, [](Real t) { return -3 / std::pow(t + 1, 4.0L); }},
      {"T^5", -1.5, 1.5, [](Real t) { return 5 * t * t * t * t; }},
      {"T^1", -1.5, 1.5, [](Real) { return 1; }},
      {"exp(2*T)", -1, 1, [](Real t) { return 2 * std::exp(2 * t); }},
      {"log(T + 1)", 0, 2, [](Real t) { return 1 / (t + 1); }},
      {"sin(3*T)", -2, 2, [](Real t) { return 3 * std::cos(3 * t); }},
      {"cos(3*T)", -2, 2, [](Real t) { return -3 * std::sin(3 * t); }},
      {"tan(T)", -1.2, 1.2, [](Real t) { return 1 / (std::cos(t) * std::cos(t)); }},
      {"asin(T/2)", -1.5, 1.5, [](Real t) { return 0.5L / std::sqrt(1 - t * t / 4); }},
      {"acos(T/2)", -1.5, 1.5, [](Real t) { return -0.5L / std::sqrt(1 - t * t / 4); }},
      {"atan(2*T)", -2, 2, [](Real t) { return 2 / (1 + 4 * t * t); }},
      {"atan2(T + 0.5, 1 - T)", 0, 0.9,
       [](Real t) { return 1.5L / ((t + 0.5L) * (t + 0.5L) + (1 - t) * (1 - t)); }},
      {"sinh(T)", -2, 2, [](Real t) { return std::cosh(t); }},
      {"cosh(T)", -2, 2, [](Real t) { return std::sinh(t); }},
      {"tanh(T)", -2, 2, [](Real t) { return 1 - std::tanh(t) * std::tanh(t); }},
      {"abs(T - 0.5)", 0, 1, [](Real t) { return sgn(t - 0.5L); }},
      {"sign(T - 0.5) * 3 + T", 0, 1, [](Real) { return 1; }},
      {"min(sin(5*T), cos(5*T))", 0, 1,
       [](Real t) { return std::sin(5 * t) < std::cos(5 * t) ? 5 * std::cos(5 * t) : -5 * std::sin(5 * t); }},
      {"max(sin(5*T), cos(5*T))", 0, 1,
       [](Real t) { return std::sin(5 * t) > std::cos(5 * t) ? 5 * std::cos(5 * t) : -5 * std::sin(5 * t); }},
      {"det([[T, 1], [2, T^2]])", -2, 2, [](Real t) { return 3 * t * t; }},
      {"det([[T, 1, 0], [0, T, 1], [1, 0, T]])", -2, 2, [](Real t) { return 3 * t * t; }},
      {"solve([[2 + T, 1], [1, 3]], [1, T])[1]", 0, 1, [](Real t) { return -14 / ((5 + 3 * t) * (5 + 3 * t)); }},
      {"solve([[2 + T, 1], [1, 3]], [1, T])[2]", 0, 1,
       [](Real t) { return (3 * t * t + 10 * t + 13) / ((5 + 3 * t) * (5 + 3 * t)); }},
      {"norm([T, 1, 2*T])", -1, 1, [](Real t) { return 5 * t / std::sqrt(5 * t * t + 1); }},
      {"dot([T, sin(T)], [cos(T), 2])", -1, 1, [](Real t) { return std::cos(t) - t * std::sin(t) + 2 * std::cos(t); }},
  };
}

TEST(Derivative, PointValuesMatchAnalyticDerivatives) {
  std::mt19937_64 rng(42);
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.expr);
    const Problem p = derivative_spec(c.expr, c.lo, c.hi);
    const NodeId d = expr_of(p, "d");
    std::uniform_real_distribution<double> u(c.lo, c.hi);
    for (int i = 0; i < 60; ++i) {
      const double t = u(rng);
      if (std::fabs(t - 0.5) < 1e-9) continue;  // the kinks of abs / sign
      const Real want = c.d(t);
      EXPECT_NEAR(point_value(p, d, t), static_cast<double>(want), 1e-9 * (1 + std::fabs(static_cast<double>(want))))
          << "T = " << t;
    }
  }
}

TEST(Derivative, EnclosuresContainTheDerivativeOverSmallBoxes) {
  std::mt19937_64 rng(7);
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.expr);
    const Problem p = derivative_spec(c.expr, c.lo, c.hi);
    const NodeId d = expr_of(p, "d");
    Workspace ws(p.dag);
    std::uniform_real_distribution<double> u(c.lo, c.hi - 1e-3);
    for (int i = 0; i < 40; ++i) {
      const double a = u(rng), w = std::ldexp(1.0, -static_cast<int>(rng() % 12) - 10);
      Box box(p.dag.num_vars(), Interval(0.0));
      box[p.time_var] = Interval(a, a + w);
      forward(p.dag, box, ws);
      const Interval y = ws.values[d];
      for (int k = 0; k <= 8; ++k) {
        const Real t = a + w * k / 8.0L;
        if (std::fabs(static_cast<double>(t) - 0.5) < 1e-12) continue;
        const double want = static_cast<double>(c.d(t));
        EXPECT_TRUE(y.lo() <= want + 1e-12 * (1 + std::fabs(want)) && want - 1e-12 * (1 + std::fabs(want)) <= y.hi())
            << "T in [" << a << ", " << a + w << "]: " << want << " not in [" << y.lo() << ", " << y.hi() << "]";
      }
    }
  }
}

TEST(Derivative, KinksEncloseBothOneSidedDerivatives) {
  // abs(T - 0.5) over a box around the kink: both -1 and +1.
  const Problem p = derivative_spec("abs(T - 0.5)", 0, 1);
  Workspace ws(p.dag);
  Box box{Interval(0.49, 0.51)};
  forward(p.dag, box, ws);
  const Interval y = ws.values[expr_of(p, "d")];
  EXPECT_LE(y.lo(), -1.0);
  EXPECT_GE(y.hi(), 1.0);
  // max(T, 1 - T) at T = 0.5: slopes -1 and +1 enclosed too.
  const Problem q = derivative_spec("max(T, 1 - T)", 0, 1);
  Workspace wq(q.dag);
  forward(q.dag, box, wq);
  EXPECT_LE(wq.values[expr_of(q, "d")].lo(), -1.0);
  EXPECT_GE(wq.values[expr_of(q, "d")].hi(), 1.0);
}

TEST(Derivative, UndefinedWhereTheFunctionIsNotDifferentiable) {
  // sqrt at 0: x'/(2 sqrt x) is undefined there; over a box reaching 0 the
  // domain flag is down, so nothing can be proven.
  const Problem p = derivative_spec("sqrt(T)", 0, 1);
  Workspace ws(p.dag);
  Box box{Interval(0.0, 0.01)};
  forward(p.dag, box, ws);
  EXPECT_FALSE(ws.domain_ok);
  // sign jumps at 0.5: its derivative is undefined on a box around it and
  // empty at the jump itself.
  const Problem s = derivative_spec("sign(T - 0.5)", 0, 1);
  Workspace wss(s.dag);
  Box around{Interval(0.4, 0.6)};
  forward(s.dag, around, wss);
  EXPECT_FALSE(wss.domain_ok);
  Box at{Interval(0.5)};
  forward(s.dag, at, wss);
  EXPECT_TRUE(wss.values[expr_of(s, "d")].is_empty());
  Box away{Interval(0.1, 0.2)};
  forward(s.dag, away, wss);
  EXPECT_TRUE(wss.domain_ok);
  EXPECT_EQ(wss.values[expr_of(s, "d")].lo(), 0.0);
  EXPECT_EQ(wss.values[expr_of(s, "d")].hi(), 0.0);
  // atan2 jumps across its cut (y = 0, x < 0).
  const Problem a = derivative_spec("atan2(T - 0.5, -1)", 0, 1);
  Workspace wa(a.dag);
  forward(a.dag, around, wa);
  EXPECT_FALSE(wa.domain_ok);
}

TEST(Derivative, UndefinedWhereTheExpressionIs) {
  // d/dT (sqrt(x) + T) = 1 where sqrt(x) is defined, but it is not for x < 0:
  // the derivative must not be defined there either.
  const Problem p = compile_spec("uncertain x in [-1, 1];\nconstraints\n  d: diff(sqrt(x) + T, T) <= 2;\n", "t.ivm");
  Workspace ws(p.dag);
  Box box(p.dag.num_vars(), Interval(0.0, 1.0));
  box[1] = Interval(-1.0, -0.5);
  forward(p.dag, box, ws);
  EXPECT_TRUE(ws.values[p.constraints[0].expr].is_empty());
  box[1] = Interval(0.25, 0.5);
  forward(p.dag, box, ws);
  EXPECT_TRUE(ws.domain_ok);
  EXPECT_EQ(ws.values[p.constraints[0].expr].lo(), 1.0);
  EXPECT_EQ(ws.values[p.constraints[0].expr].hi(), 1.0);
}

TEST(Derivative, ConstantsGiveZeroAndTheDagStaysSmall) {
  const Problem p = compile_spec("uncertain x in [1, 2];\nconstraints\n  d: diff(3*x + exp(x), T) + T <= 2;\n", "t.ivm");
  // 0 + T: the derivative folded away entirely (x is defined everywhere).
  EXPECT_EQ(p.dag.node(p.constraints[0].expr).op, Op::Var);
  const Problem q = derivative_spec("3*T + 5", 0, 1);
  ASSERT_NE(q.dag.constant(expr_of(q, "d")), nullptr);
  EXPECT_EQ(q.dag.constant(expr_of(q, "d"))->lo(), 3.0);
}

TEST(Derivative, NestedGivesAccelerations) {
  // sin(3T)^2: first derivative 3 sin(6T), second 18 cos(6T).
  const Problem p = compile_spec(
      "let s = sin(3*T)^2;\nconstraints\n  v: diff(s, T) <= 100;\n  a: diff(diff(s, T), T) <= 100;\n", "t.ivm");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const double t = u(rng);
    EXPECT_NEAR(point_value(p, expr_of(p, "v"), t), 3 * std::sin(6 * t), 1e-12);
    EXPECT_NEAR(point_value(p, expr_of(p, "a"), t), 18 * std::cos(6 * t), 1e-11);
  }
}

TEST(Derivative, VectorsElementwise) {
  const Problem p = compile_spec("let v = [T^2, sin(T)];\nconstraints\n  w: diff(v, T) <= [10, 10];\n", "t.ivm");
  ASSERT_EQ(p.constraints.size(), 2u);
  EXPECT_NEAR(point_value(p, p.constraints[0].expr, 0.3), 0.6, 1e-15);
  EXPECT_NEAR(point_value(p, p.constraints[1].expr, 0.3), std::cos(0.3), 1e-15);
}

TEST(Derivative, GoughLegVelocityAndAccelerationMatchFiniteDifferences) {
  // The seed circle through the bundled robot file (Jacobian, det and all).
  const std::string spec = "constants\n  Rc = 0.1;  zc = 0.7;  psi = 0;  theta = 0.1*T;  phi = 0;\n"
                           "uncertain\n  dx = 0 +- 1e-5;  dy = 0 +- 1e-5;  dz = 0 +- 1e-5;\n"
                           "time T in [0, 1];\n"
                           "let\n  px = Rc*cos(2*pi*T) + dx;\n  py = Rc*sin(2*pi*T) + dy;\n  pz = zc + dz;\n";
  // theta must be a let name (it depends on T).
  std::string text = spec;
  text.replace(text.find("  theta = 0.1*T;"), 16, "");
  text.replace(text.find("let\n"), 4, "let\n  theta = 0.1*sin(T);\n");
  text += "include \"" + ivm::test::source_path("robots/seed_gough.ivm") +
          "\";\nconstraints\n  len: rho1 <= 100;\n  speed: diff(rho1, T) <= 100;\n"
          "  accel: diff(diff(rho1, T), T) <= 1000;\n";
  const Problem p = compile_spec(text, write_temp("gough_speed.ivm", text));
  const NodeId len = expr_of(p, "len"), speed = expr_of(p, "speed"), accel = expr_of(p, "accel");
  for (double t : {0.05, 0.2, 0.37, 0.5, 0.81, 0.95}) {
    const double h = 1e-5, h2 = 1e-4;
    const double fd = (point_value(p, len, t + h) - point_value(p, len, t - h)) / (2 * h);
    const double fd2 =
        (point_value(p, len, t + h2) - 2 * point_value(p, len, t) + point_value(p, len, t - h2)) / (h2 * h2);
    EXPECT_NEAR(point_value(p, speed, t), fd, 1e-7) << "T = " << t;
    EXPECT_NEAR(point_value(p, accel, t), fd2, 1e-4 * (1 + std::fabs(fd2))) << "T = " << t;
  }
}

TEST(Derivative, GoughJacobianDeterminantMatchesFiniteDifferences) {
  std::string text = ivm::test::read_file(ivm::test::source_path("trajectories/seed_circle.ivm"));
  const std::string inc = "include \"../robots/seed_gough.ivm\";";
  text.replace(text.find(inc), inc.size(),
               "include \"" + ivm::test::source_path("robots/seed_gough.ivm") + "\";\n" +
                   "include \"" + ivm::test::source_path("robots/gough_jacobian.ivm") + "\";\n");
  text.replace(text.find("\nend"), 4, "\nconstraints\n  dj: diff(detJ, T) <= 1e9;\n  j: detJ <= 1e9;\n");
  const Problem p = compile_spec(text, write_temp("gough_det.ivm", text));
  for (double t : {0.1, 0.4, 0.7}) {
    const double h = 1e-5;
    const double j1 = point_value(p, expr_of(p, "j"), t + h), j0 = point_value(p, expr_of(p, "j"), t - h);
    EXPECT_NEAR(point_value(p, expr_of(p, "dj"), t), (j1 - j0) / (2 * h), 1e-6 * (1 + std::fabs(j1)));
  }
}

TEST(Derivative, Errors) {
  EXPECT_EQ(brief("uncertain x in [0, 1];\nconstraints\n  diff(T, x) <= 1;\n"),
            "3:11: diff(e, T): the second argument must be the time variable 'T', got 'x'");
  EXPECT_EQ(brief("time s in [0, 2];\nconstraints\n  diff(s, 2*s) <= 1;\n"),
            "3:11: diff(e, s): the second argument must be the time variable 's'");
  EXPECT_EQ(brief("constraints\n  diff(T) <= 1;\n"), "2:3: diff expects 2 arguments, got 1");
  EXPECT_EQ(brief("constraints\n  diff(T, T, T) <= 1;\n"), "2:3: diff expects 2 arguments, got 3");
  EXPECT_EQ(brief("let\n  diff = 1;\nconstraints\n  T <= diff;\n"),
            "2:3: 'diff' is a function name and cannot be defined");
  // A derivative is a constant when it does not depend on a variable.
  EXPECT_NO_THROW(compile_spec("constants\n  c = diff(2*T, T);\nconstraints\n  T <= c;\n", "t.ivm"));
  EXPECT_EQ(brief("constants\n  c = diff(sin(T), T);\nconstraints\n  T <= c;\n"),
            "2:7: a constant must not depend on time, uncertain or free names (define it in 'let')");
}

TEST(Derivative, CommandLine) {
  const std::string bad = write_temp("bad_diff.ivm", "uncertain x in [0, 1];\nconstraints\n  v: diff(T, x) <= 1;\n");
  const auto r = run_ivmotion("check '" + bad + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find(bad + ":3:14: error: diff(e, T): the second argument"), std::string::npos) << r.err;

  const std::string safe = write_temp("speed_safe.ivm",
                                      "time T in [0, 1];\nlet p = sin(3*T);\nconstraints v: abs(diff(p, T)) <= 3.01;\n");
  const auto s = run_ivmotion("verify '" + safe + "'");
  EXPECT_EQ(s.exit_code, 0) << s.out << s.err;
  const std::string violated = write_temp(
      "speed_violated.ivm", "time T in [0, 1];\nlet p = sin(3*T);\nconstraints v: abs(diff(p, T)) <= 2.99;\n");
  const auto v = run_ivmotion("verify '" + violated + "'");
  EXPECT_EQ(v.exit_code, 1) << v.out << v.err;
  EXPECT_NE(v.out.find("VIOLATED"), std::string::npos) << v.out;

  // Never safe where the differentiated expression is undefined (x < 0).
  const std::string undefined = write_temp(
      "speed_undefined.ivm", "uncertain x in [-1, 1];\nconstraints v: abs(diff(sqrt(x) + T, T)) <= 2;\n");
  const auto u = run_ivmotion("verify '" + undefined + "'");
  EXPECT_NE(u.exit_code, 0) << u.out << u.err;
  // A kink of abs inside: |d/dT |T - 0.5|| = 1 on both sides, proven <= 1.01.
  const std::string kink = write_temp("speed_kink.ivm", "constraints v: abs(diff(abs(T - 0.5), T)) <= 1.01;\n");
  const auto k = run_ivmotion("verify '" + kink + "'");
  EXPECT_EQ(k.exit_code, 0) << k.out << k.err;
}

TEST(Derivative, SeedCircleSpeedTrajectory) {
  const std::string path = ivm::test::source_path("trajectories/seed_circle_speed.ivm");
  const auto r = run_ivmotion("verify '" + path + "'");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  // The peak quoted in the file: nominal leg speeds between 0.15 and 0.18 m/s,
  // by sampling the compiled derivatives (checked against finite differences).
  const Problem p = compile_spec_file(path);
  double peak = 0;
  for (int i = 0; i <= 2000; ++i) {
    const double t = i / 2000.0;
    for (int leg = 1; leg <= 6; ++leg) {
      const double v = point_value(p, expr_of(p, "speed" + std::to_string(leg)), t);
      peak = std::max(peak, v);
    }
  }
  EXPECT_GT(peak, 0.15);
  EXPECT_LT(peak, 0.18);
  // With vmax = 0.15 the speed constraints are violated.
  std::string text = ivm::test::read_file(path);
  text.replace(text.find("vmax = 0.25 unit"), 11, "vmax = 0.15");
  text.replace(text.find("\"../robots/"), 11, "\"" + ivm::test::source_path("robots") + "/");
  const auto v = run_ivmotion("verify '" + write_temp("speed_015.ivm", text) + "'");
  EXPECT_EQ(v.exit_code, 1) << v.out << v.err;
  EXPECT_NE(v.out.find("speed1         VIOLATED"), std::string::npos) << v.out;
}

}  // namespace
