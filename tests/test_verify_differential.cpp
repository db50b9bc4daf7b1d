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
#include "parser/spec.hpp"
#include "support/mpfr_reference.hpp"
#include "support/test_support.hpp"
#include "verifier/verifier.hpp"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

using ivm::test::Random;

constexpr mpfr_prec_t kPrec = 200;

// A fixed number of questions, so that what CI covers does not depend on the
// machine's speed (about 35 s in Release here, fewer under the sanitizers,
// which run some five times slower); longer runs on demand.
constexpr std::size_t kDefaultQuestions = ivm::test::kSanitized ? 600 : 3000;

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
void enclose_literal(const std::string& s, IV& out) {
  std::string t = s;
  if (!t.empty() && t[0] == '.') t = "0" + t;
  const auto dot = t.find('.');
  if (dot != std::string::npos && (dot + 1 == t.size() || !std::isdigit(static_cast<unsigned char>(t[dot + 1]))))
    t.insert(dot + 1, "0");
  char* end = nullptr;
  mpfr_strtofr(out.lo.v, t.c_str(), &end, 10, MPFR_RNDD);
  if (!end || *end) throw std::logic_error("oracle cannot read literal " + s);
  mpfr_strtofr(out.hi.v, t.c_str(), &end, 10, MPFR_RNDU);
  out.def = Def::Yes;
}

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

  std::string text(int id, const std::vector<std::string>& names) const {
    const ENode& n = nodes[static_cast<std::size_t>(id)];
    auto t = [&](int c) { return text(c, names); };
    switch (n.k) {
      case K::Lit: return n.lit;
      case K::Pi: return "pi";
      case K::Var: return names[static_cast<std::size_t>(n.var)];
      case K::Neg: return "(-" + t(n.a) + ")";
      case K::Add: return "(" + t(n.a) + " + " + t(n.b) + ")";
      case K::Sub: return "(" + t(n.a) + " - " + t(n.b) + ")";
      case K::Mul: return "(" + t(n.a) + " * " + t(n.b) + ")";
      case K::Div: return "(" + t(n.a) + " / " + t(n.b) + ")";
      case K::Un: return std::string(kFnName[static_cast<int>(n.fn)]) + "(" + t(n.a) + ")";
      case K::Atan2: return "atan2(" + t(n.a) + ", " + t(n.b) + ")";
      case K::Min: return "min(" + t(n.a) + ", " + t(n.b) + ")";
      case K::Max: return "max(" + t(n.a) + ", " + t(n.b) + ")";
      case K::Pow: return "pow(" + t(n.a) + ", " + t(n.b) + ")";
      case K::Pown: return "(" + t(n.a) + ")^" + std::to_string(n.n);
    }
    return "?";
  }
  bool uses_var(int id) const {
    const ENode& n = nodes[static_cast<std::size_t>(id)];
    if (n.k == K::Var) return true;
    return (n.a >= 0 && uses_var(n.a)) || (n.b >= 0 && uses_var(n.b));
  }
};

// ---------------------------------------------------------------------------
// The MPFR interval evaluator of an arena.

class Evaluator {
 public:
  explicit Evaluator(const Arena& ar) : ar_(ar), v_(new IV[ar.nodes.size()]), n_(ar.nodes.size()) {
    for (std::size_t i = 0; i < n_; ++i) {
      const ENode& e = ar.nodes[i];
      if (e.k == K::Lit) enclose_literal(e.lit, v_[i]);
      if (e.k == K::Pi) {
        mpfr_const_pi(v_[i].lo.v, MPFR_RNDD);
        mpfr_const_pi(v_[i].hi.v, MPFR_RNDU);
      }
    }
  }
  // point[i]: the value of variable i.
  void eval(const std::vector<const IV*>& point) {
    for (std::size_t i = 0; i < n_; ++i) node(i, point);
  }
  const IV& value(int id) const { return v_[id]; }
  // Evaluates at the point of a jump: a sign() or atan2 branch-cut argument
  // that straddles 0 is taken to be 0 (its value at the point where a
  // continuous argument crosses 0).
  void set_limit_mode(bool on) { limit_ = on; }

 private:
  mpfr_ptr L(std::size_t i) { return v_[i].lo.v; }
  mpfr_ptr H(std::size_t i) { return v_[i].hi.v; }

