#include "core/dag.hpp"
#include "support/mpfr_reference.hpp"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <cmath>

using namespace ivm;

namespace {

// The doubles just below and above the real a / b (MPFR, directed roundings).
void bracket_quotient(double a, double b, double& lo, double& hi) {
  ASSERT_TRUE(test::mpfr_bracket([](mpfr_ptr r, mpfr_srcptr x, mpfr_srcptr y, mpfr_rnd_t rnd) { return mpfr_div(r, x, y, rnd); },
                                 a, b, lo, hi));
}

// The doubles just below and above the real c + sqrt(a).
void bracket_c_plus_sqrt(double c, double a, double& lo, double& hi) {
  ASSERT_TRUE(test::mpfr_bracket(
      [](mpfr_ptr r, mpfr_srcptr x, mpfr_srcptr y, mpfr_rnd_t rnd) {
        mpfr_sqrt(r, x, rnd);  // both roundings in the same direction: still a bound
        return mpfr_add(r, r, y, rnd);
      },
      a, c, lo, hi));
}

}  // namespace

TEST(Dag, HashConsingSharesIdenticalSubexpressions) {
  DagBuilder b(2);
  const NodeId x = b.variable(0), y = b.variable(1);
  const NodeId s1 = b.binary(Op::Add, x, y);
  const NodeId s2 = b.binary(Op::Add, x, y);
  EXPECT_EQ(s1, s2);
  const NodeId p = b.binary(Op::Mul, s1, s2);
  Dag d = b.finish();
  EXPECT_EQ(d.size(), 4u);
  EXPECT_EQ(d.requested(), 5u);
  EXPECT_TRUE(d.depends_on(p, 0));
  EXPECT_TRUE(d.depends_on(p, 1));
}

TEST(Dag, ConstantsFoldIntoEnclosures) {
  DagBuilder b(1);
  const NodeId tenth = b.constant(enclose_decimal("0.1"));
  const NodeId three = b.constant(Interval(3.0));
  const NodeId p = b.binary(Op::Mul, tenth, three);
  Dag d = b.finish();
  ASSERT_NE(d.constant(p), nullptr);
  const Interval v = *d.constant(p);
  // 3 * (the real one tenth) is the real 3/10, which no double equals: the
  // folded enclosure must contain it, i.e. reach the doubles on both sides.
  double below = 0, above = 0;
  bracket_quotient(3.0, 10.0, below, above);
  ASSERT_LT(below, above);
  EXPECT_LE(v.lo(), below) << format_interval(v);
  EXPECT_GE(v.hi(), above) << format_interval(v);
  // And tightly: the enclosure of 0.1 is one ulp wide, so a few ulps of 0.3.
  EXPECT_LE(v.hi() - v.lo(), 4 * (above - below)) << format_interval(v);
}

