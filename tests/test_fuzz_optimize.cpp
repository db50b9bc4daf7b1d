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
#include "support/mpfr_reference.hpp"
#include "support/test_support.hpp"

#include <gmpxx.h>  // before mpfr.h: declares mpfr_get_q / mpfr_set_q
#include <gtest/gtest.h>
#include <mpfr.h>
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
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace {

using ivm::test::Random;
using nlohmann::json;

constexpr std::size_t kDefaultQuestions = ivm::test::kSanitized ? 20 : 200;

constexpr mpfr_prec_t kPrec = 200;

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

// ---- exact decimals ---------------------------------------------------------------------

// The rational a decimal literal spells ("-0.25", "1e-06", "20").
mpq_class exact_decimal(const std::string& s) {
  std::size_t i = 0;
  const bool negative = !s.empty() && s[0] == '-';
  if (negative || (!s.empty() && s[0] == '+')) ++i;
  std::string digits;
  long exponent = 0;
  bool fraction = false;
  for (; i < s.size() && s[i] != 'e' && s[i] != 'E'; ++i) {
    if (s[i] == '.') {
      fraction = true;
      continue;
    }
    if (s[i] < '0' || s[i] > '9') throw std::invalid_argument("not a decimal: " + s);
    digits += s[i];
    if (fraction) --exponent;
  }
  if (i < s.size()) exponent += std::stol(s.substr(i + 1));
  if (digits.empty()) throw std::invalid_argument("not a decimal: " + s);
  mpz_class scale;
  mpz_ui_pow_ui(scale.get_mpz_t(), 10, static_cast<unsigned long>(std::labs(exponent)));
  mpq_class q(mpz_class(digits, 10));
  q = exponent >= 0 ? mpq_class(q * scale) : mpq_class(q / scale);
  q.canonicalize();
  return negative ? mpq_class(-q) : q;
}

// x as a decimal of `digits` significant digits (what the generator writes).
std::string decimal(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

std::string show(const mpq_class& q) { return decimal(q.get_d(), 17); }

// ---- MPFR intervals ---------------------------------------------------------------------

// A closed interval of reals with MPFR ends (rounded outward by whoever sets them).
class Iv {
 public:
  Iv() {
    mpfr_init2(lo_, kPrec);
    mpfr_init2(hi_, kPrec);
    mpfr_set_zero(lo_, 1);
    mpfr_set_zero(hi_, 1);
  }
  Iv(const Iv& o) : Iv() { *this = o; }
  Iv& operator=(const Iv& o) {
    mpfr_set(lo_, o.lo_, MPFR_RNDD);
    mpfr_set(hi_, o.hi_, MPFR_RNDU);
    return *this;
  }
  ~Iv() {
    mpfr_clear(lo_);
    mpfr_clear(hi_);
  }
  mpfr_ptr lo() { return lo_; }
  mpfr_ptr hi() { return hi_; }
  mpfr_srcptr lo() const { return lo_; }
  mpfr_srcptr hi() const { return hi_; }

 private:
  mpfr_t lo_, hi_;
};

// The tightest enclosure of the real a decimal spells.
Iv enclose(const std::string& decimal_text) {
  Iv r;
  char* end = nullptr;
  mpfr_strtofr(r.lo(), decimal_text.c_str(), &end, 10, MPFR_RNDD);
  if (!end || *end) throw std::invalid_argument("oracle cannot read " + decimal_text);
  mpfr_strtofr(r.hi(), decimal_text.c_str(), &end, 10, MPFR_RNDU);
  return r;
}

Iv enclose(const mpq_class& q) {
  Iv r;
  mpfr_set_q(r.lo(), q.get_mpq_t(), MPFR_RNDD);
  mpfr_set_q(r.hi(), q.get_mpq_t(), MPFR_RNDU);
  return r;
}

// A point: the 200-bit number nearest q (a candidate value, not an enclosure of q).
Iv nearest(const mpq_class& q) {
  Iv r;
  mpfr_set_q(r.lo(), q.get_mpq_t(), MPFR_RNDN);
  mpfr_set(r.hi(), r.lo(), MPFR_RNDN);
  return r;
}

Iv point(double x) {
  Iv r;
  mpfr_set_d(r.lo(), x, MPFR_RNDD);
  mpfr_set_d(r.hi(), x, MPFR_RNDU);
  return r;
}

std::string show(const Iv& x) {
  char buf[128];
  mpfr_snprintf(buf, sizeof buf, "%.20Rg", x.lo());
  return buf;
}

// ---- expressions: an arena (children before parents), text and MPFR evaluation -------

enum class Op { Lit, Var, Add, Sub, Mul, Neg, Abs, Sqr, Sin };

struct Node {
  Op op = Op::Lit;
  int a = -1, b = -1;  // the operands' ids
  std::size_t var = 0;
  std::string lit;
};

class Arena {
 public:
  int lit(const std::string& s) { return add({Op::Lit, -1, -1, 0, s}); }
  int var(std::size_t v) { return add({Op::Var, -1, -1, v, ""}); }
  int un(Op op, int a) { return add({op, a, -1, 0, ""}); }
  int bin(Op op, int a, int b) { return add({op, a, b, 0, ""}); }
  const std::vector<Node>& nodes() const { return nodes_; }

  // The spec text of node `id`, parenthesised as the grammar's precedence needs.
  std::string text(int id, const std::vector<std::string>& names) const { return text_prec(id, names).first; }

 private:
  int add(Node n) {
    nodes_.push_back(std::move(n));
    return static_cast<int>(nodes_.size()) - 1;
  }
  // Text and precedence: 1 sums, 2 products, 3 negations, 4 atoms.
  std::pair<std::string, int> text_prec(int id, const std::vector<std::string>& names) const {
    const Node& n = nodes_[static_cast<std::size_t>(id)];
    auto wrap = [&](int child, int min_prec) {
      auto [t, p] = text_prec(child, names);
      return p < min_prec ? "(" + t + ")" : t;
    };
    switch (n.op) {
      case Op::Lit: return {n.lit[0] == '-' ? "(" + n.lit + ")" : n.lit, 4};
      case Op::Var: return {names[n.var], 4};
      case Op::Abs: return {"abs(" + text(n.a, names) + ")", 4};
      case Op::Sqr: return {"sqr(" + text(n.a, names) + ")", 4};
      case Op::Sin: return {"sin(" + text(n.a, names) + ")", 4};
      case Op::Neg: return {"-" + wrap(n.a, 4), 3};
      case Op::Mul: return {wrap(n.a, 2) + " * " + wrap(n.b, 3), 2};
      case Op::Add: return {wrap(n.a, 1) + " + " + wrap(n.b, 2), 1};
      case Op::Sub: return {wrap(n.a, 1) + " - " + wrap(n.b, 2), 1};
    }
    return {"?", 4};
  }
  std::vector<Node> nodes_;
};

// Evaluates every node of an arena over a box of the variables, outward rounded.
class Evaluator {
 public:
  explicit Evaluator(const Arena& ar) : ar_(ar), v_(ar.nodes().size()) {
    for (std::size_t i = 0; i < v_.size(); ++i)
      if (ar.nodes()[i].op == Op::Lit) v_[i] = enclose(ar.nodes()[i].lit);
  }
  void eval(const std::vector<Iv>& box) {
    for (std::size_t i = 0; i < v_.size(); ++i) node(ar_.nodes()[i], box, v_[i]);
  }
  const Iv& value(int id) const { return v_[static_cast<std::size_t>(id)]; }

 private:
  const Iv& at(int id) const { return v_[static_cast<std::size_t>(id)]; }

  void node(const Node& n, const std::vector<Iv>& box, Iv& r) {
    switch (n.op) {
      case Op::Lit: return;
      case Op::Var: r = box[n.var]; return;
      case Op::Add:
        mpfr_add(r.lo(), at(n.a).lo(), at(n.b).lo(), MPFR_RNDD);
        mpfr_add(r.hi(), at(n.a).hi(), at(n.b).hi(), MPFR_RNDU);
        return;
      case Op::Sub:
        mpfr_sub(r.lo(), at(n.a).lo(), at(n.b).hi(), MPFR_RNDD);
        mpfr_sub(r.hi(), at(n.a).hi(), at(n.b).lo(), MPFR_RNDU);
        return;
      case Op::Neg:
        mpfr_neg(r.lo(), at(n.a).hi(), MPFR_RNDD);
        mpfr_neg(r.hi(), at(n.a).lo(), MPFR_RNDU);
        return;
      case Op::Mul: mul(at(n.a), at(n.b), r); return;
      case Op::Abs: abs(at(n.a), r); return;
      case Op::Sqr:
        abs(at(n.a), tmp_);
        mpfr_sqr(r.lo(), tmp_.lo(), MPFR_RNDD);
        mpfr_sqr(r.hi(), tmp_.hi(), MPFR_RNDU);
        return;
      case Op::Sin: sin(at(n.a), r); return;
    }
  }
  void mul(const Iv& a, const Iv& b, Iv& r) {
    bool first = true;
    for (mpfr_srcptr x : {a.lo(), a.hi()})
      for (mpfr_srcptr y : {b.lo(), b.hi()}) {
        mpfr_mul(tmp_.lo(), x, y, MPFR_RNDD);
        mpfr_mul(tmp_.hi(), x, y, MPFR_RNDU);
        if (first || mpfr_less_p(tmp_.lo(), r.lo())) mpfr_set(r.lo(), tmp_.lo(), MPFR_RNDD);
        if (first || mpfr_greater_p(tmp_.hi(), r.hi())) mpfr_set(r.hi(), tmp_.hi(), MPFR_RNDU);
        first = false;
      }
  }
  static void abs(const Iv& a, Iv& r) {
    if (mpfr_sgn(a.lo()) >= 0) {
      r = a;
    } else if (mpfr_sgn(a.hi()) <= 0) {
      mpfr_neg(r.lo(), a.hi(), MPFR_RNDD);
      mpfr_neg(r.hi(), a.lo(), MPFR_RNDU);
    } else {
      mpfr_set_zero(r.lo(), 1);
      mpfr_neg(r.hi(), a.lo(), MPFR_RNDU);
      if (mpfr_greater_p(a.hi(), r.hi())) mpfr_set(r.hi(), a.hi(), MPFR_RNDU);
    }
  }
  // |sin'| <= 1: sin(lo) -+ the width, clipped to [-1, 1].
  void sin(const Iv& a, Iv& r) {
    mpfr_sub(tmp_.hi(), a.hi(), a.lo(), MPFR_RNDU);
    mpfr_sin(r.lo(), a.lo(), MPFR_RNDD);
    mpfr_sin(r.hi(), a.lo(), MPFR_RNDU);
    mpfr_sub(r.lo(), r.lo(), tmp_.hi(), MPFR_RNDD);
    mpfr_add(r.hi(), r.hi(), tmp_.hi(), MPFR_RNDU);
    if (mpfr_cmp_si(r.lo(), -1) < 0) mpfr_set_si(r.lo(), -1, MPFR_RNDD);
    if (mpfr_cmp_si(r.hi(), 1) > 0) mpfr_set_si(r.hi(), 1, MPFR_RNDU);
  }

  const Arena& ar_;
  std::vector<Iv> v_;
  Iv tmp_;
};

// ---- the closed form: what the constraints allow each free variable at one instant -----

// An enclosure [lo, hi] of a real, in exact rationals.
struct Q2 {
  mpq_class lo, hi;
};

// A * sin(x), enclosed: MPFR's sin at both roundings of the ends of x,
// widened by |sin'| <= 1 times the width of the rounding of x.
Q2 a_sin(const mpq_class& a, const mpq_class& x) {
  Iv xs = enclose(x), s;
  mpfr_t w;
  mpfr_init2(w, kPrec);
  mpfr_sub(w, xs.hi(), xs.lo(), MPFR_RNDU);
  mpfr_sin(s.lo(), xs.lo(), MPFR_RNDD);
  mpfr_sin(s.hi(), xs.lo(), MPFR_RNDU);
  mpfr_sub(s.lo(), s.lo(), w, MPFR_RNDD);
  mpfr_add(s.hi(), s.hi(), w, MPFR_RNDU);
  mpfr_clear(w);
  Q2 r;
  mpfr_get_q(r.lo.get_mpq_t(), s.lo());
  mpfr_get_q(r.hi.get_mpq_t(), s.hi());
  if (a >= 0) return {a * r.lo, a * r.hi};
  return {a * r.hi, a * r.lo};
}

// The values one free variable may take at one instant: [L, U] with L the
// largest lower bound and U the smallest upper bound (each known within an
// enclosure), intersected with x^2 <= cap.
struct Slice {
  Q2 lower, upper;
  std::optional<mpq_class> cap;
  void at_least(const Q2& b) {
    lower.lo = std::max(lower.lo, b.lo);
    lower.hi = std::max(lower.hi, b.hi);
  }
  void at_most(const Q2& b) {
    upper.lo = std::min(upper.lo, b.lo);
    upper.hi = std::min(upper.hi, b.hi);
  }
  void square_at_most(const mpq_class& c) { cap = cap ? std::min(*cap, c) : c; }
};

enum class Truth { Feasible, Infeasible, Unknown };

mpq_class min_square(const mpq_class& lo, const mpq_class& hi) {
  if (lo <= 0 && hi >= 0) return 0;
  return std::min(lo * lo, hi * hi);
}

// Feasible with a witness value, infeasible, or unknown (a band's enclosed
// edge straddles another bound, or the value nearest 0 is beyond a cap).
Truth decide(const Slice& s, mpq_class& witness) {
  if (s.lower.lo > s.upper.hi) return Truth::Infeasible;
  if (s.cap && (*s.cap < 0 || min_square(s.lower.lo, s.upper.hi) > *s.cap)) return Truth::Infeasible;
  if (s.lower.hi > s.upper.lo) return Truth::Unknown;
  // Inside [L, U] for sure: the middle, or the value nearest 0 under a cap.
  witness = s.cap ? std::clamp(mpq_class(0), s.lower.hi, s.upper.lo) : mpq_class((s.lower.hi + s.upper.lo) / 2);
  if (s.cap && witness * witness > *s.cap) return Truth::Unknown;
  return Truth::Feasible;
}

// The families, as facts about the free variable `x` they constrain (an
// index among the free variables), for every uncertain value.
struct Band {  // |x - A sin(W T) - cu| <= R for every cu in [cu_lo, cu_hi]
  std::size_t x;
  mpq_class A, W, R, cu_lo, cu_hi;
};
struct SqrWall {  // (T - t0)^2 >= r + 1e-6 x
  std::size_t x;
  mpq_class t0, r;
};
struct RootWall {  // x^2 <= T - t0
  std::size_t x;
  mpq_class t0;
};
struct Pinch {  // x >= a - k g(T - tp) (low) or x <= a + k g(T - tp); g = abs or sqr
  std::size_t x;
  bool low, squared;
  mpq_class a, k, tp;
};
struct Ordinary {  // -1 <= x + m T <= 1 for every m in [m_lo, m_hi]
  std::size_t x;
  mpq_class m_lo, m_hi;
};
using Facts = std::variant<Band, SqrWall, RootWall, Pinch, Ordinary>;

void restrict(const Band& f, const mpq_class& t, Slice& s) {
  const Q2 c = a_sin(f.A, f.W * t);
  s.at_least({c.lo + f.cu_hi - f.R, c.hi + f.cu_hi - f.R});
  s.at_most({c.lo + f.cu_lo + f.R, c.hi + f.cu_lo + f.R});
}
void restrict(const SqrWall& f, const mpq_class& t, Slice& s) {
  const mpq_class u = ((t - f.t0) * (t - f.t0) - f.r) * 1000000;
  s.at_most({u, u});
}
void restrict(const RootWall& f, const mpq_class& t, Slice& s) { s.square_at_most(t - f.t0); }
void restrict(const Pinch& f, const mpq_class& t, Slice& s) {
  const mpq_class d = t - f.tp;
  const mpq_class g = f.squared ? mpq_class(d * d) : mpq_class(abs(d));
  const mpq_class b = f.low ? mpq_class(f.a - f.k * g) : mpq_class(f.a + f.k * g);
  if (f.low) s.at_least({b, b});
  else s.at_most({b, b});
}
void restrict(const Ordinary& f, const mpq_class& t, Slice& s) {
  // Linear in m: its extremes are at the ends (t >= 0).
  s.at_least({-1 - f.m_lo * t, -1 - f.m_lo * t});
  s.at_most({1 - f.m_hi * t, 1 - f.m_hi * t});
}

// ---- specs --------------------------------------------------------------------------------

struct Var {
  std::string name, lo, hi;  // decimals
};

// A constraint is a chain e0 <= e1 [<= e2]; written with >= (reversed) when `ge`.
struct Constraint {
  std::string name;
  std::vector<int> chain;
  bool ge = false;
  Facts facts;
};

struct Spec {
  std::vector<Var> vars;  // T, then the free variables, then the uncertain ones
  std::size_t free_count = 0;
  Arena ar;
  std::vector<Constraint> cs;
  std::string objective;  // empty: none

  static std::size_t time_var() { return 0; }
  static std::size_t free_var(std::size_t i) { return 1 + i; }
  std::size_t uncertain_var(std::size_t j) const { return 1 + free_count + j; }
  std::size_t uncertain_count() const { return vars.size() - 1 - free_count; }
  const Var& free(std::size_t i) const { return vars[free_var(i)]; }
  const Var& uncertain(std::size_t j) const { return vars[uncertain_var(j)]; }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const Var& v : vars) n.push_back(v.name);
    return n;
  }

  std::string text() const {
    std::ostringstream o;
    o << "time T in [0, 1];\n";
    for (std::size_t j = 0; j < uncertain_count(); ++j) {
      const Var& u = uncertain(j);
      o << "uncertain " << u.name << " in [" << u.lo << ", " << u.hi << "];\n";
    }
    for (std::size_t i = 0; i < free_count; ++i) {
      const Var& f = free(i);
      o << "free " << f.name << " in [" << f.lo << ", " << f.hi << "];\n";
    }
    o << "constraints\n";
    const std::vector<std::string> n = names();
    for (const Constraint& c : cs) {
      o << "  " << c.name << ": ";
      for (std::size_t k = 0; k < c.chain.size(); ++k) {
        const int e = c.ge ? c.chain[c.chain.size() - 1 - k] : c.chain[k];
        o << (k ? (c.ge ? " >= " : " <= ") : "") << ar.text(e, n);
      }
      o << ";\n";
    }
    if (!objective.empty()) o << "objective\n  minimize " << objective << ";\n";
    o << "end\n";
    return o.str();
  }
};