  // The Lipschitz enclosure of sin / cos (|f'| <= 1): f(lo) -+ width.
  void lipschitz1(int (*f)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t), const IV& x, IV& r) {
    mpfr_sub(t1_.v, x.hi.v, x.lo.v, MPFR_RNDU);
    f(r.lo.v, x.lo.v, MPFR_RNDD);
    f(r.hi.v, x.lo.v, MPFR_RNDU);
    mpfr_sub(r.lo.v, r.lo.v, t1_.v, MPFR_RNDD);
    mpfr_add(r.hi.v, r.hi.v, t1_.v, MPFR_RNDU);
    if (mpfr_cmp_si(r.lo.v, -1) < 0) mpfr_set_si(r.lo.v, -1, MPFR_RNDD);
    if (mpfr_cmp_si(r.hi.v, 1) > 0) mpfr_set_si(r.hi.v, 1, MPFR_RNDU);
  }

  void mul(const IV& a, const IV& b, IV& r) {
    mpfr_srcptr xs[2] = {a.lo.v, a.hi.v}, ys[2] = {b.lo.v, b.hi.v};
    bool first = true;
    for (auto x : xs)
      for (auto y : ys) {
        mpfr_mul(t1_.v, x, y, MPFR_RNDD);
        mpfr_mul(t2_.v, x, y, MPFR_RNDU);
        if (first || mpfr_cmp(t1_.v, r.lo.v) < 0) mpfr_set(r.lo.v, t1_.v, MPFR_RNDD);
        if (first || mpfr_cmp(t2_.v, r.hi.v) > 0) mpfr_set(r.hi.v, t2_.v, MPFR_RNDU);
        first = false;
      }
  }
  void div(const IV& a, const IV& b, IV& r) {  // b does not contain 0
    mpfr_srcptr xs[2] = {a.lo.v, a.hi.v}, ys[2] = {b.lo.v, b.hi.v};
    bool first = true;
    for (auto x : xs)
      for (auto y : ys) {
        mpfr_div(t1_.v, x, y, MPFR_RNDD);
        mpfr_div(t2_.v, x, y, MPFR_RNDU);
        if (first || mpfr_cmp(t1_.v, r.lo.v) < 0) mpfr_set(r.lo.v, t1_.v, MPFR_RNDD);
        if (first || mpfr_cmp(t2_.v, r.hi.v) > 0) mpfr_set(r.hi.v, t2_.v, MPFR_RNDU);
        first = false;
      }
  }

  void node(std::size_t i, const std::vector<const IV*>& point) {
    const ENode& e = ar_.nodes[i];
    IV& r = v_[i];
    if (e.k == K::Lit || e.k == K::Pi) return;
    if (e.k == K::Var) {
      r.set(*point[static_cast<std::size_t>(e.var)]);
      return;
    }
    const IV& a = v_[e.a];
    static IV dummy;
    const IV& b = e.b >= 0 ? v_[e.b] : dummy;
    r.def = std::max(a.def, e.b >= 0 ? b.def : Def::Yes);
    if (r.def == Def::No || r.def == Def::Maybe) return;
    // From here on the arguments' enclosures are meaningful.
    switch (e.k) {
      case K::Neg:
        mpfr_neg(r.lo.v, a.hi.v, MPFR_RNDD);
        mpfr_neg(r.hi.v, a.lo.v, MPFR_RNDU);
        break;
      case K::Add:
        mpfr_add(r.lo.v, a.lo.v, b.lo.v, MPFR_RNDD);
        mpfr_add(r.hi.v, a.hi.v, b.hi.v, MPFR_RNDU);
        break;
      case K::Sub:
        mpfr_sub(r.lo.v, a.lo.v, b.hi.v, MPFR_RNDD);
        mpfr_sub(r.hi.v, a.hi.v, b.lo.v, MPFR_RNDU);
        break;
      case K::Mul: mul(a, b, r); break;
      case K::Div:
        if (b.is_zero()) { r.def = Def::No; return; }
        if (b.contains_zero()) { r.def = Def::Maybe; return; }
        div(a, b, r);
        break;
      case K::Min:
        mpfr_min(r.lo.v, a.lo.v, b.lo.v, MPFR_RNDD);
        mpfr_min(r.hi.v, a.hi.v, b.hi.v, MPFR_RNDU);
        break;
      case K::Max:
        mpfr_max(r.lo.v, a.lo.v, b.lo.v, MPFR_RNDD);
        mpfr_max(r.hi.v, a.hi.v, b.hi.v, MPFR_RNDU);
        break;
      case K::Pown: pown(a, e.n, r); break;
      case K::Pow: {
        // exp(y log x), defined for x > 0 (x = 0 is left undecided).
        if (mpfr_sgn(a.hi.v) < 0) { r.def = Def::No; return; }
        if (mpfr_sgn(a.lo.v) <= 0) { r.def = Def::Maybe; return; }
        IV lg;
        mpfr_log(lg.lo.v, a.lo.v, MPFR_RNDD);
        mpfr_log(lg.hi.v, a.hi.v, MPFR_RNDU);
        IV p;
        mul(b, lg, p);
        mpfr_exp(r.lo.v, p.lo.v, MPFR_RNDD);
        mpfr_exp(r.hi.v, p.hi.v, MPFR_RNDU);
        break;
      }
      case K::Atan2: atan2(a, b, r); break;
      case K::Un: unary(e.fn, a, r); break;
      default: break;
    }
    if (r.def == Def::No || r.def == Def::Maybe) return;
    // Beyond the doubles (2^1024) the verifier only has infinities; and MPFR's
    // sin of a number near 2^(10^8) would need 10^8 bits of pi. Left undecided.
    auto huge = [](mpfr_srcptr x) { return !mpfr_number_p(x) || (!mpfr_zero_p(x) && mpfr_get_exp(x) > 1100); };
    if (huge(r.lo.v) || huge(r.hi.v)) r.def = Def::Maybe;
  }

  void pown(const IV& x, int n, IV& r) {
    if (n == 0) {
      mpfr_set_si(r.lo.v, 1, MPFR_RNDD);
      mpfr_set_si(r.hi.v, 1, MPFR_RNDU);
      return;
    }
    const long m = n > 0 ? n : -n;
    IV p;
    if (m % 2 == 0) {
      // [mig^m, mag^m]
      mpfr_abs(t1_.v, x.lo.v, MPFR_RNDN);
      mpfr_abs(t2_.v, x.hi.v, MPFR_RNDN);
      mpfr_srcptr mig = x.contains_zero() ? nullptr : (mpfr_cmp(t1_.v, t2_.v) < 0 ? t1_.v : t2_.v);
      mpfr_srcptr mag = mpfr_cmp(t1_.v, t2_.v) < 0 ? t2_.v : t1_.v;
      if (mig) mpfr_pow_si(p.lo.v, mig, m, MPFR_RNDD);
      else mpfr_set_zero(p.lo.v, 1);
      mpfr_pow_si(p.hi.v, mag, m, MPFR_RNDU);
    } else {
      mpfr_pow_si(p.lo.v, x.lo.v, m, MPFR_RNDD);
      mpfr_pow_si(p.hi.v, x.hi.v, m, MPFR_RNDU);
    }
    if (n > 0) {
      r.set(p);
      r.def = Def::Yes;
      return;
    }
    if (x.is_zero()) { r.def = Def::No; return; }
    if (x.contains_zero()) { r.def = Def::Maybe; return; }
    mpfr_si_div(r.lo.v, 1, p.hi.v, MPFR_RNDD);
    mpfr_si_div(r.hi.v, 1, p.lo.v, MPFR_RNDU);
  }

  void atan2(const IV& y, const IV& x, IV& r) {
    const bool y0 = y.is_zero(), x0 = x.is_zero();
    if (y0 && x0) { r.def = Def::Maybe; return; }  // atan2(0, 0): left undecided
    const bool ycz = y.contains_zero(), xcz = x.contains_zero();
    if (ycz && xcz) { r.def = Def::Maybe; return; }  // the origin may be in the box
    if (ycz && mpfr_sgn(x.hi.v) < 0) {                // on the branch cut
      if (y0 || limit_) {
        mpfr_const_pi(r.lo.v, MPFR_RNDD);
        mpfr_const_pi(r.hi.v, MPFR_RNDU);
        return;
      }
      mpfr_const_pi(r.hi.v, MPFR_RNDU);
      mpfr_neg(r.lo.v, r.hi.v, MPFR_RNDD);
      r.def = Def::Jump;
      return;
    }
    // Lipschitz: |grad atan2| = 1 / r, r >= |(mig x, mig y)|.
    auto mig = [&](const IV& v, Num& out) {
      if (v.contains_zero()) { mpfr_set_zero(out.v, 1); return; }
      if (mpfr_sgn(v.lo.v) > 0) mpfr_set(out.v, v.lo.v, MPFR_RNDD);
      else mpfr_neg(out.v, v.hi.v, MPFR_RNDD);
    };
    Num mx, my, rad, w;
    mig(x, mx);
    mig(y, my);
    mpfr_sqr(mx.v, mx.v, MPFR_RNDD);
    mpfr_sqr(my.v, my.v, MPFR_RNDD);
    mpfr_add(rad.v, mx.v, my.v, MPFR_RNDD);
    mpfr_sqrt(rad.v, rad.v, MPFR_RNDD);
    if (mpfr_zero_p(rad.v)) { r.def = Def::Maybe; return; }
    mpfr_sub(w.v, x.hi.v, x.lo.v, MPFR_RNDU);
    mpfr_sub(mx.v, y.hi.v, y.lo.v, MPFR_RNDU);
    mpfr_add(w.v, w.v, mx.v, MPFR_RNDU);
    mpfr_div(w.v, w.v, rad.v, MPFR_RNDU);
    mpfr_atan2(r.lo.v, y.lo.v, x.lo.v, MPFR_RNDD);
    mpfr_atan2(r.hi.v, y.lo.v, x.lo.v, MPFR_RNDU);
    mpfr_sub(r.lo.v, r.lo.v, w.v, MPFR_RNDD);
    mpfr_add(r.hi.v, r.hi.v, w.v, MPFR_RNDU);
  }

  void unary(Fn f, const IV& a, IV& r) {
    auto mono_up = [&](int (*g)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t)) {
      g(r.lo.v, a.lo.v, MPFR_RNDD);
      g(r.hi.v, a.hi.v, MPFR_RNDU);
    };
    switch (f) {
      case Fn::Sqr:
        if (mpfr_sgn(a.lo.v) >= 0) {
          mpfr_sqr(r.lo.v, a.lo.v, MPFR_RNDD);
          mpfr_sqr(r.hi.v, a.hi.v, MPFR_RNDU);
        } else if (mpfr_sgn(a.hi.v) <= 0) {
          mpfr_sqr(r.lo.v, a.hi.v, MPFR_RNDD);
          mpfr_sqr(r.hi.v, a.lo.v, MPFR_RNDU);
        } else {
          mpfr_sqr(t1_.v, a.lo.v, MPFR_RNDU);
          mpfr_sqr(t2_.v, a.hi.v, MPFR_RNDU);
          mpfr_max(r.hi.v, t1_.v, t2_.v, MPFR_RNDU);
          mpfr_set_zero(r.lo.v, 1);
        }
        break;
      case Fn::Sqrt:
        if (mpfr_sgn(a.hi.v) < 0) { r.def = Def::No; return; }
        if (mpfr_sgn(a.lo.v) < 0) { r.def = Def::Maybe; return; }
        mono_up(mpfr_sqrt);
        break;
      case Fn::Exp: mono_up(mpfr_exp); break;
      case Fn::Log:
        if (mpfr_sgn(a.hi.v) <= 0) { r.def = Def::No; return; }
        if (mpfr_sgn(a.lo.v) <= 0) { r.def = Def::Maybe; return; }
        mono_up(mpfr_log);
        break;
      case Fn::Sin: lipschitz1(mpfr_sin, a, r); break;
      case Fn::Cos: lipschitz1(mpfr_cos, a, r); break;
      case Fn::Tan: {
        IV c;
        lipschitz1(mpfr_cos, a, c);
        if (c.contains_zero()) { r.def = Def::Maybe; return; }
        mono_up(mpfr_tan);  // increasing between two poles
        break;
      }
      case Fn::Asin:
      case Fn::Acos:
        if (mpfr_cmp_si(a.hi.v, -1) < 0 || mpfr_cmp_si(a.lo.v, 1) > 0) { r.def = Def::No; return; }
        if (mpfr_cmp_si(a.lo.v, -1) < 0 || mpfr_cmp_si(a.hi.v, 1) > 0) { r.def = Def::Maybe; return; }
        if (f == Fn::Asin) {
          mono_up(mpfr_asin);
        } else {
          mpfr_acos(r.lo.v, a.hi.v, MPFR_RNDD);
          mpfr_acos(r.hi.v, a.lo.v, MPFR_RNDU);
        }
        break;
      case Fn::Atan: mono_up(mpfr_atan); break;
      case Fn::Sinh: mono_up(mpfr_sinh); break;
      case Fn::Tanh: mono_up(mpfr_tanh); break;
      case Fn::Cosh: {
        // Even, decreasing then increasing: [cosh(mig a), cosh(mag a)].
        mpfr_abs(t1_.v, a.lo.v, MPFR_RNDN);
        mpfr_abs(t2_.v, a.hi.v, MPFR_RNDN);
        if (mpfr_cmp(t1_.v, t2_.v) > 0) mpfr_swap(t1_.v, t2_.v);  // t1 = the smaller, t2 = the larger (mag)
        mpfr_cosh(r.hi.v, t2_.v, MPFR_RNDU);
        if (a.contains_zero()) mpfr_set_si(r.lo.v, 1, MPFR_RNDD);
        else mpfr_cosh(r.lo.v, t1_.v, MPFR_RNDD);
        break;
      }
      case Fn::Abs:
        if (mpfr_sgn(a.lo.v) >= 0) {
          r.set(a);
        } else if (mpfr_sgn(a.hi.v) <= 0) {
          mpfr_neg(r.lo.v, a.hi.v, MPFR_RNDD);
          mpfr_neg(r.hi.v, a.lo.v, MPFR_RNDU);
        } else {
          mpfr_neg(t1_.v, a.lo.v, MPFR_RNDU);
          mpfr_max(r.hi.v, t1_.v, a.hi.v, MPFR_RNDU);
          mpfr_set_zero(r.lo.v, 1);
        }
        r.def = Def::Yes;
        break;
      case Fn::Sign: {
        const int sl = mpfr_sgn(a.lo.v), sh = mpfr_sgn(a.hi.v);
        const int lo = sl > 0 ? 1 : (sl < 0 ? -1 : 0), hi = sh < 0 ? -1 : (sh > 0 ? 1 : 0);
        mpfr_set_si(r.lo.v, lo, MPFR_RNDD);
        mpfr_set_si(r.hi.v, hi, MPFR_RNDU);
        if (lo != hi && limit_) {
          mpfr_set_zero(r.lo.v, 1);
          mpfr_set_zero(r.hi.v, 1);
        } else if (lo != hi) {
          r.def = Def::Jump;
        }
        break;
      }
    }
  }

  const Arena& ar_;
  std::unique_ptr<IV[]> v_;
  std::size_t n_;
  bool limit_ = false;
  Num t1_, t2_;
};

