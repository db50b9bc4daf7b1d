// End-to-end soundness tests of `ivmotion verify`: each test is one way the
// tool once lied (called an unsafe trajectory safe, or reported a witness or a
// range that does not hold) or broke (crash, hang, unparsable JSON). The truth
// of every case is argued next to it, and whatever the tool reports as a
// witness is re-checked here, exactly or in MPFR, never with the tool's own
// arithmetic. No test depends on timing: verdicts, exit codes and bounded
// options (--max-boxes) only.
//
// The helpers (a verify run and its report, JSON ranges, MPFR comparisons,
// runs under a memory limit) are in tests/support/soundness_checks.hpp.
#include "support/soundness_checks.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <mpfr.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <regex>
#include <string>
#include <vector>

using namespace ivm::test::soundness;
using ivm::test::run_ivmotion;
using ivm::test::write_temp;
using nlohmann::json;

// ---------------------------------------------------------------------------
// 1. Lower bounds. A lower bound is broken where the expression is smallest;
// for these the minimum is at T = 0 (or u = 0), the lower end of the domain,
// so a verifier that only looked at upper ends or at interior points would
// call them safe. The whole-run range is an enclosure of the expression over
// the domain: it must contain the true range.
// ---------------------------------------------------------------------------

TEST(SoundnessE2E, LowerBoundOnTimeIsViolatedAtTheStart) {
  // T >= 0.01 fails for every T in [0, 0.01): violated.
  const Report r = run_verify("lower_t.ivm", "time T in [0, 1];\nconstraints\n  c: T >= 0.01;\n");
  ASSERT_TRUE(r.has_json()) << dump(r);
  EXPECT_EQ(r.exit_code, 1) << dump(r);
  ASSERT_EQ(r.c()["verdict"], "violated") << dump(r);
  const double t = number(r.c()["witness"]["T"]);
  EXPECT_GE(t, 0.0);
  EXPECT_LT(cmp_decimal(t, "0.01"), 0) << "witness T = " << show_ld(t) << " does not break T >= 0.01";
  EXPECT_EQ(r.c()["bound"], "lower");
  // The expression is T: its enclosure over the run holds [0, 1].
  EXPECT_TRUE(range_contains(r.c()["range"], 0, 1)) << r.c()["range"].dump();
}

TEST(SoundnessE2E, LowerBoundOnAnUncertainIsViolatedAtItsLowerEnd) {
  // u >= 0.01 fails for every u in [0, 0.01), whatever T is.
  const Report r = run_verify("lower_u.ivm", "uncertain u in [0, 1];\ntime T in [0, 1];\nconstraints\n  c: u >= 0.01;\n");
  ASSERT_TRUE(r.has_json()) << dump(r);
  EXPECT_EQ(r.exit_code, 1) << dump(r);
  ASSERT_EQ(r.c()["verdict"], "violated") << dump(r);
  const double u = number(r.c()["witness"]["u"]), t = number(r.c()["witness"]["T"]);
  EXPECT_GE(u, 0.0);
  EXPECT_LT(cmp_decimal(u, "0.01"), 0) << "witness u = " << show_ld(u);
  EXPECT_TRUE(0 <= t && t <= 1) << t;
  EXPECT_TRUE(range_contains(r.c()["range"], 0, 1)) << r.c()["range"].dump();
}

TEST(SoundnessE2E, TwoSidedBoundIsViolatedBelowItsLowerEnd) {
  // 0.01 <= T <= 2: the upper bound always holds, the lower one fails on [0, 0.01).
  const Report r = run_verify("two_sided.ivm", "time T in [0, 1];\nconstraints\n  c: 0.01 <= T <= 2;\n");
  ASSERT_TRUE(r.has_json()) << dump(r);
  EXPECT_EQ(r.exit_code, 1) << dump(r);
  ASSERT_EQ(r.c()["verdict"], "violated") << dump(r);
  EXPECT_LT(cmp_decimal(number(r.c()["witness"]["T"]), "0.01"), 0) << r.c().dump(1);
  EXPECT_EQ(r.c()["bound"], "lower");
  EXPECT_TRUE(range_contains(r.c()["range"], 0, 1)) << r.c()["range"].dump();
}