// Builds specs family by family, each constraint with its text and its facts.
class Builder {
 public:
  // `free_names`: phi, or p and q; `uncertain`: {name, lo, hi}.
  Builder(const std::vector<std::string>& free_names, const std::vector<Var>& uncertain,
          const std::string& free_lo = "-1", const std::string& free_hi = "1") {
    s_.vars.push_back({"T", "0", "1"});
    for (const std::string& n : free_names) s_.vars.push_back({n, free_lo, free_hi});
    s_.free_count = free_names.size();
    for (const Var& u : uncertain) s_.vars.push_back(u);
  }

  // abs(x - A*sin(W*T) - c*u) <= R (without u: no uncertain term), or
  // written -R <= ... <= R when `two_sided`.
  void band(std::size_t x, const std::string& A, const std::string& W, const std::string& R, const std::string& c,
            std::optional<std::size_t> u, bool two_sided) {
    Arena& a = s_.ar;
    const int wave = a.bin(Op::Mul, a.lit(A), a.un(Op::Sin, a.bin(Op::Mul, a.lit(W), T())));
    int e = a.bin(Op::Sub, X(x), wave);
    mpq_class cu_lo = 0, cu_hi = 0;
    if (u) {
      e = a.bin(Op::Sub, e, a.bin(Op::Mul, a.lit(c), U(*u)));
      cu_lo = exact_decimal(c) * exact_decimal(s_.uncertain(*u).lo);
      cu_hi = exact_decimal(c) * exact_decimal(s_.uncertain(*u).hi);
      if (cu_lo > cu_hi) std::swap(cu_lo, cu_hi);
    }
    const Band f{x, exact_decimal(A), exact_decimal(W), exact_decimal(R), cu_lo, cu_hi};
    if (two_sided) add("band", {a.un(Op::Neg, a.lit(R)), e, a.lit(R)}, false, f);
    else add("band", {a.un(Op::Abs, e), a.lit(R)}, false, f);
  }
  // sqr(T - t0) >= r + 1e-6*x
  void sqr_wall(std::size_t x, const std::string& t0, const std::string& r) {
    Arena& a = s_.ar;
    const int lhs = a.un(Op::Sqr, a.bin(Op::Sub, T(), a.lit(t0)));
    const int rhs = a.bin(Op::Add, a.lit(r), a.bin(Op::Mul, a.lit("1e-6"), X(x)));
    add("wall", {rhs, lhs}, true, SqrWall{x, exact_decimal(t0), exact_decimal(r)});
  }
  // x*x <= T - t0 (T + |t0| for a negative t0)
  void root_wall(std::size_t x, const std::string& t0) {
    Arena& a = s_.ar;
    const mpq_class q = exact_decimal(t0);
    const int rhs = q < 0 ? a.bin(Op::Add, T(), a.lit(t0.substr(1))) : a.bin(Op::Sub, T(), a.lit(t0));
    add("root", {a.bin(Op::Mul, X(x), X(x)), rhs}, false, RootWall{x, q});
  }
  // x >= a1 - k1*g(T - tp) and x <= a2 + k2*g(T - tp)
  void pinch(std::size_t x, const std::string& a1, const std::string& k1, const std::string& a2,
             const std::string& k2, const std::string& tp, bool squared) {
    Arena& a = s_.ar;
    auto g = [&](const std::string& k) {
      const int d = a.bin(Op::Sub, T(), a.lit(tp));
      return a.bin(Op::Mul, a.lit(k), a.un(squared ? Op::Sqr : Op::Abs, d));
    };
    add("low", {a.bin(Op::Sub, a.lit(a1), g(k1)), X(x)}, true,
        Pinch{x, true, squared, exact_decimal(a1), exact_decimal(k1), exact_decimal(tp)});
    add("high", {X(x), a.bin(Op::Add, a.lit(a2), g(k2))}, false,
        Pinch{x, false, squared, exact_decimal(a2), exact_decimal(k2), exact_decimal(tp)});
  }
  // -1 <= x + m*T <= 1, m the uncertain u (when given) or the literal m.
  void ordinary(std::size_t x, std::optional<std::size_t> u, const std::string& m) {
    Arena& a = s_.ar;
    const int coef = u ? U(*u) : a.lit(m);
    const int e = a.bin(Op::Add, X(x), a.bin(Op::Mul, coef, T()));
    const mpq_class lo = exact_decimal(u ? s_.uncertain(*u).lo : m);
    const mpq_class hi = exact_decimal(u ? s_.uncertain(*u).hi : m);
    add("ord", {a.un(Op::Neg, a.lit("1")), e, a.lit("1")}, false, Ordinary{x, lo, hi});
  }
  void objective(const std::string& text) { s_.objective = text; }
  std::size_t constraints() const { return s_.cs.size(); }
  Spec take() { return std::move(s_); }

