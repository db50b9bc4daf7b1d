#include "core/dag.hpp"

#include "core/linalg.hpp"

#include <atomic>
#include <bit>
#include <cstring>
#include <stdexcept>

namespace ivm {

bool Dag::depends_on(NodeId id, std::size_t var) const noexcept {
  if (var >= num_vars_) return false;
  return (deps_[id * words_per_node_ + var / 64] >> (var % 64)) & 1u;
}

std::size_t DagBuilder::KeyHash::operator()(const Key& k) const noexcept {
  std::size_t h = static_cast<std::size_t>(k.op) * 0x9e3779b97f4a7c15ull;
  auto mix = [&h](std::uint64_t v) { h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2); };
  mix(k.a);
  mix(k.b);
  mix(static_cast<std::uint32_t>(k.k));
  mix(k.lo);
  mix(k.hi);
  for (NodeId a : k.args) mix(a);
  return h;
}

DagBuilder::DagBuilder(std::size_t num_vars) {
  dag_.num_vars_ = num_vars;
  dag_.words_per_node_ = (num_vars + 63) / 64;
  if (dag_.words_per_node_ == 0) dag_.words_per_node_ = 1;
}

NodeId DagBuilder::intern(Node n, std::span<const NodeId> args) {
  ++dag_.requested_;
  Key key{n.op, n.a, n.b, n.k, 0, 0, std::vector<NodeId>(args.begin(), args.end())};
  if (n.op == Op::Const) {
    // By bit pattern: every empty constant is the same [NaN, NaN] value, and
    // NaN == NaN would be false.
    key.lo = std::bit_cast<std::uint64_t>(n.value.lo());
    key.hi = std::bit_cast<std::uint64_t>(n.value.hi());
  }
  if (auto it = index_.find(key); it != index_.end()) return it->second;
  if (dag_.nodes_.size() >= max_nodes_) throw NodeLimitError(max_nodes_);

  const NodeId id = static_cast<NodeId>(dag_.nodes_.size());
  if (!args.empty()) {
    n.args_begin = static_cast<std::uint32_t>(dag_.args_.size());
    n.args_count = static_cast<std::uint32_t>(args.size());
    dag_.args_.insert(dag_.args_.end(), args.begin(), args.end());
  }
  if (n.op == Op::Solve) {
    n.aux_begin = static_cast<std::uint32_t>(dag_.aux_size_);
    dag_.aux_size_ += static_cast<std::size_t>(n.k);
  }
  dag_.nodes_.push_back(n);

  // Dependency bitset: union of the children's.
  const std::size_t w = dag_.words_per_node_;
  dag_.deps_.resize(dag_.deps_.size() + w, 0);
  std::uint64_t* mine = &dag_.deps_[id * w];
  auto merge = [&](NodeId c) {
    if (c == kNoNode) return;
    const std::uint64_t* theirs = &dag_.deps_[c * w];
    for (std::size_t i = 0; i < w; ++i) mine[i] |= theirs[i];
  };
  if (n.op == Op::Var) mine[n.k / 64] |= std::uint64_t{1} << (n.k % 64);
  merge(n.a);
  merge(n.b);
  for (NodeId c : args) merge(c);

  index_.emplace(std::move(key), id);
  return id;
}

bool Dag::depends_on_variables(NodeId id) const noexcept {
  for (std::size_t i = 0; i < words_per_node_; ++i)
    if (deps_[id * words_per_node_ + i] != 0) return true;
  return false;
}

bool DagBuilder::depends_on_variables(NodeId id) const noexcept { return dag_.depends_on_variables(id); }

NodeId DagBuilder::constant(const Interval& value) {
  Node n;
  n.op = Op::Const;
  n.value = value;
  return intern(n);
}

NodeId DagBuilder::variable(std::size_t index) {
  if (index >= dag_.num_vars_) throw std::out_of_range("DagBuilder::variable: index out of range");
  Node n;
  n.op = Op::Var;
  n.k = static_cast<std::int32_t>(index);
  return intern(n);
}