// ---------------------------------------------------------------------------
// Specs: variables, constraints, and what the oracle knows of them.

struct VarDecl {
  std::string name;
  ivm::VarKind kind = ivm::VarKind::Uncertain;
  std::string decl;   // the declaration line ("" for the implicit T)
  IV lo, hi;          // enclosures of the exact real ends
  double in_lo = 0, in_hi = 0;  // the doubles inside the real domain
};

enum class Rel { Le, Lt, Ne };
struct Atom {
  int a = -1, b = -1;  // a rel b; for Ne, a is the expression compared with 0
  Rel rel = Rel::Le;
};

enum class Form {
  Le, Lt, Ge, Gt, CLe, CLt, CGe, CGt, Two, TwoLt, TwoLtLe, TwoLeLt, Rev, RevGt, In, NeZero, NeC, Count
};
constexpr const char* kFormName[] = {"e <= c", "e < c", "e >= c", "e > c", "c <= e", "c < e", "c >= e", "c > e",
                                     "lo <= e <= hi", "lo < e < hi", "lo < e <= hi", "lo <= e < hi",
                                     "hi >= e >= lo", "hi > e > lo", "e in [lo, hi]", "e != 0", "e != c"};

struct Question {
  std::string label, text;
  Form form = Form::Le;
  int expr = -1;  // the constrained expression
  bool var_bound = false;  // a bound depends on the variables
  std::vector<Atom> atoms;
};

enum class Status { Holds, Violated, Inconclusive };