TEST(SoundnessE2E, LogarithmUnderItsLowerBoundNearZero) {
  // log(T + 1e-60) >= -100 <=> T >= e^-100 - 1e-60 ~ 3.72e-44: broken on a
  // sliver [0, 3.7e-44) far under the time resolution, which holds T = 0.
  const Report r = run_verify("log_lower.ivm", "time T in [0, 1];\nconstraints\n  c: log(T + 1e-60) >= -100;\n");
  ASSERT_TRUE(r.has_json()) << dump(r);
  EXPECT_EQ(r.exit_code, 1) << dump(r);
  ASSERT_EQ(r.c()["verdict"], "violated") << dump(r);
  const double t = number(r.c()["witness"]["T"]);
  ASSERT_TRUE(t >= 0 && t <= 1) << t;
  // log(t + 1e-60) < -100, in MPFR: the sum and the logarithm at 256 bits.
  Mp x(t), tiny("1e-60"), lg;
  mpfr_add(x.v, x.v, tiny.v, MPFR_RNDU);
  mpfr_log(lg.v, x.v, MPFR_RNDU);
  EXPECT_LT(mpfr_cmp_si(lg.v, -100), 0) << "witness T = " << show_ld(t) << ": log(T + 1e-60) >= -100";
}

TEST(SoundnessE2E, SeedPlatformDescentUnderTheMinimumStroke) {
  // One leg of the seed platform (base joint 1 at radius 0.5, -15 degrees;
  // platform joint 1 at radius 0.3, -10 degrees), the platform centre
  // descending from z = 0.70 by 0.19 T. The leg length is
  // sqrt(h^2 + z(T)^2), h the horizontal distance between the joints, and
  // it falls under rho_min = 0.55 when z(T) < sqrt(0.55^2 - h^2): only for T
  // past T* = (0.70 - sqrt(0.55^2 - h^2)) / 0.19 ~ 0.9935, the last 0.65 % of
  // the run. Violated, with a witness after T*.
  const long double pi = 3.141592653589793238462643383279503L;
  const long double ax = 0.5L * std::cos(-15 * pi / 180), ay = 0.5L * std::sin(-15 * pi / 180);
  const long double bx = 0.3L * std::cos(-10 * pi / 180), by = 0.3L * std::sin(-10 * pi / 180);
  const long double h2 = (bx - ax) * (bx - ax) + (by - ay) * (by - ay);
  const long double t_star = (0.70L - std::sqrt(0.55L * 0.55L - h2)) / 0.19L;
  ASSERT_GT(t_star, 0.99L);
  ASSERT_LT(t_star, 0.995L);
  const std::string spec =
      "constants\n  rho_min = 0.55;\n  rho_max = 0.95;\n"
      "  A = [0.5*cos(-15*pi/180), 0.5*sin(-15*pi/180), 0];\n"
      "  B = [0.3*cos(-10*pi/180), 0.3*sin(-10*pi/180), 0];\n"
      "time T in [0, 1];\n"
      "let\n  C = [0, 0, 0.70 - 0.19*T];\n  rho = norm(C + B - A);\n"
      "constraints\n  leg1: rho_min <= rho <= rho_max;\n";
  const Report r = run_verify("descent.ivm", spec);
  ASSERT_TRUE(r.has_json()) << dump(r);
  EXPECT_EQ(r.exit_code, 1) << dump(r);
  ASSERT_EQ(r.c()["verdict"], "violated") << dump(r);
  EXPECT_EQ(r.c()["bound"], "lower");
  const long double t = number(r.c()["witness"]["T"]);
  EXPECT_GT(t, t_star) << "witness T = " << show_ld(t) << ", crossing at " << show_ld(t_star);
  EXPECT_LE(t, 1.0L);
  const long double z = 0.70L - 0.19L * t, rho = std::sqrt(h2 + z * z);
  EXPECT_LT(rho, 0.55L) << show_ld(rho);
  // The violated time ranges are those of boxes holding a witness: each
  // reaches past the crossing.
  ASSERT_GE(r.c()["violated"].size(), 1u);
  for (const auto& v : r.c()["violated"]) EXPECT_GT(number(v[1]), static_cast<double>(t_star)) << v.dump();
  // The range encloses the true one, from rho(1) to rho(0) (with a margin of
  // 1e-15 for the long double evaluation here).
  const long double rho0 = std::sqrt(h2 + 0.49L), rho1 = std::sqrt(h2 + 0.51L * 0.51L);
  EXPECT_TRUE(range_contains(r.c()["range"], static_cast<double>(rho1 * (1 + 1e-15L)),
                             static_cast<double>(rho0 * (1 - 1e-15L))))
      << r.c()["range"].dump() << " vs [" << show_ld(rho1) << ", " << show_ld(rho0) << "]";
}

