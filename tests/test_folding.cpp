// Constant folding keeps domain information: an operation on constants is
// folded only when its arguments lie entirely inside its domain; certainly
// undefined constants become empty, possibly undefined ones stay unfolded
// (so that evaluation flags them). Also: the builder's node limit, indexing
// the 1-vector that solve returns for n = 1, and huge integer powers.
#include "core/dag.hpp"
#include "parser/spec.hpp"
#include "verifier/verifier.hpp"

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <chrono>
#include <string>

using namespace ivm;

namespace {

Problem compile(const std::string& text) { return compile_spec(text, "t.ivm"); }

std::string with_expr(const std::string& expr) {
  return "time T in [0, 1];\nconstraints\n  c: " + expr + " + T <= 5;\n";
}

// Evaluates constraint 0's expression over the whole domain.
struct Eval {
  Interval value;
  bool domain_ok = true;
};
Eval eval_constraint(const Problem& p) {
  Workspace ws(p.dag);
  forward(p.dag, p.domain(), ws);
  return {ws.values[p.constraints.at(0).expr], ws.domain_ok};
}

std::string spec_error(const std::string& text) {
  try {
    compile(text);
  } catch (const SpecError& e) {
    return e.format();
  }
  return "(no error)";
}

}  // namespace

// The real value of the argument may lie outside the domain (its enclosure
// straddles the boundary): nothing may be proven, so the evaluation must flag
// the domain (before the fix these folded into ordinary constants).
TEST(Folding, PossiblyUndefinedConstantsAreNotFolded) {
  for (const std::string e : {"sqrt(0.3 - 3*0.1 - 1e-20)", "0*tan(pi/2)", "atan2(0.3 - 3*0.1, 0.3 - 3*0.1)",
                              "asin(1 + 1e-20)", "acos(-1 - 1e-20)", "(0.3 - 3*0.1)^-2", "log(0.3 - 3*0.1)",
                              "1/(0.3 - 3*0.1)", "pow(0.3 - 3*0.1, 2)", "0*sqrt(0.3 - 3*0.1)",
                              "0*log(0.3 - 3*0.1) + 0", "min(1, sqrt(0.3 - 3*0.1))", "abs(1/(0.3 - 3*0.1))",
                              "sign(log(0.3 - 3*0.1))", "(1/(0.3 - 3*0.1))^0", "det([[1, 1], [1, sqrt(0.3 - 3*0.1)]])"}) {
    const Problem p = compile(with_expr(e));
    const Eval r = eval_constraint(p);
    EXPECT_FALSE(r.domain_ok) << e << " evaluates to " << format_interval(r.value);
  }
}

// Entirely outside the domain: certainly undefined, an empty constant, and
// empty propagates through every operation up to the constraint.
TEST(Folding, CertainlyUndefinedConstantsAreEmpty) {
  for (const std::string e : {"0*(1/0)", "pow(-2, 2)", "pow(0, -1)", "pow(0, 0)", "sqrt(-1)", "log(0)", "log(-1e-300)",
                              "asin(1.5)", "acos(-2)", "atan2(0, 0)", "0^-1", "(-1 + 1)^-3", "0*sqrt(-1)",
                              "min(sqrt(-1), 1)", "max(2, log(-1))", "sign(sqrt(-1))", "abs(log(-1))",
                              "-sqrt(-1)", "(sqrt(-1))^0", "(sqrt(-1))^2", "(sqrt(-1))^3", "sqr(sqrt(-1))",
                              "exp(sqrt(-1))", "sin(sqrt(-1))", "cos(sqrt(-1))", "tan(sqrt(-1))", "atan(sqrt(-1))",
                              "atan2(sqrt(-1), 1)", "pow(2, sqrt(-1))", "1 - sqrt(-1)", "sqrt(-1)/2", "2/sqrt(-1)",
                              "det([[1, 2], [3, sqrt(-1)]])", "solve([[1, 0], [0, 1]], [1, sqrt(-1)])[1]",
                              "solve([[sqrt(-1)]], [1])[1]", "norm([1, sqrt(-1)])", "dot([1, 2], [sqrt(-1), 1])",
                              "0*sqrt(-1)*T", "T*0*(1/0)"}) {
    const Problem p = compile(with_expr(e));
    const Eval r = eval_constraint(p);
    EXPECT_TRUE(r.value.is_empty()) << e << " evaluates to " << format_interval(r.value);
    EXPECT_FALSE(r.domain_ok) << e;
  }
}

