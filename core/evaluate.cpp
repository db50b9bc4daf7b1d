// Forward interval evaluation, HC4Revise, forward-mode interval derivatives
// and double evaluation of a Dag.
#include "core/dag.hpp"
#include "core/linalg.hpp"
#include "core/projections.hpp"

#include <Eigen/LU>

#include <cassert>
#include <stdexcept>

namespace ivm {

Workspace::Workspace(const Dag& dag)
    : values(dag.size()), aux(dag.aux_size()), point(dag.size()), dag_id_(dag.id()), dag_size_(dag.size()) {}

namespace {

[[noreturn, gnu::cold, gnu::noinline]] void workspace_mismatch() {
  throw std::invalid_argument("ivm::Workspace: made for another Dag than the one evaluated");
}
// Once at the start of every pass.
inline void check_workspace(const Dag& dag, const Workspace& ws) {
  if (!ws.fits(dag)) [[unlikely]] workspace_mismatch();
}

IMatrix gather_matrix(const Dag& dag, const Node& n, const std::vector<Interval>& v) {
  const int k = n.k;
  const auto args = dag.args(n);
  IMatrix M(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) M(i, j) = v[args[i * k + j]];
  return M;
}

// Evaluates one node from its children's values. Updates the domain and
// continuity flags. Must run inside RoundingUpward.
inline Interval eval_node(const Dag& dag, const Node& n, const Box& box, Workspace& ws) {
  const std::vector<Interval>& v = ws.values;
  return visit_op(n.op, [&](auto o) -> Interval {
    using O = decltype(o);
    if constexpr (O::kind == OpKind::Const) {
      return n.value;
    } else if constexpr (O::kind == OpKind::Var) {
      return box[n.k];
    } else if constexpr (O::kind == OpKind::Unary) {
      const Interval& a = v[n.a];
      if (!O::defined(a)) ws.domain_ok = false;
      if (!O::continuous(a)) ws.continuous = false;
      return O::forward(a);
    } else if constexpr (O::kind == OpKind::UnaryInt) {
      const Interval& a = v[n.a];
      if (!O::defined(a, n.k)) ws.domain_ok = false;
      if (!O::continuous(a, n.k)) ws.continuous = false;
      return O::forward(a, n.k);
    } else if constexpr (O::kind == OpKind::Binary) {
      const Interval& a = v[n.a];
      const Interval& b = v[n.b];
      if (!O::defined(a, b)) ws.domain_ok = false;
      if (!O::continuous(a, b)) ws.continuous = false;
      return O::forward(a, b);
    } else if constexpr (O::kind == OpKind::Det) {
      return enclose_det(gather_matrix(dag, n, v));
    } else if constexpr (O::kind == OpKind::Solve) {
      const int k = n.k;
      const auto args = dag.args(n);
      IVector rhs(k);
      for (int i = 0; i < k; ++i) rhs(i) = v[args[k * k + i]];
      IVector x(k);
      if (!enclose_solve(gather_matrix(dag, n, v), rhs, x)) ws.domain_ok = false;
      for (int i = 0; i < k; ++i) ws.aux[n.aux_begin + i] = x(i);
      return Interval::entire();
    } else {
      static_assert(O::kind == OpKind::Pick);
      return ws.aux[dag.node(n.a).aux_begin + n.k];
    }
  });
}

// forward() on a cone, the workspace already checked.
void forward_nodes(const Dag& dag, const Box& box, Workspace& ws, std::span<const NodeId> ids) {
  assert(box.size() == dag.num_vars());
  RoundingUpward up;
  ws.domain_ok = true;
  ws.continuous = true;
  ws.some_empty = false;
  for (NodeId id : ids) {
    Interval r = eval_node(dag, dag.node(id), box, ws);
    if (r.is_empty()) ws.some_empty = true;
    ws.values[id] = r;
  }
  if (ws.some_empty) ws.domain_ok = false;
  if (!ws.domain_ok) ws.continuous = false;
}

}  // namespace

void forward(const Dag& dag, const Box& box, Workspace& ws) {
  check_workspace(dag, ws);
  assert(box.size() == dag.num_vars());
  RoundingUpward up;
  ws.domain_ok = true;
  ws.continuous = true;
  ws.some_empty = false;
  const auto nodes = dag.nodes();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    Interval r = eval_node(dag, nodes[i], box, ws);
    if (r.is_empty()) ws.some_empty = true;
    ws.values[i] = r;
  }
  if (ws.some_empty) ws.domain_ok = false;
  if (!ws.domain_ok) ws.continuous = false;
}

