#include "core/law.hpp"

#include "core/derivative.hpp"

#include <algorithm>

namespace ivm {

namespace {

// The slope of segment j, enclosed (guarded).
Interval slope(const VariableLaw& law, std::size_t j) {
  RoundingUpward up;
  const LawKnot &a = law.knots[j], &b = law.knots[j + 1];
  return (b.value - a.value) / (b.t - a.t);
}

// Does the law run straight through its row j (0 < j < last), that is, are
// rows j-1, j, j+1 collinear? Decided exactly on the rows' decimals:
// (v_j+1 - v_j)(t_j - t_j-1) = (v_j - v_j-1)(t_j+1 - t_j). Such a row is no
// kink: no bend term, so no jump of the slope there. Without the decimals
// (or past the exact arithmetic's size), not proven: a kink.
bool straight_through(const VariableLaw& law, std::size_t j) {
  const LawKnot &a = law.knots[j - 1], &b = law.knots[j], &c = law.knots[j + 1];
  for (const LawKnot* k : {&a, &b, &c})
    if (k->t_text.empty() || k->value_text.empty()) return false;
  const auto dv1 = decimal::sub(b.value_text, a.value_text), dv2 = decimal::sub(c.value_text, b.value_text);
  const auto dt1 = decimal::sub(b.t_text, a.t_text), dt2 = decimal::sub(c.t_text, b.t_text);
  if (!dv1 || !dv2 || !dt1 || !dt2) return false;
  const auto left = decimal::mul(*dv2, *dt1), right = decimal::mul(*dv1, *dt2);
  if (!left || !right) return false;
  const auto cmp = decimal::compare(*left, *right);
  return cmp && *cmp == 0;
}

// The law of `law` on segment k as a node of `b`, of the time node `T`.
// A bend whose row lies at or before the start of the time range `range`
// (or at or after its end) bends nowhere inside it: its term is left out,
// which is exact there (min(0, T - t_k) = 0 for every T >= t_k), and no
// jump of the speed is seen at the range's end, where only its inside counts.
NodeId segment_expression(DagBuilder& b, const VariableLaw& law, std::size_t k, NodeId T, const Interval& range) {
  const std::size_t n = law.knots.size();
  const Interval s = slope(law, k);
  const NodeId zero = b.constant(Interval(0.0));
  auto since = [&](std::size_t j) { return b.binary(Op::Sub, T, b.constant(law.knots[j].t)); };  // T - t_j
  NodeId e = b.binary(Op::Add, b.constant(law.knots[k].value), b.binary(Op::Mul, b.constant(s), since(k)));
  RoundingUpward up;
  if (k > 0 && !straight_through(law, k) && !(law.knots[k].t.hi() <= range.lo())) {
    const Interval bend = slope(law, k - 1) - s;
    e = b.binary(Op::Add, e, b.binary(Op::Mul, b.constant(bend), b.binary(Op::Min, zero, since(k))));
  }
  if (k + 2 < n && !straight_through(law, k + 1) && !(law.knots[k + 1].t.lo() >= range.hi())) {
    const Interval bend = slope(law, k + 1) - s;
    e = b.binary(Op::Add, e, b.binary(Op::Mul, b.constant(bend), b.binary(Op::Max, zero, since(k + 1))));
  }
  return e;
}

// A copy of `dag` in `b` where the Var node of each variable v with
// replace[v] != kNoNode becomes replace[v]; map[id] is the new id of node id.
std::vector<NodeId> copy_replacing(const Dag& dag, DagBuilder& b, const std::vector<NodeId>& replace) {
  std::vector<NodeId> map(dag.size(), kNoNode);
  std::vector<std::vector<NodeId>> solved(dag.size());
  std::vector<NodeId> args;
  for (NodeId id = 0; id < dag.size(); ++id) {
    const Node& n = dag.node(id);
    args.clear();
    for (NodeId c : dag.args(n)) args.push_back(map[c]);
    // By what the node holds (no dispatch on the operator itself: the
    // builder's methods take the operator code).
    switch (op_kind(n.op)) {
      case OpKind::Const: map[id] = b.constant(n.value); break;
      case OpKind::Var:
        map[id] = replace[n.k] != kNoNode ? replace[n.k] : b.variable(static_cast<std::size_t>(n.k));
        break;
      case OpKind::Unary: map[id] = b.unary(n.op, map[n.a]); break;
      case OpKind::UnaryInt: map[id] = b.pown(map[n.a], n.k); break;  // pown: the one operator of this kind
      case OpKind::Binary: map[id] = b.binary(n.op, map[n.a], map[n.b]); break;
      case OpKind::Det: map[id] = b.det(args, n.k); break;
      case OpKind::Solve: {
        const std::size_t m = static_cast<std::size_t>(n.k) * n.k;
        solved[id] = b.solve(std::span(args).first(m), std::span(args).subspan(m), n.k);
        break;
      }
      case OpKind::Pick: map[id] = solved[n.a][n.k]; break;
    }
  }
  return map;
}

// The whole law of `law` as a node of `b`, of the time node `T`.
NodeId whole_expression(DagBuilder& b, const VariableLaw& law, NodeId T) {
  const NodeId zero = b.constant(Interval(0.0));
  auto since = [&](std::size_t j) { return b.binary(Op::Sub, T, b.constant(law.knots[j].t)); };
  NodeId e = b.binary(Op::Add, b.constant(law.knots[0].value), b.binary(Op::Mul, b.constant(slope(law, 0)), since(0)));
  for (std::size_t i = 1; i + 1 < law.knots.size(); ++i) {
    if (straight_through(law, i)) continue;
    Interval bend;
    {
      RoundingUpward up;
      bend = slope(law, i) - slope(law, i - 1);
    }
    e = b.binary(Op::Add, e, b.binary(Op::Mul, b.constant(bend), b.binary(Op::Max, zero, since(i))));
  }
  return e;
}

// `problem` with its Dag rebuilt by `build` (which gets the builder and the
// time node and returns the replacement node of each variable, kNoNode to
// keep it) and every node id remapped.
template <class Build>
Problem rebuilt(const Problem& problem, Build build) {
  Problem p;
  p.file = problem.file;
  p.vars = problem.vars;
  p.time_var = problem.time_var;
  p.whole_time_outer = problem.whole_time_outer;
  p.whole_time_inner = problem.whole_time_inner;
  p.enclose_constant = problem.enclose_constant;
  DagBuilder b(problem.dag.num_vars());
  const std::vector<NodeId> replace = build(b, b.variable(problem.time_var));
  const std::vector<NodeId> map = copy_replacing(problem.dag, b, replace);
  auto remap = [&map](NodeId id) { return id == kNoNode ? kNoNode : map[id]; };
  p.constraints = problem.constraints;
  for (Constraint& c : p.constraints) {
    c.expr = remap(c.expr);
    c.lo = remap(c.lo);
    c.hi = remap(c.hi);
  }
  p.objective = problem.objective;
  if (p.objective) p.objective->expr = remap(p.objective->expr);
  p.dag = b.finish();
  return p;
}

// Each law variable's hidden derivatives (Variable::rate) replaced by the
// derivatives of its law's expression: the chain rule of diff() through a
// free variable that follows a law. The law is piecewise linear: its first
// derivative is the slopes (their hull around a row, through min / max),
// its second is 0 inside a segment and undefined at a row where the law
// bends (the speed jumps; a row it runs straight through is no bend).
void replace_rates(const Problem& problem, DagBuilder& b, std::vector<NodeId>& replace) {
  Differentiator d(b, problem.time_var);
  for (std::size_t v = 0; v < problem.vars.size(); ++v) {
    if (problem.vars[v].hidden() || replace[v] == kNoNode) continue;
    for (std::size_t u = v, r = problem.vars[v].rate; r != Variable::kNoVariable; u = r, r = problem.vars[r].rate)
      replace[r] = d(replace[u]);
  }
}

}  // namespace

std::size_t law_segments(const std::vector<VariableLaw>& laws) {
  return laws.empty() ? 0 : laws.front().knots.size() - 1;
}

LawSegment law_segment(const Problem& problem, const std::vector<VariableLaw>& laws, std::size_t k) {
  LawSegment out;
  const Interval range = problem.vars[problem.time_var].outer;
  // A segment that touches the time range only at its start (or end), at a
  // row, has nothing of its own to verify: the next (previous) segment
  // covers that instant, seen from inside the range.
  const std::vector<LawKnot>& knots = laws.front().knots;
  const bool wide = range.lo() < range.hi();
  if (wide && ((k + 2 < knots.size() && knots[k + 1].t.hi() <= range.lo()) || (k > 0 && knots[k].t.lo() >= range.hi()))) {
    out.problem = problem;
    out.empty = true;
    return out;
  }
  out.problem = rebuilt(problem, [&](DagBuilder& b, NodeId T) {
    std::vector<NodeId> replace(problem.dag.num_vars(), kNoNode);
    for (const VariableLaw& law : laws) replace[law.var] = segment_expression(b, law, k, T, range);
    replace_rates(problem, b, replace);
    return replace;
  });
  // The segment's time range.
  const Interval seg(laws.front().knots[k].t.lo(), laws.front().knots[k + 1].t.hi());
  Variable& time = out.problem.vars[out.problem.time_var];
  if (out.problem.whole_time_outer.is_empty()) {
    out.problem.whole_time_outer = time.outer;
    out.problem.whole_time_inner = time.inner;
  }
  time.outer = intersect(time.outer, seg);
  time.inner = intersect(time.inner, seg);
  out.empty = time.outer.is_empty();
  if (!out.empty) {
    time.lo_bound = Interval(time.outer.lo());
    time.hi_bound = Interval(time.outer.hi());
    time.lo_exact.clear();
    time.hi_exact.clear();
  }
  return out;
}

Problem law_problem(const Problem& problem, const std::vector<VariableLaw>& laws) {
  return rebuilt(problem, [&](DagBuilder& b, NodeId T) {
    std::vector<NodeId> replace(problem.dag.num_vars(), kNoNode);
    for (const VariableLaw& law : laws) replace[law.var] = whole_expression(b, law, T);
    replace_rates(problem, b, replace);
    return replace;
  });
}

Interval law_value(const VariableLaw& law, const Interval& t) {
  RoundingUpward up;
  Interval r = Interval::empty();
  for (std::size_t j = 0; j + 1 < law.knots.size(); ++j) {
    const LawKnot &a = law.knots[j], &b = law.knots[j + 1];
    const Interval part = intersect(t, Interval(a.t.lo(), b.t.hi()));
    if (part.is_empty()) continue;
    r = hull(r, a.value + (b.value - a.value) / (b.t - a.t) * (part - a.t));
  }
  return r;
}

}  // namespace ivm
