// The differential fuzzer's MPFR interval arithmetic: 200-bit intervals
// rounded outward, decimal literals enclosed as the reals they spell, the
// expression trees of a random spec (an arena, children before parents) and
// their evaluator. Independent of the tool's own arithmetic. Used by
// tests/test_verify_differential.cpp (through differential_spec.hpp,
// differential_generator.hpp and differential_judge.hpp).
#pragma once

#include <mpfr.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ivm::test::differential {

constexpr mpfr_prec_t kPrec = 200;

struct Num {
  mpfr_t v;
  Num() { mpfr_init2(v, kPrec); }
  ~Num() { mpfr_clear(v); }
  Num(const Num&) = delete;
  Num& operator=(const Num&) = delete;
  Num(Num&& o) noexcept {
    mpfr_init2(v, kPrec);
    mpfr_swap(v, o.v);
  }
  Num& operator=(Num&& o) noexcept {
    mpfr_swap(v, o.v);
    return *this;
  }
};

// How far a value is known: defined; defined but at (or within rounding of)
// a jump, so the enclosure proves nothing; maybe undefined; certainly
// undefined. Ordered: the worst of the arguments wins.
enum class Def : std::uint8_t { Yes, Jump, Maybe, No };

// A closed interval of reals with MPFR ends, outward rounded.
struct IV {
  Num lo, hi;
  Def def = Def::Yes;
  void set(const IV& o) {
    mpfr_set(lo.v, o.lo.v, MPFR_RNDD);
    mpfr_set(hi.v, o.hi.v, MPFR_RNDU);
    def = o.def;
  }
  void set_d(double a, double b) {
    mpfr_set_d(lo.v, a == 0 ? 0.0 : a, MPFR_RNDD);
    mpfr_set_d(hi.v, b == 0 ? 0.0 : b, MPFR_RNDU);
    def = Def::Yes;
  }
  bool contains_zero() const { return mpfr_sgn(lo.v) <= 0 && mpfr_sgn(hi.v) >= 0; }
  bool is_zero() const { return mpfr_zero_p(lo.v) && mpfr_zero_p(hi.v); }
  double mid_d() const {
    Num m;
    mpfr_add(m.v, lo.v, hi.v, MPFR_RNDN);
    mpfr_div_2ui(m.v, m.v, 1, MPFR_RNDN);
    return mpfr_get_d(m.v, MPFR_RNDN);
  }
};

// Encloses the real spelled by a decimal literal.
void enclose_literal(const std::string& s, IV& out);

// x printed with `digits` significant digits (%.*g).
std::string fmt_g(double x, int digits);

// ---------------------------------------------------------------------------
// Expression trees, in an arena (children before parents).

enum class K : std::uint8_t { Lit, Pi, Var, Neg, Add, Sub, Mul, Div, Un, Atan2, Min, Max, Pow, Pown };
enum class Fn : std::uint8_t { Sqr, Sqrt, Exp, Log, Sin, Cos, Tan, Asin, Acos, Atan, Abs, Sign, Sinh, Cosh, Tanh };
constexpr const char* kFnName[] = {"sqr",  "sqrt", "exp", "log",  "sin",  "cos",  "tan", "asin",
                                   "acos", "atan", "abs", "sign", "sinh", "cosh", "tanh"};
constexpr int kFnCount = 15;

struct ENode {
  K k = K::Lit;
  Fn fn = Fn::Sqr;
  int a = -1, b = -1;
  int var = -1;
  int n = 0;
  std::string lit;
};

struct Arena {
  std::vector<ENode> nodes;
  int add(ENode n) {
    nodes.push_back(std::move(n));
    return static_cast<int>(nodes.size()) - 1;
  }
  int lit(const std::string& s) { ENode n; n.k = K::Lit; n.lit = s; return add(n); }
  int pi() { ENode n; n.k = K::Pi; return add(n); }
  int var(int i) { ENode n; n.k = K::Var; n.var = i; return add(n); }
  int neg(int a) { ENode n; n.k = K::Neg; n.a = a; return add(n); }
  int bin(K k, int a, int b) { ENode n; n.k = k; n.a = a; n.b = b; return add(n); }
  int un(Fn f, int a) { ENode n; n.k = K::Un; n.fn = f; n.a = a; return add(n); }
  int pown(int a, int e) { ENode n; n.k = K::Pown; n.a = a; n.n = e; return add(n); }

  // The spec text of node `id`, fully parenthesised.
  std::string text(int id, const std::vector<std::string>& names) const;
  bool uses_var(int id) const;
};

// A literal node for a decimal, negated when it starts with '-'.
int literal_node(Arena& a, const std::string& s);

// ---------------------------------------------------------------------------
// The MPFR interval evaluator of an arena.

class Evaluator {
 public:
  explicit Evaluator(const Arena& ar);
  // point[i]: the value of variable i.
  void eval(const std::vector<const IV*>& point);
  const IV& value(int id) const { return v_[id]; }
  // Evaluates at the point of a jump: a sign() or atan2 branch-cut argument
  // that straddles 0 is taken to be 0 (its value at the point where a
  // continuous argument crosses 0).
  void set_limit_mode(bool on) { limit_ = on; }

 private:
  void lipschitz1(int (*f)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t), const IV& x, IV& r);
  void mul(const IV& a, const IV& b, IV& r);
  void div(const IV& a, const IV& b, IV& r);
  void node(std::size_t i, const std::vector<const IV*>& point);
  void pown(const IV& x, int n, IV& r);
  void atan2(const IV& y, const IV& x, IV& r);
  void unary(Fn f, const IV& a, IV& r);

  const Arena& ar_;
  std::unique_ptr<IV[]> v_;
  std::size_t n_;
  bool limit_ = false;
  Num t1_, t2_;
};

}  // namespace ivm::test::differential