 private:
  int T() { return s_.ar.var(Spec::time_var()); }
  int X(std::size_t i) { return s_.ar.var(Spec::free_var(i)); }
  int U(std::size_t j) { return s_.ar.var(s_.uncertain_var(j)); }
  void add(const std::string& family, std::vector<int> chain, bool ge, Facts f) {
    s_.cs.push_back({family + std::to_string(s_.cs.size() + 1), std::move(chain), ge, std::move(f)});
  }
  Spec s_;
};

// ---- the oracles ------------------------------------------------------------------------

// What the closed form says at instant t; `witness` gets a value per free
// variable when feasible.
Truth closed_form(const Spec& s, const mpq_class& t, std::vector<mpq_class>& witness) {
  std::vector<Slice> slices;
  for (std::size_t i = 0; i < s.free_count; ++i) {
    const mpq_class lo = exact_decimal(s.free(i).lo), hi = exact_decimal(s.free(i).hi);
    slices.push_back({{lo, lo}, {hi, hi}, std::nullopt});
  }
  for (const Constraint& c : s.cs)
    std::visit([&](const auto& f) { restrict(f, t, slices[f.x]); }, c.facts);
  witness.assign(s.free_count, 0);
  Truth all = Truth::Feasible;
  for (std::size_t i = 0; i < s.free_count; ++i) {
    const Truth v = decide(slices[i], witness[i]);
    if (v == Truth::Infeasible) return Truth::Infeasible;
    if (v == Truth::Unknown) all = Truth::Unknown;
  }
  return all;
}

