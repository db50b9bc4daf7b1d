// The compiled expression graph: a flat array of scalar nodes in topological
// order, hash-consed so that a sub-expression written twice is one node.
//
// Model / workspace split: a Dag is immutable once built and may be shared by
// any number of threads; each thread evaluates into its own Workspace.
#pragma once

#include "core/interval.hpp"
#include "core/operators.hpp"

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace ivm {

using NodeId = std::uint32_t;
inline constexpr NodeId kNoNode = 0xffffffffu;

// Op, its kinds and op_name / op_arity: the operator table, core/operators.hpp.

// One node; which fields it uses depends on its operator's kind (OpKind).
struct Node {
  Op op = Op::Const;
  NodeId a = kNoNode;
  NodeId b = kNoNode;
  std::int32_t k = 0;
  std::uint32_t args_begin = 0;  // into Dag::args() for Det / Solve
  std::uint32_t args_count = 0;
  std::uint32_t aux_begin = 0;   // Solve: its n results in Workspace::aux
  Interval value;                // Const only
};

class Dag {
 public:
  std::size_t size() const noexcept { return nodes_.size(); }
  const Node& node(NodeId id) const noexcept { return nodes_[id]; }
  std::span<const Node> nodes() const noexcept { return nodes_; }
  // 0, 1, ..., size()-1: every node, as a cone.
  std::span<const NodeId> all() const noexcept { return all_; }
  std::span<const NodeId> args(const Node& n) const noexcept {
    return {args_.data() + n.args_begin, n.args_count};
  }
  std::size_t num_vars() const noexcept { return num_vars_; }
  std::size_t aux_size() const noexcept { return aux_size_; }
  // Number of nodes that were requested before sharing (the tree size).
  std::size_t requested() const noexcept { return requested_; }
  // A Const node's value, or nullptr.
  const Interval* constant(NodeId id) const noexcept {
    return nodes_[id].op == Op::Const ? &nodes_[id].value : nullptr;
  }
  // Does node `id` depend on variable `var`? (computed once at build time)
  bool depends_on(NodeId id, std::size_t var) const noexcept;
  // Is node `id` a Const node (a folded constant)?
  bool is_constant(NodeId id) const noexcept { return nodes_[id].op == Op::Const; }
  // Does node `id` depend on some variable? A node that does not and is no
  // Const is a constant expression left unfolded because it may be undefined.
  bool depends_on_variables(NodeId id) const noexcept;
  // Identifies the Dag a Workspace was sized for: a number given by
  // DagBuilder::finish, unique in the process, kept by copies and moves (a
  // copy is the same immutable graph); 0 for a default-constructed Dag.
  std::uint64_t id() const noexcept { return id_; }

 private:
  friend class DagBuilder;
  std::uint64_t id_ = 0;
  std::vector<Node> nodes_;
  std::vector<NodeId> args_;
  std::vector<NodeId> all_;
  std::vector<std::uint64_t> deps_;  // bitsets, words_per_node_ words per node
  std::size_t words_per_node_ = 0;
  std::size_t num_vars_ = 0;
  std::size_t aux_size_ = 0;
  std::size_t requested_ = 0;
};

// Thrown by DagBuilder when creating one more node would exceed its node
// limit (set_max_nodes): bounds the memory a hostile spec can take.
class NodeLimitError : public std::length_error {
 public:
  explicit NodeLimitError(std::size_t limit)
      : std::length_error("expression graph node limit reached"), limit_(limit) {}
  std::size_t limit() const noexcept { return limit_; }

 private:
  std::size_t limit_;
};

// Builds a Dag. Every call returns the id of an existing identical node when
// there is one (hash-consing), and folds operations on constants into a
// constant enclosure. Builder methods are guarded (they take their own
// rounding guard for constant folding).
//
// Folding keeps domain information (IEEE 1788 set semantics): an operation on
// constants is folded only when its arguments lie entirely inside its natural
// domain. When they lie entirely outside, the sub-expression is certainly
// undefined and becomes an empty constant (empty propagates through every
// operation, so the whole expression is then empty). When they lie partly
// inside (the enclosure of the real argument straddles a domain boundary), the
// operation node is kept over the constant, so that evaluation flags
// Workspace::domain_ok = false and nothing can be proven from it.
class DagBuilder {
 public:
  explicit DagBuilder(std::size_t num_vars);

  // At most this many distinct nodes (default: no limit); creating one more
  // throws NodeLimitError and leaves the builder unchanged.
  void set_max_nodes(std::size_t n) noexcept { max_nodes_ = n; }
  std::size_t max_nodes() const noexcept { return max_nodes_; }
  std::size_t num_vars() const noexcept { return dag_.num_vars_; }
  // Does node `id` depend on some variable? (Its dependency bitset is not
  // empty.) A node that does not is a constant expression, folded or not.
  bool depends_on_variables(NodeId id) const noexcept;
  // Does node `id` depend on variable `var`?
  bool depends_on(NodeId id, std::size_t var) const noexcept { return dag_.depends_on(id, var); }
  // An empty Const node: a certainly undefined constant expression.
  bool is_empty_constant(NodeId id) const noexcept {
    return node(id).op == Op::Const && node(id).value.is_empty();
  }

  NodeId constant(const Interval& value);
  NodeId variable(std::size_t index);
  NodeId unary(Op op, NodeId a);
  NodeId binary(Op op, NodeId a, NodeId b);
  NodeId pown(NodeId a, int n);
  // det of the n x n matrix whose entries are given by rows.
  NodeId det(std::span<const NodeId> entries, int n);
  // The n components of the solution x of M x = b (M by rows).
  std::vector<NodeId> solve(std::span<const NodeId> matrix, std::span<const NodeId> rhs, int n);

  const Node& node(NodeId id) const noexcept { return dag_.nodes_[id]; }
  // The arguments of a Det / Solve node built so far (empty for other nodes).
  std::span<const NodeId> args(const Node& n) const noexcept { return dag_.args(n); }
  std::size_t size() const noexcept { return dag_.nodes_.size(); }
  std::size_t requested() const noexcept { return dag_.requested_; }

  // Ends construction; the builder is left empty.
  Dag finish();

 private:
  NodeId intern(Node n, std::span<const NodeId> args = {});
  // A unary, integer-parameter or binary operation, folded on constants.
  template <class O>
  NodeId operation(Op op, NodeId a, NodeId b, std::int32_t k);
  // A constant's bounds are keyed by their bit patterns, so that equal empty
  // constants (NaN bounds) are one node too.
  struct Key {
    Op op; NodeId a, b; std::int32_t k; std::uint64_t lo, hi; std::vector<NodeId> args;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash { std::size_t operator()(const Key&) const noexcept; };
  Dag dag_;
  std::unordered_map<Key, NodeId, KeyHash> index_;
  std::size_t max_nodes_ = static_cast<std::size_t>(-1);
};

// A box: one interval per variable of the Dag.
using Box = std::vector<Interval>;

// Per-thread evaluation buffers, sized from one Dag. Every pass below checks
// that the workspace was made for the Dag it is given (its id and size) and
// throws std::invalid_argument otherwise: a programming error.
struct Workspace {
  explicit Workspace(const Dag& dag);
  // Was this workspace made for `dag` (or a copy of it)?
  bool fits(const Dag& dag) const noexcept { return dag_id_ == dag.id() && dag_size_ == dag.size(); }
  std::vector<Interval> values;  // one per node
  std::vector<Interval> aux;     // Solve results
  // Set by forward(): false when some operation was applied to an argument
  // partly outside its natural domain (sqrt of negatives, division by an
  // interval containing 0, ...). Nothing may be proven on such a box.
  bool domain_ok = true;
  // Set by forward(): false when an operation may be discontinuous on the box
  // (sign around 0, a pole, a branch cut). Implied by !domain_ok.
  bool continuous = true;
  // Set by forward(): true when some node's value is empty, i.e. some
  // sub-expression is certainly undefined at every point of the box (IEEE 1788
  // set semantics: an operation yields the empty set only when its argument
  // lies wholly outside its domain). Implies !domain_ok.
  bool some_empty = false;
  // Gradients (forward mode), filled by forward_gradient(): the row of node
  // `id` starts at grad[grad_row[id] * vars] (see gradient_row()). Rows are
  // numbered along the cone that was differentiated, so memory grows with the
  // cone, not with the whole Dag.
  std::vector<Interval> grad;
  std::vector<std::uint32_t> grad_row;
  std::vector<double> point;  // forward_point values, one per node
  std::vector<double> point_aux;  // forward_point's Solve results
  std::vector<char> live;     // scratch for contract()
  std::vector<Interval> adjoint;  // scratch for reverse_gradient()
  // Scratch for the derivatives of Solve results: reverse_gradient's
  // adjoints of the components (one per aux entry), forward_gradient's rows
  // (aux entries x variables).
  std::vector<Interval> aux_adjoint;
  std::vector<Interval> aux_grad;

 private:
  std::uint64_t dag_id_ = 0;
  std::size_t dag_size_ = 0;
};

// Interval value of every node over `box` (guarded: takes one rounding guard
// for the whole pass).
void forward(const Dag& dag, const Box& box, Workspace& ws);

// The nodes that `roots` depend on (roots included), in topological order.
// Evaluating only a constraint's cone is what makes per-constraint branch and
// bound cheap on a large model.
std::vector<NodeId> cone(const Dag& dag, std::span<const NodeId> roots);

// Interval values of the nodes of `nodes` (a cone, topologically sorted) over
// `box`; the other entries of ws.values are left as they were (guarded).
// ws.domain_ok / ws.continuous describe these nodes only.
void forward(const Dag& dag, const Box& box, Workspace& ws, std::span<const NodeId> nodes);

// Values and interval gradients of every node over `box` (guarded).
// gradient_row(ws, node, num_vars)[var].
void forward_gradient(const Dag& dag, const Box& box, Workspace& ws);

// Values and interval gradients of the nodes of `nodes` (a cone) with respect
// to the variables `vars` only: gradient_row(ws, node, vars.size())[j] is the
// derivative with respect to vars[j] (guarded). Memory: nodes.size() x
// vars.size() intervals.
void forward_gradient(const Dag& dag, const Box& box, Workspace& ws, std::span<const NodeId> nodes,
                      std::span<const std::uint32_t> vars);

// The gradient row of `node` after forward_gradient with `num_vars` variables
// (the node must be in the cone that was differentiated).
inline const Interval* gradient_row(const Workspace& ws, NodeId node, std::size_t num_vars) {
  return ws.grad.data() + static_cast<std::size_t>(ws.grad_row[node]) * num_vars;
}

// HC4Revise: contracts `box` to (a superset of) the points of `box` where
// node `root` takes a value in `target`. Returns false if that set is proven
// empty. Uses ws.values from a fresh forward pass it runs itself (guarded).
bool contract(const Dag& dag, NodeId root, const Interval& target, Box& box, Workspace& ws);
// The same on a cone of `root` (from cone()), without allocating.
bool contract(const Dag& dag, NodeId root, const Interval& target, Box& box, Workspace& ws,
              std::span<const NodeId> root_cone);

// Values over `box` and an interval enclosure of the gradient of node `root`
// with respect to `vars`, by one reverse (adjoint) sweep over the cone `nodes`
// of root: as sound as forward_gradient, and cheaper when there are many
// variables. gradient[j] is d root / d vars[j] (guarded).
void reverse_gradient(const Dag& dag, const Box& box, Workspace& ws, std::span<const NodeId> nodes, NodeId root,
                      std::span<const std::uint32_t> vars, std::vector<Interval>& gradient);

// Non-rigorous double evaluation at a point (round-to-nearest); fills ws.point.
void forward_point(const Dag& dag, std::span<const double> point, Workspace& ws);
void forward_point(const Dag& dag, std::span<const double> point, Workspace& ws,
                   std::span<const NodeId> nodes);

}  // namespace ivm