TEST(Dag, ForwardEnclosesAndContractNarrows) {
  // (x-1)^2 + (y-4)^2 = 10 on x in [3, 5], y in [3, 5] (seed paper 3.1 with z
  // dropped). (y-4)^2 lies in [0, 1], so (x-1)^2 in [9, 10]: the solutions
  // have x in [4, 1 + sqrt 10] = [4, 4.1623], both ends reached (x = 4 at
  // y = 3 or 5, x = 1 + sqrt 10 at y = 4), and every y in [3, 5] is reached.
  // One HC4Revise pass gets exactly there: x from [3, 5] to [4, 1 + sqrt 10].
  DagBuilder b(2);
  const NodeId x = b.variable(0), y = b.variable(1);
  const NodeId one = b.constant(Interval(1.0)), four = b.constant(Interval(4.0));
  const NodeId f = b.binary(Op::Add, b.unary(Op::Sqr, b.binary(Op::Sub, x, one)),
                            b.unary(Op::Sqr, b.binary(Op::Sub, y, four)));
  Dag d = b.finish();
  Workspace ws(d);
  Box box{Interval(3.0, 5.0), Interval(3.0, 5.0)};
  forward(d, box, ws);
  EXPECT_TRUE(ws.values[f].contains(4.0));
  EXPECT_TRUE(ws.domain_ok);
  ASSERT_EQ(box[0], Interval(3.0, 5.0));  // before
  ASSERT_TRUE(contract(d, f, Interval(10.0), box, ws));
  // After: the lower end rose from 3 to 4 (1 + 3, both doubles), and not
  // beyond, since x = 4 is a solution.
  EXPECT_LE(box[0].lo(), 4.0) << format_interval(box[0]);
  EXPECT_GE(box[0].lo(), 4.0 - 1e-12) << format_interval(box[0]);
  // The upper end came down from 5 to 1 + sqrt 10 (not a double): it must
  // still contain the real 1 + sqrt 10 (a solution), and be within 1e-12 of it.
  double s_lo = 0, s_hi = 0;
  bracket_c_plus_sqrt(1.0, 10.0, s_lo, s_hi);
  EXPECT_GE(box[0].hi(), s_hi) << format_interval(box[0]);
  EXPECT_LE(box[0].hi(), s_hi + 1e-12) << format_interval(box[0]);
  // y: nothing to remove, and nothing removed.
  EXPECT_EQ(box[1], Interval(3.0, 5.0)) << format_interval(box[1]);
}

TEST(Dag, ReverseAndForwardGradientsEncloseTheDerivative) {
  // f(x, y) = sin(x) * y^2 + x / (1 + y^2) + det([[x, y], [1, x]]).
  DagBuilder b(2);
  const NodeId x = b.variable(0), y = b.variable(1);
  const NodeId one = b.constant(Interval(1.0));
  const NodeId y2 = b.unary(Op::Sqr, y);
  const NodeId t1 = b.binary(Op::Mul, b.unary(Op::Sin, x), y2);
  const NodeId t2 = b.binary(Op::Div, x, b.binary(Op::Add, one, y2));
  const NodeId entries[4] = {x, y, one, x};
  const NodeId t3 = b.det(entries, 2);
  const NodeId f = b.binary(Op::Add, b.binary(Op::Add, t1, t2), t3);
  Dag d = b.finish();
  Workspace ws(d);
  const std::vector<std::uint32_t> vars{0, 1};
  const std::vector<NodeId> all(d.all().begin(), d.all().end());
  const Box box{Interval(0.3, 0.5), Interval(1.0, 1.25)};
  std::vector<Interval> rev;
  reverse_gradient(d, box, ws, all, f, vars, rev);
  forward_gradient(d, box, ws, all, vars);
  const Interval fx = ws.grad[f * 2 + 0], fy = ws.grad[f * 2 + 1];
  ASSERT_TRUE(rev[0].is_bounded() && rev[1].is_bounded());
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 10; ++j) {
      const double px = 0.3 + 0.02 * i, py = 1.0 + 0.025 * j;
      // d/dx = cos x y^2 + 1/(1+y^2) + 2x;  d/dy = 2 y sin x - 2 x y/(1+y^2)^2 - 1.
      const double dx = std::cos(px) * py * py + 1 / (1 + py * py) + 2 * px;
      const double dy = 2 * py * std::sin(px) - 2 * px * py / ((1 + py * py) * (1 + py * py)) - 1;
      EXPECT_TRUE(rev[0].contains(dx)) << px << " " << py;
      EXPECT_TRUE(rev[1].contains(dy)) << px << " " << py;
      EXPECT_TRUE(fx.contains(dx));
      EXPECT_TRUE(fy.contains(dy));
    }
  // Not absurdly wide either.
  EXPECT_LT(rev[0].width(), 3.0);  // true range width 1.12
  EXPECT_LT(rev[1].width(), 3.0);
}