// An instant in [0, 1] where the closed form proves that no value is
// admissible (the walls' and pinches' centres, a few fixed instants), if any.
std::optional<mpq_class> known_infeasible_instant(const Spec& s) {
  std::vector<mpq_class> hints{0, mpq_class(1, 4), mpq_class(1, 2), mpq_class(3, 4), 1};
  for (const Constraint& c : s.cs) {
    if (const auto* w = std::get_if<SqrWall>(&c.facts)) hints.push_back(w->t0);
    if (const auto* w = std::get_if<RootWall>(&c.facts)) hints.push_back(w->t0 / 2);
    if (const auto* p = std::get_if<Pinch>(&c.facts)) hints.push_back(p->tp);
  }
  std::vector<mpq_class> witness;
  for (const mpq_class& t : hints)
    if (t >= 0 && t <= 1 && closed_form(s, t, witness) == Truth::Infeasible) return t;
  return std::nullopt;
}

// Feasible by construction: only bands (at most one per free variable,
// narrower than 2R once the uncertain shift is taken) and ordinary
// constraints, with room for both in [-1, 1], the domain at least [-1, 1],
// and a --max-rate (when given) at least the band's speed |A| W. The law
// x(T) = A sin(W T) + the middle of the shift then satisfies every
// constraint with a positive margin, and so does a fine enough table of it
// (its slopes are values of x' by the mean value theorem).
bool feasible_by_construction(const Spec& s, const std::optional<std::string>& max_rate) {
  std::vector<int> bands(s.free_count, 0);
  std::vector<mpq_class> reach(s.free_count, 0), tilt(s.free_count, 0);
  for (const Constraint& c : s.cs) {
    if (const auto* b = std::get_if<Band>(&c.facts)) {
      const std::size_t x = b->x;
      if (++bands[x] > 1 || !(b->cu_hi - b->cu_lo < 2 * b->R)) return false;
      if (max_rate && exact_decimal(*max_rate) < abs(b->A) * b->W) return false;
      reach[x] = abs(b->A) + std::max(mpq_class(abs(b->cu_lo)), mpq_class(abs(b->cu_hi)));
    } else if (const auto* o = std::get_if<Ordinary>(&c.facts)) {
      const std::size_t x = o->x;
      tilt[x] = std::max({tilt[x], mpq_class(abs(o->m_lo)), mpq_class(abs(o->m_hi))});
    } else {
      return false;
    }
  }
  for (std::size_t i = 0; i < s.free_count; ++i) {
    if (!(reach[i] + tilt[i] < 1)) return false;
    if (exact_decimal(s.free(i).lo) > -1 || exact_decimal(s.free(i).hi) < 1) return false;
  }
  return true;
}

