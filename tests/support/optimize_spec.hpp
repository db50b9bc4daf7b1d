// The optimiser fuzzer's specs and their MPFR arithmetic: decimals read as
// the exact rationals they spell, 200-bit intervals (rounded outward by
// whoever sets them), expression arenas written as spec text and evaluated
// over boxes, and the specs themselves, built family by family (band, sqr
// wall, root wall, pinch, ordinary), each constraint with its text and the
// facts the closed form knows of it (optimize_oracle.hpp). Used by
// tests/test_fuzz_optimize.cpp.
#pragma once

#include <gmpxx.h>  // before mpfr.h: declares mpfr_get_q / mpfr_set_q
#include <mpfr.h>

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace ivm::test::optimize {

constexpr mpfr_prec_t kPrec = 200;

// ---- exact decimals ---------------------------------------------------------------------

// The rational a decimal literal spells ("-0.25", "1e-06", "20").
mpq_class exact_decimal(const std::string& s);

// x as a decimal of `digits` significant digits (what the generator writes).
std::string decimal(double x, int digits);

std::string show(const mpq_class& q);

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
Iv enclose(const std::string& decimal_text);
Iv enclose(const mpq_class& q);

// A point: the 200-bit number nearest q (a candidate value, not an enclosure of q).
Iv nearest(const mpq_class& q);

Iv point(double x);

std::string show(const Iv& x);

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
  std::pair<std::string, int> text_prec(int id, const std::vector<std::string>& names) const;
  std::vector<Node> nodes_;
};

// Evaluates every node of an arena over a box of the variables, outward rounded.
class Evaluator {
 public:
  explicit Evaluator(const Arena& ar);
  void eval(const std::vector<Iv>& box);
  const Iv& value(int id) const { return v_[static_cast<std::size_t>(id)]; }

 private:
  const Iv& at(int id) const { return v_[static_cast<std::size_t>(id)]; }

  void node(const Node& n, const std::vector<Iv>& box, Iv& r);
  void mul(const Iv& a, const Iv& b, Iv& r);
  static void abs(const Iv& a, Iv& r);
  // |sin'| <= 1: sin(lo) -+ the width, clipped to [-1, 1].
  void sin(const Iv& a, Iv& r);

  const Arena& ar_;
  std::vector<Iv> v_;
  Iv tmp_;
};

// ---- the constraint families, as facts the closed form knows ------------------------------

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

  std::string text() const;
};

// Builds specs family by family, each constraint with its text and its facts.
class Builder {
 public:
  // `free_names`: phi, or p and q; `uncertain`: {name, lo, hi}.
  Builder(const std::vector<std::string>& free_names, const std::vector<Var>& uncertain,
          const std::string& free_lo = "-1", const std::string& free_hi = "1");

  // abs(x - A*sin(W*T) - c*u) <= R (without u: no uncertain term), or
  // written -R <= ... <= R when `two_sided`.
  void band(std::size_t x, const std::string& A, const std::string& W, const std::string& R, const std::string& c,
            std::optional<std::size_t> u, bool two_sided);
  // sqr(T - t0) >= r + 1e-6*x
  void sqr_wall(std::size_t x, const std::string& t0, const std::string& r);
  // x*x <= T - t0 (T + |t0| for a negative t0)
  void root_wall(std::size_t x, const std::string& t0);
  // x >= a1 - k1*g(T - tp) and x <= a2 + k2*g(T - tp)
  void pinch(std::size_t x, const std::string& a1, const std::string& k1, const std::string& a2,
             const std::string& k2, const std::string& tp, bool squared);
  // -1 <= x + m*T <= 1, m the uncertain u (when given) or the literal m.
  void ordinary(std::size_t x, std::optional<std::size_t> u, const std::string& m);
  void objective(const std::string& text) { s_.objective = text; }
  std::size_t constraints() const { return s_.cs.size(); }
  Spec take() { return std::move(s_); }

 private:
  int T() { return s_.ar.var(Spec::time_var()); }
  int X(std::size_t i) { return s_.ar.var(Spec::free_var(i)); }
  int U(std::size_t j) { return s_.ar.var(s_.uncertain_var(j)); }
  void add(const std::string& family, std::vector<int> chain, bool ge, Facts f);
  Spec s_;
};

}  // namespace ivm::test::optimize