TEST(Dag, GradientsThroughSolveEncloseTheDerivative) {
  // x = solve([[x, y], [1, x]], [1, y]); f = x_1 + 2 x_2 = N / D with
  // N = x - y^2 + 2 x y - 2 and D = x^2 - y (Cramer's rule).
  DagBuilder b(2);
  const NodeId x = b.variable(0), y = b.variable(1);
  const NodeId one = b.constant(Interval(1.0)), two = b.constant(Interval(2.0));
  const NodeId matrix[4] = {x, y, one, x};
  const NodeId rhs[2] = {one, y};
  const std::vector<NodeId> sol = b.solve(matrix, rhs, 2);
  const NodeId f = b.binary(Op::Add, sol[0], b.binary(Op::Mul, two, sol[1]));
  Dag d = b.finish();
  Workspace ws(d);
  const std::vector<std::uint32_t> vars{0, 1};
  const std::vector<NodeId> all(d.all().begin(), d.all().end());
  // A narrow box, so that a wrong sign of any term shows.
  const Box box{Interval(2.1, 2.11), Interval(0.7, 0.71)};
  std::vector<Interval> rev;
  reverse_gradient(d, box, ws, all, f, vars, rev);
  forward_gradient(d, box, ws, all, vars);
  const Interval fx = ws.grad[ws.grad_row[f] * 2 + 0], fy = ws.grad[ws.grad_row[f] * 2 + 1];
  ASSERT_TRUE(rev[0].is_bounded() && rev[1].is_bounded());
  ASSERT_TRUE(fx.is_bounded() && fy.is_bounded());
  double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 20; ++j) {
      const double px = 2.1 + 0.0005 * i, py = 0.7 + 0.0005 * j;
      const double N = px - py * py + 2 * px * py - 2, D = px * px - py;
      const double dx = ((1 + 2 * py) * D - N * 2 * px) / (D * D);
      const double dy = ((2 * px - 2 * py) * D + N) / (D * D);
      lo_x = std::min(lo_x, dx), hi_x = std::max(hi_x, dx);
      lo_y = std::min(lo_y, dy), hi_y = std::max(hi_y, dy);
      EXPECT_TRUE(rev[0].contains(dx)) << px << " " << py;
      EXPECT_TRUE(rev[1].contains(dy)) << px << " " << py;
      EXPECT_TRUE(fx.contains(dx)) << px << " " << py;
      EXPECT_TRUE(fy.contains(dy)) << px << " " << py;
    }
  // Useful, not merely bounded: within a few times the true range (forward
  // mode carries every variable through A^-1 and is the wider).
  EXPECT_LT(rev[0].width(), 4 * (hi_x - lo_x) + 1e-3) << format_interval(rev[0]);
  EXPECT_LT(rev[1].width(), 4 * (hi_y - lo_y) + 1e-3) << format_interval(rev[1]);
  EXPECT_LT(fx.width(), 6 * (hi_x - lo_x) + 1e-3) << format_interval(fx);
  EXPECT_LT(fy.width(), 6 * (hi_y - lo_y) + 1e-3) << format_interval(fy);
}

TEST(Dag, OperatorTableNamesAndKinds) {
  EXPECT_STREQ(op_name(Op::Add), "+");
  EXPECT_STREQ(op_name(Op::Pown), "^");
  EXPECT_STREQ(op_name(Op::Atan2), "atan2");
  EXPECT_STREQ(op_name(static_cast<Op>(kOpCount)), "?");
  EXPECT_EQ(op_arity(Op::Var), 0);
  EXPECT_EQ(op_arity(Op::Sqrt), 1);
  EXPECT_EQ(op_arity(Op::Pown), 1);
  EXPECT_EQ(op_arity(Op::Pick), 1);
  EXPECT_EQ(op_arity(Op::Max), 2);
  EXPECT_EQ(op_arity(Op::Solve), -1);
  // The spec language's functions are looked up by name in the table; the
  // operators with their own syntax are not functions.
  EXPECT_EQ(function_op("sin"), Op::Sin);
  EXPECT_EQ(function_op("sqr"), Op::Sqr);
  EXPECT_EQ(function_op("atan2"), Op::Atan2);
  EXPECT_EQ(function_op("min"), Op::Min);
  EXPECT_EQ(op_spelling(Op::Min), Spelling::Fold);
  for (const char* f : {"neg", "+", "^", "const", "var", "det", "solve", "pick", "sinus"})
    EXPECT_FALSE(function_op(f).has_value()) << f;
  // Every operator has one kind-consistent entry.
  for (unsigned i = 0; i < kOpCount; ++i) {
    const Op op = static_cast<Op>(i);
    EXPECT_NE(std::string(op_name(op)), "?");
    if (const auto f = function_op(op_name(op))) {
      EXPECT_EQ(*f, op);
    }
  }
  DagBuilder b(1);
  const NodeId x = b.variable(0);
  EXPECT_THROW(b.unary(Op::Add, x), std::invalid_argument);
  EXPECT_THROW(b.unary(Op::Pown, x), std::invalid_argument);
  EXPECT_THROW(b.binary(Op::Sin, x, x), std::invalid_argument);
  EXPECT_THROW(b.unary(static_cast<Op>(kOpCount), x), std::invalid_argument);
}

