// The operator codes and what every operator struct of the table
// (core/operators.hpp) builds on: IVM_OPERATORS (every operator, in the
// order of the Op codes), Op, OpKind (what a node holds), Spelling (how the
// spec language writes it), the defaults of ops::Total and the bases of the
// unary, binary and structural entries, and the structural entries
// themselves (Const, Var, Det, Solve, Pick), which have a kind and a name
// only. Include core/operators.hpp, not this header.
#pragma once

#include <cstdint>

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

}  // namespace ops

}  // namespace ivm
