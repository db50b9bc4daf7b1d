// The operator table (core/operators.hpp), the smooth elementary functions:
// sqrt, exp, log, the circular functions and their inverses, the
// hyperbolic functions, atan2. Include core/operators.hpp, not this header.
#pragma once

#include "core/interval.hpp"
#include "core/operator_base.hpp"
#include "core/projections.hpp"

#include <cmath>

namespace ivm::ops {

struct Sqrt : UnaryOp {
  static constexpr const char* name = "sqrt";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.div(da, d.mul(d.cst(2.0), y));  // undefined at 0
  }
  static Interval forward(const Interval& a) noexcept { return ivm::sqrt(a); }
  static bool defined(const Interval& a) noexcept { return inside_domain_sqrt(a); }
  static bool partials(const Interval& a, const Interval& y, Interval& fa) noexcept {
    if (y.contains_zero() || a.lo() < 0) return false;
    fa = Interval(1.0) / (Interval(2.0) * y);
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_sqrt(y, a); }
  static double point(double a) noexcept { return std::sqrt(a); }
};

struct Exp : UnaryOp {
  static constexpr const char* name = "exp";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.mul(y, da);
  }
  static Interval forward(const Interval& a) noexcept { return ivm::exp(a); }
  static bool partials(const Interval&, const Interval& y, Interval& fa) noexcept {
    fa = y;
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_exp(y, a); }
  static double point(double a) noexcept { return std::exp(a); }
};

struct Log : UnaryOp {
  static constexpr const char* name = "log";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.div(da, a);
  }
  static Interval forward(const Interval& a) noexcept { return ivm::log(a); }
  static bool defined(const Interval& a) noexcept { return inside_domain_log(a); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    if (a.lo() <= 0) return false;
    fa = Interval(1.0) / a;
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_log(y, a); }
  static double point(double a) noexcept { return std::log(a); }
};

struct Sin : UnaryOp {
  static constexpr const char* name = "sin";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.mul(d.unary(Op::Cos, a), da);
  }
  static Interval forward(const Interval& a) noexcept { return ivm::sin(a); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    fa = ivm::cos(a);
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_sin(y, a); }
  static double point(double a) noexcept { return std::sin(a); }
};

struct Cos : UnaryOp {
  static constexpr const char* name = "cos";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.neg(d.mul(d.unary(Op::Sin, a), da));
  }
  static Interval forward(const Interval& a) noexcept { return ivm::cos(a); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    fa = -ivm::sin(a);
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_cos(y, a); }
  static double point(double a) noexcept { return std::cos(a); }
};

struct Tan : UnaryOp {
  static constexpr const char* name = "tan";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.mul(d.add(d.cst(1.0), d.unary(Op::Sqr, y)), da);
  }
  static Interval forward(const Interval& a) noexcept { return ivm::tan(a); }
  static bool defined(const Interval& a) noexcept { return inside_domain_tan(a); }
  static bool partials(const Interval& a, const Interval& y, Interval& fa) noexcept {
    if (!inside_domain_tan(a)) return false;
    fa = Interval(1.0) + ivm::sqr(y);
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_tan(y, a); }
  static double point(double a) noexcept { return std::tan(a); }
};

struct Asin : UnaryOp {
  static constexpr const char* name = "asin";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.div(da, d.unary(Op::Sqrt, d.sub(d.cst(1.0), d.unary(Op::Sqr, a))));  // undefined at +-1
  }
  static Interval forward(const Interval& a) noexcept { return ivm::asin(a); }
  static bool defined(const Interval& a) noexcept { return inside_domain_asin(a); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    const Interval d = Interval(1.0) - ivm::sqr(a);
    if (d.lo() <= 0) return false;
    fa = Interval(1.0) / ivm::sqrt(d);
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_asin(y, a); }
  static double point(double a) noexcept { return std::asin(a); }
};