// Inside the domain: folded as before.
TEST(Folding, DefinedConstantsStillFold) {
  for (const std::string e : {"sqrt(2)", "log(0.5)", "asin(1)", "acos(-1)", "atan2(0, -1)", "atan2(1, 0)",
                              "pow(0, 2)", "pow(2, 0.5)", "2^-2", "0^0", "0^3", "1/3", "tan(1)", "0*T"}) {
    const Problem p = compile(with_expr(e));
    const Eval r = eval_constraint(p);
    EXPECT_TRUE(r.domain_ok) << e;
    EXPECT_FALSE(r.value.is_empty()) << e;
  }
  const Problem p = compile(with_expr("sqrt(2)"));
  // sqrt(2) + T: the sum of a folded constant and the variable.
  const Node& sum = p.dag.node(p.constraints[0].expr);
  ASSERT_EQ(sum.op, Op::Add);
  EXPECT_TRUE(p.dag.constant(sum.a) != nullptr || p.dag.constant(sum.b) != nullptr);
}

TEST(Folding, BuilderPropagatesEmpty) {
  DagBuilder b(1);
  const NodeId e = b.constant(Interval::empty());
  const NodeId x = b.variable(0);
  EXPECT_EQ(b.constant(Interval::empty()), e);  // empty constants are one node
  for (Op op : {Op::Neg, Op::Sqr, Op::Sqrt, Op::Exp, Op::Log, Op::Sin, Op::Cos, Op::Tan, Op::Asin, Op::Acos,
                Op::Atan, Op::Abs, Op::Sign})
    EXPECT_TRUE(b.is_empty_constant(b.unary(op, e))) << op_name(op);
  for (Op op : {Op::Add, Op::Sub, Op::Mul, Op::Div, Op::Atan2, Op::Min, Op::Max, Op::Pow}) {
    EXPECT_TRUE(b.is_empty_constant(b.binary(op, e, x))) << op_name(op);
    EXPECT_TRUE(b.is_empty_constant(b.binary(op, x, e))) << op_name(op);
    EXPECT_TRUE(b.is_empty_constant(b.binary(op, e, b.constant(Interval(0.0))))) << op_name(op);
  }
  for (int k : {-3, -2, -1, 0, 1, 2, 3, 999999})
    EXPECT_TRUE(b.is_empty_constant(b.pown(e, k))) << k;
  const NodeId one = b.constant(Interval(1.0));
  const NodeId m[] = {one, x, e, one};
  EXPECT_TRUE(b.is_empty_constant(b.det(m, 2)));
  const NodeId rhs[] = {one, one};
  for (NodeId c : b.solve(m, rhs, 2)) EXPECT_TRUE(b.is_empty_constant(c));
  // Entirely outside the domain: empty; partly: the node is kept.
  const NodeId zero = b.constant(Interval(0.0)), around0 = b.constant(Interval(-1e-17, 1e-17));
  EXPECT_TRUE(b.is_empty_constant(b.binary(Op::Div, one, zero)));
  EXPECT_TRUE(b.is_empty_constant(b.pown(zero, -2)));
  EXPECT_TRUE(b.is_empty_constant(b.binary(Op::Atan2, zero, zero)));
  EXPECT_TRUE(b.is_empty_constant(b.unary(Op::Sqrt, b.constant(Interval(-2.0, -1.0)))));
  EXPECT_EQ(b.node(b.binary(Op::Div, one, around0)).op, Op::Div);
  EXPECT_EQ(b.node(b.pown(around0, -1)).op, Op::Pown);
  EXPECT_EQ(b.node(b.unary(Op::Log, around0)).op, Op::Log);
  EXPECT_EQ(b.node(b.binary(Op::Atan2, around0, around0)).op, Op::Atan2);
  EXPECT_FALSE(b.depends_on_variables(b.unary(Op::Log, around0)));
  EXPECT_TRUE(b.depends_on_variables(b.binary(Op::Add, x, one)));
}