void forward(const Dag& dag, const Box& box, Workspace& ws, std::span<const NodeId> ids) {
  check_workspace(dag, ws);
  forward_nodes(dag, box, ws, ids);
}

std::vector<NodeId> cone(const Dag& dag, std::span<const NodeId> roots) {
  std::vector<char> mark(dag.size(), 0);
  NodeId top = 0;
  for (NodeId r : roots) {
    if (r == kNoNode) continue;
    mark[r] = 1;
    top = std::max(top, r);
  }
  for (NodeId id = top + 1; id-- > 0;) {
    if (!mark[id]) continue;
    const Node& n = dag.node(id);
    if (n.a != kNoNode) mark[n.a] = 1;
    if (n.b != kNoNode) mark[n.b] = 1;
    for (NodeId c : dag.args(n)) mark[c] = 1;
  }
  std::vector<NodeId> out;
  for (NodeId id = 0; id <= top && id < dag.size(); ++id)
    if (mark[id]) out.push_back(id);
  return out;
}

// ---- HC4Revise ------------------------------------------------------------------


bool contract(const Dag& dag, NodeId root, const Interval& target, Box& box, Workspace& ws) {
  const std::vector<NodeId> c = cone(dag, std::span<const NodeId>(&root, 1));
  return contract(dag, root, target, box, ws, c);
}

bool contract(const Dag& dag, NodeId root, const Interval& target, Box& box, Workspace& ws,
              std::span<const NodeId> root_cone) {
  check_workspace(dag, ws);
  forward_nodes(dag, box, ws, root_cone);
  RoundingUpward up;
  std::vector<Interval>& v = ws.values;
  v[root] = intersect(v[root], target);
  if (v[root].is_empty()) return false;

  // Only nodes whose value was narrowed need their projection: mark them
  // while walking down (reverse topological order = every parent first).
  std::vector<char>& live = ws.live;
  if (live.size() < dag.size()) live.resize(dag.size());
  for (NodeId id : root_cone) live[id] = 0;
  live[root] = 1;
  for (std::size_t idx = root_cone.size(); idx-- > 0;) {
    const NodeId id = root_cone[idx];
    if (!live[id]) continue;
    const Node& n = dag.node(id);
    const Interval& y = v[id];
    // A projection can only narrow a child when the node itself was
    // narrowed; and only a narrowed child needs its own projection.
    const bool ok = visit_op(n.op, [&](auto o) -> bool {
      using O = decltype(o);
      if constexpr (O::kind == OpKind::Const) {
        return !intersect(n.value, y).is_empty();
      } else if constexpr (O::kind == OpKind::Unary || O::kind == OpKind::UnaryInt) {
        Interval& a = v[n.a];
        const Interval a0 = a;
        bool kept;
        if constexpr (O::kind == OpKind::Unary) kept = O::backward(y, a);
        else kept = O::backward(y, a, n.k);
        if (!kept) return false;
        if (a != a0) live[n.a] = 1;
        return true;
      } else if constexpr (O::kind == OpKind::Binary) {
        Interval& a = v[n.a];
        Interval& b = v[n.b];
        const Interval a0 = a, b0 = b;
        if (!O::backward(y, a, b)) return false;
        if (v[n.a] != a0) live[n.a] = 1;
        if (v[n.b] != b0) live[n.b] = 1;
        return true;
      } else {
        return true;  // Var: read below; Det, Solve, Pick: no projection
      }
    });
    if (!ok) return false;
  }
  // Var nodes carry the contracted ranges back into the box.
  for (NodeId id : root_cone) {
    const Node& n = dag.node(id);
    if (n.op == Op::Var && live[id]) {
      box[n.k] = intersect(box[n.k], v[id]);
      if (box[n.k].is_empty()) return false;
    }
  }
  return true;
}

// ---- forward-mode interval derivatives -----------------------------------------

void forward_gradient(const Dag& dag, const Box& box, Workspace& ws) {
  const std::span<const NodeId> all = dag.all();
  std::vector<std::uint32_t> vars(dag.num_vars());
  for (std::uint32_t j = 0; j < vars.size(); ++j) vars[j] = j;
  forward_gradient(dag, box, ws, all, vars);
}