// ---------------------------------------------------------------------------
// 2. Undefined constant sub-expressions. Each of these holds a constant that
// is undefined as a real number (0.3 - 3*0.1 is exactly 0 for reals; pi/2 is
// a pole of tan; asin is defined on [-1, 1] only), even though its double
// evaluation may look harmless. A constraint whose expression is undefined
// everywhere holds nowhere: it must never be safe. When the enclosure of the
// constant straddles the edge of the domain, the tool may not be able to
// tell, so unknown (or rejecting the spec) is acceptable; when it is certainly
// undefined, it is violated with "undefined": true.
// ---------------------------------------------------------------------------

TEST(SoundnessE2E, UndefinedConstantSubExpressionsAreNeverSafe) {
  const std::vector<std::string> cases = {
      "sqrt(0.3 - 3*0.1 - 1e-20) + T <= 2",        // sqrt of -1e-20
      "0*tan(pi/2) + T <= 2",                      // tan at its pole
      "atan2(0.3 - 3*0.1, 0.3 - 3*0.1) + T <= 5",  // atan2(0, 0)
      "asin(1 + 1e-20) + T <= 5",                  // outside [-1, 1]
      "(0.3 - 3*0.1)^-2 + T <= 5",                 // 1/0^2
      "0*(1/0) + T <= 2",                          // 0 times undefined is undefined
      "log(0.3 - 3*0.1) + T <= 5",                 // log 0
      "pow(-2, 0.5) + T <= 5",                     // exp(0.5 log(-2))
      "T <= sqrt(-1)",                             // an undefined bound
  };
  int i = 0;
  for (const std::string& c : cases) {
    // A bounded budget: where the tool cannot decide, it would split T down
    // to the resolution (a million boxes) for nothing.
    const Report r = run_verify("undef" + std::to_string(i++) + ".ivm",
                                "time T in [0, 1];\nconstraints\n  c: " + c + ";\n", "--max-boxes 20000");
    EXPECT_TRUE(r.exit_code >= 1 && r.exit_code <= 3) << c << "\n" << dump(r);
    if (r.has_json()) {
      EXPECT_NE(r.j["verdict"], "safe") << c << "\n" << dump(r);
      EXPECT_NE(r.c()["verdict"], "safe") << c << "\n" << dump(r);
    } else {
      EXPECT_EQ(r.exit_code, 3) << c << ": no JSON report\n" << dump(r);
    }
  }
}

TEST(SoundnessE2E, CertainlyUndefinedConstantsAreViolatedAsUndefined) {
  // 1/0, pow(-2, 0.5) = exp(0.5 log(-2)) and sqrt(-1) are undefined for
  // certain (no enclosure issue): the expression is undefined at every
  // point, so the constraint is violated at any point, as undefined.
  for (const std::string c : {"0*(1/0) + T <= 2", "pow(-2, 0.5) + T <= 5", "T <= sqrt(-1)"}) {
    const Report r = run_verify("certain_undef.ivm", "time T in [0, 1];\nconstraints\n  c: " + c + ";\n");
    ASSERT_TRUE(r.has_json()) << c << "\n" << dump(r);
    EXPECT_EQ(r.exit_code, 1) << c << "\n" << dump(r);
    EXPECT_EQ(r.c()["verdict"], "violated") << c << "\n" << dump(r);
    EXPECT_EQ(r.c().value("undefined", false), true) << c << "\n" << dump(r);
    if (r.c().contains("witness")) {
      const double t = number(r.c()["witness"]["T"]);
      EXPECT_TRUE(0 <= t && t <= 1) << c << ": witness T = " << t;
    }
  }
}

