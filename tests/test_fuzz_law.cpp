// Differential fuzzer of `ivmotion verify --law`: laws of free variables,
// checked against exact rational arithmetic (GMP's mpq_class).
//
// Each question is a random law table (2 to 12 rows from 0 to 1, or from
// before 0 to after 1; times dyadic, short decimals, 17-digit double
// spellings, some 1e-3 to 1e-5 apart; values short decimals, 17-digit double
// spellings, zeros; rows made collinear exactly, or bent by a last digit) and
// a spec `free phi in [-10, 10];` with 1 to 4 constraints on phi, its speed
// through the law (diff(phi, T), |.|, d(phi T)/dT, d(phi^2)/dT, d|phi|/dT) and
// its acceleration, each bound put at, just below or just above the
// constraint's exact extreme over the law. `verify --law --json -
// --max-boxes 20000` runs on it and every verdict is judged against the
// oracle (docs/language.md, "Derivatives"):
//  - inside a segment phi' is the segment's slope and phi'' is 0;
//  - at a row where the neighbouring slopes differ (exactly, on the decimals)
//    phi' has two one-sided values, and a constraint holds only if both do;
//    phi'' has no value there, so a constraint on it is violated;
//  - a row collinear with its neighbours is no bend; the first and last rows
//    have only their inner side.
// Every constraint is piecewise linear or quadratic in T on each segment, so
// the oracle is complete: its extreme over a segment is at the segment's ends,
// at the zero of phi or at the vertex of phi T (the ends seen from inside).
//
// A constraint fails when the tool says `safe` and the oracle finds a
// violation; says `violated` where it holds everywhere; gives a witness
// instant (the JSON double, exactly) at which every one-sided value satisfies
// it, an `undefined` witness that is not a bending row or on a constraint
// without a second derivative, a witness phi that is not the law's value, a
// witness_value that encloses no value at the witness, a certified excess above
// the true one, a proven_violated range with an instant that satisfies it;
// when a report's range misses a value, a safe margin is above the true one;
// or when the run ends with exit 3 or 4, an exit code that disagrees with the
// verdicts, or unparseable output. `unknown` is always acceptable; the count
// is printed.
//
// Deterministic: question k is generated from seed + k alone, so a failure
// prints the seed that reproduces it by itself (IVM_FUZZ_LAW_SEED=<that>
// IVM_FUZZ_LAW_QUESTIONS=1). Environment: IVM_FUZZ_LAW_QUESTIONS (default
// kDefaultQuestions, about 10 s in Release, fewer under AddressSanitizer),
// IVM_FUZZ_LAW_SEED. Verdicts are counted per constraint.
//
// The exact oracle (decimals, the law, the expressions' values and truth) is
// tests/support/law_oracle.hpp.
#include "support/law_oracle.hpp"
#include "support/mpfr_reference.hpp"
#include "support/test_support.hpp"

#include <gmpxx.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

using namespace ivm::test::law;
using ivm::test::Random;
using ivm::test::run_ivmotion;
using ivm::test::write_temp;
using nlohmann::json;

