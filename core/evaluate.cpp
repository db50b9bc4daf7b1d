// Forward interval evaluation, HC4Revise, forward-mode interval derivatives
// and double evaluation of a Dag.
#include "core/dag.hpp"
#include "core/linalg.hpp"
#include "core/projections.hpp"

#include <Eigen/LU>

#include <cassert>

namespace ivm {

Workspace::Workspace(const Dag& dag)
    : values(dag.size()), aux(dag.aux_size()), point(dag.size()) {}

namespace {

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
  switch (n.op) {
    case Op::Const: return n.value;
    case Op::Var: return box[n.k];
    case Op::Add: return v[n.a] + v[n.b];
    case Op::Sub: return v[n.a] - v[n.b];
    case Op::Mul: return v[n.a] * v[n.b];
    case Op::Div:
      if (!inside_domain_div(v[n.b])) ws.domain_ok = false;
      return v[n.a] / v[n.b];
    case Op::Neg: return -v[n.a];
    case Op::Sqr: return sqr(v[n.a]);
    case Op::Sqrt:
      if (!inside_domain_sqrt(v[n.a])) ws.domain_ok = false;
      return sqrt(v[n.a]);
    case Op::Exp: return exp(v[n.a]);
    case Op::Log:
      if (!inside_domain_log(v[n.a])) ws.domain_ok = false;
      return log(v[n.a]);
    case Op::Sin: return sin(v[n.a]);
    case Op::Cos: return cos(v[n.a]);
    case Op::Tan:
      if (!inside_domain_tan(v[n.a])) ws.domain_ok = false;
      return tan(v[n.a]);
    case Op::Asin:
      if (!inside_domain_asin(v[n.a])) ws.domain_ok = false;
      return asin(v[n.a]);
    case Op::Acos:
      if (!inside_domain_asin(v[n.a])) ws.domain_ok = false;
      return acos(v[n.a]);
    case Op::Atan: return atan(v[n.a]);
    case Op::Atan2: {
      const Interval& y = v[n.a];
      const Interval& x = v[n.b];
      if (y.contains_zero() && x.contains_zero()) ws.domain_ok = false;
      // The branch cut: atan2 jumps from pi to -pi across y = 0 for x < 0.
      if (y.contains_zero() && x.lo() < 0) ws.continuous = false;
      return atan2(y, x);
    }
    case Op::Abs: return abs(v[n.a]);
    case Op::Sign:
      if (v[n.a].contains_zero()) ws.continuous = false;
      return sign(v[n.a]);
    case Op::Min: return min(v[n.a], v[n.b]);
    case Op::Max: return max(v[n.a], v[n.b]);
    case Op::Pow:
      if (!inside_domain_pow(v[n.a], v[n.b])) ws.domain_ok = false;
      return pow(v[n.a], v[n.b]);
    case Op::Pown:
      if (n.k < 0 && !inside_domain_div(v[n.a])) ws.domain_ok = false;
      return pown(v[n.a], n.k);
    case Op::Det: return enclose_det(gather_matrix(dag, n, v));
    case Op::Solve: {
      const int k = n.k;
      const auto args = dag.args(n);
      IVector rhs(k);
      for (int i = 0; i < k; ++i) rhs(i) = v[args[k * k + i]];
      IVector x(k);
      if (!enclose_solve(gather_matrix(dag, n, v), rhs, x)) ws.domain_ok = false;
      for (int i = 0; i < k; ++i) ws.aux[n.aux_begin + i] = x(i);
      return Interval::entire();
    }
    case Op::Pick: return ws.aux[dag.node(n.a).aux_begin + n.k];
  }
  return Interval::entire();
}

}  // namespace

