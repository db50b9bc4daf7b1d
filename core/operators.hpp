// The operator table: every operation of the Dag described once.
//
// Each operator is a struct in namespace ivm::ops with static members only:
//   kind        what its node holds (OpKind below) and so how it is called;
//   name        op_name(); for a function of the spec language, its name there;
//   spelling    how the spec language writes it (the parser looks functions
//               up by name here);
// and, for the unary (f(a)), integer-parameter (f(a, k)) and binary (f(a, b))
// operators, the functions every pass needs (all inside RoundingUpward except
// point; ARGS = a | a, k | a, b):
//   forward(ARGS)    the enclosure of f with IEEE 1788 set semantics (core/elementary.cpp);
//   defined(ARGS)    are the arguments wholly inside f's natural domain? (else
//                    forward() flags Workspace::domain_ok and the builder does not fold);
//   continuous(ARGS) given defined(ARGS), is f continuous on the box? (else
//                    forward() flags Workspace::continuous: sign at 0, atan2's cut);
//   partials(a, [b | k,] y, fa[, fb])
//                    interval local derivatives over the box (y: the node's
//                    value), false when unknown there (a pole, a kink that is
//                    not Lipschitz, a jump); where f is only Lipschitz (abs,
//                    min, max) the generalised derivative keeps the mean-value
//                    enclosure valid;
//   backward(y, ARGS...)
//                    the HC4 projection (core/projections.cpp), contracting the
//                    arguments in place; false when proven empty;
//   point(ARGS)      double evaluation (round-to-nearest, not rigorous);
//   derive(d, y, ARGS, da[, db])
//                    the node of the derivative of y = f(ARGS) by the chain
//                    rule, built with d (core/derivative.hpp) from the
//                    arguments' derivatives da, db: undefined where f is not
//                    differentiable, sign-based where f is only Lipschitz.
// The structural nodes (Const, Var, Det, Solve, Pick) are entries too, with
// their kind and name only: each pass handles them itself.
//
// The one dispatch on the operator code is visit_op(op, f), which calls
// f(ops::Name{}) for the operator `op`; every pass (folding in DagBuilder,
// forward evaluation, contraction, gradients, point evaluation) is written
// once over the operator type with `if constexpr` on its kind, and the
// compiler inlines each operator's functions into its case.
//
// Adding an operator: its struct below, its name in IVM_OPERATORS, its
// elementary function (interval.hpp), projection (projections.hpp) and
// derivative rule (derive).
#pragma once

#include "core/interval.hpp"
#include "core/projections.hpp"

#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>
#include <utility>