TEST(SoundnessE2E, AnUndefinedNamedConstantIsBadInputAtItsLine) {
  // A constant's value must be finite (docs/language.md): 1/0 and sqrt(-1)
  // are no value at all, an error at the definition (line 3 here).
  for (const std::string def : {"1/0", "sqrt(-1)"}) {
    const std::string path =
        write_temp("bad_const.ivm", "time T in [0, 1];\nconstants\n  c = " + def + ";\nconstraints\n  k: T + c <= 2;\n");
    const auto r = run_ivmotion("verify '" + path + "' --json -");
    EXPECT_EQ(r.exit_code, 3) << def << "\n" << r.out << r.err;
    const std::regex where(std::regex_replace(path, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)") +
                           R"(:3:(3|7): error: )");  // at the name or at its value
    EXPECT_TRUE(std::regex_search(r.err, where)) << def << "\n" << r.err;
  }
  // A constant that is undefined for reals but whose enclosure straddles the
  // domain edge: an error, or never safe.
  const Report r = run_verify("straddle_const.ivm",
                       "time T in [0, 1];\nconstants\n  c = sqrt(0.3 - 3*0.1 - 1e-20);\nconstraints\n  k: T + c <= 2;\n",
                       "--max-boxes 20000");
  EXPECT_TRUE(r.exit_code >= 1 && r.exit_code <= 3) << dump(r);
  if (r.has_json()) {
    EXPECT_NE(r.j["verdict"], "safe") << dump(r);
  }
}

// ---------------------------------------------------------------------------
// 3. Huge time ranges. T - T is 0 for every real T, so T - T <= 1 is safe
// however wide the range; a naive interval subtraction gives [-w, w], which
// overflows near 1e308 (and inf - inf is NaN). Nothing in the report may be a
// NaN (written as null by the JSON library).
// ---------------------------------------------------------------------------

TEST(SoundnessE2E, TMinusTIsSafeOverAHugeTimeRange) {
  const Report r = run_verify("huge_t.ivm", "time T in [0, 1.2e307];\nconstraints\n  c: T - T <= 1;\n", "--max-boxes 100000");
  ASSERT_TRUE(r.has_json()) << dump(r);
  EXPECT_EQ(r.exit_code, 0) << dump(r);
  EXPECT_EQ(r.c()["verdict"], "safe") << dump(r);
  expect_no_null_numbers(r.j);
  // |T - T| <= 2.4e307 even for a naive enclosure: finite numbers, around 0.
  const json& range = r.c()["range"];
  ASSERT_TRUE(range.is_array() && range.size() == 2) << range.dump();
  EXPECT_TRUE(range[0].is_number() && range[1].is_number()) << range.dump();
  EXPECT_TRUE(range_contains(range, 0, 0)) << range.dump();
}

TEST(SoundnessE2E, TMinusTIsSafeOverTheWholeDoubleRange) {
  // Here a naive T - T is [-2e308, 2e308]: it overflows, so a range end may be
  // infinite (null), but never NaN, and the verdict is still safe.
  const Report r =
      run_verify("huge_t2.ivm", "time T in [-1e308, 1e308];\nconstraints\n  c: T - T <= 1;\n", "--max-boxes 100000");
  ASSERT_TRUE(r.has_json()) << dump(r);
  EXPECT_EQ(r.exit_code, 0) << dump(r);
  EXPECT_EQ(r.c()["verdict"], "safe") << dump(r);
  expect_no_null_numbers(r.j);
  EXPECT_TRUE(range_contains(r.c()["range"], 0, 0)) << r.c()["range"].dump();
}

