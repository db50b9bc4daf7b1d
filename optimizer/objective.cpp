#include "optimizer/objective.hpp"

#include "search/box_search.hpp"
#include "verifier/bisector.hpp"
#include "verifier/bounders.hpp"

#include <algorithm>
#include <cmath>

namespace ivm::opt {

ObjectiveModel::ObjectiveModel(const Problem& p) {
  constraint.name = "objective";
  constraint.kind = Constraint::Kind::Bounds;
  constraint.expr = p.objective ? p.objective->expr : kNoNode;
  if (p.objective) model = steps::make_model(p, constraint);
  model.c = &constraint;
  if (!p.objective) return;
  std::vector<NodeId> todo{constraint.expr};
  while (!todo.empty()) {
    const NodeId id = todo.back();
    todo.pop_back();
    const Node& n = p.dag.node(id);
    if (n.op == Op::Max) {
      todo.push_back(n.b);
      todo.push_back(n.a);
      continue;
    }
    auto term = std::make_unique<Term>();
    term->abs = n.op == Op::Abs;
    term->constraint.name = "objective term";
    term->constraint.kind = Constraint::Kind::Bounds;
    term->constraint.expr = term->abs ? n.a : id;
    term->model = steps::make_model(p, term->constraint);
    term->model.c = &term->constraint;
    terms.push_back(std::move(term));
  }
}

namespace {

struct Piece {
  double upper;
  Box box;
  std::vector<Interval> gradient;  // of the term with the largest bound, for the bisector
  std::size_t term;                // that term
  int splits;
};

// An enclosure of a smooth term over `box` (natural and mean-value forms,
// the side that bounds the term's largest magnitude (for_maximum) or its
// smallest also on the face where the ranges it is monotone in sit at
// their worst end: the many narrow tolerances, whose whole width no
// bisection of 39 ranges could remove), with the gradient it used.
// Empty when the term may be undefined on the box.
Interval enclose_term(const Problem& p, const ObjectiveModel::Term& t, const Box& box, std::vector<Interval>& g,
                      bool for_maximum, Workspace& ws) {
  const steps::ConstraintModel& m = t.model;
  steps::Enclosure en = steps::natural_with_gradient(p, m, box, ws, g);
  if (!en.defined) return Interval::empty();
  if (!en.continuous) return en.expr;
  Interval r = steps::mean_value(p, m, box, steps::midpoint(box), g, en.expr, ws);
  // Only the sides that bound what is asked: the largest (or smallest)
  // value of the term, or of its magnitude.
  bool upper = for_maximum, lower = !for_maximum;
  if (t.abs) {
    const bool positive = r.lo() >= 0, negative = r.hi() <= 0;
    upper = for_maximum ? !negative : negative && !positive;
    lower = for_maximum ? !positive : positive && !negative;
  }
  const Interval up = upper ? steps::monotone(p, m, box, g, Side::Upper, ws) : Interval::entire();
  const Interval down = lower ? steps::monotone(p, m, box, g, Side::Lower, ws) : Interval::entire();
  const Interval sharper(std::max(r.lo(), down.lo()), std::min(r.hi(), up.hi()));
  return sharper.lo() <= sharper.hi() ? sharper : r;
}

// The largest value of the term over the box, from its enclosure.
double term_upper(const ObjectiveModel::Term& t, const Interval& e) {
  if (e.is_empty()) return Interval::inf();
  return t.abs ? std::max(e.hi(), -e.lo()) : e.hi();
}

// A certified lower bound of the maximum: the objective's enclosure at a
// point of the box. The point is the midpoint moved, in every variable whose
// partial derivative of the leading term has one sign on the box, to the
// end where that term grows in magnitude: with many narrow uncertain ranges
// the worst case sits at such a corner, and the midpoint alone would leave
// the bound short of it by their whole effect, however fine the boxes.
double lower_at(const Problem& p, const ObjectiveModel& om, const Piece& piece, Box& point, Workspace& ws) {
  const Box& box = piece.box;
  const std::vector<double> c = steps::midpoint(box);
  point.resize(box.size());
  for (std::size_t i = 0; i < box.size(); ++i) point[i] = Interval(c[i]);
  auto value = [&] {
    const steps::Enclosure at = steps::natural(p, om.model, point, ws);
    return at.defined && !at.expr.is_empty() ? at.expr.lo() : -Interval::inf();
  };
  const double at_mid = value();
  const ObjectiveModel::Term& t = *om.terms[piece.term];
  const std::vector<Interval>& g = piece.gradient;
  if (g.size() != t.model.vars.size()) return at_mid;
  // Which way the term's magnitude grows: up, unless it is an abs of a
  // negative value at the midpoint.
  double sign = 1;
  if (t.abs) {
    const steps::Enclosure tm = steps::natural(p, t.model, point, ws);
    if (tm.defined && tm.expr.hi() < 0) sign = -1;
  }
  bool moved = false;
  for (std::size_t j = 0; j < t.model.vars.size(); ++j) {
    const std::size_t v = t.model.vars[j];
    if (sign * g[j].lo() > 0 || sign * g[j].hi() < 0) {
      const bool up = (g[j].lo() > 0) == (sign > 0);
      point[v] = Interval(up ? box[v].hi() : box[v].lo());
      moved = true;
    }
  }
  const double at_corner = moved ? value() : -Interval::inf();
  if (at_corner >= at_mid) return at_corner;
  for (std::size_t i = 0; i < box.size(); ++i) point[i] = Interval(c[i]);
  return at_mid;
}

}  // namespace

Interval enclose_objective(const Problem& p, const ObjectiveModel& om, const Box& box, Workspace& ws) {
  if (!p.objective) return Interval(0.0);
  std::vector<Interval> g;
  double lo = -Interval::inf(), hi = -Interval::inf();
  for (const auto& t : om.terms) {
    const Interval e = enclose_term(p, *t, box, g, false, ws);
    if (e.is_empty()) return Interval::entire();
    hi = std::max(hi, term_upper(*t, e));
    lo = std::max(lo, t->abs ? (e.lo() > 0 ? e.lo() : e.hi() < 0 ? -e.hi() : 0.0) : e.lo());
  }
  return Interval(lo, hi);
}

namespace {

// A lower bound of a term's magnitude from its enclosure.
double magnitude_lower(const ObjectiveModel::Term& t, const Interval& e) {
  if (!t.abs) return e.lo();
  return e.lo() > 0 ? e.lo() : e.hi() < 0 ? -e.hi() : 0.0;
}

}  // namespace

std::vector<TermCorner> worst_corners(const Problem& p, const ObjectiveModel& om, const Box& point, double share,
                                      Workspace& ws) {
  std::vector<TermCorner> corners;
  if (!p.objective) return corners;
  std::vector<Interval> g;
  std::vector<double> values;
  for (std::size_t k = 0; k < om.terms.size(); ++k) {
    const ObjectiveModel::Term& t = *om.terms[k];
    const steps::Enclosure em = steps::natural_with_gradient(p, t.model, point, ws, g);
    if (!em.defined || em.expr.is_empty() || g.size() != t.model.vars.size()) continue;
    // Which way the term's magnitude grows at the point.
    const double sign = t.abs && em.expr.mid() < 0 ? -1.0 : 1.0;
    TermCorner c{k, point};
    bool real = true;
    for (std::size_t j = 0; j < t.model.vars.size(); ++j) {
      const std::size_t v = t.model.vars[j];
      const Variable& var = p.vars[v];
      if (var.kind != VarKind::Uncertain) continue;
      // A real value of its whole range (inside the inner enclosure), at
      // the end where the term's magnitude grows, or its middle.
      if (var.inner.is_empty()) real = false;
      const double slope = sign * g[j].mid();
      c.at[v] = Interval(slope > 0 ? var.inner.hi() : slope < 0 ? var.inner.lo() : var.inner.mid());
    }
    if (!real) continue;
    const steps::Enclosure ec = steps::natural(p, t.model, c.at, ws);
    if (!ec.defined || ec.expr.is_empty()) continue;
    values.push_back(magnitude_lower(t, ec.expr));
    corners.push_back(std::move(c));
  }
  if (corners.empty()) return corners;
  // Only the terms that come close to the largest can be the maximum nearby.
  const double top = *std::max_element(values.begin(), values.end());
  std::vector<TermCorner> near;
  for (std::size_t i = 0; i < corners.size(); ++i)
    if (values[i] >= top - share * std::fabs(top)) near.push_back(std::move(corners[i]));
  return near;
}

double corner_lower(const Problem& p, const ObjectiveModel& om, const std::vector<TermCorner>& corners,
                    const std::vector<std::size_t>& free_vars, const Box& free_box, Workspace& ws) {
  std::vector<Interval> g;
  double best = -Interval::inf();
  for (const TermCorner& c : corners) {
    Box at = c.at;
    for (std::size_t j = 0; j < free_vars.size(); ++j) at[free_vars[j]] = free_box[j];
    const Interval e = enclose_term(p, *om.terms[c.term], at, g, false, ws);
    if (!e.is_empty()) best = std::max(best, magnitude_lower(*om.terms[c.term], e));
  }
  return best;
}

namespace {

// Decides the pieces of maximise, best first by their upper bound: the top
// piece is split until its bound comes within the tolerance of the best
// value seen, or the box budget is spent.
class MaximumDecider {
 public:
  MaximumDecider(const Problem& p, const ObjectiveModel& om, double tolerance, std::size_t max_boxes, Maximum& best,
                 Workspace& ws)
      : p_(p), om_(om), tolerance_(tolerance), max_boxes_(max_boxes), best_(best), ws_(ws) {}