TEST(Folding, ConstantsSection) {
  // Certainly undefined: bad input, at its line.
  const std::string err = spec_error("constants\n  c = sqrt(-1);\nconstraints\n  c + T <= 2;\n");
  EXPECT_NE(err.find("t.ivm:2:7: error: constant 'c' is undefined"), std::string::npos) << err;
  const std::string err2 = spec_error("constants\n  v = [1, 0*(1/0)];\nconstraints\n  v[1] + T <= 2;\n");
  EXPECT_NE(err2.find("t.ivm:2:7: error: constant 'v' is undefined (component 2)"), std::string::npos) << err2;
  // Possibly undefined: accepted, unfolded, and flagged at evaluation.
  const Problem p = compile("constants\n  c = sqrt(0.3 - 3*0.1 - 1e-20);\nconstraints\n  c + T <= 2;\n");
  EXPECT_FALSE(eval_constraint(p).domain_ok);
  // Still no variables in constants.
  const std::string err3 = spec_error("constants\n  c = T;\nconstraints\n  c <= 2;\n");
  EXPECT_NE(err3.find("a constant must not depend on time"), std::string::npos) << err3;
  const std::string err4 = spec_error("constants\n  c = log(0.3 - 3*0.1) + T;\nconstraints\n  c <= 2;\n");
  EXPECT_NE(err4.find("a constant must not depend on time"), std::string::npos) << err4;
}

TEST(Folding, DomainBoundsMustBeKnownConstants) {
  const std::string err = spec_error("uncertain\n  u in [0, sqrt(0.3 - 3*0.1 - 1e-20)];\nconstraints\n  u + T <= 2;\n");
  EXPECT_NE(err.find("t.ivm:2:12: error: this bound may be undefined"), std::string::npos) << err;
  const std::string err2 = spec_error("uncertain\n  u = 1 +- log(0.3 - 3*0.1);\nconstraints\n  u + T <= 2;\n");
  EXPECT_NE(err2.find("t.ivm:2:12: error: this bound may be undefined"), std::string::npos) << err2;
  const std::string err3 = spec_error("uncertain\n  u in [sqrt(-1), 1];\nconstraints\n  u + T <= 2;\n");
  EXPECT_NE(err3.find("t.ivm:2:9: error: this bound is undefined"), std::string::npos) << err3;
  const std::string err4 = spec_error("time s in [0, 1/(0.3 - 3*0.1)];\nconstraints\n  s <= 2;\n");
  EXPECT_NE(err4.find("this bound may be undefined"), std::string::npos) << err4;
}

// The verifier never calls such constraints safe (short budget: unknown at best).
TEST(Folding, VerifierDoesNotProvePossiblyUndefined) {
  for (const std::string e : {"sqrt(0.3 - 3*0.1 - 1e-20)", "0*tan(pi/2)", "log(0.3 - 3*0.1)", "asin(1 + 1e-20)",
                              "atan2(0.3 - 3*0.1, 0.3 - 3*0.1)", "0*(1/0)", "pow(-2, 2)", "(0.3 - 3*0.1)^-2"}) {
    const Problem p = compile(with_expr(e));
    VerifyOptions o;
    o.threads = 1;
    o.max_boxes_per_constraint = 20000;
    const VerifyReport r = verify(p, o);
    EXPECT_NE(r.verdict, Verdict::Safe) << e;
  }
}

TEST(NodeLimit, BuilderThrowsWhenCreatingTooManyNodes) {
  DagBuilder b(1);
  b.set_max_nodes(10);
  NodeId s = b.variable(0);
  const NodeId x = s;
  EXPECT_THROW(
      {
        for (int i = 0; i < 100; ++i) s = b.binary(Op::Add, s, x);
      },
      NodeLimitError);
  EXPECT_EQ(b.size(), 10u);
  // Existing nodes are still found (no new node).
  EXPECT_EQ(b.variable(0), x);
}