// ---------------------------------------------------------------------------
// 4. A huge power of something that is 1: sin^2 + cos^2 = 1, so the left side
// is 1 <= 1.0001 for every T (safe). An enclosure of the base is [1 - e, 1 + e],
// and (1 + e)^999999 ~ e^(1e6 e) may exceed 1.0001, so the verifier may not
// prove it; it must end within the box budget, and never call it violated.
// ---------------------------------------------------------------------------

TEST(SoundnessE2E, HugePowerOfOneEndsAndIsNeverViolated) {
  const std::string path = write_temp(
      "power.ivm", "time T in [0, 1];\nconstraints\n  c: (sin(T)^2 + cos(T)^2)^999999 <= 1.0001;\n");
  const auto r = run_ivmotion("verify '" + path + "' --json - --max-boxes 20000");
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 2) << "exit " << r.exit_code << "\n" << r.out << r.err;
  const json j = json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out << r.err;
  EXPECT_NE(j["verdict"], "violated") << j.dump(1);
  EXPECT_NE(j["constraints"][0]["verdict"], "violated") << j.dump(1);
}

// ---------------------------------------------------------------------------
// 5. JSON. Unbounded enclosures: JSON has no infinity, so a range end that is
// infinite is written as null: [null, x] means (-inf, x], [x, null] means
// [x, +inf). 1/T on (0, 1] is unbounded above and log(T) unbounded below, so
// every enclosure of them has that end infinite. Both commands must still
// write valid JSON.
// ---------------------------------------------------------------------------

TEST(SoundnessE2E, UnboundedRangesAreNullEndsInValidJson) {
  struct Case {
    const char* constraint;
    bool lo_infinite;  // else the upper end is
    double finite_end;  // the finite end of the true range: 1/T >= 1, log(T) <= 0
  };
  for (const Case& k : {Case{"1/T <= 1e300", false, 1.0}, Case{"log(T) <= 5", true, 0.0}}) {
    const std::string path =
        write_temp("unbounded.ivm", std::string("time T in [0, 1];\nconstraints\n  c: ") + k.constraint + ";\n");
    for (const std::string cmd : {"check", "verify"}) {
      const auto r = run_ivmotion(cmd + " '" + path + "' --json -");
      EXPECT_TRUE(r.exit_code >= 0 && r.exit_code <= 2) << cmd << " " << k.constraint << ": exit " << r.exit_code << "\n"
                                                        << r.err;
      const json j = json::parse(r.out, nullptr, false);
      ASSERT_FALSE(j.is_discarded()) << cmd << " " << k.constraint << ": not JSON\n" << r.out;
      const json& range = j["constraints"][0]["range"];
      ASSERT_TRUE(range.is_array() && range.size() == 2) << cmd << " " << k.constraint << " " << range.dump();
      if (k.lo_infinite) {
        EXPECT_TRUE(range[0].is_null()) << cmd << " " << k.constraint << " " << range.dump();
        EXPECT_TRUE(range[1].is_number() && range[1].get<double>() >= k.finite_end) << cmd << " " << range.dump();
      } else {
        EXPECT_TRUE(range[1].is_null()) << cmd << " " << k.constraint << " " << range.dump();
        EXPECT_TRUE(range[0].is_number() && range[0].get<double>() <= k.finite_end) << cmd << " " << range.dump();
      }
    }
  }
}

