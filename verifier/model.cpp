#include "verifier/model.hpp"

#include <algorithm>
#include <span>

namespace ivm::steps {

ConstraintModel make_model(const Problem& p, const Constraint& c) {
  ConstraintModel m;
  m.c = &c;
  std::vector<NodeId> roots{c.expr};
  if (c.lo != kNoNode) roots.push_back(c.lo);
  if (c.hi != kNoNode) roots.push_back(c.hi);
  m.cone = cone(p.dag, roots);
  m.expr_cone = cone(p.dag, std::span<const NodeId>(&c.expr, 1));
  for (NodeId id : m.cone)
    if (p.dag.node(id).op == Op::Var) m.vars.push_back(static_cast<std::uint32_t>(p.dag.node(id).k));
  std::sort(m.vars.begin(), m.vars.end());
  for (NodeId id : m.cone)
    if (!p.dag.is_constant(id) && !p.dag.depends_on_variables(id)) m.maybe_undefined_constant = true;
  for (NodeId id : m.cone)
    if (p.dag.node(id).op == Op::Jump) m.jumps = true;
  const Node& top = p.dag.node(c.expr);
  if (top.op == Op::Det) {
    m.det = c.expr;
  } else if ((top.op == Op::Abs || top.op == Op::Neg) && p.dag.node(top.a).op == Op::Det) {
    m.det = top.a;
    m.det_wrap = top.op;
  }
  return m;
}

ConstraintPlan make_plan(const Problem& p, const Constraint& c, std::size_t max_boxes, const SearchPolicy& policy) {
  ConstraintPlan plan;
  plan.model = make_model(p, c);
  const ConstraintModel& m = plan.model;
  const double per_box = static_cast<double>(m.cone.size()) * static_cast<double>(m.vars.size() + 1);
  const double scale = std::min(1.0, policy.reference_cost / std::max(per_box, 1.0));
  const std::size_t floor = policy.min_boxes_per_slice * static_cast<std::size_t>(policy.time_slices);
  plan.max_boxes = max_boxes > 0 ? max_boxes
                                 : std::max<std::size_t>(floor, static_cast<std::size_t>(policy.default_max_boxes * scale));
  plan.mapping_budget =
      std::max<std::size_t>(policy.min_mapping_boxes, static_cast<std::size_t>(policy.mapping_boxes * scale));
  // Not a determinant: its centred forms make a slab cost as much as a box
  // of the search, and it is seldom proven on a slab the search would not
  // split anyway (shaving made the seed's singularity questions 4 to 16 %
  // slower).
  plan.shave_tests = m.det == kNoNode ? policy.shave_tests : 0;
  return plan;
}

}  // namespace ivm::steps
