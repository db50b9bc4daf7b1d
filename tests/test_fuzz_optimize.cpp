// Differential fuzzer of `ivmotion optimize`'s claims, above all "infeasible".
//
// Small random specs are written as TEXT and given to the command
// (`optimize SPEC --table LAW.csv --dt DT [--min-dt] [--max-rate] --json -`):
// one free variable (phi) or two (p, q), 0 to 2 uncertain values, T in
// [0, 1], 1 to 3 constraints from families whose truth is known in closed
// form, chosen so that infeasibility is sometimes real and sometimes fake:
//   band      abs(x - A*sin(W*T) - c*u) <= R   narrow, slow to fast: a law
//             follows the centre (unless c*u moves more than 2R: then no
//             value holds for every u, at every instant);
//   sqr wall  sqr(T - t0) >= r + 1e-6*x        infeasible for (T - t0)^2 < r - 1e-6*|lo|;
//   root wall x*x <= T - t0                    infeasible for T < t0;
//   pinch     x >= a1 - k1*g(T - tp), x <= a2 + k2*g(T - tp), g = abs or sqr:
//             infeasible near tp when a1 > a2, touching when a1 = a2;
//   ordinary  -1 <= x + u*T <= 1.
// Each outcome is judged by oracles computed here, independently of the tool:
//  - infeasible at t (exit 1): `where` must be [t, t] inside the time range
//    and `excluded_by` name constraints of the spec. Then the claim (every
//    value excluded at t) is attacked: a value x* for which every constraint
//    holds at t for EVERY uncertain value, proven by outward-rounded MPFR
//    interval arithmetic on the constraints as written (decimals read as the
//    reals they spell), refutes it; so does the closed form, in exact
//    rational arithmetic (sin enclosed by MPFR), when it proves a value
//    admissible at t.
//  - law (exit 0): `verify SPEC --law LAW.csv` must prove it safe; no row may
//    certainly violate a constraint at a corner of the uncertain values; the
//    rows respect --max-rate exactly (on the decimals); and the closed form
//    must not know an instant where the spec is infeasible.
//  - undecided (exit 2): acceptable; counted apart when the spec is feasible
//    by construction (how often the optimiser misses an existing law).
//  - any other exit code, an outcome that disagrees with the exit code,
//    JSON that does not parse, a table left behind without a law: failures.
//
// Deterministic: a fixed number of questions (IVM_FUZZ_OPT_QUESTIONS,
// default 200, 20 under AddressSanitizer), seed IVM_FUZZ_OPT_SEED. Question
// k is generated from seed + k alone, so a failure prints the seed that
// reproduces it: IVM_FUZZ_OPT_SEED=<that> IVM_FUZZ_OPT_QUESTIONS=1.
//
// The specs, their MPFR arithmetic and the oracles live in tests/support:
// optimize_spec (exact decimals, MPFR intervals, the families and the spec
// builder) and optimize_oracle (the closed form, the MPFR refutation).
#include "support/mpfr_reference.hpp"
#include "support/optimize_oracle.hpp"
#include "support/optimize_spec.hpp"
#include "support/test_support.hpp"

#include <gmpxx.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using namespace ivm::test::optimize;