TEST(SoundnessE2E, ExcessIsACertifiedLowerBound) {
  // "excess" is how far the constraint is broken at the witness, rounded
  // towards 0: the real excess there, recomputed in MPFR, is at least it.
  struct Case {
    const char* constraint;
    bool upper;
    std::function<void(mpfr_ptr, double)> real_excess;  // at the witness T
  };
  const std::vector<Case> cases = {
      {"exp(T) <= 2.5", true,
       [](mpfr_ptr e, double t) {
         Mp x(t), b("2.5");
         mpfr_exp(e, x.v, MPFR_RNDD);
         mpfr_sub(e, e, b.v, MPFR_RNDD);
       }},
      {"sqr(T) + 0.1*T >= 0.3", false,
       [](mpfr_ptr e, double t) {  // 0.3 - (T^2 + 0.1 T)
         Mp x(t), sq, lin, tenth("0.1"), b("0.3");
         mpfr_sqr(sq.v, x.v, MPFR_RNDU);
         mpfr_mul(lin.v, x.v, tenth.v, MPFR_RNDU);
         mpfr_add(sq.v, sq.v, lin.v, MPFR_RNDU);
         mpfr_sub(e, b.v, sq.v, MPFR_RNDD);
       }},
      {"sin(3*T) <= 0.9", true,
       [](mpfr_ptr e, double t) {
         Mp x(t), three("3"), b("0.9");
         mpfr_mul(x.v, x.v, three.v, MPFR_RNDN);  // exact at 256 bits
         mpfr_sin(e, x.v, MPFR_RNDD);
         mpfr_sub(e, e, b.v, MPFR_RNDD);
       }},
  };
  for (const Case& k : cases) {
    const Report r = run_verify("excess.ivm", std::string("time T in [0, 1];\nconstraints\n  c: ") + k.constraint + ";\n");
    ASSERT_TRUE(r.has_json()) << k.constraint << "\n" << dump(r);
    ASSERT_EQ(r.c()["verdict"], "violated") << k.constraint << "\n" << dump(r);
    EXPECT_EQ(r.c()["bound"], k.upper ? "upper" : "lower") << k.constraint;
    ASSERT_TRUE(r.c()["excess"].is_number()) << k.constraint << "\n" << dump(r);
    const double excess = r.c()["excess"].get<double>(), t = number(r.c()["witness"]["T"]);
    ASSERT_TRUE(0 <= t && t <= 1) << t;
    EXPECT_GT(excess, 0) << k.constraint;
    Mp real;
    k.real_excess(real.v, t);
    EXPECT_GT(mpfr_sgn(real.v), 0) << k.constraint << ": the witness T = " << show_ld(t) << " does not break it";
    EXPECT_GE(mpfr_cmp_d(real.v, excess), 0)
        << k.constraint << ": excess " << show_ld(excess) << " above the real excess " << mpfr_get_d(real.v, MPFR_RNDN)
        << " at T = " << show_ld(t);
  }
}

// ---------------------------------------------------------------------------
// 6. --fix checks the domain exactly: 0.10000000000000000001 is above the
// real 0.1 (though it rounds to the same double), so it is outside [0, 0.1].
// ---------------------------------------------------------------------------

TEST(SoundnessE2E, FixOutsideTheExactDomainIsRejected) {
  const std::string path =
      write_temp("fix_exact.ivm", "uncertain x in [0, 0.1];\ntime T in [0, 1];\nconstraints\n  c: x + T <= 2;\n");
  const auto bad = run_ivmotion("verify '" + path + "' --fix x=0.10000000000000000001");
  EXPECT_EQ(bad.exit_code, 3) << bad.out << bad.err;
  EXPECT_FALSE(bad.err.empty());
  const auto good = run_ivmotion("verify '" + path + "' --fix x=0.1");
  EXPECT_EQ(good.exit_code, 0) << good.out << good.err;  // 0.1 + T <= 1.1 <= 2
}

// ---------------------------------------------------------------------------
// 7. solve with a 1x1 system: solve([[a]], [1]) is the 1-vector [1/a], and
// [x] is the scalar x, so [1] indexes it. 1/(T + 1) lies in [1/2, 1].
// ---------------------------------------------------------------------------