void forward(const Dag& dag, const Box& box, Workspace& ws) {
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
  forward(dag, box, ws, root_cone);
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
    if (n.op == Op::Det || n.op == Op::Solve || n.op == Op::Pick) continue;  // no projection
    const Interval& y = v[id];
    // A projection can only narrow a child when the node itself was
    // narrowed; and only a narrowed child needs its own projection.
    const Interval a0 = n.a != kNoNode ? v[n.a] : Interval();
    const Interval b0 = n.b != kNoNode ? v[n.b] : Interval();
    bool ok = true;
    switch (n.op) {
      case Op::Const: ok = !intersect(n.value, y).is_empty(); break;
      case Op::Var: break;
      case Op::Add: ok = bwd_add(y, v[n.a], v[n.b]); break;
      case Op::Sub: ok = bwd_sub(y, v[n.a], v[n.b]); break;
      case Op::Mul: ok = bwd_mul(y, v[n.a], v[n.b]); break;
      case Op::Div: ok = bwd_div(y, v[n.a], v[n.b]); break;
      case Op::Neg: ok = bwd_neg(y, v[n.a]); break;
      case Op::Sqr: ok = bwd_sqr(y, v[n.a]); break;
      case Op::Sqrt: ok = bwd_sqrt(y, v[n.a]); break;
      case Op::Exp: ok = bwd_exp(y, v[n.a]); break;
      case Op::Log: ok = bwd_log(y, v[n.a]); break;
      case Op::Sin: ok = bwd_sin(y, v[n.a]); break;
      case Op::Cos: ok = bwd_cos(y, v[n.a]); break;
      case Op::Tan: ok = bwd_tan(y, v[n.a]); break;
      case Op::Asin: ok = bwd_asin(y, v[n.a]); break;
      case Op::Acos: ok = bwd_acos(y, v[n.a]); break;
      case Op::Atan: ok = bwd_atan(y, v[n.a]); break;
      case Op::Atan2: ok = bwd_atan2(y, v[n.a], v[n.b]); break;
      case Op::Abs: ok = bwd_abs(y, v[n.a]); break;
      case Op::Sign: ok = bwd_sign(y, v[n.a]); break;
      case Op::Min: ok = bwd_min(y, v[n.a], v[n.b]); break;
      case Op::Max: ok = bwd_max(y, v[n.a], v[n.b]); break;
      case Op::Pow: ok = bwd_pow(y, v[n.a], v[n.b]); break;
      case Op::Pown: ok = bwd_pown(y, v[n.a], n.k); break;
      case Op::Det:
      case Op::Solve:
      case Op::Pick: break;
    }
    if (!ok) return false;
    if (n.a != kNoNode && v[n.a] != a0) live[n.a] = 1;
    if (n.b != kNoNode && v[n.b] != b0) live[n.b] = 1;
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
// unary or binary node over the box (a, b: the children's values, y: the
// node's). False when unknown there: a pole, a kink that is not Lipschitz,
// a discontinuity. Where a function is only Lipschitz (abs, min, max), the
// generalised derivative keeps the mean-value enclosure valid.
bool local_partials(const Node& n, const Interval& a, const Interval& b, const Interval& y, Interval& fa,
                    Interval& fb) {
  const Interval two(2.0), one(1.0), zero(0.0);
  fb = zero;
  switch (n.op) {
    case Op::Add: fa = one; fb = one; return true;
    case Op::Sub: fa = one; fb = -one; return true;
    case Op::Mul: fa = b; fb = a; return true;
    case Op::Div:
      if (b.contains_zero()) return false;
      fa = one / b;
      fb = -(y / b);
      return true;
    case Op::Neg: fa = -one; return true;
    case Op::Sqr: fa = two * a; return true;
    case Op::Sqrt:
      if (y.contains_zero() || a.lo() < 0) return false;
      fa = one / (two * y);
      return true;
    case Op::Exp: fa = y; return true;
    case Op::Log:
      if (a.lo() <= 0) return false;
      fa = one / a;
      return true;
    case Op::Sin: fa = cos(a); return true;
    case Op::Cos: fa = -sin(a); return true;
    case Op::Tan:
      if (!inside_domain_tan(a)) return false;
      fa = one + sqr(y);
      return true;
    case Op::Asin:
    case Op::Acos: {
      const Interval d = one - sqr(a);
      if (d.lo() <= 0) return false;
      fa = one / sqrt(d);
      if (n.op == Op::Acos) fa = -fa;
      return true;
    }
    case Op::Atan: fa = one / (one + sqr(a)); return true;
    case Op::Atan2: {  // a = y, b = x
      const Interval r2 = sqr(a) + sqr(b);
      if (r2.lo() <= 0 || (a.contains_zero() && b.lo() < 0)) return false;
      fa = b / r2;
      fb = -(a / r2);
      return true;
    }
    case Op::Abs: fa = a.lo() > 0 ? one : a.hi() < 0 ? -one : Interval(-1.0, 1.0); return true;
    case Op::Sign:
      if (a.contains_zero()) return false;
      fa = zero;  // zero derivative away from 0
      return true;
    case Op::Min:
    case Op::Max: {
      const bool a_wins = n.op == Op::Min ? a.hi() < b.lo() : a.lo() > b.hi();
      const bool b_wins = n.op == Op::Min ? b.hi() < a.lo() : b.lo() > a.hi();
      if (a_wins) { fa = one; fb = zero; }
      else if (b_wins) { fa = zero; fb = one; }
      else { fa = Interval(0.0, 1.0); fb = Interval(0.0, 1.0); }  // a convex combination
      return true;
    }
    case Op::Pow:
      if (a.lo() <= 0) return false;
      fa = b * (y / a);
      fb = y * log(a);
      return true;
    case Op::Pown:
      if (n.k == 0) { fa = zero; return true; }
      if (n.k < 0 && a.contains_zero()) return false;
      fa = Interval(static_cast<double>(n.k)) * pown(a, n.k - 1);
      return true;
    default: return false;
  }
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
  forward(dag, box, ws, ids);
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
    auto unknown = [&]() {
      for (std::size_t j = 0; j < nv; ++j)
        if (dag.depends_on(i, vars[j])) out[j] = Interval::entire();
    };
    switch (n.op) {
      case Op::Const: break;
      case Op::Var:
        for (std::size_t j = 0; j < nv; ++j)
          if (vars[j] == static_cast<std::uint32_t>(n.k)) out[j] = one;
        break;
      case Op::Det: {
        // Jacobi's formula: d det(A) = det(A) tr(A^-1 dA), with A^-1
        // enclosed over the box (unknown when A may be singular there).
        const int k = n.k;
        const auto args = dag.args(n);
        IMatrix Ainv;
        if (!v[i].is_bounded() || !enclose_inverse(gather_matrix(dag, n, v), Ainv)) { unknown(); break; }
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
        break;
      }
      case Op::Solve:
      case Op::Pick: unknown(); break;
      default: {
        const Interval a = v[n.a];
        const Interval b = n.b != kNoNode ? v[n.b] : Interval();
        Interval fa, fb;
        if (!local_partials(n, a, b, v[i], fa, fb)) { unknown(); break; }
        const Interval* ga = g(n.a);
        if (n.b != kNoNode) {
          const Interval* gb = g(n.b);
          for (std::size_t j = 0; j < nv; ++j) out[j] = fa * ga[j] + fb * gb[j];
        } else {
          for (std::size_t j = 0; j < nv; ++j) out[j] = fa * ga[j];
        }
      }
    }
  }
}

