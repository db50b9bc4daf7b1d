// Differential fuzzer of the verifier.
//
// Random spec files are generated as TEXT (so the parser and the compiler are
// exercised too), compiled with compile_spec and verified; every verdict is
// then compared with an oracle computed here, independently of the tool:
// the expression trees are evaluated in MPFR (200 bits) interval arithmetic,
// with outward rounding, at many points of the domain (all corners, a time
// grid, random points; the ends of a domain are the exact reals its decimals
// spell). A decimal literal is the real it spells (mpfr_strtofr, both ways).
//
// A question fails when
//  (1) the verifier says `safe` and the oracle certifies, at one sampled
//      point, a violation (or an expression certainly undefined there);
//  (2) it says `violated` and its witness, re-checked in MPFR, is a point
//      where the constraint certainly holds, lies outside the domain or is
//      not a point; for `!= 0` a sign-change witness must be a certified sign
//      change, and bisecting between its two points must end at a zero, an
//      undefined point or a possible pole (not at a jump of a defined
//      expression such as sign() or atan2 across its branch cut);
//  (3) anything throws.
// `unknown` is always acceptable; its share is printed.
//
// Deterministic (fixed seed) and bounded by a number of questions.
// Environment: IVM_DIFF_QUESTIONS (default 3000, 600 under the sanitizers),
// IVM_DIFF_SECONDS (a time limit besides, none by default), IVM_DIFF_SEED,
// IVM_DIFF_SHOW (failures printed, shortest specs first; default 25). Each spec k
// is generated from seed + k alone, so a failure prints the seed that
// reproduces it by itself: IVM_DIFF_SEED=<that> IVM_DIFF_QUESTIONS=1.
//
// The oracle and the generator live in tests/support: differential_evaluator
// (MPFR intervals, expression trees), differential_spec (specs, questions,
// sample points), differential_generator (random specs) and
// differential_judge (running and judging a spec, the tally).
#include "support/differential_generator.hpp"
#include "support/differential_judge.hpp"
#include "support/differential_spec.hpp"
#include "support/test_support.hpp"
#include "verifier/verifier.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

using namespace ivm::test::differential;
using ivm::test::Random;

namespace {

// A fixed number of questions, so that what CI covers does not depend on the
// machine's speed (about 35 s in Release here, fewer under the sanitizers,
// which run some five times slower); longer runs on demand.
constexpr std::size_t kDefaultQuestions = ivm::test::kSanitized ? 600 : 3000;

}  // namespace

TEST(VerifyDifferential, RandomSpecsAgreeWithTheMpfrOracle) {
  const std::uint64_t seed = std::stoull(env_or("IVM_DIFF_SEED", "20240611"));
  // No time limit unless asked (IVM_DIFF_SECONDS): the count decides.
  const double seconds = std::stod(env_or("IVM_DIFF_SECONDS", "1e300"));
  const std::size_t max_questions = std::stoull(env_or("IVM_DIFF_QUESTIONS", std::to_string(kDefaultQuestions)));
  Tally t;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  for (std::uint64_t k = 0; t.questions < max_questions && elapsed() < seconds; ++k) {
    Random r(seed + k);
    Spec s;
    try {
      s = random_spec(r);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "the generator failed at seed " << seed + k << ": " << e.what();
      break;
    }
    run_spec(s, seed + k, r, t);
    if (t.failures.size() >= 200) break;  // enough to read
  }
  print_summary(t, elapsed(), seed);
  report_failures(t);
  EXPECT_GT(t.questions, 0u);
}

// ---------------------------------------------------------------------------
// Explicit regression cases: each through the same oracle, with the verdict
// a correct verifier must reach on these easy questions.

namespace {

enum class Expect { Safe, Violated, NotSafe, NotViolated };

struct Case {
  std::string name;
  std::function<Spec()> make;
  Expect expect;
};

// One variable v with domain [0, 1] of the given kind, one constraint.
Spec one_var(ivm::VarKind kind, Form f, const std::string& a, const std::string& b = "") {
  Spec s;
  if (kind == ivm::VarKind::Time) s.declare("T", kind, "0", "1", false);
  else {
    s.declare("T", ivm::VarKind::Time, "0", "1", false);
    s.declare(kind == ivm::VarKind::Free ? "f" : "u", kind, "0", "1", false);
  }
  const int v = s.ar.var(static_cast<int>(s.vars.size()) - 1);
  const int la = literal_node(s.ar, a);
  s.constrain(f, v, la, b.empty() ? -1 : literal_node(s.ar, b));
  return s;
}

void run_case(const std::string& name, const Spec& s, Expect expect) {
  Tally t;
  Random r(1);
  std::vector<ivm::Verdict> verdicts;
  run_spec(s, 0, r, t, &verdicts);
  for (const auto& f : t.failures) ADD_FAILURE() << name << ": " << f.second;
  ASSERT_EQ(t.rejected, 0u) << name << ": " << (t.rejections.empty() ? "" : t.rejections[0]);
  ASSERT_EQ(verdicts.size(), 1u) << name;
  const ivm::Verdict v = verdicts[0];
  const std::string text = s.text();
  switch (expect) {
    case Expect::Safe: EXPECT_STREQ(verdict_name(v), "safe") << name << "\n" << text; break;
    case Expect::Violated: EXPECT_STREQ(verdict_name(v), "violated") << name << "\n" << text; break;
    case Expect::NotSafe: EXPECT_STRNE(verdict_name(v), "safe") << name << "\n" << text; break;
    case Expect::NotViolated: EXPECT_STRNE(verdict_name(v), "violated") << name << "\n" << text; break;
  }
}

}  // namespace

