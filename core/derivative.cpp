#include "core/derivative.hpp"

#include <string>
#include <unordered_set>

namespace ivm {

NodeId Differentiator::guard(NodeId x, NodeId g) {
  // Built without the simplifications (mul_domain_kept would drop the guard
  // itself): 0 * atan(g) is exactly 0 where g is defined (atan is bounded),
  // flags the domain and is empty where g is not; the builder folds it only
  // when g is a constant certainly defined.
  return add(x, b_.binary(Op::Mul, cst(0.0), b_.unary(Op::Atan, g)));
}

void Differentiator::kids(NodeId id, std::vector<NodeId>& out) const {
  const Node& n = b_.node(id);
  switch (op_arity(n.op)) {
    case 0: break;
    case 1: out.push_back(n.a); break;  // unary, Pown, Pick (its Solve node)
    case 2:
      out.push_back(n.a);
      out.push_back(n.b);
      break;
    default:
      for (NodeId c : b_.args(n)) out.push_back(c);
  }
}

// Is some node of e's cone possibly undefined somewhere (an operation not
// defined on all reals, a Solve, an empty constant)? Memoised per node, so
// that many diff() of one large model cost one pass over it.
bool Differentiator::may_be_undefined(NodeId e) {
  std::vector<NodeId> stack{e}, k;
  while (!stack.empty()) {
    const NodeId id = stack.back();
    if (partial_.count(id)) {
      stack.pop_back();
      continue;
    }
    k.clear();
    kids(id, k);
    bool ready = true;
    for (NodeId c : k)
      if (!partial_.count(c)) {
        stack.push_back(c);
        ready = false;
      }
    if (!ready) continue;
    const Node& n = b_.node(id);
    bool partial = visit_op(n.op, [&](auto o) -> bool {
      using O = decltype(o);
      const Interval all = Interval::entire();
      if constexpr (O::kind == OpKind::Const) return n.value.is_empty();
      else if constexpr (O::kind == OpKind::Unary) return !O::defined(all);
      else if constexpr (O::kind == OpKind::UnaryInt) return !O::defined(all, n.k);
      else if constexpr (O::kind == OpKind::Binary) return !O::defined(all, all);
      else if constexpr (O::kind == OpKind::Solve || O::kind == OpKind::Pick) return true;
      else return false;  // Var, Det
    });
    for (NodeId c : k) partial = partial || partial_.at(c);
    partial_.emplace(id, partial);
    stack.pop_back();
  }
  return partial_.at(e);
}

// Does node `from` depend on node `target`? (Arguments come before the nodes
// that use them, so nodes numbered below target are not searched.) Gives up,
// answering no, after kReachBudget nodes: the caller then adds the guard,
// which is sound either way; so a hostile spec cannot make this quadratic.
bool Differentiator::reaches(NodeId from, NodeId target) const {
  constexpr std::size_t kReachBudget = 4096;
  if (from == target) return true;
  if (from < target) return false;
  std::vector<NodeId> stack{from}, k;
  std::unordered_set<NodeId> seen{from};
  while (!stack.empty()) {
    const NodeId id = stack.back();
    stack.pop_back();
    k.clear();
    kids(id, k);
    for (NodeId c : k) {
      if (c == target) return true;
      if (c > target && seen.insert(c).second) stack.push_back(c);
    }
    if (seen.size() > kReachBudget) return false;
  }
  return false;
}

bool Differentiator::varies(NodeId id) const {
  if (b_.depends_on(id, var_)) return true;
  for (std::size_t v : varying_)
    if (b_.depends_on(id, v)) return true;
  return false;
}

NodeId Differentiator::operator()(NodeId e) {
  const NodeId d = raw(e);
  if (may_be_undefined(e) && !reaches(d, e)) return guard(d, e);
  return d;
}

// Post-order over e's cone with an explicit stack; a node that does not
// depend on the variable has derivative 0 without visiting its cone.
NodeId Differentiator::raw(NodeId e) {
  std::vector<NodeId> stack{e}, k;
  while (!stack.empty()) {
    const NodeId id = stack.back();
    if (memo_.count(id)) {
      stack.pop_back();
      continue;
    }
    if (!varies(id)) {
      memo_.emplace(id, cst(0.0));
      stack.pop_back();
      continue;
    }
    const Node& n = b_.node(id);
    k.clear();
    if (n.op == Op::Pick) {  // needs the derivatives of its Solve node's arguments
      if (!solved_.count(n.a))
        for (NodeId c : b_.args(b_.node(n.a))) k.push_back(c);
    } else {
      kids(id, k);
    }
    bool ready = true;
    for (NodeId c : k)
      if (!memo_.count(c)) {
        stack.push_back(c);
        ready = false;
      }
    if (!ready) continue;
    const NodeId d = rule(id);
    memo_.emplace(id, d);
    stack.pop_back();
  }
  return memo_.at(e);
}

// The chain rule at one node, by the operator's derive() (the one dispatch:
// visit_op); the structural nodes here.
NodeId Differentiator::rule(NodeId id) {
  const Node n = b_.node(id);  // a copy: building may grow the node array
  return visit_op(n.op, [&](auto o) -> NodeId {
    using O = decltype(o);
    if constexpr (O::kind == OpKind::Const) {
      return cst(0.0);
    } else if constexpr (O::kind == OpKind::Var) {
      const auto v = static_cast<std::size_t>(n.k);
      if (v == var_) return cst(1.0);
      const std::size_t r = v < rates_.size() ? rates_[v] : kNoRate;
      if (r == kNoRate) return cst(0.0);
      if (r == kUnknownRate) return b_.constant(Interval::entire());
      return b_.variable(r);
    } else if constexpr (O::kind == OpKind::Unary) {
      return O::derive(*this, id, n.a, memo_.at(n.a));
    } else if constexpr (O::kind == OpKind::UnaryInt) {
      return O::derive(*this, id, n.a, static_cast<int>(n.k), memo_.at(n.a));
    } else if constexpr (O::kind == OpKind::Binary) {
      return O::derive(*this, id, n.a, n.b, memo_.at(n.a), memo_.at(n.b));
    } else if constexpr (O::kind == OpKind::Det) {
      // Cofactor expansion: det' = sum_ij (-1)^(i+j) det(minor_ij) A'_ij
      // (a polynomial identity, defined everywhere, unlike Jacobi's formula
      // with A^-1).
      const std::vector<NodeId> a(b_.args(n).begin(), b_.args(n).end());
      const int m = n.k;
      if (m == 1) return memo_.at(a[0]);
      NodeId sum = cst(0.0);
      std::vector<NodeId> minor;
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
          const NodeId da = memo_.at(a[static_cast<std::size_t>(i) * m + j]);
          if (is_value(da, 0.0)) continue;
          minor.clear();
          for (int r = 0; r < m; ++r)
            for (int c = 0; c < m; ++c)
              if (r != i && c != j) minor.push_back(a[static_cast<std::size_t>(r) * m + c]);
          NodeId cof = m == 2 ? minor[0] : b_.det(minor, m - 1);
          if ((i + j) % 2) cof = neg(cof);
          sum = add(sum, mul(cof, da));
        }
      return sum;
    } else if constexpr (O::kind == OpKind::Pick) {
      if (!solved_.count(n.a)) solve_rule(n.a);
      return solved_.at(n.a)[static_cast<std::size_t>(n.k)];
    } else {
      throw DerivativeError(std::string("no derivative for operator ") + O::name);
    }
  });
}