namespace {

// Interval partial derivatives fa = d node / d a and fb = d node / d b of a
// unary, integer-parameter or binary node over the box (y: the node's value;
// see partials in core/operators.hpp). False when unknown there.
// What forward_gradient does after a node's own part.
enum class Chain : std::uint8_t { Done, Unknown, Unary, Binary };

template <class O>
inline bool local_partials(const Node& n, const std::vector<Interval>& v, const Interval& y, Interval& fa,
                           Interval& fb) {
  if constexpr (O::kind == OpKind::Binary) return O::partials(v[n.a], v[n.b], y, fa, fb);
  else if constexpr (O::kind == OpKind::UnaryInt) return O::partials(v[n.a], n.k, y, fa);
  else return O::partials(v[n.a], y, fa);
}

// An enclosure of A^-1 over the interval matrix A (false if A may be singular).
bool enclose_inverse(const IMatrix& A, IMatrix& inv) {
  const Eigen::Index k = A.rows();
  inv.resize(k, k);
  IVector e(k), col(k);
  for (Eigen::Index c = 0; c < k; ++c) {
    for (Eigen::Index r = 0; r < k; ++r) e(r) = Interval(r == c ? 1.0 : 0.0);
    if (!enclose_solve(A, e, col)) return false;
    inv.col(c) = col;
  }
  return true;
}

}  // namespace

void forward_gradient(const Dag& dag, const Box& box, Workspace& ws, std::span<const NodeId> ids,
                      std::span<const std::uint32_t> vars) {
  check_workspace(dag, ws);
  forward_nodes(dag, box, ws, ids);
  const std::size_t nv = vars.size();
  // Rows along the cone: memory is cone x variables, whatever the Dag's size.
  if (ws.grad_row.size() < dag.size()) ws.grad_row.resize(dag.size());
  for (std::size_t r = 0; r < ids.size(); ++r) ws.grad_row[ids[r]] = static_cast<std::uint32_t>(r);
  if (nv == 0) return;  // a constant: nothing to differentiate
  if (ws.grad.size() < ids.size() * nv) ws.grad.resize(ids.size() * nv);
  RoundingUpward up;
  const std::vector<Interval>& v = ws.values;
  auto g = [&](NodeId id) { return &ws.grad[static_cast<std::size_t>(ws.grad_row[id]) * nv]; };
  const Interval one(1.0), zero(0.0);
  for (NodeId i : ids) {
    const Node& n = dag.node(i);
    Interval* out = g(i);
    for (std::size_t j = 0; j < nv; ++j) out[j] = zero;
    // The node's own work, or its local partials (chained below, in one
    // place for every operator).
    Interval fa, fb;
    const Chain chain = visit_op(n.op, [&](auto o) -> Chain {
      using O = decltype(o);
      if constexpr (O::kind == OpKind::Const) {
        return Chain::Done;
      } else if constexpr (O::kind == OpKind::Var) {
        for (std::size_t j = 0; j < nv; ++j)
          if (vars[j] == static_cast<std::uint32_t>(n.k)) out[j] = one;
        return Chain::Done;
      } else if constexpr (O::kind == OpKind::Det) {
        // Jacobi's formula: d det(A) = det(A) tr(A^-1 dA), with A^-1
        // enclosed over the box (unknown when A may be singular there).
        const int k = n.k;
        const auto args = dag.args(n);
        IMatrix Ainv;
        if (!v[i].is_bounded() || !enclose_inverse(gather_matrix(dag, n, v), Ainv)) return Chain::Unknown;
        for (std::size_t j = 0; j < nv; ++j) {
          Interval tr(0.0);
          for (int r = 0; r < k; ++r)
            for (int c = 0; c < k; ++c) {
              const Interval& d = g(args[r * k + c])[j];
              if (d.lo() == 0.0 && d.hi() == 0.0) continue;
              tr += Ainv(c, r) * d;
            }
          out[j] = v[i] * tr;
        }
        return Chain::Done;
      } else if constexpr (O::kind == OpKind::Solve) {
        // x = A^-1 b, so dx = A^-1 (db - dA x), with A^-1 enclosed over the
        // box and x its enclosed solution; the rows of the components are
        // kept for their Pick nodes (unknown when A may be singular).
        const int k = n.k;
        const auto args = dag.args(n);
        if (ws.aux_grad.size() < dag.aux_size() * nv) ws.aux_grad.resize(dag.aux_size() * nv);
        Interval* rows = &ws.aux_grad[static_cast<std::size_t>(n.aux_begin) * nv];
        IMatrix Ainv;
        const bool known = enclose_inverse(gather_matrix(dag, n, v), Ainv);
        IVector rhs(k);
        for (std::size_t j = 0; j < nv; ++j) {
          if (!known) {
            for (int r = 0; r < k; ++r) rows[r * nv + j] = Interval::entire();
            continue;
          }
          for (int r = 0; r < k; ++r) {
            Interval acc = g(args[k * k + r])[j];
            for (int c = 0; c < k; ++c) {
              const Interval& d = g(args[r * k + c])[j];
              if (d.lo() == 0.0 && d.hi() == 0.0) continue;
              acc -= d * ws.aux[n.aux_begin + c];
            }
            rhs(r) = acc;
          }
          for (int r = 0; r < k; ++r) {
            Interval acc(0.0);
            for (int c = 0; c < k; ++c) acc += Ainv(r, c) * rhs(c);
            rows[r * nv + j] = acc;
          }
        }
        return Chain::Done;
      } else if constexpr (O::kind == OpKind::Pick) {
        const Interval* row = &ws.aux_grad[(static_cast<std::size_t>(dag.node(n.a).aux_begin) + n.k) * nv];
        for (std::size_t j = 0; j < nv; ++j) out[j] = row[j];
        return Chain::Done;
      } else {
        if (!local_partials<O>(n, v, v[i], fa, fb)) return Chain::Unknown;
        return O::kind == OpKind::Binary ? Chain::Binary : Chain::Unary;
      }
    });
    if (chain == Chain::Unary) {
      const Interval* ga = g(n.a);
      for (std::size_t j = 0; j < nv; ++j) out[j] = fa * ga[j];
    } else if (chain == Chain::Binary) {
      const Interval* ga = g(n.a);
      const Interval* gb = g(n.b);
      for (std::size_t j = 0; j < nv; ++j) out[j] = fa * ga[j] + fb * gb[j];
    } else if (chain == Chain::Unknown) {
      for (std::size_t j = 0; j < nv; ++j)
        if (dag.depends_on(i, vars[j])) out[j] = Interval::entire();
    }
  }
}