// Folding on constant arguments (see the class comment): an empty argument or
// an empty result (arguments entirely outside the domain) gives the empty
// constant; arguments entirely inside the domain (O::defined, the predicate
// of the evaluator's domain flag) give the folded enclosure; otherwise the
// node is kept.
template <class O>
NodeId DagBuilder::operation(Op op, NodeId a, NodeId b, std::int32_t k) {
  if constexpr (O::kind == OpKind::Binary) {
    // An empty operand makes the result empty whatever the other one is.
    if (is_empty_constant(a)) return a;
    if (is_empty_constant(b)) return b;
    const Node& x = node(a);
    const Node& y = node(b);
    if (x.op == Op::Const && y.op == Op::Const) {
      const Interval xv = x.value, yv = y.value;
      Interval v;
      bool inside;
      {
        RoundingUpward up;
        v = O::forward(xv, yv);
        inside = O::defined(xv, yv);
      }
      if (v.is_empty()) return constant(Interval::empty());
      if (inside) return constant(v);
    }
  } else {
    if (const Node& x = node(a); x.op == Op::Const) {
      const Interval xv = x.value;
      if (xv.is_empty()) return a;
      Interval v;
      bool inside;
      {
        RoundingUpward up;
        if constexpr (O::kind == OpKind::UnaryInt) {
          v = O::forward(xv, k);
          inside = O::defined(xv, k);
        } else {
          v = O::forward(xv);
          inside = O::defined(xv);
        }
      }
      if (v.is_empty()) return constant(Interval::empty());
      if (inside) return constant(v);
    }
  }
  Node n;
  n.op = op;
  n.a = a;
  n.b = b;
  n.k = k;
  return intern(n);
}

NodeId DagBuilder::unary(Op op, NodeId a) {
  if (!is_op(op)) throw std::invalid_argument("DagBuilder::unary: not an operation");
  return visit_op(op, [&](auto o) -> NodeId {
    using O = decltype(o);
    if constexpr (O::kind == OpKind::Unary) return operation<O>(op, a, kNoNode, 0);
    else throw std::invalid_argument("DagBuilder::unary: not a unary operation");
  });
}

NodeId DagBuilder::binary(Op op, NodeId a, NodeId b) {
  if (!is_op(op)) throw std::invalid_argument("DagBuilder::binary: not an operation");
  return visit_op(op, [&](auto o) -> NodeId {
    using O = decltype(o);
    if constexpr (O::kind == OpKind::Binary) return operation<O>(op, a, b, 0);
    else throw std::invalid_argument("DagBuilder::binary: not a binary operation");
  });
}

NodeId DagBuilder::pown(NodeId a, int k) { return operation<ops::Pown>(Op::Pown, a, kNoNode, k); }

NodeId DagBuilder::det(std::span<const NodeId> entries, int n) {
  if (n <= 0 || entries.size() != static_cast<std::size_t>(n) * n)
    throw std::invalid_argument("DagBuilder::det: need n*n entries");
  for (NodeId e : entries)
    if (is_empty_constant(e)) return e;  // a certainly undefined entry
  Node node;
  node.op = Op::Det;
  node.k = n;
  return intern(node, entries);
}

std::vector<NodeId> DagBuilder::solve(std::span<const NodeId> matrix, std::span<const NodeId> rhs, int n) {
  if (n <= 0 || matrix.size() != static_cast<std::size_t>(n) * n || rhs.size() != static_cast<std::size_t>(n))
    throw std::invalid_argument("DagBuilder::solve: need n*n matrix entries and n right-hand sides");
  std::vector<NodeId> args(matrix.begin(), matrix.end());
  args.insert(args.end(), rhs.begin(), rhs.end());
  for (NodeId e : args)
    if (is_empty_constant(e)) return std::vector<NodeId>(static_cast<std::size_t>(n), e);  // certainly undefined
  Node s;
  s.op = Op::Solve;
  s.k = n;
  const NodeId sid = intern(s, args);
  std::vector<NodeId> out;
  out.reserve(n);
  for (int i = 0; i < n; ++i) {
    Node p;
    p.op = Op::Pick;
    p.a = sid;
    p.k = i;
    out.push_back(intern(p));
  }
  return out;
}

Dag DagBuilder::finish() {
  static std::atomic<std::uint64_t> last_id{0};
  index_.clear();
  dag_.all_.resize(dag_.nodes_.size());
  for (NodeId i = 0; i < dag_.all_.size(); ++i) dag_.all_[i] = i;
  dag_.id_ = ++last_id;
  Dag out = std::move(dag_);
  dag_ = Dag{};
  return out;
}

}  // namespace ivm
