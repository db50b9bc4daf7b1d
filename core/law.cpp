#include "core/law.hpp"

#include "core/derivative.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace ivm {

std::optional<Decimal> decimal_number(std::string_view text) {
  if (!decimal::valid(text)) return std::nullopt;
  Decimal d{std::string(text), enclose_decimal(text)};
  if (d.enclosure.is_empty() || !d.enclosure.is_bounded()) return std::nullopt;
  RoundingNearest n;
  d.nearest = std::strtod(d.text.c_str(), nullptr);
  return d;
}

Decimal shortest_decimal(double x) {
  // fmt's default form of a double is the shortest that reads back as it.
  const std::optional<Decimal> d = decimal_number(fmt::format("{}", x));
  if (!d) throw std::invalid_argument("shortest_decimal: not a finite number");
  return *d;
}

std::optional<std::size_t> Law::column(std::string_view name) const {
  for (std::size_t c = 0; c < names.size(); ++c)
    if (names[c] == name) return c;
  return std::nullopt;
}

void Law::add_row(Decimal time, std::vector<Decimal> row, std::vector<std::string> row_notes) {
  if (row.size() != names.size()) throw std::invalid_argument("Law::add_row: one value per column");
  times.push_back(std::move(time));
  values.push_back(std::move(row));
  if (!row_notes.empty()) {
    notes.resize(times.size() - 1);  // rows without notes before this one get empty ones
    for (auto& n : notes) n.resize(note_names.size());
    row_notes.resize(note_names.size());
    notes.push_back(std::move(row_notes));
  } else if (!notes.empty()) {
    notes.emplace_back(note_names.size());
  }
}

void Law::drop_last_row() {
  if (times.empty()) return;
  times.pop_back();
  values.pop_back();
  if (notes.size() > times.size()) notes.pop_back();
}

double Law::at(std::size_t c, double t) const {
  if (times.empty()) return 0;
  if (t <= times.front().nearest) return values.front()[c].nearest;
  if (t >= times.back().nearest) return values.back()[c].nearest;
  // The segment [i-1, i] holding t: the first row after it.
  const auto after = std::upper_bound(times.begin(), times.end(), t,
                                      [](double x, const Decimal& row) { return x < row.nearest; });
  const std::size_t i = static_cast<std::size_t>(after - times.begin());
  const double t0 = times[i - 1].nearest, t1 = times[i].nearest;
  const double v0 = values[i - 1][c].nearest, v1 = values[i][c].nearest;
  return v0 + (t - t0) / (t1 - t0) * (v1 - v0);
}

Interval Law::slope(std::size_t c, std::size_t k) const {
  RoundingUpward up;
  return (values[k + 1][c].enclosure - values[k][c].enclosure) / (times[k + 1].enclosure - times[k].enclosure);
}

Interval Law::enclose(std::size_t c, const Interval& t) const {
  RoundingUpward up;
  Interval r = Interval::empty();
  for (std::size_t j = 0; j + 1 < times.size(); ++j) {
    const Interval part = intersect(t, Interval(times[j].enclosure.lo(), times[j + 1].enclosure.hi()));
    if (part.is_empty()) continue;
    r = hull(r, values[j][c].enclosure + slope(c, j) * (part - times[j].enclosure));
  }
  return r;
}