void reverse_gradient(const Dag& dag, const Box& box, Workspace& ws, std::span<const NodeId> ids, NodeId root,
                      std::span<const std::uint32_t> vars, std::vector<Interval>& gradient) {
  check_workspace(dag, ws);
  forward_nodes(dag, box, ws, ids);
  gradient.assign(vars.size(), Interval(0.0));
  if (vars.empty()) return;
  RoundingUpward up;
  std::vector<Interval>& adj = ws.adjoint;
  if (adj.size() < dag.size()) adj.resize(dag.size());
  for (NodeId id : ids) adj[id] = Interval(0.0);
  adj[root] = Interval(1.0);
  std::vector<Interval>& aux_adj = ws.aux_adjoint;
  aux_adj.assign(dag.aux_size(), Interval(0.0));
  const std::vector<Interval>& v = ws.values;
  const Interval entire = Interval::entire();
  auto is_zero = [](const Interval& x) { return x.lo() == 0.0 && x.hi() == 0.0; };
  for (std::size_t idx = ids.size(); idx-- > 0;) {
    const NodeId i = ids[idx];
    if (i > root) continue;
    const Node& n = dag.node(i);
    const Interval w = adj[i];
    if (is_zero(w)) continue;
    visit_op(n.op, [&](auto o) {
      using O = decltype(o);
      if constexpr (O::kind == OpKind::Const || O::kind == OpKind::Var) {
      } else if constexpr (O::kind == OpKind::Det) {
        // d det / d A(r, c) = det(A) (A^-1)(c, r).
        const int k = n.k;
        const auto args = dag.args(n);
        IMatrix Ainv;
        const bool known = v[i].is_bounded() && enclose_inverse(gather_matrix(dag, n, v), Ainv);
        for (int r = 0; r < k; ++r)
          for (int c = 0; c < k; ++c) adj[args[r * k + c]] += known ? w * (v[i] * Ainv(c, r)) : entire;
      } else if constexpr (O::kind == OpKind::Pick) {
        // The component's adjoint, for its Solve node (visited later, its
        // own scalar adjoint only marks that some component is used).
        aux_adj[dag.node(n.a).aux_begin + n.k] += w;
        adj[n.a] = Interval(1.0);
      } else if constexpr (O::kind == OpKind::Solve) {
        // x = A^-1 b: with lambda = A^-T w (w the components' adjoints),
        // d/db = lambda and d/dA(r, c) = -lambda_r x_c (unknown when A may
        // be singular on the box).
        // One interval solve of the transposed system (it encloses
        // A^-T w for every A and w of their enclosures), not A^-1.
        const int k = n.k;
        const auto args = dag.args(n);
        IVector w(k), lambda(k);
        for (int i = 0; i < k; ++i) w(i) = aux_adj[n.aux_begin + i];
        const IMatrix At = gather_matrix(dag, n, v).transpose();
        if (!enclose_solve(At, w, lambda)) {
          for (NodeId c : args) adj[c] = entire;
          return;
        }
        for (int r = 0; r < k; ++r) {
          adj[args[k * k + r]] += lambda(r);
          for (int c = 0; c < k; ++c) adj[args[r * k + c]] -= lambda(r) * ws.aux[n.aux_begin + c];
        }
      } else {
        Interval fa, fb;
        if (!local_partials<O>(n, v, v[i], fa, fb)) {
          adj[n.a] = entire;
          if constexpr (O::kind == OpKind::Binary) adj[n.b] = entire;
          return;
        }
        adj[n.a] += w * fa;
        if constexpr (O::kind == OpKind::Binary) adj[n.b] += w * fb;
      }
    });
  }
  for (NodeId id : ids) {
    const Node& n = dag.node(id);
    if (n.op != Op::Var || id > root) continue;
    for (std::size_t j = 0; j < vars.size(); ++j)
      if (vars[j] == static_cast<std::uint32_t>(n.k)) gradient[j] += adj[id];
  }
}