  // A piece of `b`, bounded by the term with the largest bound; its value
  // at a point may raise the best lower bound.
  Piece make_piece(Box b, int splits) {
    Piece piece{-Interval::inf(), std::move(b), {}, 0, splits};
    for (std::size_t k = 0; k < om_.terms.size(); ++k) {
      const double u = term_upper(*om_.terms[k], enclose_term(p_, *om_.terms[k], piece.box, g_, true, ws_));
      if (u > piece.upper || k == 0) {
        piece.upper = u;
        piece.term = k;
        piece.gradient = g_;
      }
    }
    const double lo = lower_at(p_, om_, piece, point_, ws_);
    if (lo > best_.lower) {
      best_.lower = lo;
      best_.at = point_;
    }
    ++best_.boxes;
    return piece;
  }

  bool goal_reached(const Piece& top) const {
    const double tol = tolerance_ > 0 ? tolerance_ : 1e-3 * std::fabs(best_.lower);
    return top.upper - best_.lower <= tol || best_.boxes >= max_boxes_;
  }

  search::Step<Piece> decide(Piece piece) {
    const steps::Cell cell{piece.box, piece.splits, 1.0};
    const auto var = steps::choose_var(p_, om_.terms[piece.term]->model, cell, piece.gradient, 0.0, policy_);
    if (!var) {
      leaves_.push_back(std::move(piece));  // cannot be split further: its bound stands
      return search::Step<Piece>::settled();
    }
    auto [left, right] = steps::bisect(cell, *var, p_.time_var);
    Piece first = make_piece(std::move(left.box), left.uncertain_splits);
    Piece second = make_piece(std::move(right.box), right.uncertain_splits);
    return search::Step<Piece>::split(std::move(first), std::move(second));
  }