namespace {

// Every run of the command is several times slower under AddressSanitizer.
constexpr std::size_t kDefaultQuestions = ivm::test::kSanitized ? 60 : 400;  // about 12 s / about 10 s

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

// ---------------------------------------------------------------------------
// The generator.

// A short decimal in [-3, 3]: "0.35", "-1.5", "1e-3", "25e-2".
std::string short_decimal(Random& r) {
  const int places = 1 + r.pick(3);
  const int bound = 3 * static_cast<int>(std::pow(10, places));
  const mpz_class m = r.pick(2 * bound + 1) - bound;
  if (r.pick(4) == 0) return m.get_str() + "e-" + std::to_string(places);
  return positional(m, places);
}

std::string double_spelling(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

std::string random_value(Random& r) {
  switch (r.pick(7)) {
    case 0: return "0";
    case 1: case 2: return double_spelling(r.uniform(-3, 3));
    default: return short_decimal(r);
  }
}

// An instant strictly inside (0, 1): dyadic (a double, so that a bend can be
// hit exactly), on a grid of hundredths or thousandths, or a random double.
std::string random_inner_time(Random& r) {
  switch (r.pick(4)) {
    case 0: case 1: {
      const int bits = 1 + r.pick(6);
      const int k = 1 + r.pick((1 << bits) - 1);
      mpq_class t(k, 1 << bits);
      t.canonicalize();
      return *exact_decimal(t);
    }
    case 2: return r.pick(2) ? positional(1 + r.pick(99), 2) : positional(1 + r.pick(999), 3);
    default: return double_spelling(r.uniform(1e-3, 1 - 1e-3));
  }
}

// Rows i+1 .. i+m-1 put exactly on the line from row i to row i+m (where
// the exact value is a decimal of reasonable length).
void make_straight(Law& law, std::size_t i, std::size_t m) {
  const mpq_class s = (law.v[i + m] - law.v[i]) / (law.t[i + m] - law.t[i]);
  for (std::size_t j = i + 1; j < i + m; ++j)
    if (auto v = exact_decimal(law.v[i] + s * (law.t[j] - law.t[i]))) law.set(j, law.t_text[j], *v);
}

// Row j's value moved by one unit in a digit beyond its last: a tiny bend.
void bend_slightly(Law& law, std::size_t j, Random& r) {
  const std::string text = *exact_decimal(law.v[j], 100000);
  const auto dot = text.find('.');
  const unsigned long places = dot == std::string::npos ? 0 : text.size() - dot - 1;
  const mpq_class unit(1, pow10(places + 1 + static_cast<unsigned long>(r.pick(15))));
  law.set(j, law.t_text[j], *exact_decimal(law.v[j] + (r.pick(2) ? unit : mpq_class(-unit)), 100000));
}

// `count` instants inside (0, 1), increasing, more than 1e-6 apart (the tool
// refuses rows closer than a double's precision); some just after the
// previous one: a short, steep segment.
std::vector<std::string> random_inner_times(Random& r, std::size_t count) {
  std::vector<std::pair<mpq_class, std::string>> times;
  for (std::size_t i = 0; i < count; ++i) {
    std::string t = random_inner_time(r);
    if (!times.empty() && r.pick(6) == 0)
      t = *exact_decimal(times.back().first + mpq_class(1, pow10(3 + static_cast<unsigned long>(r.pick(3)))));
    const mpq_class q = parse_decimal(t);
    const bool apart = std::all_of(times.begin(), times.end(),
                                   [&](const auto& o) { return abs_q(o.first - q) > mpq_class(1, 1000000); });
    if (apart && q < 1) times.emplace_back(q, t);
  }
  std::sort(times.begin(), times.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::string> out;
  for (const auto& time : times) out.push_back(time.second);
  return out;
}

// 2 to 12 rows, from 0 to 1 or from before 0 to after 1; then a row may lie
// at 0 or 1 themselves, its outer side outside the range.
Law random_law(Random& r) {
  const std::vector<std::string> inner = random_inner_times(r, static_cast<std::size_t>(r.pick(11)));
  const bool covering = r.pick(6) == 0;
  Law law;
  law.push(covering ? (r.pick(2) ? "-0.25" : "-1e-3") : "0", random_value(r));
  if (covering && r.pick(2) == 0) law.push("0", random_value(r));
  for (const std::string& t : inner) law.push(t, random_value(r));
  if (covering && r.pick(2) == 0) law.push("1", random_value(r));
  law.push(covering ? (r.pick(2) ? "1.5" : "1.0078125") : "1", random_value(r));
  const int rows = static_cast<int>(law.rows());
  if (rows >= 3 && r.pick(3) == 0) {
    const int m = 2 + r.pick(rows - 2);
    make_straight(law, static_cast<std::size_t>(r.pick(rows - m)), static_cast<std::size_t>(m));
  }
  if (rows >= 3 && r.pick(4) == 0) bend_slightly(law, static_cast<std::size_t>(1 + r.pick(rows - 2)), r);
  return law;
}

// A bound near the exact extreme e: at it, rounded to a few digits either
// way, offset by a small power of ten either way, or far from it.
std::string bound_near(const mpq_class& e, Random& r) {
  const int dir = r.pick(2) ? 1 : -1;
  switch (r.pick(6)) {
    case 0: case 1:
      if (auto exact = exact_decimal(e)) return *exact;
      return rounded_decimal(e, 17, dir);
    case 2: return rounded_decimal(e, 1 + r.pick(17), dir);
    case 3: case 4: {
      const mpq_class offset = e + dir * mpq_class(1, pow10(1 + static_cast<unsigned long>(r.pick(16))));
      if (auto exact = exact_decimal(offset)) return *exact;
      return rounded_decimal(offset, 25, dir);
    }
    default: return rounded_decimal(e + dir * mpq_class(1, 2), 3, dir);
  }
}

Constraint random_constraint(const Law& law, Random& r) {
  Constraint c;
  c.form = static_cast<Form>(r.pick(kForms));
  c.upper = r.pick(2) == 0;
  c.strict = r.pick(3) == 0;
  const Extremes e = extremes(c.form, law);
  c.bound_text = bound_near(c.upper ? e.hi : e.lo, r);
  c.bound = parse_decimal(c.bound_text);
  return c;
}

struct Question {
  Law law;
  std::vector<Constraint> constraints;

  std::string spec() const {
    std::string s = "free phi in [-10, 10];\nconstraints\n";
    for (std::size_t i = 0; i < constraints.size(); ++i)
      s += "  c" + std::to_string(i + 1) + ": " + constraints[i].text() + ";\n";
    return s;
  }
};

Question random_question(Random& r) {
  Question q;
  q.law = random_law(r);
  const int m = 1 + r.pick(4);
  for (int i = 0; i < m; ++i) q.constraints.push_back(random_constraint(q.law, r));
  return q;
}

// ---------------------------------------------------------------------------
// Running a question and judging the report.

struct Tally {
  std::size_t questions = 0, safe = 0, violated = 0, unknown = 0;
  std::size_t with_bends = 0, with_straight_rows = 0, undefined_witnesses = 0;
  std::vector<std::string> failures;
};

mpq_class exact(double x) { return mpq_class(x); }

// Interval ends of the report: null is unbounded.
bool below_or_at(const json& lo, const mpq_class& x) { return lo.is_null() || exact(lo.get<double>()) <= x; }
bool above_or_at(const json& hi, const mpq_class& x) { return hi.is_null() || x <= exact(hi.get<double>()); }

// What is wrong with the witness of a violated constraint ("" if nothing).
std::string witness_fault(const Constraint& c, const Law& law, const json& jc) {
  if (!jc.contains("witness") || !jc["witness"].contains("T")) return "violated without a witness instant";
  const double wt = jc["witness"]["T"].get<double>();
  const mpq_class T = exact(wt);
  if (!in_range(T)) return "witness T outside the time range";
  if (jc.value("undefined", false)) {
    if (!second_derivative(c.form)) return "undefined witness on a constraint without a second derivative";
    if (!is_bending_row(law, T)) return "undefined witness at an instant that is no bending row";
  } else if (!broken_at(c, law, T)) {
    return "witness instant where every one-sided value satisfies the constraint";
  }
  const mpq_class phi = law_at(law, T);
  const double wphi = jc["witness"].value("phi", std::nan(""));
  if (!(std::fabs(wphi - phi.get_d()) <= 1e-9 * (1 + std::fabs(phi.get_d()))))
    return "witness phi is not the law's value";
  const json& wv = jc.value("witness_value", json());
  if (wv.is_array()) {
    const auto values = values_at(c.form, law, T);
    const bool encloses = std::any_of(values.begin(), values.end(), [&](const mpq_class& x) {
      return below_or_at(wv[0], x) && above_or_at(wv[1], x);
    });
    if (!encloses) return "witness_value encloses no value at the witness";
  }
  return "";
}

// What is wrong with the certified excess and the proven ranges ("" if nothing).
std::string violation_fault(const Constraint& c, const Law& law, const json& jc) {
  if (jc.contains("excess") && jc["excess"].is_number()) {
    const Extremes e = extremes(c.form, law);
    if (exact(jc["excess"].get<double>()) > c.excess(c.upper ? e.hi : e.lo)) return "excess above the true excess";
  }
  for (const json& range : jc.value("proven_violated", json::array())) {
    const mpq_class a = exact(range[0].get<double>()), b = exact(range[1].get<double>());
    for (const mpq_class& T : {a, mpq_class((a + b) / 2), b})
      if (!broken_at(c, law, T)) return "proven_violated holds an instant where the constraint holds";
  }
  return "";
}

// The verdict's fault for one constraint ("" if none).
std::string judge(const Constraint& c, const Law& law, const json& jc) {
  const std::string verdict = jc.value("verdict", "");
  const bool truth = truly_violated(c, law);
  const Extremes e = extremes(c.form, law);
  if (jc.contains("range") && jc["range"].is_array() &&
      !(below_or_at(jc["range"][0], e.lo) && above_or_at(jc["range"][1], e.hi)))
    return "range misses a value of the expression";
  if (verdict == "safe") {
    if (truth) return "safe, but the oracle finds a violation";
    const bool margin_above = jc.contains("margin") && jc["margin"].is_number() &&
                              exact(jc["margin"].get<double>()) > -c.excess(c.upper ? e.hi : e.lo);
    return margin_above ? "margin above the true margin" : "";
  }
  if (verdict == "unknown") return "";
  if (verdict != "violated") return "no verdict";
  if (!truth) return "violated, but the constraint holds everywhere";
  if (std::string w = witness_fault(c, law, jc); !w.empty()) return w;
  return violation_fault(c, law, jc);
}

int expected_exit(const json& report) {
  bool all_safe = true;
  for (const json& jc : report["constraints"]) {
    if (jc.value("verdict", "") == "violated") return 1;
    all_safe = all_safe && jc.value("verdict", "") == "safe";
  }
  return all_safe ? 0 : 2;
}

// How a failure names a random question: the seed that reproduces it alone.
std::string seed_label(std::uint64_t seed) {
  return "[fuzz-law] seed " + std::to_string(seed) + " (IVM_FUZZ_LAW_SEED=" + std::to_string(seed) +
         " IVM_FUZZ_LAW_QUESTIONS=1)";
}

std::string describe(const std::string& label, const Question& q, const std::string& what) {
  return label + ": " + what + "\nspec:\n" + q.spec() + "table:\n" + q.law.csv();
}

// Runs the question; tallies its verdicts and failures (named by `label`).
// Returns the report (null when the run failed).
json ask(const Question& q, const std::string& label, Tally& t) {
  ++t.questions;
  if (!bending_rows(q.law).empty()) ++t.with_bends;
  for (std::size_t j = 1; j + 1 < q.law.rows(); ++j)
    if (!q.law.bends(j)) {
      ++t.with_straight_rows;
      break;
    }
  const std::string spec = write_temp("fuzz_law.ivm", q.spec()), table = write_temp("fuzz_law.csv", q.law.csv());
  const auto run = run_ivmotion("verify '" + spec + "' --law '" + table + "' --json - --max-boxes 20000");
  json report = json::parse(run.out, nullptr, false);
  if (run.exit_code < 0 || run.exit_code > 2 || report.is_discarded() || !report.contains("constraints") ||
      report["constraints"].size() != q.constraints.size()) {
    t.failures.push_back(describe(label, q, "exit " + std::to_string(run.exit_code) + "\n" + run.out + run.err));
    return json();
  }
  if (run.exit_code != expected_exit(report))
    t.failures.push_back(describe(label, q, "exit " + std::to_string(run.exit_code) + " disagrees with the verdicts"));
  for (std::size_t i = 0; i < q.constraints.size(); ++i) {
    const json& jc = report["constraints"][i];
    const std::string verdict = jc.value("verdict", "");
    ++(verdict == "safe" ? t.safe : verdict == "violated" ? t.violated : t.unknown);
    if (jc.value("undefined", false)) ++t.undefined_witnesses;
    if (std::string fault = judge(q.constraints[i], q.law, jc); !fault.empty())
      t.failures.push_back(describe(label, q, "c" + std::to_string(i + 1) + ": " + fault + "\nreport: " + jc.dump()));
  }
  return report;
}

}  // namespace

TEST(FuzzLaw, VerdictsAgreeWithTheExactOracle) {
  const std::uint64_t seed = std::stoull(env_or("IVM_FUZZ_LAW_SEED", "20250101"));
  const std::size_t questions = std::stoull(env_or("IVM_FUZZ_LAW_QUESTIONS", std::to_string(kDefaultQuestions)));
  Tally t;
  const auto start = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0; k < questions && t.failures.size() < 100; ++k) {
    Random r(seed + k);
    ask(random_question(r), seed_label(seed + k), t);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[fuzz-law] seed %llu: %zu questions in %.1f s (%.1f questions/s); safe %zu, violated %zu, unknown %zu; "
              "failures %zu\n",
              static_cast<unsigned long long>(seed), t.questions, seconds, seconds > 0 ? t.questions / seconds : 0.0,
              t.safe, t.violated, t.unknown, t.failures.size());
  std::fflush(stdout);
  for (std::size_t i = 0; i < std::min<std::size_t>(t.failures.size(), 20); ++i) ADD_FAILURE() << t.failures[i];
  EXPECT_TRUE(t.failures.empty()) << t.failures.size() << " failures";
  // The generator must not degenerate (checked on runs long enough for that,
  // not on a single question reproduced alone).
  if (questions >= 50) {
    EXPECT_GT(t.safe, 0u);
    EXPECT_GT(t.violated, 0u);
    EXPECT_GT(t.with_bends, 0u);
    EXPECT_GT(t.with_straight_rows, 0u);
    EXPECT_GT(t.undefined_witnesses, 0u);
  }
}

// Hand-computed cases, judged by the same oracle and with the verdict a
// correct tool reaches on them.
TEST(FuzzLaw, HandComputedLaws) {
  struct Case {
    const char* why;
    std::vector<std::pair<std::string, std::string>> rows;
    Form form;
    bool upper, strict;
    std::string bound;
    std::string verdict;
    std::string witness_from = "";  // a witness at or after this instant (exactly), if set
  };
  const std::vector<Case> cases = {
      {"a row collinear with its neighbours is no bend", {{"0", "0"}, {"0.5", "0.1"}, {"1", "0.2"}},
       Form::AbsAccel, true, false, "1", "safe"},
      {"the speed jumps at the row 0.5: phi'' undefined there", {{"0", "0"}, {"0.5", "0.1"}, {"1", "0.3"}},
       Form::AbsAccel, true, false, "1", "violated", "0.5"},
      {"slopes 0.2 and -0.2: both one-sided speeds are 0.2 in absolute value",
       {{"0", "0"}, {"0.5", "0.1"}, {"1", "0"}}, Form::AbsSpeed, false, false, "0.15", "safe"},
      {"broken by the right-hand slope 2 from the row 0.75 on", {{"0", "0"}, {"0.75", "0"}, {"1", "0.5"}},
       Form::Speed, true, false, "1", "violated", "0.75"},
      {"broken by the right-hand slope 2 from the row 0.7 (no double) on", {{"0", "0"}, {"0.7", "0"}, {"1", "0.6"}},
       Form::Speed, true, false, "1", "violated", "0.7"},
      {"17-digit spellings collinear: no bend", {{"0", "0.10000000000000001"}, {"0.5", "0.20000000000000001"},
       {"1", "0.30000000000000001"}}, Form::AbsAccel, true, false, "0", "safe"},
      {"a tiny bend at a row that is no double: not safe",
       {{"0", "0"}, {"0.1", "0.01"}, {"1", "0.10000000000000000001"}}, Form::AbsAccel, true, false, "1", "unknown"},
      {"the first and last rows have one side", {{"0", "0"}, {"1", "1"}}, Form::Speed, false, false, "1", "safe"},
      {"|d|phi|/dT| is 1 on both sides of the zero at 0.5", {{"0", "-0.5"}, {"1", "0.5"}},
       Form::AbsAbsValueSpeed, false, false, "1", "safe"},
      {"d|phi|/dT is -1 then 1 around the zero at 0.5", {{"0", "-0.5"}, {"1", "0.5"}},
       Form::AbsValueSpeed, false, true, "-1", "violated"},
      {"a row at the range's start bends nowhere inside it", {{"-0.5", "-2"}, {"0", "0"}, {"1", "0.5"}},
       Form::AbsAccel, true, false, "1", "safe"},
      {"the slope before the range's start is not the law's", {{"-0.5", "-2"}, {"0", "0"}, {"1", "0.5"}},
       Form::Speed, true, false, "1", "safe"},
      {"a row at the range's end bends nowhere inside it", {{"0", "0"}, {"1", "0.5"}, {"1.5", "3"}},
       Form::AbsAccel, true, false, "1", "safe"},
  };
  for (const Case& c : cases) {
    Question q;
    for (const auto& [time, value] : c.rows) q.law.push(time, value);
    q.constraints.push_back({c.form, c.upper, c.strict, c.bound, parse_decimal(c.bound)});
    Tally t;
    const json report = ask(q, c.why, t);
    for (const std::string& f : t.failures) ADD_FAILURE() << f;
    if (report.is_null()) continue;
    const json& jc = report["constraints"][0];
    const std::string context = std::string(c.why) + "\n" + q.spec() + q.law.csv() + jc.dump();
    EXPECT_EQ(jc["verdict"], c.verdict) << context;
    if (jc["verdict"] != "violated") continue;
    // The judge has checked the witness; these say where it must be.
    EXPECT_EQ(jc.value("undefined", false), second_derivative(c.form)) << context;
    const mpq_class T = exact(jc["witness"]["T"].get<double>());
    if (!c.witness_from.empty()) {
      EXPECT_GE(T, parse_decimal(c.witness_from)) << context;
    }
    if (second_derivative(c.form)) {
      EXPECT_EQ(T, parse_decimal(c.witness_from)) << context;
    }
  }
}