// ---- double evaluation ---------------------------------------------------------------

void forward_point(const Dag& dag, std::span<const double> x, Workspace& ws) {
  forward_point(dag, x, ws, dag.all());
}

void forward_point(const Dag& dag, std::span<const double> x, Workspace& ws, std::span<const NodeId> ids) {
  check_workspace(dag, ws);
  RoundingNearest nearest;
  std::vector<double>& p = ws.point;
  std::vector<double>& aux = ws.point_aux;
  if (aux.size() < dag.aux_size()) aux.resize(dag.aux_size());
  auto point_matrix = [&](const Node& n) {
    const int k = n.k;
    const auto args = dag.args(n);
    Eigen::MatrixXd M(k, k);
    for (int ii = 0; ii < k; ++ii)
      for (int jj = 0; jj < k; ++jj) M(ii, jj) = p[args[ii * k + jj]];
    return M;
  };
  for (NodeId i : ids) {
    const Node& n = dag.node(i);
    p[i] = visit_op(n.op, [&](auto o) -> double {
      using O = decltype(o);
      if constexpr (O::kind == OpKind::Const) {
        return n.value.mid();
      } else if constexpr (O::kind == OpKind::Var) {
        return x[n.k];
      } else if constexpr (O::kind == OpKind::Unary) {
        return O::point(p[n.a]);
      } else if constexpr (O::kind == OpKind::UnaryInt) {
        return O::point(p[n.a], n.k);
      } else if constexpr (O::kind == OpKind::Binary) {
        return O::point(p[n.a], p[n.b]);
      } else if constexpr (O::kind == OpKind::Det) {
        return point_matrix(n).determinant();
      } else if constexpr (O::kind == OpKind::Solve) {
        const int k = n.k;
        const auto args = dag.args(n);
        Eigen::VectorXd rhs(k);
        for (int ii = 0; ii < k; ++ii) rhs(ii) = p[args[k * k + ii]];
        const Eigen::VectorXd sol = point_matrix(n).partialPivLu().solve(rhs);
        for (int ii = 0; ii < k; ++ii) aux[n.aux_begin + ii] = sol(ii);
        return 0.0;
      } else {
        static_assert(O::kind == OpKind::Pick);
        return aux[dag.node(n.a).aux_begin + n.k];
      }
    });
  }
}

}  // namespace ivm
