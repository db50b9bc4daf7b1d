// The differential fuzzer's MPFR interval arithmetic: see
// differential_evaluator.hpp.
#include "support/differential_evaluator.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <stdexcept>

namespace ivm::test::differential {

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

std::string fmt_g(double x, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, x);
  return b;
}

std::string Arena::text(int id, const std::vector<std::string>& names) const {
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
bool Arena::uses_var(int id) const {
  const ENode& n = nodes[static_cast<std::size_t>(id)];
  if (n.k == K::Var) return true;
  return (n.a >= 0 && uses_var(n.a)) || (n.b >= 0 && uses_var(n.b));
}

int literal_node(Arena& a, const std::string& s) {
  if (!s.empty() && s[0] == '-') return a.neg(a.lit(s.substr(1)));
  return a.lit(s);
}

// ---------------------------------------------------------------------------
// The MPFR interval evaluator of an arena.

Evaluator::Evaluator(const Arena& ar) : ar_(ar), v_(new IV[ar.nodes.size()]), n_(ar.nodes.size()) {
  for (std::size_t i = 0; i < n_; ++i) {
    const ENode& e = ar.nodes[i];
    if (e.k == K::Lit) enclose_literal(e.lit, v_[i]);
    if (e.k == K::Pi) {
      mpfr_const_pi(v_[i].lo.v, MPFR_RNDD);
      mpfr_const_pi(v_[i].hi.v, MPFR_RNDU);
    }
  }
}

void Evaluator::eval(const std::vector<const IV*>& point) {
  for (std::size_t i = 0; i < n_; ++i) node(i, point);
}

// The Lipschitz enclosure of sin / cos (|f'| <= 1): f(lo) -+ width.
void Evaluator::lipschitz1(int (*f)(mpfr_ptr, mpfr_srcptr, mpfr_rnd_t), const IV& x, IV& r) {
  mpfr_sub(t1_.v, x.hi.v, x.lo.v, MPFR_RNDU);
  f(r.lo.v, x.lo.v, MPFR_RNDD);
  f(r.hi.v, x.lo.v, MPFR_RNDU);
  mpfr_sub(r.lo.v, r.lo.v, t1_.v, MPFR_RNDD);
  mpfr_add(r.hi.v, r.hi.v, t1_.v, MPFR_RNDU);
  if (mpfr_cmp_si(r.lo.v, -1) < 0) mpfr_set_si(r.lo.v, -1, MPFR_RNDD);
  if (mpfr_cmp_si(r.hi.v, 1) > 0) mpfr_set_si(r.hi.v, 1, MPFR_RNDU);
}

void Evaluator::mul(const IV& a, const IV& b, IV& r) {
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

void Evaluator::div(const IV& a, const IV& b, IV& r) {  // b does not contain 0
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

void Evaluator::node(std::size_t i, const std::vector<const IV*>& point) {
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

void Evaluator::pown(const IV& x, int n, IV& r) {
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

void Evaluator::atan2(const IV& y, const IV& x, IV& r) {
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

void Evaluator::unary(Fn f, const IV& a, IV& r) {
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

}  // namespace ivm::test::differential