struct Spec {
  Arena ar;
  std::vector<VarDecl> vars;
  std::vector<Question> qs;
  bool time_line = true;

  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& v : vars) n.push_back(v.name);
    return n;
  }
  std::string text() const {
    std::ostringstream s;
    for (const auto& v : vars)
      if (!v.decl.empty()) s << v.decl << "\n";
    s << "constraints\n";
    for (const auto& q : qs) s << "  " << q.label << ": " << q.text << ";\n";
    return s.str();
  }

  // Declares a variable with domain [lo, hi] (decimal strings) or c +- d.
  int declare(const std::string& name, ivm::VarKind kind, const std::string& a, const std::string& b,
              bool tolerance, bool implicit = false) {
    vars.emplace_back();
    VarDecl& v = vars.back();
    v.name = name;
    v.kind = kind;
    const char* kw = kind == ivm::VarKind::Time ? "time" : kind == ivm::VarKind::Free ? "free" : "uncertain";
    if (!implicit) v.decl = std::string(kw) + " " + name + (tolerance ? " = " + a + " +- " + b : " in [" + a + ", " + b + "]") + ";";
    IV x, y;
    enclose_literal(a, x);
    enclose_literal(b, y);
    if (tolerance) {
      mpfr_sub(v.lo.lo.v, x.lo.v, y.hi.v, MPFR_RNDD);
      mpfr_sub(v.lo.hi.v, x.hi.v, y.lo.v, MPFR_RNDU);
      mpfr_add(v.hi.lo.v, x.lo.v, y.lo.v, MPFR_RNDD);
      mpfr_add(v.hi.hi.v, x.hi.v, y.hi.v, MPFR_RNDU);
    } else {
      v.lo.set(x);
      v.hi.set(y);
    }
    v.in_lo = mpfr_get_d(v.lo.hi.v, MPFR_RNDU);
    v.in_hi = mpfr_get_d(v.hi.lo.v, MPFR_RNDD);
    return static_cast<int>(vars.size()) - 1;
  }

  // Adds a constraint; lo / hi are arena nodes (hi unused for one-sided forms).
  void constrain(Form f, int e, int lo, int hi = -1) {
    Question q;
    q.label = "q" + std::to_string(qs.size());
    q.form = f;
    q.expr = e;
    q.var_bound = (lo >= 0 && ar.uses_var(lo)) || (hi >= 0 && ar.uses_var(hi));
    const auto nm = names();
    const std::string E = ar.text(e, nm), A = lo >= 0 ? ar.text(lo, nm) : "", B = hi >= 0 ? ar.text(hi, nm) : "";
    switch (f) {
      case Form::Le: q.text = E + " <= " + A; q.atoms = {{e, lo, Rel::Le}}; break;
      case Form::Lt: q.text = E + " < " + A; q.atoms = {{e, lo, Rel::Lt}}; break;
      case Form::Ge: q.text = E + " >= " + A; q.atoms = {{lo, e, Rel::Le}}; break;
      case Form::Gt: q.text = E + " > " + A; q.atoms = {{lo, e, Rel::Lt}}; break;
      case Form::CLe: q.text = A + " <= " + E; q.atoms = {{lo, e, Rel::Le}}; break;
      case Form::CLt: q.text = A + " < " + E; q.atoms = {{lo, e, Rel::Lt}}; break;
      case Form::CGe: q.text = A + " >= " + E; q.atoms = {{e, lo, Rel::Le}}; break;
      case Form::CGt: q.text = A + " > " + E; q.atoms = {{e, lo, Rel::Lt}}; break;
      case Form::Two: q.text = A + " <= " + E + " <= " + B; q.atoms = {{lo, e, Rel::Le}, {e, hi, Rel::Le}}; break;
      case Form::TwoLt: q.text = A + " < " + E + " < " + B; q.atoms = {{lo, e, Rel::Lt}, {e, hi, Rel::Lt}}; break;
      case Form::TwoLtLe: q.text = A + " < " + E + " <= " + B; q.atoms = {{lo, e, Rel::Lt}, {e, hi, Rel::Le}}; break;
      case Form::TwoLeLt: q.text = A + " <= " + E + " < " + B; q.atoms = {{lo, e, Rel::Le}, {e, hi, Rel::Lt}}; break;
      case Form::Rev: q.text = B + " >= " + E + " >= " + A; q.atoms = {{lo, e, Rel::Le}, {e, hi, Rel::Le}}; break;
      case Form::RevGt: q.text = B + " > " + E + " > " + A; q.atoms = {{lo, e, Rel::Lt}, {e, hi, Rel::Lt}}; break;
      case Form::In: q.text = E + " in [" + A + ", " + B + "]"; q.atoms = {{lo, e, Rel::Le}, {e, hi, Rel::Le}}; break;
      case Form::NeZero: q.text = E + " != 0"; q.atoms = {{e, -1, Rel::Ne}}; break;
      case Form::NeC: q.text = E + " != " + A; q.atoms = {{ar.bin(K::Sub, e, lo), -1, Rel::Ne}}; break;
      case Form::Count: break;
    }
    qs.push_back(std::move(q));
  }
};

Status atom_status(const Evaluator& ev, const Atom& at) {
  if (at.rel == Rel::Ne) {
    const IV& d = ev.value(at.a);
    if (d.def == Def::No) return Status::Violated;
    if (d.def != Def::Yes) return Status::Inconclusive;
    if (d.is_zero()) return Status::Violated;
    return d.contains_zero() ? Status::Inconclusive : Status::Holds;
  }
  const IV& a = ev.value(at.a);
  const IV& b = ev.value(at.b);
  if (a.def == Def::No || b.def == Def::No) return Status::Violated;
  if (a.def != Def::Yes || b.def != Def::Yes) return Status::Inconclusive;
  const int c_hold = mpfr_cmp(a.hi.v, b.lo.v), c_viol = mpfr_cmp(a.lo.v, b.hi.v);
  if (at.rel == Rel::Le) {
    if (c_hold <= 0) return Status::Holds;
    if (c_viol > 0) return Status::Violated;
  } else {
    if (c_hold < 0) return Status::Holds;
    if (c_viol >= 0) return Status::Violated;
  }
  return Status::Inconclusive;
}

Status question_status(const Evaluator& ev, const Question& q) {
  bool all_hold = true;
  for (const Atom& at : q.atoms) {
    const Status s = atom_status(ev, at);
    if (s == Status::Violated) return s;
    all_hold &= s == Status::Holds;
  }
  return all_hold ? Status::Holds : Status::Inconclusive;
}

// A sample point: each coordinate is a double, or an exact end of the domain.
struct Coord {
  int kind = 0;  // 0 double, 1 exact lower end, 2 exact upper end
  double x = 0;
};
using Sample = std::vector<Coord>;

class PointSetter {
 public:
  explicit PointSetter(const Spec& s) : s_(s), store_(new IV[s.vars.size()]) {
    for (std::size_t i = 0; i < s.vars.size(); ++i) ptrs_.push_back(&store_[i]);
  }
  const std::vector<const IV*>& at(const Sample& p) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p[i].kind == 1) ptrs_[i] = &s_.vars[i].lo;
      else if (p[i].kind == 2) ptrs_[i] = &s_.vars[i].hi;
      else {
        store_[i].set_d(p[i].x, p[i].x);
        ptrs_[i] = &store_[i];
      }
    }
    return ptrs_;
  }
  std::vector<const IV*>& raw() { return ptrs_; }
  IV& slot(std::size_t i) { return store_[i]; }

 private:
  const Spec& s_;
  std::unique_ptr<IV[]> store_;
  std::vector<const IV*> ptrs_;
};

std::string describe(const Spec& s, const Sample& p) {
  std::ostringstream o;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (i) o << ", ";
    o << s.vars[i].name << " = ";
    if (p[i].kind == 1) o << "(exact lower end)";
    else if (p[i].kind == 2) o << "(exact upper end)";
    else {
      char b[40];
      std::snprintf(b, sizeof b, "%.17g", p[i].x);
      o << b;
    }
  }
  return o.str();
}