enum class Status { Holds, Fails, Unclear };

// A constraint over the box last evaluated: holds (every link certainly),
// fails (some link certainly not), or unclear.
Status status(const Evaluator& ev, const Constraint& c) {
  Status s = Status::Holds;
  for (std::size_t k = 0; k + 1 < c.chain.size(); ++k) {
    const Iv& a = ev.value(c.chain[k]);
    const Iv& b = ev.value(c.chain[k + 1]);
    if (mpfr_greater_p(a.lo(), b.hi())) return Status::Fails;
    if (!mpfr_lessequal_p(a.hi(), b.lo())) s = Status::Unclear;
  }
  return s;
}

// The box at instant t (a point), the uncertain values over their whole domains.
std::vector<Iv> box_at(const Spec& s, const Iv& t) {
  std::vector<Iv> box(s.vars.size());
  box[0] = t;
  for (std::size_t j = 0; j < s.uncertain_count(); ++j) {
    const Var& u = s.uncertain(j);
    const Iv lo = enclose(u.lo), hi = enclose(u.hi);
    Iv& b = box[s.uncertain_var(j)];
    mpfr_set(b.lo(), lo.lo(), MPFR_RNDD);
    mpfr_set(b.hi(), hi.hi(), MPFR_RNDU);
  }
  return box;
}

