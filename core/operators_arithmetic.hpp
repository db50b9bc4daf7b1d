// The operator table (core/operators.hpp), arithmetic: + - * /, unary
// minus, sqr, x^k for an integer k, and pow. Include core/operators.hpp,
// not this header.
#pragma once

#include "core/interval.hpp"
#include "core/operator_base.hpp"
#include "core/projections.hpp"

#include <cmath>

namespace ivm::ops {

struct Add : BinaryOp {
  static constexpr const char* name = "+";
  static constexpr Spelling spelling = Spelling::Syntax;
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, [[maybe_unused]] N b, N da, N db) {
    return d.add(da, db);
  }
  static Interval forward(const Interval& a, const Interval& b) noexcept { return a + b; }
  static bool partials(const Interval&, const Interval&, const Interval&, Interval& fa, Interval& fb) noexcept {
    fa = Interval(1.0);
    fb = Interval(1.0);
    return true;
  }
  static bool backward(const Interval& y, Interval& a, Interval& b) noexcept { return bwd_add(y, a, b); }
  static double point(double a, double b) noexcept { return a + b; }
};

struct Sub : BinaryOp {
  static constexpr const char* name = "-";
  static constexpr Spelling spelling = Spelling::Syntax;
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, [[maybe_unused]] N b, N da, N db) {
    return d.sub(da, db);
  }
  static Interval forward(const Interval& a, const Interval& b) noexcept { return a - b; }
  static bool partials(const Interval&, const Interval&, const Interval&, Interval& fa, Interval& fb) noexcept {
    fa = Interval(1.0);
    fb = -Interval(1.0);
    return true;
  }
  static bool backward(const Interval& y, Interval& a, Interval& b) noexcept { return bwd_sub(y, a, b); }
  static double point(double a, double b) noexcept { return a - b; }
};

struct Mul : BinaryOp {
  static constexpr const char* name = "*";
  static constexpr Spelling spelling = Spelling::Syntax;
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, [[maybe_unused]] N b, N da, N db) {
    return d.add(d.mul(da, b), d.mul(a, db));
  }
  static Interval forward(const Interval& a, const Interval& b) noexcept { return a * b; }
  static bool partials(const Interval& a, const Interval& b, const Interval&, Interval& fa, Interval& fb) noexcept {
    fa = b;
    fb = a;
    return true;
  }
  static bool backward(const Interval& y, Interval& a, Interval& b) noexcept { return bwd_mul(y, a, b); }
  static double point(double a, double b) noexcept { return a * b; }
};

struct Div : BinaryOp {
  static constexpr const char* name = "/";
  static constexpr Spelling spelling = Spelling::Syntax;
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, [[maybe_unused]] N b, N da, N db) {
    return d.div(d.sub(da, d.mul(y, db)), b);  // (a' - y b') / b
  }
  static Interval forward(const Interval& a, const Interval& b) noexcept { return a / b; }
  static bool defined(const Interval&, const Interval& b) noexcept { return inside_domain_div(b); }
  static bool partials(const Interval&, const Interval& b, const Interval& y, Interval& fa, Interval& fb) noexcept {
    if (b.contains_zero()) return false;
    fa = Interval(1.0) / b;
    fb = -(y / b);
    return true;
  }
  static bool backward(const Interval& y, Interval& a, Interval& b) noexcept { return bwd_div(y, a, b); }
  static double point(double a, double b) noexcept { return a / b; }
};

struct Neg : UnaryOp {
  static constexpr const char* name = "neg";
  static constexpr Spelling spelling = Spelling::Syntax;
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.neg(da);
  }
  static Interval forward(const Interval& a) noexcept { return -a; }
  static bool partials(const Interval&, const Interval&, Interval& fa) noexcept {
    fa = -Interval(1.0);
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_neg(y, a); }
  static double point(double a) noexcept { return -a; }
};

struct Sqr : UnaryOp {
  static constexpr const char* name = "sqr";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.mul(d.mul(d.cst(2.0), a), da);
  }
  static Interval forward(const Interval& a) noexcept { return ivm::sqr(a); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    fa = Interval(2.0) * a;
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_sqr(y, a); }
  static double point(double a) noexcept { return a * a; }
};

// x^k for an integer k (written x^k); k < 0 is 1 / x^-k, undefined at 0.
struct Pown : Total {
  static constexpr OpKind kind = OpKind::UnaryInt;
  static constexpr Spelling spelling = Spelling::Syntax;
  static constexpr const char* name = "^";
  template <class D, class N>
  static N derive(D& d, N, N a, int k, N da) {
    if (k == 0) return d.cst(0.0);
    if (k == 1) return da;
    return d.mul(d.mul(d.cst(static_cast<double>(k)), k == 2 ? a : d.pown(a, k - 1)), da);
  }
  static Interval forward(const Interval& a, int k) noexcept { return ivm::pown(a, k); }
  static bool defined(const Interval& a, int k) noexcept { return k >= 0 || inside_domain_div(a); }
  static bool partials(const Interval& a, int k, const Interval&, Interval& fa) noexcept {
    if (k == 0) {
      fa = Interval(0.0);
      return true;
    }
    if (k < 0 && a.contains_zero()) return false;
    fa = Interval(static_cast<double>(k)) * ivm::pown(a, k - 1);
    return true;
  }
  static bool backward(const Interval& y, Interval& a, int k) noexcept { return bwd_pown(y, a, k); }
  static double point(double a, int k) noexcept { return std::pow(a, static_cast<double>(k)); }
};

// pow(x, y) = exp(y log x): x > 0, or x = 0 with y > 0.
struct Pow : BinaryOp {
  static constexpr const char* name = "pow";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, [[maybe_unused]] N b, N da, N db) {
    return d.mul(y, d.add(d.mul(db, d.unary(Op::Log, a)), d.div(d.mul(b, da), a)));  // y (b' log a + b a'/a)
  }
  static Interval forward(const Interval& a, const Interval& b) noexcept { return ivm::pow(a, b); }
  static bool defined(const Interval& a, const Interval& b) noexcept { return inside_domain_pow(a, b); }
  static bool partials(const Interval& a, const Interval& b, const Interval& y, Interval& fa, Interval& fb) noexcept {
    if (a.lo() <= 0) return false;
    fa = b * (y / a);
    fb = y * ivm::log(a);
    return true;
  }
  static bool backward(const Interval& y, Interval& a, Interval& b) noexcept { return bwd_pow(y, a, b); }
  static double point(double a, double b) noexcept { return std::pow(a, b); }
};

}  // namespace ivm::ops
