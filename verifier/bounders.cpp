#include "verifier/bounders.hpp"

#include "core/linalg.hpp"

#include <algorithm>
#include <span>

namespace ivm::steps {

namespace {

// Reads the enclosures and flags that the last forward pass over m.cone left
// in the workspace: copied out at once, so that no later pass can change them.
Enclosure read_enclosure(const ConstraintModel& m, const Workspace& ws) {
  const Constraint& c = *m.c;
  Enclosure e;
  e.expr = ws.values[c.expr];
  e.lo = c.lo != kNoNode ? ws.values[c.lo] : Interval::entire();
  e.hi = c.hi != kNoNode ? ws.values[c.hi] : Interval::entire();
  e.undefined = ws.some_empty;
  e.defined = ws.domain_ok && !ws.some_empty;
  e.continuous = e.defined && ws.continuous;
  return e;
}

Box degenerate(const std::vector<double>& x) {
  Box b(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) b[i] = Interval(x[i]);
  return b;
}

}  // namespace

Enclosure natural(const Problem& p, const ConstraintModel& m, const Box& box, Workspace& ws) {
  forward(p.dag, box, ws, m.cone);
  return read_enclosure(m, ws);
}

Enclosure natural_with_gradient(const Problem& p, const ConstraintModel& m, const Box& box, Workspace& ws,
                                std::vector<Interval>& gradient) {
  reverse_gradient(p.dag, box, ws, m.cone, m.c->expr, m.vars, gradient);
  return read_enclosure(m, ws);
}

std::vector<double> midpoint(const Box& box) {
  std::vector<double> x(box.size());
  for (std::size_t i = 0; i < box.size(); ++i) x[i] = box[i].mid();
  return x;
}

Interval mean_value(const Problem& p, const ConstraintModel& m, const Box& box, const std::vector<double>& c,
                    const std::vector<Interval>& gradient, const Interval& natural_enclosure, Workspace& ws) {
  forward(p.dag, degenerate(c), ws, m.expr_cone);
  const Interval fc = ws.values[m.c->expr];
  if (fc.is_empty() || !ws.domain_ok || gradient.size() != m.vars.size()) return natural_enclosure;
  Interval acc = fc;
  {
    RoundingUpward up;
    for (std::size_t j = 0; j < m.vars.size(); ++j) {
      const std::uint32_t v = m.vars[j];
      acc += gradient[j] * (box[v] - Interval(c[v]));
    }
  }
  const Interval r = intersect(acc, natural_enclosure);
  return r.is_empty() ? natural_enclosure : r;
}

Interval monotone(const Problem& p, const ConstraintModel& m, const Box& box, const std::vector<Interval>& gradient,
                  Side side, Workspace& ws) {
  if (gradient.size() != m.vars.size()) return Interval::entire();
  Box reduced = box;
  bool pinned = false;
  for (std::size_t j = 0; j < m.vars.size(); ++j) {
    const std::uint32_t v = m.vars[j];
    const Interval& g = gradient[j];
    if (g.is_empty() || box[v].is_degenerate()) continue;
    const bool increasing = g.lo() >= 0.0;  // non-decreasing in v over the box
    const bool decreasing = g.hi() <= 0.0;
    if (!increasing && !decreasing) continue;
    // The largest value lies at the upper end of v when the expression grows
    // with v; the smallest at its lower end. Mirror both when it decreases.
    const bool at_upper_end = (side == Side::Upper) == increasing;
    reduced[v] = Interval(at_upper_end ? box[v].hi() : box[v].lo());
    pinned = true;
  }
  if (!pinned) return Interval::entire();
  const Enclosure on_face = natural(p, m, reduced, ws);
  if (!on_face.defined) return Interval::entire();
  const Interval r = mean_value(p, m, reduced, midpoint(reduced), gradient, on_face.expr, ws);
  if (r.is_empty()) return Interval::entire();
  return side == Side::Upper ? Interval(-Interval::inf(), r.hi()) : Interval(r.lo(), Interval::inf());
}

namespace {

// The parametric matrix K of the det node over the box, in the centred form
// of core/linalg.hpp: K at the midpoint, dK/dx_v over the box, x_v - mid_v.
struct CentredMatrix {
  IMatrix at_mid;
  std::vector<IMatrix> dK;
  std::vector<Interval> dev;
};

bool centred_matrix(const Problem& p, const ConstraintModel& m, const Box& box, Workspace& ws, CentredMatrix& out) {
  if (m.det == kNoNode) return false;
  const Node& n = p.dag.node(m.det);
  const int k = n.k;
  const auto args = p.dag.args(n);
  const std::size_t nv = m.vars.size();
  // The entries' own gradients over the box: forward mode over the cone.
  forward_gradient(p.dag, box, ws, m.cone, m.vars);
  if (!ws.domain_ok || !ws.continuous) return false;
  out.dK.assign(nv, IMatrix(k, k));
  for (int r = 0; r < k; ++r)
    for (int s = 0; s < k; ++s) {
      const Interval* row = gradient_row(ws, args[r * k + s], nv);
      for (std::size_t j = 0; j < nv; ++j) out.dK[j](r, s) = row[j];
    }
  const std::vector<double> mid = midpoint(box);
  forward(p.dag, degenerate(mid), ws, m.cone);
  if (!ws.domain_ok) return false;
  out.at_mid.resize(k, k);
  for (int r = 0; r < k; ++r)
    for (int s = 0; s < k; ++s) out.at_mid(r, s) = ws.values[args[r * k + s]];
  out.dev.resize(nv);
  RoundingUpward up;
  for (std::size_t j = 0; j < nv; ++j) out.dev[j] = box[m.vars[j]] - Interval(mid[m.vars[j]]);
  return true;
}

}  // namespace

bool centred_regular(const Problem& p, const ConstraintModel& m, const Box& box, Workspace& ws) {
  if (m.c->kind != Constraint::Kind::NotZero || m.det != m.c->expr) return false;
  CentredMatrix K;
  if (!centred_matrix(p, m, box, ws, K)) return false;
  RoundingUpward up;  // the interval linear algebra is only sound in upward rounding
  return is_regular_centered(K.at_mid, K.dK, K.dev);
}

Interval centred_det(const Problem& p, const ConstraintModel& m, const Box& box, Workspace& ws) {
  CentredMatrix K;
  if (!centred_matrix(p, m, box, ws, K)) return Interval::entire();
  Interval d;
  {
    RoundingUpward up;
    d = enclose_det_centered(K.at_mid, K.dK, K.dev);
    if (d.is_empty()) return Interval::entire();
    if (m.det_wrap == Op::Abs) d = abs(d);
    else if (m.det_wrap == Op::Neg) d = -d;
  }
  return d;
}

}  // namespace ivm::steps