namespace {

using ivm::test::Random;
using nlohmann::json;

constexpr std::size_t kDefaultQuestions = ivm::test::kSanitized ? 20 : 200;

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

// ---- the questions ----------------------------------------------------------------------

struct RunOptions {
  std::string dt;
  std::optional<std::string> min_dt, max_rate;
  std::string flags() const {
    std::string f = " --dt " + dt;
    if (min_dt) f += " --min-dt " + *min_dt;
    if (max_rate) f += " --max-rate " + *max_rate;
    return f;
  }
};

struct Question {
  std::uint64_t seed;
  Spec spec;
  RunOptions options;
};

std::string pick(Random& r, std::initializer_list<const char*> xs) {
  return *(xs.begin() + r.pick(static_cast<int>(xs.size())));
}

double log_uniform(Random& r, double a, double b) { return std::exp(r.uniform(std::log(a), std::log(b))); }

// How narrow and how fast the bands may be.
struct BandLimits {
  double narrowest_r, fastest_w;
  bool uncertain_shift;  // a c*u term (when it moves more than 2R: infeasible everywhere)
};

// One random constraint family on free variable x (a pinch, two
// constraints, only when both fit under `room`).
void random_family(Builder& b, Random& r, std::size_t x, int uncertain, bool bands_only, std::size_t room,
                   BandLimits limits) {
  enum Family { kBand, kOrdinary, kSqrWall, kRootWall, kPinch };
  static constexpr Family kMixed[] = {kBand,     kBand,     kBand,     kOrdinary, kSqrWall,
                                      kSqrWall, kRootWall, kRootWall, kPinch,    kPinch};
  Family f = bands_only ? (r.pick(3) ? kBand : kOrdinary) : kMixed[r.pick(10)];
  if (f == kPinch && room < 2) f = kSqrWall;
  auto some_u = [&](bool allowed) -> std::optional<std::size_t> {
    if (allowed && uncertain > 0 && r.pick(3)) return static_cast<std::size_t>(r.pick(uncertain));
    return std::nullopt;
  };
  switch (f) {
    case kBand:
      b.band(x, decimal(r.uniform(0.1, 0.7), 2), decimal(log_uniform(r, 1, limits.fastest_w), 2),
             decimal(log_uniform(r, limits.narrowest_r, 0.05), 1), pick(r, {"0.5", "1", "2"}),
             some_u(limits.uncertain_shift), r.pick(4) == 0);
      return;
    case kOrdinary: b.ordinary(x, some_u(true), decimal(r.uniform(-0.1, 0.1), 1)); return;
    case kSqrWall: b.sqr_wall(x, decimal(r.uniform(0, 1), 2), decimal(log_uniform(r, 1e-4, 0.04), 1)); return;
    case kRootWall: b.root_wall(x, r.pick(4) == 0 ? std::string("0") : decimal(r.uniform(-0.2, 0.9), 2)); return;
    case kPinch: {
      // a1 above, equal to (touching) or below a2.
      const double a1 = r.uniform(-0.5, 0.5);
      const std::string s1 = decimal(a1, 2);
      const std::string s2 = r.pick(3) == 0 ? s1 : decimal(a1 + r.uniform(-0.3, 0.3), 2);
      b.pinch(x, s1, pick(r, {"0.5", "1", "2"}), s2, pick(r, {"0.5", "1", "2"}), decimal(r.uniform(0.1, 0.9), 2),
              r.pick(2) == 0);
      return;
    }
  }
}

Question random_question(std::uint64_t seed) {
  Random r(seed);
  const bool two = r.pick(6) == 0;
  std::vector<Var> uncertain;
  const int nu = r.pick(3);
  for (int j = 0; j < nu; ++j) {
    const std::string e = pick(r, {"0.001", "0.005", "0.01", "0.05"});
    const int shape = r.pick(3);  // symmetric, or one-sided
    uncertain.push_back({"u" + std::to_string(j + 1), shape == 2 ? "0" : "-" + e, shape == 1 ? "0" : e});
  }
  Builder b(two ? std::vector<std::string>{"p", "q"} : std::vector<std::string>{"phi"}, uncertain,
            r.pick(5) ? "-1" : "-2", r.pick(5) ? "1" : "2");
  // Often only bands and ordinary constraints: the specs that have laws.
  const bool bands_only = r.pick(5) < 2;
  const std::size_t target = 1 + static_cast<std::size_t>(r.pick(3));
  // With two free variables a box left undecided by a band on one is split
  // in the other as well, down to 1/256 of its domain: a band narrower than
  // the boxes, too fast for them, or shifted by an uncertain value more than
  // its width (never excluded: the exclusions take the uncertain values at
  // their midpoints) costs 256^2 boxes per step, at every halving (seconds a
  // question). Such bands are asked with one free variable.
  const BandLimits limits = two ? BandLimits{0.02, 10, false} : BandLimits{1e-4, 80, true};
  while (b.constraints() < target)
    random_family(b, r, two ? static_cast<std::size_t>(r.pick(2)) : 0, nu, bands_only, target - b.constraints(),
                  limits);
  if (r.pick(3) == 0) b.objective(two ? "abs(p - T) + abs(q)" : "abs(phi - T)");
  Question q{seed, b.take(), {}};
  q.options.dt = pick(r, {"0.05", "0.1", "0.25"});
  // Two free variables: few halvings (each costs a 2-d branch and bound).
  if (two) q.options.min_dt = "0.01";
  else if (r.pick(3) == 0) q.options.min_dt = pick(r, {"0.01", "0.002", "0.0005"});
  if (r.pick(3) == 0) q.options.max_rate = pick(r, {"0.5", "2", "10", "100"});
  return q;
}

// ---- judging ----------------------------------------------------------------------------

struct Tally {
  std::size_t questions = 0, law = 0, infeasible = 0, undecided = 0, undecided_feasible = 0;
  std::size_t first_failure = 0;  // the question (from 1) of the first failure, 0 if none
  std::vector<std::string> failures;
};

// The table's rows as decimal texts: T, then the free variables.
std::vector<std::vector<std::string>> read_rows(const std::string& path, std::size_t columns) {
  std::istringstream in(ivm::test::read_file(path));
  std::string line;
  std::getline(in, line);  // the header
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::vector<std::string> row(columns);
    for (std::string& cell : row) std::getline(f, cell, ',');
    rows.push_back(row);
  }
  return rows;
}