// A short chain of products of a 6x6 symbolic matrix expands to millions of
// nodes: it must stop at the node limit with a message at that expression,
// quickly and within bounded memory (it reached 4.4 GB before).
TEST(NodeLimit, MatrixProductChainFailsFastWithBoundedMemory) {
  std::string text = "uncertain\n";
  std::string rows;
  for (int i = 0; i < 6; ++i) {
    rows += i ? ", [" : "[";
    for (int j = 0; j < 6; ++j) {
      const std::string n = "m" + std::to_string(i) + std::to_string(j);
      text += "  " + n + " in [-1, 1];\n";
      rows += (j ? ", " : "") + n;
    }
    rows += "]";
  }
  text += "let\n  M = [" + rows + "];\n";  // lines 38, 39
  text += "  A = M*M*M*M*M*M*M*M*M*M;\n";
  // Each product of two 6x6 matrices makes 396 new nodes: this is about 4.8
  // million of them.
  std::string chain = "A";
  for (int i = 0; i < 12000; ++i) chain += "*A";
  text += "  P = " + chain + ";\n";  // line 41
  text += "constraints\n  c: P[1, 1] <= 5;\n";
  EXPECT_LT(text.size(), 30000u);
  rusage before{};
  getrusage(RUSAGE_SELF, &before);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string err = spec_error(text);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage after{};
  getrusage(RUSAGE_SELF, &after);
  EXPECT_NE(err.find("t.ivm:41:7: error: the spec is too large (more than"), std::string::npos) << err;
  EXPECT_NE(err.find("distinct expression nodes)"), std::string::npos) << err;
  EXPECT_LT(seconds, 120.0);
  // ru_maxrss is in KB; the limit keeps the builder under about 700 MB (more
  // under AddressSanitizer, hence the margin).
  EXPECT_LT(after.ru_maxrss, 2'500'000L) << "before: " << before.ru_maxrss;
}

TEST(Solve, OneByOneResultIsAVector) {
  const Problem p = compile("constraints\n  c: solve([[T + 2]], [1])[1] <= 1;\n  d: solve([[2]], [1])[1, 1] + T <= 2;\n");
  ASSERT_EQ(p.constraints.size(), 2u);
  Workspace ws(p.dag);
  forward(p.dag, p.domain(), ws);
  const Interval v = ws.values[p.constraints[0].expr];
  EXPECT_TRUE(v.contains(0.5) && v.contains(1.0 / 3.0)) << format_interval(v);
  const std::string err = spec_error("constraints\n  c: solve([[T + 2]], [1])[2] <= 1;\n");
  EXPECT_NE(err.find("index 2 out of range 1..1 (indexing a 1-vector)"), std::string::npos) << err;
  // A 1-vector is still usable as a scalar.
  EXPECT_NO_THROW(compile("constraints\n  c: solve([[T + 2]], [1]) + 1 <= 2;\n  d: 2*solve([[3]], [T])[1] <= 1;\n"));
  // Other scalars are not vectors.
  const std::string err2 = spec_error("constraints\n  c: det([[T]])[1] <= 1;\n");
  EXPECT_NE(err2.find("indexing a scalar"), std::string::npos) << err2;
}

TEST(Pown, HugeExponentIsFast) {
  // (sin^2 + cos^2)^999999 took about 45 minutes (linear powering in the
  // backward projection).
  const Problem p = compile(
      "constraints\n  c: (sin(T)^2 + cos(T)^2)^999999 <= 1.0001;\n  d: (sin(T)^2 + cos(T)^2)^-999999 <= 1.0001;\n");
  VerifyOptions o;
  o.threads = 1;
  o.max_boxes_per_constraint = 20000;
  const auto t0 = std::chrono::steady_clock::now();
  const VerifyReport r = verify(p, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(r.verdict, Verdict::Violated);
  EXPECT_LT(seconds, 60.0);
}