std::vector<Sample> make_samples(const Spec& s, Random& rnd) {
  const std::size_t n = s.vars.size();
  std::vector<Sample> out;
  auto rand_double = [&](std::size_t i) {
    const VarDecl& v = s.vars[i];
    return v.in_lo == v.in_hi ? v.in_lo : std::clamp(rnd.uniform(v.in_lo, v.in_hi), v.in_lo, v.in_hi);
  };
  // Every corner, at the exact ends.
  for (std::size_t m = 0; m < (std::size_t{1} << n); ++m) {
    Sample p(n);
    for (std::size_t i = 0; i < n; ++i) p[i].kind = (m >> i) & 1 ? 2 : 1;
    out.push_back(p);
  }
  // Inner corners (doubles), with the time at each inner end.
  for (std::size_t m = 0; m < (std::size_t{1} << n); ++m) {
    Sample p(n);
    for (std::size_t i = 0; i < n; ++i) p[i].x = (m >> i) & 1 ? s.vars[i].in_hi : s.vars[i].in_lo;
    out.push_back(p);
  }
  // A grid along time (variable 0), the others at an end or inside.
  const int grid = 64;
  for (int k = 0; k <= grid; ++k) {
    Sample p(n);
    const VarDecl& t = s.vars[0];
    p[0].x = k == 0 ? t.in_lo : k == grid ? t.in_hi : t.in_lo + (t.in_hi - t.in_lo) * k / grid;
    for (std::size_t i = 1; i < n; ++i) {
      const int c = rnd.pick(3);
      p[i].kind = c == 0 ? 1 : c == 1 ? 2 : 0;
      p[i].x = rand_double(i);
    }
    out.push_back(p);
  }
  // Random points.
  for (int k = 0; k < 64; ++k) {
    Sample p(n);
    for (std::size_t i = 0; i < n; ++i) {
      const int c = rnd.pick(5);
      p[i].kind = c == 0 ? 1 : c == 1 ? 2 : 0;
      p[i].x = rand_double(i);
    }
    out.push_back(p);
  }
  return out;
}

// ---------------------------------------------------------------------------
// The generator.