TEST(VerifyDifferential, LowerUpperStrictConstantLeftInAndTwoSidedMatrix) {
  using ivm::VarKind;
  struct Row { Form f; const char* a; const char* b; Expect e; };
  const std::vector<Row> rows = {
      // lower bounds
      {Form::Ge, "0.01", "", Expect::Violated}, {Form::Ge, "0", "", Expect::Safe}, {Form::Ge, "-0.01", "", Expect::Safe},
      {Form::Gt, "0", "", Expect::Violated}, {Form::Gt, "-0.01", "", Expect::Safe}, {Form::Gt, "0.5", "", Expect::Violated},
      {Form::CLe, "0.01", "", Expect::Violated}, {Form::CLe, "-0.01", "", Expect::Safe},
      {Form::CLt, "0", "", Expect::Violated}, {Form::CLt, "-0.01", "", Expect::Safe},
      // upper bounds
      {Form::Le, "0.99", "", Expect::Violated}, {Form::Le, "1", "", Expect::Safe}, {Form::Le, "1.01", "", Expect::Safe},
      {Form::Lt, "1", "", Expect::Violated}, {Form::Lt, "1.01", "", Expect::Safe}, {Form::Lt, "0.5", "", Expect::Violated},
      {Form::CGe, "0.99", "", Expect::Violated}, {Form::CGe, "1.01", "", Expect::Safe},
      {Form::CGt, "1", "", Expect::Violated}, {Form::CGt, "1.01", "", Expect::Safe},
      // in [..]
      {Form::In, "0.01", "1", Expect::Violated}, {Form::In, "0", "0.99", Expect::Violated}, {Form::In, "0", "1", Expect::Safe},
      {Form::In, "-1", "2", Expect::Safe},
      // two-sided, both directions
      {Form::Two, "0.01", "2", Expect::Violated}, {Form::Two, "-1", "0.99", Expect::Violated}, {Form::Two, "0", "1", Expect::Safe},
      {Form::TwoLt, "0", "2", Expect::Violated}, {Form::TwoLt, "-1", "1", Expect::Violated}, {Form::TwoLt, "-1", "2", Expect::Safe},
      {Form::TwoLtLe, "0", "1", Expect::Violated}, {Form::TwoLeLt, "0", "1", Expect::Violated},
      {Form::TwoLtLe, "-0.5", "1", Expect::Safe}, {Form::TwoLeLt, "0", "1.5", Expect::Safe},
      {Form::Rev, "0.01", "2", Expect::Violated}, {Form::Rev, "-1", "0.99", Expect::Violated}, {Form::Rev, "0", "1", Expect::Safe},
      {Form::RevGt, "0", "2", Expect::Violated}, {Form::RevGt, "-1", "1", Expect::Violated}, {Form::RevGt, "-1", "2", Expect::Safe},
  };
  for (VarKind kind : {VarKind::Time, VarKind::Uncertain, VarKind::Free})
    for (const Row& row : rows) {
      const Spec s = one_var(kind, row.f, row.a, row.b);
      run_case(std::string(kind == VarKind::Time ? "time" : kind == VarKind::Free ? "free" : "uncertain") + " " +
                   kFormName[static_cast<int>(row.f)] + " " + row.a + " " + row.b,
               s, row.e);
    }
}