namespace ivm {

// Every operator, in the order of the Op codes.
#define IVM_OPERATORS(X)                                   \
  X(Const) X(Var)                                          \
  X(Add) X(Sub) X(Mul) X(Div)                              \
  X(Neg) X(Sqr) X(Sqrt) X(Exp) X(Log)                      \
  X(Sin) X(Cos) X(Tan) X(Asin) X(Acos) X(Atan)             \
  X(Sinh) X(Cosh) X(Tanh)                                  \
  X(Atan2) X(Abs) X(Sign) X(Min) X(Max) X(Pow) X(Pown)     \
  X(Det) X(Solve) X(Pick) X(Kink) X(Jump)

enum class Op : std::uint8_t {
#define IVM_OP_ENUMERATOR(name) name,
  IVM_OPERATORS(IVM_OP_ENUMERATOR)
#undef IVM_OP_ENUMERATOR
};

#define IVM_OP_ONE(name) +1
inline constexpr unsigned kOpCount = 0 IVM_OPERATORS(IVM_OP_ONE);
#undef IVM_OP_ONE

// What a node of the operator holds (see Node in core/dag.hpp).
enum class OpKind : std::uint8_t {
  Const,     // value
  Var,       // k = variable index into the Box
  Unary,     // a
  UnaryInt,  // a, k = an integer parameter (pown's exponent)
  Binary,    // a, b
  Det,       // args = n*n entries by rows, k = n
  Solve,     // args = n*n entries of M by rows, then n entries of b; k = n.
             // Its own value is unused; Pick nodes read its components.
  Pick,      // a = a Solve node, k = component index (0-based)
};

// How the spec language writes an operator.
enum class Spelling : std::uint8_t {
  Syntax,  // its own syntax (+ - * / ^, unary minus, literals, names, det, solve)
  Call,    // name(x), componentwise (unary), or name(x, y), elementwise (binary)
  Fold,    // name(x): over the components of x; name(x, y, ...): elementwise,
           // folded from the left (binary min and max)
};

namespace ops {

// Defaults: defined on all reals, continuous there.
struct Total {
  template <class... A>
  static constexpr bool defined(const A&...) noexcept { return true; }
  template <class... A>
  static constexpr bool continuous(const A&...) noexcept { return true; }
};
struct UnaryOp : Total {
  static constexpr OpKind kind = OpKind::Unary;
  static constexpr Spelling spelling = Spelling::Call;
};
struct BinaryOp : Total {
  static constexpr OpKind kind = OpKind::Binary;
  static constexpr Spelling spelling = Spelling::Call;
};
template <OpKind K>
struct Structural {
  static constexpr OpKind kind = K;
  static constexpr Spelling spelling = Spelling::Syntax;
};

// ---- structural nodes ---------------------------------------------------------------
struct Const : Structural<OpKind::Const> { static constexpr const char* name = "const"; };
struct Var : Structural<OpKind::Var> { static constexpr const char* name = "var"; };
struct Det : Structural<OpKind::Det> { static constexpr const char* name = "det"; };
struct Solve : Structural<OpKind::Solve> { static constexpr const char* name = "solve"; };
struct Pick : Structural<OpKind::Pick> { static constexpr const char* name = "pick"; };

// ---- arithmetic -----------------------------------------------------------------------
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

// ---- elementary functions -------------------------------------------------------------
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

struct Abs : UnaryOp {
  static constexpr const char* name = "abs";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.mul(d.unary(Op::Kink, a), da);  // the one-sided derivatives (Kink)
  }
  static Interval forward(const Interval& a) noexcept { return ivm::abs(a); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    fa = a.lo() > 0 ? Interval(1.0) : a.hi() < 0 ? -Interval(1.0) : Interval(-1.0, 1.0);
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_abs(y, a); }
  static double point(double a) noexcept { return std::fabs(a); }
};

// sign: -1, 0 or 1; jumps at 0.
struct Sign : UnaryOp {
  static constexpr const char* name = "sign";
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, N da) {
    return d.guard(d.cst(0.0), d.div(d.cst(1.0), a));  // 0, undefined at 0 where sign jumps
  }
  static Interval forward(const Interval& a) noexcept { return ivm::sign(a); }
  static bool continuous(const Interval& a) noexcept { return !a.contains_zero(); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    if (a.contains_zero()) return false;
    fa = Interval(0.0);  // zero derivative away from 0
    return true;
  }
  static bool backward(const Interval& y, Interval& a) noexcept { return bwd_sign(y, a); }
  static double point(double a) noexcept { return a > 0 ? 1.0 : a < 0 ? -1.0 : 0.0; }
};

// min and max: where neither argument certainly wins, the generalised
// derivative is a convex combination.
inline bool winner_partials(bool a_wins, bool b_wins, Interval& fa, Interval& fb) noexcept {
  if (a_wins) {
    fa = Interval(1.0);
    fb = Interval(0.0);
  } else if (b_wins) {
    fa = Interval(0.0);
    fb = Interval(1.0);
  } else {
    fa = Interval(0.0, 1.0);
    fb = Interval(0.0, 1.0);
  }
  return true;
}

struct Min : BinaryOp {
  static constexpr const char* name = "min";
  static constexpr Spelling spelling = Spelling::Fold;
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, [[maybe_unused]] N b, N da, N db) {
    return d.sub(d.mul(d.cst(0.5), d.add(da, db)),
                 d.mul(d.mul(d.cst(0.5), d.unary(Op::Kink, d.sub(a, b))), d.sub(da, db)));
  }
  static Interval forward(const Interval& a, const Interval& b) noexcept { return ivm::min(a, b); }
  static bool partials(const Interval& a, const Interval& b, const Interval&, Interval& fa, Interval& fb) noexcept {
    return winner_partials(a.hi() < b.lo(), b.hi() < a.lo(), fa, fb);
  }
  static bool backward(const Interval& y, Interval& a, Interval& b) noexcept { return bwd_min(y, a, b); }
  // fmin(a, b) as glibc computes it: b when a == b (min(0, -0) = -0), the
  // other argument when one is NaN; spelled out, since the compiler may swap
  // the arguments of the (commutative) std::fmin.
  static double point(double a, double b) noexcept { return a < b || std::isnan(b) ? a : b; }
};