TEST(Dag, AWorkspaceOfAnotherDagIsRefused) {
  // Two Dags of the same size and variables: only the one the workspace was
  // made for (or a copy, or the same Dag moved) may be evaluated into it.
  auto build = [](Op op) {
    DagBuilder b(1);
    b.unary(op, b.variable(0));
    return b.finish();
  };
  Dag mine = build(Op::Sin), other = build(Op::Cos);
  ASSERT_EQ(mine.size(), other.size());
  EXPECT_NE(mine.id(), other.id());
  Workspace ws(mine);
  EXPECT_TRUE(ws.fits(mine));
  EXPECT_FALSE(ws.fits(other));
  const Box box{Interval(0.0, 1.0)};
  const NodeId root = 1;
  const std::vector<NodeId> c = cone(other, std::span<const NodeId>(&root, 1));
  const std::vector<std::uint32_t> vars{0};
  const double x[] = {0.5};
  std::vector<Interval> g;
  Box b = box;
  EXPECT_THROW(forward(other, box, ws), std::invalid_argument);
  EXPECT_THROW(forward(other, box, ws, c), std::invalid_argument);
  EXPECT_THROW(contract(other, root, Interval(0.0), b, ws), std::invalid_argument);
  EXPECT_THROW(contract(other, root, Interval(0.0), b, ws, c), std::invalid_argument);
  EXPECT_THROW(forward_gradient(other, box, ws), std::invalid_argument);
  EXPECT_THROW(forward_gradient(other, box, ws, c, vars), std::invalid_argument);
  EXPECT_THROW(reverse_gradient(other, box, ws, c, root, vars, g), std::invalid_argument);
  EXPECT_THROW(forward_point(other, x, ws), std::invalid_argument);
  EXPECT_THROW(forward_point(other, x, ws, c), std::invalid_argument);
  EXPECT_EQ(b, box);  // nothing was touched
  // A larger Dag, and a default-constructed one, are refused too.
  DagBuilder big(1);
  big.binary(Op::Add, big.unary(Op::Sin, big.variable(0)), big.constant(Interval(1.0)));
  const Dag larger = big.finish();
  EXPECT_THROW(forward(larger, box, ws), std::invalid_argument);
  EXPECT_THROW(forward(Dag{}, Box{}, ws), std::invalid_argument);
  // The Dag it was made for: also after a move (as inside a Problem) and in a copy.
  EXPECT_NO_THROW(forward(mine, box, ws));
  const Dag moved = std::move(mine);
  EXPECT_TRUE(ws.fits(moved));
  EXPECT_NO_THROW(forward(moved, box, ws));
  const Dag copy = moved;
  EXPECT_NO_THROW(forward(copy, box, ws));
  EXPECT_NO_THROW(contract(copy, root, Interval(0.0, 0.5), b, ws));
  EXPECT_NO_THROW(forward_point(copy, x, ws));
  EXPECT_NEAR(ws.point[root], std::sin(0.5), 1e-15);
}