std::string fmt_g(double x, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

// A nonnegative decimal literal, in every spelling the language accepts.
std::string random_literal(Random& r) {
  switch (r.pick(12)) {
    case 0: return std::to_string(r.pick(10));
    case 1: return "0.5";
    case 2: return "0.1";
    case 3: return "0.01";
    case 4: return "." + std::to_string(1 + r.pick(9));
    case 5: return std::to_string(1 + r.pick(5)) + ".";
    case 6: return "1e-" + std::to_string(1 + r.pick(4));
    case 7: return std::to_string(1 + r.pick(9)) + "." + std::to_string(r.pick(100)) + (r.pick(2) ? "E+0" : "e-1");
    case 8: return "2.5e1";
    case 9: return r.pick(4) == 0 ? "1e-60" : "1e16";
    default: return fmt_g(r.uniform(0, 4), 1 + r.pick(17));
  }
}

class Generator {
 public:
  Generator(Spec& s, Random& r) : s_(s), r_(r) {}

  int leaf() {
    const int c = r_.pick(20);
    if (c < 13) return s_.ar.var(r_.pick(static_cast<int>(s_.vars.size())));
    if (c < 19) return s_.ar.lit(random_literal(r_));
    return s_.ar.pi();
  }

  int tree(int depth) {
    if (depth == 0 || r_.pick(10) < 2) return leaf();
    Arena& a = s_.ar;
    const int c = r_.pick(14 + kFnCount);  // 4 arithmetic, neg, the functions, 4 binary, 5 powers
    if (c < 4) return a.bin(static_cast<K>(static_cast<int>(K::Add) + c), tree(depth - 1), tree(depth - 1));
    if (c == 4) return a.neg(tree(depth - 1));
    if (c < 5 + kFnCount) return a.un(static_cast<Fn>(c - 5), tree(depth - 1));
    if (c == 5 + kFnCount) return a.bin(K::Atan2, tree(depth - 1), tree(depth - 1));
    if (c == 6 + kFnCount) return a.bin(K::Min, tree(depth - 1), tree(depth - 1));
    if (c == 7 + kFnCount) return a.bin(K::Max, tree(depth - 1), tree(depth - 1));
    if (c == 8 + kFnCount) return a.bin(K::Pow, tree(depth - 1), tree(depth - 1));
    return a.pown(tree(depth - 1), r_.pick(8) - 3);  // -3 .. 4
  }

  int signed_lit() {
    const int l = s_.ar.lit(fmt_g(r_.uniform(0.05, 3), 1 + r_.pick(4)));
    return r_.pick(2) ? s_.ar.neg(l) : l;
  }
  int rvar() { return s_.ar.var(r_.pick(static_cast<int>(s_.vars.size()))); }

  // A sum of c_i * x_i + c0 over a random subset of the variables.
  int affine() {
    Arena& a = s_.ar;
    int e = a.bin(K::Mul, signed_lit(), a.var(0));
    for (std::size_t i = 1; i < s_.vars.size(); ++i)
      if (r_.pick(2)) e = a.bin(K::Add, e, a.bin(K::Mul, signed_lit(), a.var(static_cast<int>(i))));
    if (r_.pick(2)) e = a.bin(K::Add, e, signed_lit());
    return e;
  }

  // Families with known extremes: at the ends, at a corner, at a peak inside.
  int family() {
    Arena& a = s_.ar;
    switch (r_.pick(14)) {
      case 0: return rvar();                                      // a variable: extremes at its ends
      case 1: return affine();                                    // at corners
      case 2: return a.un(Fn::Exp, affine());                     // monotone
      case 3: return a.un(Fn::Atan, affine());
      case 4: return a.un(Fn::Log, a.bin(K::Add, a.var(0), a.lit("1e-60")));
      case 5: return a.pown(affine(), 3);
      case 6: return a.un(Fn::Sin, a.bin(K::Add, a.bin(K::Mul, a.lit(fmt_g(r_.uniform(1, 8), 3)), a.var(0)), a.lit(fmt_g(r_.uniform(0, 3), 2))));
      case 7: return a.bin(K::Add, a.bin(K::Mul, a.lit(fmt_g(r_.uniform(0.5, 2), 2)), a.un(Fn::Cos, a.bin(K::Mul, a.pi(), a.var(0)))), rvar());
      case 8: return a.un(Fn::Sqr, affine());                     // minimum inside
      case 9: return a.neg(a.pown(a.bin(K::Sub, a.var(0), a.lit(fmt_g(r_.uniform(-0.5, 1.5), 3))), 2));
      case 10: return a.bin(K::Mul, a.var(0), a.bin(K::Sub, a.lit("1"), a.var(0)));
      // Jumps: sign changes without a zero unless the value at the jump is 0.
      case 11: return a.bin(K::Add, a.un(Fn::Sign, affine()), a.lit(fmt_g(r_.uniform(0, 1.5), 2)));
      case 12: return a.bin(K::Atan2, affine(), a.neg(a.lit(fmt_g(r_.uniform(0.1, 2), 2))));
      default: return a.bin(K::Add, rvar(), a.bin(K::Mul, a.lit(fmt_g(r_.uniform(0.01, 1), 2)), rvar()));
    }
  }

  int expression() {
    int e = r_.pick(3) == 0 ? family() : tree(1 + r_.pick(4));
    if (!s_.ar.uses_var(e)) e = s_.ar.bin(K::Add, e, rvar());
    return e;
  }

  // A bound variable-free of undefined points (for `e <= g(T, u)`).
  int variable_bound() {
    Arena& a = s_.ar;
    int g = a.bin(K::Mul, signed_lit(), rvar());
    if (r_.pick(2)) g = a.bin(K::Add, g, a.un(r_.pick(2) ? Fn::Sin : Fn::Cos, rvar()));
    if (r_.pick(3) == 0) g = a.bin(K::Add, g, a.un(Fn::Sqr, rvar()));
    return g;
  }

 private:
  Spec& s_;
  Random& r_;
};

// A decimal just beyond (dir = +1) or short of (dir = -1) x, or x itself.
std::string near(double x, int dir, Random& r) {
  static const double rel[] = {1e-1, 1e-3, 1e-6, 1e-9, 1e-12, 1e-15, 0};
  const double d = rel[r.pick(7)] * std::max(std::fabs(x), 1.0);
  double v = x + dir * d;
  if (r.pick(5) == 0) return fmt_g(v, 1 + r.pick(4));  // a short decimal, either side
  if (!std::isfinite(v)) v = x;
  return fmt_g(v, 17);
}

int literal_node(Arena& a, const std::string& s) {
  if (!s.empty() && s[0] == '-') return a.neg(a.lit(s.substr(1)));
  return a.lit(s);
}

// ---------------------------------------------------------------------------
// Running and judging questions.

struct Tally {
  std::size_t specs = 0, questions = 0, safe = 0, violated = 0, unknown = 0, rejected = 0;
  std::size_t unconfirmed = 0;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  double verify_seconds = 0, slowest = 0;  // time in verify, and its slowest spec
  std::string slowest_text;  // witnesses that MPFR could neither confirm nor refute
  std::map<std::string, std::size_t> per_form_unsafe_found;
  std::vector<std::string> rejections;
  std::vector<std::pair<std::string, std::string>> failures;  // spec text, message
  std::map<std::string, std::size_t> causes;                   // failure counts by kind
  double first_failure_seconds = -1;
  std::size_t first_failure_question = 0;
};

struct Judge {
  const Spec& s;
  const ivm::Problem& p;
  std::vector<int> index;  // my variable -> problem variable
  PointSetter ps;
  Evaluator ev;

  Judge(const Spec& spec, const ivm::Problem& prob) : s(spec), p(prob), ps(spec), ev(spec.ar) {
    for (const auto& v : s.vars) index.push_back(p.find_var(v.name));
  }

  // Loads a witness box; false (with why) if it is not a point of the domain.
  bool load_box(const ivm::Box& box, std::string& why) {
    if (box.size() != p.vars.size()) {
      why = "witness box has the wrong size";
      return false;
    }
    for (std::size_t i = 0; i < s.vars.size(); ++i) {
      const int k = index[i];
      if (k < 0) { why = "variable " + s.vars[i].name + " missing from the problem"; return false; }
      const ivm::Interval x = box[static_cast<std::size_t>(k)];
      if (x.is_empty() || x.lo() != x.hi()) { why = "witness coordinate of " + s.vars[i].name + " is not a point"; return false; }
      if (mpfr_cmp_d(s.vars[i].lo.hi.v, x.lo()) > 0 || mpfr_cmp_d(s.vars[i].hi.lo.v, x.lo()) < 0) {
        why = "witness coordinate of " + s.vars[i].name + " = " + fmt_g(x.lo(), 17) + " is outside its domain";
        return false;
      }
      ps.slot(i).set_d(x.lo(), x.hi());
      ps.raw()[i] = &ps.slot(i);
    }
    return true;
  }

  std::string box_text(const ivm::Box& box) const {
    std::string t;
    for (std::size_t i = 0; i < s.vars.size(); ++i)
      t += (i ? ", " : "") + s.vars[i].name + " = " + fmt_g(box[static_cast<std::size_t>(index[i])].lo(), 17);
    return t;
  }

  // Sign of the != expression at the loaded point: +1 / -1 certified, 0 a
  // certified zero or undefined point, 2 inconclusive.
  int ne_sign(const Question& q) {
    ev.eval(ps.raw());
    const IV& d = ev.value(q.atoms[0].a);
    if (d.def == Def::No) return 0;
    if (d.def != Def::Yes) return 2;
    if (d.is_zero()) return 0;
    if (mpfr_sgn(d.lo.v) > 0) return 1;
    if (mpfr_sgn(d.hi.v) < 0) return -1;
    return 2;
  }

  // Bisects between two points of opposite certified signs. Empty when it
  // ends at a zero, a possibly undefined point or a possible pole; else why not.
  std::string check_sign_change(const Question& q, const ivm::Box& pa, const ivm::Box& pb, int sa) {
    const std::size_t n = s.vars.size();
    std::vector<std::unique_ptr<Num>> a, b, m;
    for (std::size_t i = 0; i < n; ++i) {
      a.push_back(std::make_unique<Num>());
      b.push_back(std::make_unique<Num>());
      m.push_back(std::make_unique<Num>());
      mpfr_set_d(a[i]->v, pa[static_cast<std::size_t>(index[i])].lo(), MPFR_RNDN);
      mpfr_set_d(b[i]->v, pb[static_cast<std::size_t>(index[i])].lo(), MPFR_RNDN);
    }
    auto load = [&](const std::vector<std::unique_ptr<Num>>& x) {
      for (std::size_t i = 0; i < n; ++i) {
        mpfr_set(ps.slot(i).lo.v, x[i]->v, MPFR_RNDD);
        mpfr_set(ps.slot(i).hi.v, x[i]->v, MPFR_RNDU);
        ps.slot(i).def = Def::Yes;
        ps.raw()[i] = &ps.slot(i);
      }
    };
    for (int it = 0; it < 160; ++it) {
      for (std::size_t i = 0; i < n; ++i) {
        mpfr_add(m[i]->v, a[i]->v, b[i]->v, MPFR_RNDN);
        mpfr_div_2ui(m[i]->v, m[i]->v, 1, MPFR_RNDN);
      }
      load(m);
      const int sm = ne_sign(q);
      if (sm == 0 || sm == 2) return "";
      if (sm == sa) std::swap(a, m);
      else std::swap(b, m);
    }
    // The segment [a, b] is tiny. Over its hull, an expression that is
    // defined and continuous (no sign() or atan2 cut straddled) has a zero
    // by the intermediate value theorem; a possibly undefined one may have a
    // pole there (undefined: a violation too). A jump is a zero only if the
    // expression is 0 at the jump itself.
    for (std::size_t i = 0; i < n; ++i) {
      mpfr_min(ps.slot(i).lo.v, a[i]->v, b[i]->v, MPFR_RNDD);
      mpfr_max(ps.slot(i).hi.v, a[i]->v, b[i]->v, MPFR_RNDU);
      ps.slot(i).def = Def::Yes;
      ps.raw()[i] = &ps.slot(i);
    }
    ev.eval(ps.raw());
    if (ev.value(q.atoms[0].a).def != Def::Jump) return "";
    ev.set_limit_mode(true);
    ev.eval(ps.raw());
    ev.set_limit_mode(false);
    const IV& d = ev.value(q.atoms[0].a);
    if (d.def != Def::Yes || d.contains_zero()) return "";
    return "the sign change is a jump of a defined expression, not a zero (at the jump, within 2^-160, the value is " +
           fmt_g(d.mid_d(), 6) + ")";
    return "";
  }
};

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

ivm::VerifyOptions fuzz_options() {
  ivm::VerifyOptions o;
  o.threads = 1;
  o.max_boxes_per_constraint = 20000;
  o.time_limit = 0.5;
  return o;
}

// Compiles, verifies and judges one spec. Failures go to the tally.
// `samples` may be empty (then they are made here from `rnd`).
void run_spec(const Spec& spec, std::uint64_t seed, Random& rnd, Tally& t, std::vector<ivm::Verdict>* verdicts = nullptr) {
  const std::string text = spec.text();
  auto fail = [&](const std::string& what, const std::string& cause = "other") {
    ++t.causes[cause];
    if (t.first_failure_seconds < 0) {
      t.first_failure_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t.start).count();
      t.first_failure_question = t.questions;
    }
    std::ostringstream m;
    m << "[" << cause << "] " << what << "\n--- spec (reproduce with IVM_DIFF_SEED=" << seed << " IVM_DIFF_QUESTIONS=1) ---\n" << text << "---";
    t.failures.emplace_back(text, m.str());
  };
  ++t.specs;
  ivm::Problem problem;
  try {
    problem = ivm::compile_spec(text, "fuzz.ivm");
  } catch (const ivm::SpecError& e) {
    ++t.rejected;
    if (t.rejections.size() < 5) t.rejections.push_back(e.format() + text);
    return;
  } catch (const std::exception& e) {
    fail(std::string("compile_spec threw a non-SpecError exception: ") + e.what(), "exception");
    return;
  }
  if (problem.constraints.size() != spec.qs.size()) {
    fail("the problem has " + std::to_string(problem.constraints.size()) + " constraints, the spec " +
         std::to_string(spec.qs.size()));
    return;
  }
  ivm::VerifyReport report;
  try {
    const auto t0 = std::chrono::steady_clock::now();
    report = ivm::verify(problem, fuzz_options());
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t.verify_seconds += dt;
    if (dt > t.slowest) {
      t.slowest = dt;
      t.slowest_text = text;
    }
  } catch (const std::exception& e) {
    fail(std::string("verify threw: ") + e.what(), "exception");
    return;
  }
  if (report.constraints.size() != spec.qs.size()) {
    fail("the report has " + std::to_string(report.constraints.size()) + " constraints");
    return;
  }
  Judge j(spec, problem);
  const std::vector<Sample> samples = make_samples(spec, rnd);
  // Oracle status of every question at every sample (first violation kept).
  std::vector<int> first_violation(spec.qs.size(), -1);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    j.ev.eval(j.ps.at(samples[k]));
    for (std::size_t qi = 0; qi < spec.qs.size(); ++qi)
      if (first_violation[qi] < 0 && question_status(j.ev, spec.qs[qi]) == Status::Violated)
        first_violation[qi] = static_cast<int>(k);
  }
  for (std::size_t qi = 0; qi < spec.qs.size(); ++qi) {
    const Question& q = spec.qs[qi];
    const ivm::ConstraintReport& cr = report.constraints[qi];
    ++t.questions;
    if (verdicts) verdicts->push_back(cr.verdict);
    const std::string head = "question " + q.label + " (" + kFormName[static_cast<int>(q.form)] + "): ";
    if (cr.name != q.label) {
      fail(head + "report names it '" + cr.name + "'");
      continue;
    }
    switch (cr.verdict) {
      case ivm::Verdict::Unknown: ++t.unknown; break;
      case ivm::Verdict::Safe:
        ++t.safe;
        if (first_violation[qi] >= 0) {
          const Sample& p = samples[static_cast<std::size_t>(first_violation[qi])];
          j.ev.eval(j.ps.at(p));
          const bool undef = [&] {
            for (const Atom& at : q.atoms)
              if (j.ev.value(at.a).def == Def::No || (at.b >= 0 && j.ev.value(at.b).def == Def::No)) return true;
            return false;
          }();
          // Named as the compiler sees it: `a op b` with variables on both
          // sides is `a - b op 0`, an upper bound for <= / <, a lower one for >= / >.
          std::string cause = "SAFE but undefined at a point";
          const bool one_sided = q.form <= Form::CGt;
          const bool textual_upper = q.form == Form::Le || q.form == Form::Lt || q.form == Form::CLe || q.form == Form::CLt;
          if (!undef)
            for (const Atom& at : q.atoms)
              if (atom_status(j.ev, at) == Status::Violated) {
                const bool lower = q.var_bound && one_sided ? !textual_upper : at.b == q.expr;
                cause = std::string("SAFE but violated: ") + (at.rel == Rel::Ne ? "!= 0" : lower ? "lower bound" : "upper bound") +
                        (at.rel == Rel::Lt ? ", strict" : at.rel == Rel::Le ? ", non-strict" : "") +
                        (q.var_bound ? " (bound depends on the variables)" : "");
                break;
              }
          fail(head + "verify says SAFE, but MPFR certifies " + (undef ? "an undefined expression" : "a violation") +
               " at " + describe(spec, p), cause);
        }
        break;
      case ivm::Verdict::Violated: {
        ++t.violated;
        ++t.per_form_unsafe_found[kFormName[static_cast<int>(q.form)]];
        if (!cr.witness) {
          fail(head + "verify says VIOLATED without a witness", "VIOLATED without a witness");
          break;
        }
        const ivm::Witness& w = *cr.witness;
        std::string why;
        if (!j.load_box(w.point, why)) {
          fail(head + "verify says VIOLATED: " + why, "VIOLATED with a witness that is not a point of the domain");
          break;
        }
        if (q.form == Form::NeZero || q.form == Form::NeC) {
          const int s1 = j.ne_sign(q);
          if (!w.other) {
            if (s1 == 1 || s1 == -1)
              fail(head + "verify says VIOLATED (a zero) at " + j.box_text(w.point) + ", where MPFR certifies a nonzero value", "VIOLATED != 0 at a certified nonzero");
            else if (s1 == 2) ++t.unconfirmed;
            break;
          }
          if (s1 == 0) break;  // the first point is already a zero
          if (!j.load_box(*w.other, why)) {
            fail(head + "verify says VIOLATED by a sign change: second point: " + why, "VIOLATED with a witness that is not a point of the domain");
            break;
          }
          const int s2 = j.ne_sign(q);
          if (s2 == 0) break;
          if (s1 == 2 || s2 == 2) { ++t.unconfirmed; break; }
          if (s1 == s2) {
            fail(head + "verify says VIOLATED by a sign change between " + j.box_text(w.point) + " and " +
                 j.box_text(*w.other) + ", but MPFR gives the same sign at both", "VIOLATED != 0: no sign change");
            break;
          }
          const std::string jump = j.check_sign_change(q, w.point, *w.other, s1);
          if (!jump.empty())
            fail(head + "verify says VIOLATED by a sign change between " + j.box_text(w.point) + " and " +
                 j.box_text(*w.other) + ": " + jump, "VIOLATED != 0: a jump, not a zero");
          break;
        }
        j.ev.eval(j.ps.raw());
        const Status st = question_status(j.ev, q);
        if (st == Status::Holds)
          fail(head + "verify says VIOLATED at " + j.box_text(w.point) + ", where MPFR certifies that it holds", "VIOLATED at a point where it holds");
        else if (st == Status::Inconclusive)
          ++t.unconfirmed;
        break;
      }
    }
  }
}