class Judge {
 public:
  Judge(const Question& q, Tally& t) : q_(q), t_(t) {}

  void run() {
    const std::string spec = ivm::test::write_temp("fuzz_opt.ivm", q_.spec.text());
    table_ = ivm::test::temp_dir() + "/fuzz_opt.csv";
    std::remove(table_.c_str());
    const auto r =
        ivm::test::run_ivmotion("optimize '" + spec + "' --table '" + table_ + "'" + q_.options.flags() + " --json -");
    ++t_.questions;
    json j;
    std::string outcome;
    try {
      j = json::parse(r.out);
      outcome = j.at("outcome").get<std::string>();
    } catch (const std::exception& e) {
      return fail("exit " + std::to_string(r.exit_code) + ", no JSON outcome (" + e.what() + "):\n" + r.out + r.err);
    }
    const int expected_exit = outcome == "law" ? 0 : outcome == "infeasible" ? 1 : outcome == "undecided" ? 2 : -1;
    if (r.exit_code != expected_exit)
      return fail("exit " + std::to_string(r.exit_code) + " with outcome '" + outcome + "'\n" + r.err);
    if (outcome != "law" && std::ifstream(table_).good()) fail("outcome " + outcome + " but a table was written");
    try {
      if (outcome == "law") judge_law(spec);
      else if (outcome == "infeasible") judge_infeasible(j);
      else judge_undecided();
    } catch (const std::exception& e) {
      fail(std::string("the oracle failed: ") + e.what() + "\n" + j.dump());
    }
  }

 private:
  void fail(const std::string& what) {
    if (!t_.first_failure) t_.first_failure = t_.questions;
    std::ostringstream m;
    m << what << "\n--- reproduce with IVM_FUZZ_OPT_SEED=" << q_.seed
      << " IVM_FUZZ_OPT_QUESTIONS=1: ivmotion optimize SPEC" << q_.options.flags() << " ---\n"
      << q_.spec.text() << "---";
    t_.failures.push_back(m.str());
  }

  void judge_undecided() {
    ++t_.undecided;
    if (feasible_by_construction(q_.spec, q_.options.max_rate)) ++t_.undecided_feasible;
  }

  void judge_infeasible(const json& j) {
    ++t_.infeasible;
    const json& where = j.at("where");
    if (!where.is_array() || where.size() != 2 || !where[0].is_number() || !where[1].is_number())
      return fail("infeasible: 'where' is not a pair of numbers: " + j.dump());
    const double t = where[0].get<double>();
    if (where[1].get<double>() != t) return fail("infeasible: 'where' is not an instant: " + where.dump());
    if (!(t >= 0 && t <= 1)) return fail("infeasible: 'where' is outside the time range [0, 1]: " + where.dump());
    const json& by = j.at("excluded_by");
    if (!by.is_array() || by.empty()) return fail("infeasible: 'excluded_by' names no constraint: " + j.dump());
    for (const json& name : by)
      if (std::none_of(q_.spec.cs.begin(), q_.spec.cs.end(), [&](const Constraint& c) { return name == c.name; }))
        return fail("infeasible: 'excluded_by' names " + name.dump() + ", not a constraint of the spec");
    std::vector<mpq_class> witness;
    const Truth truth = closed_form(q_.spec, mpq_class(t), witness);
    const auto refutation = admissible_point(q_.spec, t, truth == Truth::Feasible ? &witness : nullptr);
    const std::string at = "infeasible at T = " + decimal(t, 17) + " (excluded by " + by.dump() + "), but ";
    if (refutation) {
      std::string values;
      for (std::size_t i = 0; i < refutation->size(); ++i)
        values += (i ? ", " : "") + q_.spec.free(i).name + " = " + show((*refutation)[i]);
      return fail(at + values + " satisfies every constraint there for every uncertain value (MPFR intervals)" +
                  (truth == Truth::Infeasible ? "; THE CLOSED FORM DISAGREES (an oracle bug)" : ""));
    }
    if (truth == Truth::Feasible) {
      std::string values;
      for (std::size_t i = 0; i < witness.size(); ++i)
        values += (i ? ", " : "") + q_.spec.free(i).name + " = " + witness[i].get_str() + " (" +
                  show(witness[i]) + ")";
      fail(at + "the closed form proves " + values + " admissible there (exact rationals)");
    }
  }