// Candidate values of free variable i at instant t: the closed form's
// witness first (when it has one), the centres of the bands on it, then a
// grid over its domain (exact binary ends, so the grid lies inside).
std::vector<Iv> candidates(const Spec& s, std::size_t i, double t, const std::optional<mpq_class>& witness) {
  std::vector<Iv> out;
  if (witness) out.push_back(nearest(*witness));
  for (const Constraint& c : s.cs)
    if (const auto* b = std::get_if<Band>(&c.facts); b && b->x == i) {
      const Q2 w = a_sin(b->A, b->W * mpq_class(t));
      out.push_back(nearest((w.lo + w.hi + b->cu_lo + b->cu_hi) / 2));
    }
  const int n = s.free_count == 1 ? 128 : 32;
  const double lo = std::stod(s.free(i).lo), hi = std::stod(s.free(i).hi);
  for (int k = 0; k <= n; ++k) out.push_back(point(lo + (hi - lo) * k / n));
  return out;
}

// A point of free values at which every constraint provably holds at
// instant t for every uncertain value (the refutation of "infeasible at t").
std::optional<std::vector<Iv>> admissible_point(const Spec& s, double t, const std::vector<mpq_class>* witness) {
  std::vector<std::vector<Iv>> cand;
  for (std::size_t i = 0; i < s.free_count; ++i)
    cand.push_back(candidates(s, i, t,
                              witness ? std::optional<mpq_class>((*witness)[i]) : std::nullopt));
  Evaluator ev(s.ar);
  std::vector<Iv> box = box_at(s, point(t));
  std::vector<std::size_t> idx(s.free_count, 0);
  for (;;) {
    for (std::size_t i = 0; i < s.free_count; ++i) box[Spec::free_var(i)] = cand[i][idx[i]];
    ev.eval(box);
    if (std::all_of(s.cs.begin(), s.cs.end(), [&](const Constraint& c) { return status(ev, c) == Status::Holds; })) {
      std::vector<Iv> p;
      for (std::size_t i = 0; i < s.free_count; ++i) p.push_back(cand[i][idx[i]]);
      return p;
    }
    std::size_t i = 0;  // the next combination (odometer)
    while (i < s.free_count && ++idx[i] == cand[i].size()) idx[i++] = 0;
    if (i == s.free_count) return std::nullopt;
  }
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