namespace {

// Does column c of the law run straight through its row j (0 < j < last),
// that is, are rows j-1, j, j+1 collinear? Decided exactly on the rows'
// decimals: (v_j+1 - v_j)(t_j - t_j-1) = (v_j - v_j-1)(t_j+1 - t_j). Such a
// row is no kink: no bend term, so no jump of the slope there. Past the
// exact arithmetic's size, not proven: a kink.
bool straight_through(const Law& law, std::size_t c, std::size_t j) {
  const std::string &ta = law.times[j - 1].text, &tb = law.times[j].text, &tc = law.times[j + 1].text;
  const std::string &va = law.values[j - 1][c].text, &vb = law.values[j][c].text, &vc = law.values[j + 1][c].text;
  const auto dv1 = decimal::sub(vb, va), dv2 = decimal::sub(vc, vb);
  const auto dt1 = decimal::sub(tb, ta), dt2 = decimal::sub(tc, tb);
  if (!dv1 || !dv2 || !dt1 || !dt2) return false;
  const auto left = decimal::mul(*dv2, *dt1), right = decimal::mul(*dv1, *dt2);
  if (!left || !right) return false;
  const auto cmp = decimal::compare(*left, *right);
  return cmp && *cmp == 0;
}

// The law of column c of `law` on segment k as a node of `b`, of the time node `T`.
// A bend whose row lies at or before the start of the time range `range`
// (or at or after its end) bends nowhere inside it: its term is left out,
// which is exact there (min(0, T - t_k) = 0 for every T >= t_k), and no
// jump of the speed is seen at the range's end, where only its inside counts.
NodeId segment_expression(DagBuilder& b, const Law& law, std::size_t c, std::size_t k, NodeId T,
                          const Interval& range) {
  const std::size_t n = law.rows();
  const Interval s = law.slope(c, k);
  const NodeId zero = b.constant(Interval(0.0));
  auto since = [&](std::size_t j) { return b.binary(Op::Sub, T, b.constant(law.times[j].enclosure)); };  // T - t_j
  NodeId e = b.binary(Op::Add, b.constant(law.values[k][c].enclosure), b.binary(Op::Mul, b.constant(s), since(k)));
  RoundingUpward up;
  if (k > 0 && !straight_through(law, c, k) && !(law.times[k].enclosure.hi() <= range.lo())) {
    const Interval bend = law.slope(c, k - 1) - s;
    e = b.binary(Op::Add, e, b.binary(Op::Mul, b.constant(bend), b.binary(Op::Min, zero, since(k))));
  }
  if (k + 2 < n && !straight_through(law, c, k + 1) && !(law.times[k + 1].enclosure.lo() >= range.hi())) {
    const Interval bend = law.slope(c, k + 1) - s;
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

// The whole law of column c of `law` as a node of `b`, of the time node `T`.
NodeId whole_expression(DagBuilder& b, const Law& law, std::size_t c, NodeId T) {
  const NodeId zero = b.constant(Interval(0.0));
  auto since = [&](std::size_t j) { return b.binary(Op::Sub, T, b.constant(law.times[j].enclosure)); };
  NodeId e = b.binary(Op::Add, b.constant(law.values[0][c].enclosure),
                      b.binary(Op::Mul, b.constant(law.slope(c, 0)), since(0)));
  for (std::size_t i = 1; i + 1 < law.rows(); ++i) {
    if (straight_through(law, c, i)) continue;
    Interval bend;
    {
      RoundingUpward up;
      bend = law.slope(c, i) - law.slope(c, i - 1);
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

LawSegment law_segment(const Problem& problem, const BoundLaw& bound, std::size_t k) {
  LawSegment out;
  const Law& law = bound.law;
  const Interval range = problem.vars[problem.time_var].outer;
  // A segment that touches the time range only at its start (or end), at a
  // row, has nothing of its own to verify: the next (previous) segment
  // covers that instant, seen from inside the range.
  const bool wide = range.lo() < range.hi();
  if (wide && ((k + 2 < law.rows() && law.times[k + 1].enclosure.hi() <= range.lo()) ||
               (k > 0 && law.times[k].enclosure.lo() >= range.hi()))) {
    out.problem = problem;
    out.empty = true;
    return out;
  }
  out.problem = rebuilt(problem, [&](DagBuilder& b, NodeId T) {
    std::vector<NodeId> replace(problem.dag.num_vars(), kNoNode);
    for (std::size_t c = 0; c < bound.vars.size(); ++c) replace[bound.vars[c]] = segment_expression(b, law, c, k, T, range);
    replace_rates(problem, b, replace);
    return replace;
  });
  // The segment's time range.
  const Interval seg(law.times[k].enclosure.lo(), law.times[k + 1].enclosure.hi());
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

Problem law_problem(const Problem& problem, const BoundLaw& bound) {
  return rebuilt(problem, [&](DagBuilder& b, NodeId T) {
    std::vector<NodeId> replace(problem.dag.num_vars(), kNoNode);
    for (std::size_t c = 0; c < bound.vars.size(); ++c) replace[bound.vars[c]] = whole_expression(b, bound.law, c, T);
    replace_rates(problem, b, replace);
    return replace;
  });
}

Problem with_constants(const Problem& problem, const std::vector<std::pair<std::size_t, Interval>>& constants) {
  return rebuilt(problem, [&](DagBuilder& b, NodeId) {
    std::vector<NodeId> replace(problem.dag.num_vars(), kNoNode);
    for (const auto& [v, x] : constants) replace[v] = b.constant(x);
    return replace;
  });
}

}  // namespace ivm