TEST(SoundnessE2E, OneByOneSolveInAConstraint) {
  {
    const Report r = run_verify("solve1.ivm", "time T in [0, 1];\nconstraints\n  c: solve([[T + 1]], [1])[1] <= 2;\n");
    ASSERT_TRUE(r.has_json()) << dump(r);
    EXPECT_EQ(r.exit_code, 0) << dump(r);
    EXPECT_EQ(r.c()["verdict"], "safe") << dump(r);
    EXPECT_TRUE(range_contains(r.c()["range"], 0.5, 1.0)) << r.c()["range"].dump();
  }
  {
    // 1/(T + 1) <= 0.9 fails for T < 1/9.
    const Report r = run_verify("solve2.ivm", "time T in [0, 1];\nconstraints\n  c: solve([[T + 1]], [1])[1] <= 0.9;\n");
    ASSERT_TRUE(r.has_json()) << dump(r);
    EXPECT_EQ(r.exit_code, 1) << dump(r);
    ASSERT_EQ(r.c()["verdict"], "violated") << dump(r);
    const double t = number(r.c()["witness"]["T"]);
    EXPECT_TRUE(t >= 0 && 9 * static_cast<long double>(t) < 1) << show_ld(t);  // exact in long double
  }
}

// ---------------------------------------------------------------------------
// 8. A function undefined at the start of the time range: log(0) and 1/0 are
// not numbers, so log(T) <= 5 and 1/T <= 1e300 do not hold at T = 0: violated
// there, as undefined. (1/T > 1e300 also on (0, 1e-300), but the witness the
// tool certifies is the undefined point.)
// ---------------------------------------------------------------------------

TEST(SoundnessE2E, UndefinedAtTheStartIsViolated) {
  for (const std::string c : {"log(T) <= 5", "1/T <= 1e300"}) {
    const Report r = run_verify("undef_start.ivm", "time T in [0, 1];\nconstraints\n  c: " + c + ";\n");
    ASSERT_TRUE(r.has_json()) << c << "\n" << dump(r);
    EXPECT_EQ(r.exit_code, 1) << c << "\n" << dump(r);
    ASSERT_EQ(r.c()["verdict"], "violated") << c << "\n" << dump(r);
    EXPECT_EQ(r.c().value("undefined", false), true) << c << "\n" << dump(r);
    EXPECT_EQ(number(r.c()["witness"]["T"]), 0.0) << c << "\n" << dump(r);
  }
}

// ---------------------------------------------------------------------------
// 9. Memory. Under a 3 GB address-space limit, a spec with a large DAG must
// end with a verdict or a clean error: never a signal (an abort on a failed
// allocation, a segfault), and exit 4 only with an out-of-memory message.
// ---------------------------------------------------------------------------

// det([[T, 1], [1, T]]) = T^2 - 1 is 0 at T = 1, the lower end of the range:
// the centred regularity test, once run in round-to-nearest, "proved" it
// regular there. It is violated (a certified zero at T = 1).
TEST(SoundnessE2E, SingularMatrixAtTheEndOfTheRangeIsNotRegular) {
  const Report r = run_verify("singular_end.ivm", "time T in [1, 1.0625];\nconstraints\n  s: det([[T, 1], [1, T]]) != 0;\n");
  ASSERT_TRUE(r.has_json()) << dump(r);
  EXPECT_EQ(r.exit_code, 1) << dump(r);
  ASSERT_EQ(r.c()["verdict"], "violated") << dump(r);
  EXPECT_EQ(number(r.c()["witness"]["T"]), 1.0) << dump(r);
}