struct Acos : UnaryOp {
  static constexpr const char* name = "acos";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.neg(d.div(da, d.unary(Op::Sqrt, d.sub(d.cst(1.0), d.unary(Op::Sqr, a)))));
  }
  static Interval forward(const Interval& a) noexcept { return ivm::acos(a); }
  static bool defined(const Interval& a) noexcept { return inside_domain_asin(a); }
  static bool partials(const Interval& a, const Interval& y, Interval& fa) noexcept {
    if (!Asin::partials(a, y, fa)) return false;
    fa = -fa;
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_acos(y, a); }
  static double point(double a) noexcept { return std::acos(a); }
};

struct Atan : UnaryOp {
  static constexpr const char* name = "atan";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.div(da, d.add(d.cst(1.0), d.unary(Op::Sqr, a)));
  }
  static Interval forward(const Interval& a) noexcept { return ivm::atan(a); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    fa = Interval(1.0) / (Interval(1.0) + ivm::sqr(a));
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_atan(y, a); }
  static double point(double a) noexcept { return std::atan(a); }
};

struct Sinh : UnaryOp {
  static constexpr const char* name = "sinh";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.mul(d.unary(Op::Cosh, a), da);
  }
  static Interval forward(const Interval& a) noexcept { return ivm::sinh(a); }
  static bool partials(const Interval&, const Interval& y, Interval& fa) noexcept {
    fa = ivm::sqrt(Interval(1.0) + ivm::sqr(y));  // cosh = sqrt(1 + sinh^2), from the node's value
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_sinh(y, a); }
  static double point(double a) noexcept { return std::sinh(a); }
};

struct Cosh : UnaryOp {
  static constexpr const char* name = "cosh";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.mul(d.unary(Op::Sinh, a), da);
  }
  static Interval forward(const Interval& a) noexcept { return ivm::cosh(a); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    fa = ivm::sinh(a);
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_cosh(y, a); }
  static double point(double a) noexcept { return std::cosh(a); }
};

struct Tanh : UnaryOp {
  static constexpr const char* name = "tanh";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.mul(d.sub(d.cst(1.0), d.unary(Op::Sqr, y)), da);
  }
  static Interval forward(const Interval& a) noexcept { return ivm::tanh(a); }
  static bool partials(const Interval&, const Interval& y, Interval& fa) noexcept {
    fa = Interval(1.0) - ivm::sqr(y);  // 1 - tanh^2, from the node's value
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_tanh(y, a); }
  static double point(double a) noexcept { return std::tanh(a); }
};

// atan2(y, x): a = y, b = x. Undefined at the origin; jumps from pi to -pi
// across y = 0 for x < 0 (the branch cut).
struct Atan2 : BinaryOp {
  static constexpr const char* name = "atan2";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, [[maybe_unused]] N b, N da, N db) {
    return d.guard(d.div(d.sub(d.mul(b, da), d.mul(a, db)), d.add(d.unary(Op::Sqr, a), d.unary(Op::Sqr, b))),
                   // undefined where atan2 jumps (a = 0, b < 0): 1 / (a^2 + max(b, 0))
                   d.div(d.cst(1.0), d.add(d.unary(Op::Sqr, a), d.binary(Op::Max, b, d.cst(0.0)))));
  }
  static Interval forward(const Interval& a, const Interval& b) noexcept { return ivm::atan2(a, b); }
  static bool defined(const Interval& a, const Interval& b) noexcept {
    return !(a.contains_zero() && b.contains_zero());
  }
  static bool continuous(const Interval& a, const Interval& b) noexcept { return !(a.contains_zero() && b.lo() < 0); }
  static bool partials(const Interval& a, const Interval& b, const Interval&, Interval& fa, Interval& fb) noexcept {
    const Interval r2 = ivm::sqr(a) + ivm::sqr(b);
    if (r2.lo() <= 0 || (a.contains_zero() && b.lo() < 0)) return false;
    fa = b / r2;
    fb = -(a / r2);
    return true;
  }
  static bool backward(const Interval& y, Interval& a, Interval& b) noexcept { return bwd_atan2(y, a, b); }
  static double point(double a, double b) noexcept { return std::atan2(a, b); }
};

}  // namespace ivm::ops
