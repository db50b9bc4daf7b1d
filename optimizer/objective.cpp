#include "optimizer/objective.hpp"

#include "verifier/bisector.hpp"
#include "verifier/bounders.hpp"

#include <algorithm>
#include <cmath>
#include <queue>

namespace ivm::opt {

ObjectiveModel::ObjectiveModel(const Problem& p) {
  constraint.name = "objective";
  constraint.kind = Constraint::Kind::Bounds;
  constraint.expr = p.objective ? p.objective->expr : kNoNode;
  if (p.objective) model = steps::make_model(p, constraint);
  model.c = &constraint;
}

namespace {

struct Piece {
  double upper;
  Box box;
  int splits;
  bool operator<(const Piece& o) const { return upper < o.upper; }  // max-heap on upper
};

// The best certified upper bound of the objective over `box`, and its
// gradient for the bisector.
double upper_bound(const Problem& p, const steps::ConstraintModel& m, const Box& box, std::vector<Interval>& g,
                   Workspace& ws) {
  steps::Enclosure en = steps::natural_with_gradient(p, m, box, ws, g);
  if (!en.defined) return Interval::inf();
  if (en.continuous) en.expr = steps::mean_value(p, m, box, steps::midpoint(box), g, en.expr, ws);
  return en.expr.is_empty() ? Interval::inf() : en.expr.hi();
}

// A certified lower bound: the value's enclosure at the midpoint.
double lower_at(const Problem& p, const steps::ConstraintModel& m, const Box& box, Box& point, Workspace& ws) {
  const std::vector<double> c = steps::midpoint(box);
  point.resize(box.size());
  for (std::size_t i = 0; i < box.size(); ++i) point[i] = Interval(c[i]);
  const steps::Enclosure at = steps::natural(p, m, point, ws);
  return at.defined && !at.expr.is_empty() ? at.expr.lo() : -Interval::inf();
}

}  // namespace

Maximum maximise(const Problem& p, const ObjectiveModel& om, const Box& box, double tolerance, std::size_t max_boxes,
                 Workspace& ws) {
  Maximum best;
  if (!p.objective) {
    best.upper = best.lower = 0;
    best.at = box;
    return best;
  }
  const steps::ConstraintModel& m = om.model;
  const steps::SearchPolicy policy;
  std::priority_queue<Piece> open;
  std::vector<Interval> g;
  Box point;
  best.lower = lower_at(p, m, box, point, ws);
  best.at = point;
  open.push({upper_bound(p, m, box, g, ws), box, 0});
  best.boxes = 1;
  std::vector<Piece> leaves;  // pieces that cannot be split further
  while (!open.empty()) {
    const double top = open.top().upper;
    const double tol = tolerance > 0 ? tolerance : 1e-3 * std::fabs(best.lower);
    if (top - best.lower <= tol || best.boxes >= max_boxes) break;
    Piece piece = open.top();
    open.pop();
    std::vector<Interval> grad;
    upper_bound(p, m, piece.box, grad, ws);
    const steps::Cell cell{piece.box, piece.splits, 1.0};
    const auto var = steps::choose_var(p, m, cell, grad, 0.0, policy);
    if (!var) {
      leaves.push_back(std::move(piece));
      continue;
    }
    auto [left, right] = steps::bisect(cell, *var, p.time_var);
    for (steps::Cell* half : {&left, &right}) {
      ++best.boxes;
      const double lo = lower_at(p, m, half->box, point, ws);
      if (lo > best.lower) {
        best.lower = lo;
        best.at = point;
      }
      open.push({upper_bound(p, m, half->box, g, ws), std::move(half->box), half->uncertain_splits});
    }
  }
  double upper = best.lower;
  if (!open.empty()) upper = std::max(upper, open.top().upper);
  for (const Piece& l : leaves) upper = std::max(upper, l.upper);
  best.upper = upper;
  return best;
}

double estimate_maximum(const Problem& p, const ObjectiveModel& om, const Box& box, int samples, Workspace& ws) {
  if (!p.objective) return 0;
  std::vector<double> x = steps::midpoint(box);
  double best = -Interval::inf();
  const Interval t = box[p.time_var];
  for (int s = 0; s <= samples; ++s) {
    x[p.time_var] = samples == 0 ? t.mid() : t.lo() + (t.hi() - t.lo()) * s / samples;
    forward_point(p.dag, x, ws, om.model.cone);
    const double v = ws.point[om.constraint.expr];
    if (std::isnan(v)) return Interval::inf();
    best = std::max(best, v);
  }
  return best;
}

}  // namespace ivm::opt