TEST(SoundnessE2E, LargeDagUnderAMemoryLimitEndsCleanly) {
  // 300 uncertain ranges; a chain of 150000 let products (each a new product
  // and a new sum: about 300000 distinct nodes) constrained at its end, and
  // beside it a small det constraint over the first four uncertains.
  constexpr int kVars = 300, kChain = 150000;
  std::string spec = "time T in [0, 1];\nuncertain\n";
  for (int i = 1; i <= kVars; ++i) spec += "  u" + std::to_string(i) + " in [0.5, 1];\n";
  spec += "let\n  p0 = T;\n";
  for (int k = 1; k <= kChain; ++k)
    spec += "  p" + std::to_string(k) + " = p" + std::to_string(k - 1) + "*u" + std::to_string(k % kVars + 1) +
            " + 0.5;\n";
  spec += "constraints\n  chain: p" + std::to_string(kChain) + " <= 2;\n";
  spec += "  regular: det([[u1 + 1, u2], [u3, u4 + 1]]) != 0;\n";
  const std::string path = write_temp("large_dag.ivm", spec);
  // With every u = 1 the chain is p_k = T + k/2, far above 2: violated, at
  // the corner every u = 1 that the first box's worst corner finds; the det
  // is (u1 + 1)(u4 + 1) - u2 u3 >= 1.5^2 - 1 = 1.25 > 0 over the box, which
  // its first box proves. The exact outcome, within the memory limit.
  const auto r = run_limited("verify '" + path + "' --json - --max-boxes 200 --threads 2");
  expect_clean_end(r, "large DAG");
  ASSERT_EQ(r.exit_code, 1) << r.err.substr(0, 2000);
  const json j = json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out.substr(0, 2000);
  ASSERT_EQ(j["constraints"].size(), 2u);
  EXPECT_EQ(j["constraints"][1]["verdict"], "safe") << j["constraints"][1].dump(1);
  // The chain's witness, re-run here in long double, breaks p <= 2 by far.
  const json& chain = j["constraints"][0];
  ASSERT_EQ(chain["verdict"], "violated");
  {
    const json& w = chain["witness"];
    long double p = number(w["T"]);
    for (int k = 1; k <= kChain; ++k) {
      const long double u = number(w["u" + std::to_string(k % kVars + 1)]);
      ASSERT_TRUE(u >= 0.5L && u <= 1) << "u" << k % kVars + 1 << " = " << show_ld(u);
      p = p * u + 0.5L;
    }
    EXPECT_GT(p, 2.001L) << "the chain at the witness is " << show_ld(p);
  }
}

TEST(SoundnessE2E, MatrixProductChainOverTheNodeLimitIsBadInput) {
  // A 100x100 matrix, multiplied by itself again and again: each product is
  // 10^6 multiply-adds, about 2*10^6 requested nodes, so 40 of them request
  // 8*10^7, beyond the limit of 3*10^7 (docs/language.md, Limits). The entries
  // are all the same non-constant u*T, so hash-consing keeps the distinct
  // nodes few and the refusal comes quickly; the compiler must refuse it
  // (exit 3, naming the limit, at the product where it is reached) and not
  // run out of memory. (A chain of distinct entries reaches the limit of
  // distinct nodes instead, about 4*10^6: the same refusal, but creating
  // those nodes takes many seconds.)
  constexpr int n = 100, kProducts = 40;
  std::string spec = "time T in [0, 1];\nuncertain\n  u in [0, 1];\nlet\n  M0 = [";
  for (int i = 0; i < n; ++i) {
    spec += i ? ",\n    [" : "[";
    for (int j = 0; j < n; ++j) spec += j ? ", u*T" : "u*T";
    spec += "]";
  }
  spec += "];\n";
  for (int k = 1; k <= kProducts; ++k)
    spec += "  M" + std::to_string(k) + " = M" + std::to_string(k - 1) + " * M0;\n";
  spec += "constraints\n  c: M" + std::to_string(kProducts) + "[1, 1] <= 1;\n";
  const std::string path = write_temp("product_chain.ivm", spec);
  const auto r = run_limited("verify '" + path + "' --json -");
  expect_clean_end(r, "product chain");
  EXPECT_EQ(r.exit_code, 3) << r.err.substr(0, 2000);
  EXPECT_NE(r.err.find("too large"), std::string::npos) << r.err.substr(0, 2000);
  EXPECT_NE(r.err.find("30 million expression nodes"), std::string::npos) << r.err.substr(0, 2000);
  // FILE:LINE:COLUMN at one of the products (M0 takes lines 5 to 104).
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.err, m, std::regex(R"(:([0-9]+):[0-9]+: error: )"))) << r.err.substr(0, 2000);
  const int line = std::stoi(m[1]);
  EXPECT_TRUE(line >= 5 + n && line <= 4 + n + kProducts) << r.err.substr(0, 2000);
  EXPECT_EQ(r.err.find(path + ":"), 0u) << r.err.substr(0, 2000);
}