// A random spec: 1 to 4 variables (time, uncertain, free), 1 to 3 constraints.
Spec random_spec(Random& r) {
  Spec s;
  // Domains: short decimals, often not doubles (0.1), sometimes wide.
  auto end_pair = [&](std::string& a, std::string& b) {
    static const char* nice[] = {"0", "1", "-1", "0.5", "2", "-0.25", "0.1", "3", "-2", "0.3", "1e-3", "0.75"};
    for (;;) {
      a = r.pick(2) ? nice[r.pick(12)] : fmt_g(r.uniform(-3, 3), 1 + r.pick(4));
      b = r.pick(2) ? nice[r.pick(12)] : fmt_g(r.uniform(-3, 3), 1 + r.pick(4));
      if (std::strtod(a.c_str(), nullptr) < std::strtod(b.c_str(), nullptr)) return;
    }
  };
  std::string a, b;
  switch (r.pick(5)) {
    case 0: s.declare("T", ivm::VarKind::Time, "0", "1", false, true); s.time_line = false; break;
    case 1: end_pair(a, b); s.declare("tau", ivm::VarKind::Time, a, b, false); break;
    default:
      if (r.pick(2)) s.declare("T", ivm::VarKind::Time, "0", "1", false);
      else { end_pair(a, b); s.declare("T", ivm::VarKind::Time, a, b, false); }
  }
  const int extra = r.pick(4);  // 0 to 3 more variables
  for (int i = 0; i < extra; ++i) {
    const bool is_free = r.pick(3) == 0;
    const std::string name = (is_free ? "f" : "u") + std::to_string(i + 1);
    if (!is_free && r.pick(2)) {
      static const char* tol[] = {"1e-4", "0.01", "0.5", "1", "0.001"};
      s.declare(name, ivm::VarKind::Uncertain, fmt_g(r.uniform(-2, 2), 1 + r.pick(3)), tol[r.pick(5)], true);
    } else {
      end_pair(a, b);
      s.declare(name, is_free ? ivm::VarKind::Free : ivm::VarKind::Uncertain, a, b, false);
    }
  }
  // The first variables' names must be known to the text printer before any
  // constraint is added: they are (declare fills s.vars).
  Generator g(s, r);
  const int nq = r.pick(5) == 0 ? 2 + r.pick(2) : 1;
  for (int k = 0; k < nq; ++k) {
    const int e = g.expression();
    const Form f = static_cast<Form>(r.pick(static_cast<int>(Form::Count)));
    const bool var_bound = f != Form::In && f != Form::NeZero && r.pick(5) == 0;
    int gb = var_bound ? g.variable_bound() : -1;
    // The sampled extremes of e (or of e - g for a variable bound).
    const int probe = gb >= 0 ? s.ar.bin(K::Sub, e, gb) : e;
    double lo = INFINITY, hi = -INFINITY;
    {
      Random sampler(r.pick(1 << 30));
      const std::vector<Sample> pts = make_samples(s, sampler);
      PointSetter ps(s);
      Evaluator ev(s.ar);
      for (const auto& p : pts) {
        ev.eval(ps.at(p));
        const IV& v = ev.value(probe);
        if (v.def != Def::Yes) continue;
        const double m = v.mid_d();
        if (!std::isfinite(m)) continue;
        lo = std::min(lo, m);
        hi = std::max(hi, m);
      }
    }
    if (!(lo <= hi)) { lo = -1; hi = 1; }
    // Bounds just inside or just outside the sampled range.
    const std::string up = near(hi, r.pick(2) ? 1 : -1, r), down = near(lo, r.pick(2) ? -1 : 1, r);
    auto bound = [&](const std::string& c) {
      const int l = literal_node(s.ar, c);
      return gb >= 0 ? s.ar.bin(K::Add, gb, l) : l;
    };
    switch (f) {
      case Form::Le: case Form::Lt: case Form::CGe: case Form::CGt:
        s.constrain(f, e, bound(up)); break;
      case Form::Ge: case Form::Gt: case Form::CLe: case Form::CLt:
        s.constrain(f, e, bound(down)); break;
      case Form::NeZero:
        s.constrain(f, e, -1); break;
      case Form::NeC: {
        // A value crossed inside, or one beyond the range.
        const std::string c = r.pick(2) ? fmt_g(lo + (hi - lo) * r.uniform(0, 1), 1 + r.pick(17)) : r.pick(2) ? up : down;
        s.constrain(f, e, bound(c));
        break;
      }
      default: {
        std::string l = down, h = up;
        if (std::strtod(l.c_str(), nullptr) > std::strtod(h.c_str(), nullptr)) std::swap(l, h);
        s.constrain(f, e, bound(l), bound(h));
      }
    }
  }
  return s;
}