  void judge_law(const std::string& spec) {
    ++t_.law;
    if (const auto t = known_infeasible_instant(q_.spec))
      fail("law, but no value is admissible at T = " + t->get_str() + " (closed form, exact)");
    const auto rows = read_rows(table_, 1 + q_.spec.free_count);
    check_rate(rows);
    check_rows(rows);
    const auto v = ivm::test::run_ivmotion("verify '" + spec + "' --law '" + table_ + "'");
    if (v.exit_code != 0) fail("law, but verify --law exits " + std::to_string(v.exit_code) + ":\n" + v.out + v.err);
  }

  // |v[k+1] - v[k]| <= R (t[k+1] - t[k]) exactly, on the table's decimals.
  void check_rate(const std::vector<std::vector<std::string>>& rows) {
    if (!q_.options.max_rate) return;
    const mpq_class rate = exact_decimal(*q_.options.max_rate);
    for (std::size_t k = 0; k + 1 < rows.size(); ++k)
      for (std::size_t i = 1; i < rows[k].size(); ++i) {
        const mpq_class dv = abs(exact_decimal(rows[k + 1][i]) - exact_decimal(rows[k][i]));
        if (dv > rate * (exact_decimal(rows[k + 1][0]) - exact_decimal(rows[k][0])))
          return fail("law: rows " + std::to_string(k) + " and " + std::to_string(k + 1) + " (T = " + rows[k][0] +
                      ", " + rows[k + 1][0] + ") move " + q_.spec.free(i - 1).name + " faster than --max-rate");
      }
  }

  // No row may certainly violate a constraint at a corner of the uncertain values.
  void check_rows(const std::vector<std::vector<std::string>>& rows) {
    const Spec& s = q_.spec;
    Evaluator ev(s.ar);
    const std::size_t corners = std::size_t{1} << s.uncertain_count();
    for (const auto& row : rows) {
      std::vector<Iv> box(s.vars.size());
      box[0] = enclose(row[0]);
      for (std::size_t i = 0; i < s.free_count; ++i) box[1 + i] = enclose(row[1 + i]);
      for (std::size_t corner = 0; corner < corners; ++corner) {
        for (std::size_t j = 0; j < s.uncertain_count(); ++j) {
          const Var& u = s.uncertain(j);
          box[s.uncertain_var(j)] = enclose(corner >> j & 1 ? u.hi : u.lo);
        }
        ev.eval(box);
        for (const Constraint& c : s.cs)
          if (status(ev, c) == Status::Fails)
            return fail("law: the row at T = " + row[0] + " violates " + c.name +
                        " (MPFR, at a corner of the uncertain values)");
      }
    }
  }

  const Question& q_;
  Tally& t_;
  std::string table_;
};

void print_summary(const Tally& t, std::uint64_t seed, double seconds) {
  std::printf("[fuzz-optimize] seed %llu: %zu questions in %.1f s (%.1f questions/s); law %zu, infeasible %zu, "
              "undecided %zu (of which known feasible %zu); failures %zu\n",
              static_cast<unsigned long long>(seed), t.questions, seconds,
              seconds > 0 ? static_cast<double>(t.questions) / seconds : 0.0, t.law, t.infeasible, t.undecided,
              t.undecided_feasible, t.failures.size());
  if (t.first_failure) std::printf("[fuzz-optimize] first failure at question %zu\n", t.first_failure);
  std::fflush(stdout);
}