  // The largest bound of the pieces that cannot be split.
  double leaves_upper() const {
    double u = -Interval::inf();
    for (const Piece& l : leaves_) u = std::max(u, l.upper);
    return u;
  }

 private:
  const Problem& p_;
  const ObjectiveModel& om_;
  const double tolerance_;
  const std::size_t max_boxes_;
  Maximum& best_;
  Workspace& ws_;
  const steps::SearchPolicy policy_;
  Box point_;
  std::vector<Interval> g_;
  std::vector<Piece> leaves_;
};

struct HigherBound {
  bool operator()(const Piece& a, const Piece& b) const { return a.upper > b.upper; }
};

}  // namespace

Maximum maximise(const Problem& p, const ObjectiveModel& om, const Box& box, double tolerance, std::size_t max_boxes,
                 Workspace& ws) {
  Maximum best;
  if (!p.objective) {
    best.upper = best.lower = 0;
    best.at = box;
    return best;
  }
  MaximumDecider decider(p, om, tolerance, max_boxes, best, ws);
  search::BestFirst<Piece, HigherBound> open;
  open.push(decider.make_piece(box, 0));
  search::Limits limits;  // the decider's own goal and budget end it
  search::explore(open, decider, limits);
  double upper = std::max(best.lower, decider.leaves_upper());
  if (!open.empty()) upper = std::max(upper, open.next().upper);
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