void print_summary(const Tally& t, double seconds, std::uint64_t seed) {
  std::printf("[differential] seed %llu: %zu specs, %zu questions in %.1f s (%.1f questions/s); safe %zu, violated %zu, "
              "unknown %zu (%.1f%%); %zu specs rejected by the compiler; %zu witnesses not decidable in MPFR; %zu failures\n",
              static_cast<unsigned long long>(seed), t.specs, t.questions, seconds,
              seconds > 0 ? static_cast<double>(t.questions) / seconds : 0.0, t.safe, t.violated, t.unknown,
              t.questions ? 100.0 * static_cast<double>(t.unknown) / static_cast<double>(t.questions) : 0.0, t.rejected,
              t.unconfirmed, t.failures.size());
  std::printf("[differential] %.1f s in verify (slowest spec %.2f s:\n%s), the rest in the generator and the oracle\n",
              t.verify_seconds, t.slowest, t.slowest_text.c_str());
  if (t.first_failure_seconds >= 0)
    std::printf("[differential] first failure after %.2f s, at question %zu\n", t.first_failure_seconds,
                t.first_failure_question + 1);
  for (const auto& [cause, n] : t.causes) std::printf("[differential]   failures: %-60s %zu\n", cause.c_str(), n);
  for (const auto& [form, n] : t.per_form_unsafe_found) std::printf("[differential]   violated found, %-14s %zu\n", form.c_str(), n);
  for (const auto& r : t.rejections) std::printf("[differential] rejected spec:\n%s\n", r.c_str());
  std::fflush(stdout);
}

// Reports the failures, shortest specs first (the most readable ones).
void report_failures(Tally& t) {
  std::stable_sort(t.failures.begin(), t.failures.end(),
                   [](const auto& a, const auto& b) { return a.first.size() < b.first.size(); });
  const std::size_t shown = std::min<std::size_t>(t.failures.size(), std::stoull(env_or("IVM_DIFF_SHOW", "25")));
  for (std::size_t i = 0; i < shown; ++i) ADD_FAILURE() << t.failures[i].second;
  if (t.failures.size() > shown) ADD_FAILURE() << (t.failures.size() - shown) << " more failures not shown";
}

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