// x = solve(A, b): A x = b, so A x' = b' - A' x and x' = solve(A, b' - A' x)
// (undefined where A is singular, as x is).
void Differentiator::solve_rule(NodeId sid) {
  const Node s = b_.node(sid);
  const int m = s.k;
  const std::size_t mm = static_cast<std::size_t>(m) * m;
  const std::vector<NodeId> args(b_.args(s).begin(), b_.args(s).end());
  const std::span<const NodeId> A(args.data(), mm), rhs(args.data() + mm, static_cast<std::size_t>(m));
  const std::vector<NodeId> x = b_.solve(A, rhs, m);  // the existing Pick nodes (hash-consed)
  std::vector<NodeId> r(static_cast<std::size_t>(m));
  bool all_zero = true;
  for (int i = 0; i < m; ++i) {
    NodeId ri = memo_.at(rhs[static_cast<std::size_t>(i)]);
    for (int j = 0; j < m; ++j) ri = sub(ri, mul(memo_.at(A[static_cast<std::size_t>(i) * m + j]), x[static_cast<std::size_t>(j)]));
    r[static_cast<std::size_t>(i)] = ri;
    all_zero = all_zero && is_value(ri, 0.0);
  }
  if (all_zero) {
    solved_.emplace(sid, std::vector<NodeId>(static_cast<std::size_t>(m), cst(0.0)));
    return;
  }
  solved_.emplace(sid, b_.solve(A, r, m));
}

NodeId differentiate(DagBuilder& b, NodeId e, std::size_t var) { return Differentiator(b, var)(e); }

}  // namespace ivm