struct Max : BinaryOp {
  static constexpr const char* name = "max";
  static constexpr Spelling spelling = Spelling::Fold;
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, [[maybe_unused]] N a, [[maybe_unused]] N b, N da, N db) {
    return d.add(d.mul(d.cst(0.5), d.add(da, db)),
                 d.mul(d.mul(d.cst(0.5), d.unary(Op::Kink, d.sub(a, b))), d.sub(da, db)));
  }
  static Interval forward(const Interval& a, const Interval& b) noexcept { return ivm::max(a, b); }
  static bool partials(const Interval& a, const Interval& b, const Interval&, Interval& fa, Interval& fb) noexcept {
    return winner_partials(a.lo() > b.hi(), b.lo() > a.hi(), fa, fb);
  }
  static bool backward(const Interval& y, Interval& a, Interval& b) noexcept { return bwd_max(y, a, b); }
  static double point(double a, double b) noexcept { return a > b || std::isnan(b) ? a : b; }  // as Min's
};

// ---- kinks: the derivatives of abs, min and max --------------------------------------
// Not functions of the spec language: diff() builds them. Where x = 0 the
// derivative of abs(x) has two one-sided values, -x' and x', and a bound on
// it must hold for both (docs/language.md, "Kinks"). kink(x) is the sign
// that gives them, "seen from within" a box: over a box where x >= 0 it is
// 1, even where x = 0 at the box's end (abs(x) = x on the box, so x' is the
// one-sided derivative there from inside the box; the other side's is the
// neighbouring box's, where x <= 0), likewise -1 where x <= 0, and [-1, 1]
// where x takes both signs or is 0 at a single point. At a point where x = 0
// exactly both one-sided values are in the enclosure; where the enclosure of
// a point is [0, e] (a rounding) 1 gives x' either way: the derivative if
// x > 0, one of the two one-sided ones if x = 0. So a witness is always a
// one-sided value, never the mean of two (which may satisfy a bound, such as
// |x'| >= 0.5, that neither one-sided value breaks).
inline Interval kink_sign(const Interval& x) noexcept {
  if (x.is_empty()) return x;
  if (x.lo() >= 0 && x.hi() > 0) return Interval(1.0);
  if (x.hi() <= 0 && x.lo() < 0) return Interval(-1.0);
  return Interval(-1.0, 1.0);
}
// Is kink(x) one sign over the whole box (seen from within)?
inline bool kink_constant(const Interval& x) noexcept {
  return (x.lo() >= 0 && x.hi() > 0) || (x.hi() <= 0 && x.lo() < 0);
}

struct Kink : UnaryOp {
  static constexpr const char* name = "kink";
  static constexpr Spelling spelling = Spelling::Syntax;
  template <class D, class N>
  static N derive(D& d, [[maybe_unused]] N y, N a, N da) {
    return d.binary(Op::Jump, a, da);  // 0, undefined where the first derivative jumps
  }
  static Interval forward(const Interval& a) noexcept { return kink_sign(a); }
  static bool continuous(const Interval& a) noexcept { return kink_constant(a); }
  static bool partials(const Interval& a, const Interval&, Interval& fa) noexcept {
    if (!kink_constant(a)) return false;
    fa = Interval(0.0);
    return true;
  }
  // Its values are -1 and 1: a target without 1 leaves the points where
  // x <= 0, one without -1 those where x >= 0 (x = 0 has both).
  static bool backward(const Interval& y, Interval& a) noexcept {
    const bool plus = y.contains(1.0), minus = y.contains(-1.0);
    if (!plus && !minus) return false;
    if (!plus) a = intersect(a, Interval(-Interval::inf(), 0.0));
    if (!minus) a = intersect(a, Interval(0.0, Interval::inf()));
    return !a.is_empty();
  }
  static double point(double a) noexcept { return a > 0 ? 1.0 : a < 0 ? -1.0 : 0.0; }
};