// One question through the judge, its failures reported as test failures.
Tally judge_one(const Question& q) {
  Tally t;
  Judge(q, t).run();
  for (const std::string& f : t.failures) ADD_FAILURE() << f;
  return t;
}

}  // namespace

TEST(FuzzOptimize, EveryClaimSurvivesTheOracles) {
  const std::uint64_t seed = std::stoull(env_or("IVM_FUZZ_OPT_SEED", "20250301"));
  const std::size_t n = std::stoull(env_or("IVM_FUZZ_OPT_QUESTIONS", std::to_string(kDefaultQuestions)));
  Tally t;
  const auto start = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0; k < n; ++k) Judge(random_question(seed + k), t).run();
  print_summary(t, seed, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  for (const std::string& f : t.failures) ADD_FAILURE() << f;
  // The mix, on runs long enough to have one (not on a reproduction of one seed).
  if (n >= 20) {
    EXPECT_GT(t.law, 0u);
    EXPECT_GT(t.infeasible, 0u);
    EXPECT_GT(t.undecided, 0u);
  }
}

// Fixed questions through the same judge, with the outcome a correct
// optimiser must (or must not) reach.
TEST(FuzzOptimize, FixedBandsWallsAndPinches) {
  const std::vector<Var> none;
  auto ask = [](Builder b, const std::string& dt) {
    Question q{0, b.take(), {dt, std::nullopt, std::nullopt}};
    return std::pair{q.spec.text(), judge_one(q)};
  };
  {
    // Excluded box by box at every instant of the small steps, never all at
    // one instant: a law follows the centre, so never infeasible.
    Builder b({"phi"}, none);
    b.band(0, "0.9", "50", "0.001", "", std::nullopt, false);
    const auto [text, t] = ask(std::move(b), "0.25");
    EXPECT_EQ(t.infeasible, 0u) << text;
  }
  {
    // phi*phi <= T - 0.5: no value before 0.5.
    Builder b({"phi"}, none);
    b.root_wall(0, "0.5");
    const auto [text, t] = ask(std::move(b), "0.1");
    EXPECT_EQ(t.infeasible, 1u) << text;
  }
  {
    // 0.5 - |T - 0.5| > |T - 0.5| - 0.3 for |T - 0.5| < 0.4: no value in (0.1, 0.9).
    Builder b({"phi"}, none);
    b.pinch(0, "0.5", "1", "-0.3", "1", "0.5", false);
    const auto [text, t] = ask(std::move(b), "0.25");
    EXPECT_EQ(t.infeasible, 1u) << text;
  }
  {
    // Touching at T = 0.5, where only phi = 0.2 is admissible: not infeasible.
    Builder b({"phi"}, none);
    b.pinch(0, "0.2", "1", "0.2", "1", "0.5", false);
    const auto [text, t] = ask(std::move(b), "0.25");
    EXPECT_EQ(t.infeasible, 0u) << text;
  }
  {
    // (T - 0.3)^2 >= 0.01 + 1e-6 phi: no value for |T - 0.3| < sqrt(0.01 - 1e-6).
    Builder b({"phi"}, none);
    b.sqr_wall(0, "0.3", "0.01");
    const auto [text, t] = ask(std::move(b), "0.05");
    EXPECT_EQ(t.infeasible, 1u) << text;
  }
  {
    // A slow band shifted by an uncertain value, with an objective: a law.
    Builder b({"phi"}, {{"u1", "-0.01", "0.01"}});
    b.band(0, "0.3", "1", "0.05", "1", 0, false);
    b.ordinary(0, 0, "");
    b.objective("abs(phi - T)");
    const auto [text, t] = ask(std::move(b), "0.05");
    EXPECT_EQ(t.law, 1u) << text;
  }
  {
    // The uncertain shift (2 * 0.02) is wider than the band (2 * 0.01): no
    // value holds for every u, at any instant. Never a law; the optimiser
    // may leave it undecided (its exclusions at an instant take the
    // uncertain values at their midpoints, where the band is not empty).
    Builder b({"phi"}, {{"u1", "-0.01", "0.01"}});
    b.band(0, "0.5", "2", "0.01", "2", 0, false);
    const auto [text, t] = ask(std::move(b), "0.1");
    EXPECT_EQ(t.law, 0u) << text;
  }
}