TEST(VerifyDifferential, MinimalLowerBoundAndEndpointRegressions) {
  // time T in [0, 1]; T >= 0.01 (the monotonicity step used to pin T at the
  // wrong end for a lower bound and call this safe).
  run_case("T >= 0.01", one_var(ivm::VarKind::Time, Form::Ge, "0.01"), Expect::Violated);
  run_case("u >= 0.01", one_var(ivm::VarKind::Uncertain, Form::Ge, "0.01"), Expect::Violated);
  run_case("0.01 <= T <= 2", one_var(ivm::VarKind::Time, Form::Two, "0.01", "2"), Expect::Violated);
  run_case("T <= 0.99", one_var(ivm::VarKind::Time, Form::Le, "0.99"), Expect::Violated);
  {
    Spec s;  // log(T + 1e-60) >= -100: log(1e-60) = -138.2 at T = 0
    s.declare("T", ivm::VarKind::Time, "0", "1", false);
    s.constrain(Form::Ge, s.ar.un(Fn::Log, s.ar.bin(K::Add, s.ar.var(0), s.ar.lit("1e-60"))), s.ar.neg(s.ar.lit("100")));
    run_case("log(T + 1e-60) >= -100", s, Expect::Violated);
  }
  {
    Spec s;  // a time range that is not [0, 1]
    s.declare("s", ivm::VarKind::Time, "2", "3", false);
    s.constrain(Form::Ge, s.ar.var(0), s.ar.lit("2.01"));
    run_case("time s in [2, 3]; s >= 2.01", s, Expect::Violated);
  }
  {
    Spec s;  // a tolerance corner: T + u >= 0.01 with u in [0, 1], T in [0, 1]
    s.declare("T", ivm::VarKind::Time, "0", "1", false);
    s.declare("u", ivm::VarKind::Uncertain, "0", "1", false);
    s.constrain(Form::Ge, s.ar.bin(K::Add, s.ar.var(0), s.ar.var(1)), s.ar.lit("0.01"));
    run_case("T + u >= 0.01", s, Expect::Violated);
  }
  {
    Spec s;  // T - u >= -0.99: broken at T = 0, u = 1
    s.declare("T", ivm::VarKind::Time, "0", "1", false);
    s.declare("u", ivm::VarKind::Uncertain, "0.5", "0.5", true);  // u = 0.5 +- 0.5
    s.constrain(Form::Ge, s.ar.bin(K::Sub, s.ar.var(0), s.ar.var(1)), s.ar.neg(s.ar.lit("0.99")));
    run_case("T - u >= -0.99", s, Expect::Violated);
  }
  {
    Spec s;  // inside: sqr(T - 0.5) >= 0.01 is broken around T = 0.5
    s.declare("T", ivm::VarKind::Time, "0", "1", false);
    s.constrain(Form::Ge, s.ar.un(Fn::Sqr, s.ar.bin(K::Sub, s.ar.var(0), s.ar.lit("0.5"))), s.ar.lit("0.01"));
    run_case("sqr(T - 0.5) >= 0.01", s, Expect::Violated);
  }
  {
    Spec s;  // inside: sin(pi T) <= 0.99
    s.declare("T", ivm::VarKind::Time, "0", "1", false);
    s.constrain(Form::Le, s.ar.un(Fn::Sin, s.ar.bin(K::Mul, s.ar.pi(), s.ar.var(0))), s.ar.lit("0.99"));
    run_case("sin(pi*T) <= 0.99", s, Expect::Violated);
  }
  {
    Spec s;  // a bound that depends on the variables: T <= u + 0.5 broken at T = 1, u = 0
    s.declare("T", ivm::VarKind::Time, "0", "1", false);
    s.declare("u", ivm::VarKind::Uncertain, "0", "0.25", false);
    s.constrain(Form::Le, s.ar.var(0), s.ar.bin(K::Add, s.ar.var(1), s.ar.lit("0.5")));
    run_case("T <= u + 0.5", s, Expect::Violated);
  }
  {
    Spec s;  // and a lower one: T >= u - 0.1 broken at T = 0, u = 0.25
    s.declare("T", ivm::VarKind::Time, "0", "1", false);
    s.declare("u", ivm::VarKind::Uncertain, "0", "0.25", false);
    s.constrain(Form::Ge, s.ar.var(0), s.ar.bin(K::Sub, s.ar.var(1), s.ar.lit("0.1")));
    run_case("T >= u - 0.1", s, Expect::Violated);
  }
}

TEST(VerifyDifferential, NotZeroZerosSignChangesAndJumps) {
  auto spec = [](const std::function<int(Arena&)>& e, Form f = Form::NeZero) {
    Spec s;
    s.declare("T", ivm::VarKind::Time, "0", "1", false);
    s.constrain(f, e(s.ar), -1);
    return s;
  };
  // A zero at a double, and a sign change around a non-double zero.
  run_case("T - 0.5 != 0", spec([](Arena& a) { return a.bin(K::Sub, a.var(0), a.lit("0.5")); }), Expect::Violated);
  run_case("T - 0.3 != 0", spec([](Arena& a) { return a.bin(K::Sub, a.var(0), a.lit("0.3")); }), Expect::Violated);
  run_case("T + 1 != 0", spec([](Arena& a) { return a.bin(K::Add, a.var(0), a.lit("1")); }), Expect::Safe);
  // Undefined at a point of the domain: violated.
  run_case("1/(T - 0.5) != 0", spec([](Arena& a) { return a.bin(K::Div, a.lit("1"), a.bin(K::Sub, a.var(0), a.lit("0.5"))); }),
           Expect::NotSafe);
  // Sign changes without a zero: jumps of defined expressions.
  run_case("sign(T - 0.3) + 0.5 != 0",
           spec([](Arena& a) { return a.bin(K::Add, a.un(Fn::Sign, a.bin(K::Sub, a.var(0), a.lit("0.3"))), a.lit("0.5")); }),
           Expect::NotViolated);
  run_case("atan2(T - 0.3, -1) != 0",
           spec([](Arena& a) { return a.bin(K::Atan2, a.bin(K::Sub, a.var(0), a.lit("0.3")), a.neg(a.lit("1"))); }),
           Expect::NotViolated);
}