// jump(x, x'): the derivative of kink(x) times what it multiplies, the term
// of a second derivative that a kink adds: 0 where the first derivative does
// not jump, undefined where it does (x = 0 and x' != 0: the speed changes at
// an instant, the acceleration there is no number). Unlike kink this is a
// property of the instant, not of a side: a box whose end is such an
// instant holds it, so the term is 0 only where x cannot vanish, or where
// x' = 0 (x touches 0 without crossing); elsewhere it is [0, 0] and partly
// undefined: nothing is proven there, and a witness needs a point where the
// jump is certain (x = [0, 0], x' away from 0).
inline bool jump_defined(const Interval& x, const Interval& dx) noexcept {
  return !x.contains_zero() || (dx.lo() == 0 && dx.hi() == 0);
}
struct Jump : BinaryOp {
  static constexpr const char* name = "jump";
  static constexpr Spelling spelling = Spelling::Syntax;
  template <class D, class N>
  static N derive(D& d, N y, [[maybe_unused]] N a, [[maybe_unused]] N b, [[maybe_unused]] N da,
                  [[maybe_unused]] N db) {
    return d.guard(d.cst(0.0), y);  // 0 where it is defined
  }
  static Interval forward(const Interval& a, const Interval& b) noexcept {
    if (a.is_empty() || b.is_empty()) return Interval::empty();
    if (a.lo() == 0 && a.hi() == 0 && !b.contains_zero()) return Interval::empty();
    return Interval(0.0);
  }
  static bool defined(const Interval& a, const Interval& b) noexcept { return jump_defined(a, b); }
  static bool continuous(const Interval& a, const Interval& b) noexcept { return jump_defined(a, b); }
  static bool partials(const Interval& a, const Interval& b, const Interval&, Interval& fa, Interval& fb) noexcept {
    if (!jump_defined(a, b)) return false;
    fa = fb = Interval(0.0);
    return true;
  }
  static bool backward(const Interval& y, Interval& a, Interval& b) noexcept {
    return y.contains_zero() && !forward(a, b).is_empty();
  }
  static double point(double a, double b) noexcept {
    return a == 0 && b != 0 ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  }
};

}  // namespace ops

// The one dispatch on the operator code: f(ops::Name{}) for op == Op::Name.
// `op` must be one of the enumerators (every node built by DagBuilder is).
template <class F>
[[gnu::always_inline]] constexpr decltype(auto) visit_op(Op op, F&& f) {
  switch (op) {
#define IVM_OP_CASE(name) \
  case Op::name: return std::forward<F>(f)(ops::name{});
    IVM_OPERATORS(IVM_OP_CASE)
#undef IVM_OP_CASE
  }
  __builtin_unreachable();
}

// Is `op` one of the enumerators?
constexpr bool is_op(Op op) noexcept { return static_cast<unsigned>(op) < kOpCount; }

constexpr OpKind op_kind(Op op) noexcept {
  return visit_op(op, [](auto o) { return decltype(o)::kind; });
}

// "+", "sqrt", "^", ...; "?" for a value that is no operator.
constexpr const char* op_name(Op op) noexcept {
  if (!is_op(op)) return "?";
  return visit_op(op, [](auto o) { return decltype(o)::name; });
}

// 0 (Const, Var), 1 (unary, Pown, Pick), 2 (binary), or -1 for n-ary (Det, Solve).
constexpr int op_arity(Op op) noexcept {
  if (!is_op(op)) return 1;
  const OpKind k = op_kind(op);
  if (k == OpKind::Const || k == OpKind::Var) return 0;
  if (k == OpKind::Binary) return 2;
  if (k == OpKind::Det || k == OpKind::Solve) return -1;
  return 1;
}

constexpr Spelling op_spelling(Op op) noexcept {
  return visit_op(op, [](auto o) { return decltype(o)::spelling; });
}

// The operator that the spec language calls `name` (Spelling::Call or Fold):
// "sin", "atan2", "min", ...; nullopt for any other name.
constexpr std::optional<Op> function_op(std::string_view name) noexcept {
  for (unsigned i = 0; i < kOpCount; ++i) {
    const Op op = static_cast<Op>(i);
    if (op_spelling(op) != Spelling::Syntax && name == op_name(op)) return op;
  }
  return std::nullopt;
}

}  // namespace ivm
