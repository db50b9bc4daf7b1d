// The optimiser fuzzer's specs and their MPFR arithmetic: see optimize_spec.hpp.
#include "support/optimize_spec.hpp"

#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <sstream>
#include <stdexcept>

namespace ivm::test::optimize {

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

std::string decimal(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

std::string show(const mpq_class& q) { return decimal(q.get_d(), 17); }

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

std::pair<std::string, int> Arena::text_prec(int id, const std::vector<std::string>& names) const {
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

Evaluator::Evaluator(const Arena& ar) : ar_(ar), v_(ar.nodes().size()) {
  for (std::size_t i = 0; i < v_.size(); ++i)
    if (ar.nodes()[i].op == Op::Lit) v_[i] = enclose(ar.nodes()[i].lit);
}

void Evaluator::eval(const std::vector<Iv>& box) {
  for (std::size_t i = 0; i < v_.size(); ++i) node(ar_.nodes()[i], box, v_[i]);
}

void Evaluator::node(const Node& n, const std::vector<Iv>& box, Iv& r) {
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

void Evaluator::mul(const Iv& a, const Iv& b, Iv& r) {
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

void Evaluator::abs(const Iv& a, Iv& r) {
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

void Evaluator::sin(const Iv& a, Iv& r) {
  mpfr_sub(tmp_.hi(), a.hi(), a.lo(), MPFR_RNDU);
  mpfr_sin(r.lo(), a.lo(), MPFR_RNDD);
  mpfr_sin(r.hi(), a.lo(), MPFR_RNDU);
  mpfr_sub(r.lo(), r.lo(), tmp_.hi(), MPFR_RNDD);
  mpfr_add(r.hi(), r.hi(), tmp_.hi(), MPFR_RNDU);
  if (mpfr_cmp_si(r.lo(), -1) < 0) mpfr_set_si(r.lo(), -1, MPFR_RNDD);
  if (mpfr_cmp_si(r.hi(), 1) > 0) mpfr_set_si(r.hi(), 1, MPFR_RNDU);
}

std::string Spec::text() const {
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

Builder::Builder(const std::vector<std::string>& free_names, const std::vector<Var>& uncertain,
                 const std::string& free_lo, const std::string& free_hi) {
  s_.vars.push_back({"T", "0", "1"});
  for (const std::string& n : free_names) s_.vars.push_back({n, free_lo, free_hi});
  s_.free_count = free_names.size();
  for (const Var& u : uncertain) s_.vars.push_back(u);
}

void Builder::band(std::size_t x, const std::string& A, const std::string& W, const std::string& R,
                   const std::string& c, std::optional<std::size_t> u, bool two_sided) {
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

void Builder::sqr_wall(std::size_t x, const std::string& t0, const std::string& r) {
  Arena& a = s_.ar;
  const int lhs = a.un(Op::Sqr, a.bin(Op::Sub, T(), a.lit(t0)));
  const int rhs = a.bin(Op::Add, a.lit(r), a.bin(Op::Mul, a.lit("1e-6"), X(x)));
  add("wall", {rhs, lhs}, true, SqrWall{x, exact_decimal(t0), exact_decimal(r)});
}

void Builder::root_wall(std::size_t x, const std::string& t0) {
  Arena& a = s_.ar;
  const mpq_class q = exact_decimal(t0);
  const int rhs = q < 0 ? a.bin(Op::Add, T(), a.lit(t0.substr(1))) : a.bin(Op::Sub, T(), a.lit(t0));
  add("root", {a.bin(Op::Mul, X(x), X(x)), rhs}, false, RootWall{x, q});
}

void Builder::pinch(std::size_t x, const std::string& a1, const std::string& k1, const std::string& a2,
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

void Builder::ordinary(std::size_t x, std::optional<std::size_t> u, const std::string& m) {
  Arena& a = s_.ar;
  const int coef = u ? U(*u) : a.lit(m);
  const int e = a.bin(Op::Add, X(x), a.bin(Op::Mul, coef, T()));
  const mpq_class lo = exact_decimal(u ? s_.uncertain(*u).lo : m);
  const mpq_class hi = exact_decimal(u ? s_.uncertain(*u).hi : m);
  add("ord", {a.un(Op::Neg, a.lit("1")), e, a.lit("1")}, false, Ordinary{x, lo, hi});
}

void Builder::add(const std::string& family, std::vector<int> chain, bool ge, Facts f) {
  s_.cs.push_back({family + std::to_string(s_.cs.size() + 1), std::move(chain), ge, std::move(f)});
}

}  // namespace ivm::test::optimize