void reverse_gradient(const Dag& dag, const Box& box, Workspace& ws, std::span<const NodeId> ids, NodeId root,
                      std::span<const std::uint32_t> vars, std::vector<Interval>& gradient) {
  forward(dag, box, ws, ids);
  gradient.assign(vars.size(), Interval(0.0));
  if (vars.empty()) return;
  RoundingUpward up;
  std::vector<Interval>& adj = ws.adjoint;
  if (adj.size() < dag.size()) adj.resize(dag.size());
  for (NodeId id : ids) adj[id] = Interval(0.0);
  adj[root] = Interval(1.0);
  const std::vector<Interval>& v = ws.values;
  const Interval entire = Interval::entire();
  auto is_zero = [](const Interval& x) { return x.lo() == 0.0 && x.hi() == 0.0; };
  for (std::size_t idx = ids.size(); idx-- > 0;) {
    const NodeId i = ids[idx];
    if (i > root) continue;
    const Node& n = dag.node(i);
    const Interval w = adj[i];
    if (is_zero(w)) continue;
    switch (n.op) {
      case Op::Const:
      case Op::Var: break;
      case Op::Det: {
        // d det / d A(r, c) = det(A) (A^-1)(c, r).
        const int k = n.k;
        const auto args = dag.args(n);
        IMatrix Ainv;
        const bool known = v[i].is_bounded() && enclose_inverse(gather_matrix(dag, n, v), Ainv);
        for (int r = 0; r < k; ++r)
          for (int c = 0; c < k; ++c) adj[args[r * k + c]] += known ? w * (v[i] * Ainv(c, r)) : entire;
        break;
      }
      case Op::Pick:
        for (NodeId c : dag.args(dag.node(n.a))) adj[c] = entire;
        break;
      case Op::Solve: break;  // reached through its Pick nodes
      default: {
        Interval fa, fb;
        const Interval b = n.b != kNoNode ? v[n.b] : Interval();
        if (!local_partials(n, v[n.a], b, v[i], fa, fb)) {
          adj[n.a] = entire;
          if (n.b != kNoNode) adj[n.b] = entire;
          break;
        }
        adj[n.a] += w * fa;
        if (n.b != kNoNode) adj[n.b] += w * fb;
      }
    }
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
  RoundingNearest nearest;
  std::vector<double>& p = ws.point;
  std::vector<double>& aux = ws.point_aux;
  if (aux.size() < dag.aux_size()) aux.resize(dag.aux_size());
  for (NodeId i : ids) {
    const Node& n = dag.node(i);
    const double a = n.a != kNoNode && n.op != Op::Pick ? p[n.a] : 0.0;
    const double b = n.b != kNoNode ? p[n.b] : 0.0;
    double r = 0.0;
    switch (n.op) {
      case Op::Const: r = n.value.mid(); break;
      case Op::Var: r = x[n.k]; break;
      case Op::Add: r = a + b; break;
      case Op::Sub: r = a - b; break;
      case Op::Mul: r = a * b; break;
      case Op::Div: r = a / b; break;
      case Op::Neg: r = -a; break;
      case Op::Sqr: r = a * a; break;
      case Op::Sqrt: r = std::sqrt(a); break;
      case Op::Exp: r = std::exp(a); break;
      case Op::Log: r = std::log(a); break;
      case Op::Sin: r = std::sin(a); break;
      case Op::Cos: r = std::cos(a); break;
      case Op::Tan: r = std::tan(a); break;
      case Op::Asin: r = std::asin(a); break;
      case Op::Acos: r = std::acos(a); break;
      case Op::Atan: r = std::atan(a); break;
      case Op::Atan2: r = std::atan2(a, b); break;
      case Op::Abs: r = std::fabs(a); break;
      case Op::Sign: r = a > 0 ? 1.0 : a < 0 ? -1.0 : 0.0; break;
      case Op::Min: r = std::fmin(a, b); break;
      case Op::Max: r = std::fmax(a, b); break;
      case Op::Pow: r = std::pow(a, b); break;
      case Op::Pown: r = std::pow(a, static_cast<double>(n.k)); break;
      case Op::Det:
      case Op::Solve: {
        const int k = n.k;
        const auto args = dag.args(n);
        Eigen::MatrixXd M(k, k);
        for (int ii = 0; ii < k; ++ii)
          for (int jj = 0; jj < k; ++jj) M(ii, jj) = p[args[ii * k + jj]];
        if (n.op == Op::Det) {
          r = M.determinant();
        } else {
          Eigen::VectorXd rhs(k);
          for (int ii = 0; ii < k; ++ii) rhs(ii) = p[args[k * k + ii]];
          const Eigen::VectorXd sol = M.partialPivLu().solve(rhs);
          for (int ii = 0; ii < k; ++ii) aux[n.aux_begin + ii] = sol(ii);
        }
        break;
      }
      case Op::Pick: r = aux[dag.node(n.a).aux_begin + n.k]; break;
    }
    p[i] = r;
  }
}

}  // namespace ivm
