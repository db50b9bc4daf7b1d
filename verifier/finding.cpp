#include "verifier/finding.hpp"

#include <algorithm>

namespace ivm {

Verdict verdict_of(bool violated, bool undecided) noexcept {
  if (violated) return Verdict::Violated;
  return undecided ? Verdict::Unknown : Verdict::Safe;
}

Verdict constraint_verdict(const ConstraintReport& r) noexcept {
  return verdict_of(r.witness.has_value(), !r.unknown.empty());
}

Verdict run_verdict(const std::vector<ConstraintReport>& constraints) noexcept {
  bool violated = false, undecided = false;
  for (const ConstraintReport& r : constraints) {
    violated |= r.verdict == Verdict::Violated;
    undecided |= r.verdict == Verdict::Unknown;
  }
  return verdict_of(violated, undecided);
}

double safety_margin(Constraint::Kind kind, const Interval& range, const Limit& lower, const Limit& upper) noexcept {
  if (range.is_empty()) return std::nan("");
  double m = Interval::inf();
  if (kind == Constraint::Kind::NotZero) {
    m = range.mig();
  } else {
    // The upper side first: std::min keeps its first argument against a NaN
    // (an undefined distance), so the order is part of the result.
    if (upper.present) m = std::min(m, certified_margin(Side::Upper, range, upper.over_domain));
    if (lower.present) m = std::min(m, certified_margin(Side::Lower, range, lower.over_domain));
  }
  return m > 0 && std::isfinite(m) ? m : std::nan("");
}

namespace {

// The nodes of every bound of the constraints and what they depend on: the
// limits over the domain cost one evaluation of that cone, not one of the
// whole Dag per constraint.
std::vector<NodeId> bounds_cone(const Problem& p) {
  std::vector<NodeId> roots;
  for (const Constraint& c : p.constraints)
    for (Side side : {Side::Lower, Side::Upper})
      if (has_side(c, side)) roots.push_back(bound_node(c, side));
  return roots.empty() ? roots : cone(p.dag, roots);
}

Limit limit(const Constraint& c, Side side, const Workspace& over_domain) {
  Limit l;
  l.present = has_side(c, side);
  l.strict = side == Side::Upper ? c.hi_strict : c.lo_strict;
  if (l.present) l.over_domain = over_domain.values[bound_node(c, side)];
  return l;
}

// The broken bound's value at the witness: the end of its enclosure there
// that certified_excess measures from (H.hi above an upper bound, L.lo below
// a lower one), so that the text's "over its upper bound B by at least E"
// holds as printed.
double bound_at_witness(const Problem& p, const Constraint& c, Side side, const Box& point, Workspace& ws) {
  const NodeId node = bound_node(c, side);
  forward(p.dag, point, ws, cone(p.dag, std::vector<NodeId>{node}));
  const Interval& b = ws.values[node];
  return side == Side::Upper ? b.hi() : b.lo();
}

Finding make_finding(const Problem& p, const Constraint& c, const ConstraintReport& r, const Workspace& over_domain,
                     Workspace& at_point) {
  Finding f;
  f.name = r.name;
  f.kind = c.kind;
  f.unit = c.unit;
  f.text = c.text;
  f.expression = c.expr_text;
  f.lower = limit(c, Side::Lower, over_domain);
  f.upper = limit(c, Side::Upper, over_domain);
  f.verdict = r.verdict;
  f.range = r.range;
  if (r.verdict == Verdict::Safe) f.margin = safety_margin(c.kind, r.range, f.lower, f.upper);
  f.witness = r.witness;
  if (r.witness && r.broken_bound) {
    f.broken = r.broken_bound;
    f.bound = bound_at_witness(p, c, *r.broken_bound, r.witness->point, at_point);
    f.excess = r.excess;
  }
  f.violated = r.violated;
  f.proven_violated = r.proven_violated;
  f.unknown = r.unknown;
  f.vars = r.vars;
  f.boxes = r.boxes;
  f.max_boxes = r.max_boxes;
  f.budget_exhausted = r.budget_exhausted;
  f.mapping_stopped = r.mapping_stopped;
  return f;
}

}  // namespace

std::vector<Finding> make_findings(const Problem& problem, const VerifyReport& report) {
  Workspace over_domain(problem.dag), at_point(problem.dag);
  const std::vector<NodeId> bounds = bounds_cone(problem);
  if (!bounds.empty()) forward(problem.dag, problem.domain(), over_domain, bounds);
  std::vector<Finding> findings;
  findings.reserve(report.constraints.size());
  for (std::size_t i = 0; i < report.constraints.size(); ++i)
    findings.push_back(make_finding(problem, problem.constraints.at(i), report.constraints[i], over_domain, at_point));
  return findings;
}

}  // namespace ivm
