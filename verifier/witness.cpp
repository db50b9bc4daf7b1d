#include "verifier/witness.hpp"

#include "verifier/refiner.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <initializer_list>

namespace ivm::steps {

namespace {

// Does the point's instant touch an end of the time range?
bool at_time_end(const Problem& p, const Box& point) {
  const bool part = !p.whole_time_outer.is_empty();
  const Interval& outer = part ? p.whole_time_outer : p.vars[p.time_var].outer;
  const Interval& inner = part ? p.whole_time_inner : p.vars[p.time_var].inner;
  const Interval& x = point[p.time_var];
  return x.lo() <= outer.lo() || (!inner.is_empty() && x.lo() <= inner.lo()) || x.hi() >= outer.hi() ||
         (!inner.is_empty() && x.hi() >= inner.hi());
}

}  // namespace

PointValue evaluate_point(const Problem& p, const ConstraintModel& m, const Box& point, Workspace& ws) {
  PointValue v;
  v.at = natural(p, m, point, ws);
  const Constraint& c = *m.c;
  if (v.at.undefined && m.jumps && at_time_end(p, point)) {
    // A jump of the speed at an end of the time range is no jump: only its
    // inside counts there (docs/language.md, "Kinks"). Not a witness.
    v.judgement = Judgement::Undecided;
    return v;
  }
  if (v.at.undefined) {
    // Some sub-expression's value set is empty at this point: no real value.
    v.undefined = true;
    v.judgement = Judgement::Violated;
    return v;
  }
  v.judgement = judge(c, v.at.expr, v.at.lo, v.at.hi);
  if (c.kind == Constraint::Kind::NotZero && !v.at.expr.is_empty())
    v.sign = v.at.expr.lo() > 0 ? 1 : v.at.expr.hi() < 0 ? -1 : 0;
  return v;
}

Interval WitnessFinder::time_domain() const {
  const Variable& t = problem_.vars[time_var()];
  return t.inner.is_empty() ? t.outer : t.inner;
}

// A variable's coordinate in a witness box: the point clamped into the inner
// domain; the outer enclosure for a single real that is no double.
Interval WitnessFinder::witness_coordinate(std::size_t var, double x) const {
  const Variable& v = problem_.vars[var];
  if (v.inner.is_empty()) return v.outer;
  return Interval(std::clamp(x, v.inner.lo(), v.inner.hi()));
}

Box WitnessFinder::witness_box(const std::vector<double>& x) const {
  Box w(problem_.vars.size());
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = witness_coordinate(i, x[i]);
  return w;
}

bool WitnessFinder::both_inside(const Box& a, const Box& b, const Box& box) {
  for (std::size_t v = 0; v < box.size(); ++v)
    if (!subset(a[v], box[v]) || !subset(b[v], box[v])) return false;
  return true;
}

std::optional<Found> WitnessFinder::certify(const std::vector<double>& x, PointValue* value, Box* where) {
  const Box w = witness_box(x);
  const PointValue v = evaluate_point(problem_, model_, w, ws_);
  if (value) *value = v;
  if (where) *where = w;
  if (v.judgement != Judgement::Violated) return std::nullopt;
  Found f;
  f.instants = TimeRange{w[time_var()].lo(), w[time_var()].hi()};
  const bool maybe_undefined = !v.undefined && !v.at.defined;
  f.witness = Witness{w, v.at.expr, v.undefined, maybe_undefined, std::nullopt, Interval()};
  if (v.undefined) {
    f.excess = Interval::inf();
  } else {
    // The bound the point breaks (none for `!= 0`), and by how much.
    f.broken = failing_side(constraint_, v.at.expr, v.at.lo, v.at.hi);
    if (f.broken) f.excess = certified_excess(*f.broken, v.at.expr, bound_of(*f.broken, v.at.lo, v.at.hi));
  }
  return f;
}

std::vector<double> WitnessFinder::corner(const Box& box, const std::vector<Interval>& g, Side side,
                                          bool move_time) const {
  std::vector<double> x = midpoint(box);
  const double dir = direction(side);
  for (std::size_t j = 0; j < model_.vars.size() && j < g.size(); ++j) {
    const std::uint32_t v = model_.vars[j];
    if (v == time_var() && !move_time) continue;
    const double s = g[j].is_empty() || !g[j].is_bounded() ? 0.0 : g[j].mid() * dir;
    if (s > 0) x[v] = box[v].hi();
    else if (s < 0) x[v] = box[v].lo();
  }
  return x;
}

std::optional<Found> WitnessFinder::at_candidates(const Box& box, const std::vector<double>& mid,
                                                  const std::vector<Interval>& g, const Enclosure& en) {
  std::vector<double> t_lo = mid, t_hi = mid;
  t_lo[time_var()] = box[time_var()].lo();
  t_hi[time_var()] = box[time_var()].hi();
  if (constraint_.kind == Constraint::Kind::NotZero) {
    const std::vector<std::vector<double>> candidates{mid, t_lo, t_hi, corner(box, g, Side::Upper, true),
                                                      corner(box, g, Side::Lower, true)};
    std::vector<PointValue> value(candidates.size());
    std::vector<Box> where(candidates.size());
    for (std::size_t i = 0; i < candidates.size(); ++i)
      if (auto f = certify(candidates[i], &value[i], &where[i])) return f;
    // A certified sign change on a box where the expression is continuous
    // proves a zero (intermediate value theorem on the segment).
    if (!en.continuous) return std::nullopt;
    for (std::size_t i = 0; i < candidates.size(); ++i)
      for (std::size_t j = i + 1; j < candidates.size(); ++j)
        if (value[i].sign * value[j].sign < 0 && both_inside(where[i], where[j], box))
          return Found{Witness{where[i], value[i].at.expr, false, false, where[j], value[j].at.expr},
                       std::nullopt, 0.0, std::nullopt};
    return std::nullopt;
  }
  const bool upper_open = !side_holds(constraint_, Side::Upper, en.expr, en.hi);
  const bool lower_open = !side_holds(constraint_, Side::Lower, en.expr, en.lo);
  // Where some operation may be undefined, an undefined point is a
  // counterexample too: the ends of the box are where poles and domain edges
  // usually sit (log(T) at T = 0).
  if (!en.defined) {
    std::vector<double> all_lo = mid, all_hi = mid;
    for (std::uint32_t v : model_.vars) {
      all_lo[v] = box[v].lo();
      all_hi[v] = box[v].hi();
    }
    for (const std::vector<double>* x : std::initializer_list<const std::vector<double>*>{&mid, &t_lo, &t_hi, &all_lo, &all_hi})
      if (auto f = certify(*x)) return f;
  }
  if (!upper_open && !lower_open) return std::nullopt;
  if (auto f = certify(mid)) return f;
  for (bool move_time : {false, true}) {
    if (upper_open)
      if (auto f = certify(corner(box, g, Side::Upper, move_time))) return f;
    if (lower_open)
      if (auto f = certify(corner(box, g, Side::Lower, move_time))) return f;
  }
  return std::nullopt;
}

bool WitnessFinder::proven_on_slab(const Box& box, const Box& point) {
  if (constraint_.kind != Constraint::Kind::Bounds || point.empty()) return false;
  Box slab = point;
  slab[time_var()] = box[time_var()];
  const Enclosure nat = natural(problem_, model_, slab, ws_);
  if (nat.undefined || judge(constraint_, nat.expr, nat.lo, nat.hi) == Judgement::Violated) return true;
  if (!nat.continuous) return false;
  std::vector<Interval> g;
  Enclosure en = natural_with_gradient(problem_, model_, slab, ws_, g);
  en.expr = mean_value(problem_, model_, slab, midpoint(slab), g, en.expr, ws_);
  return judge(constraint_, en.expr, en.lo, en.hi) == Judgement::Violated;
}

std::optional<Found> WitnessFinder::sign_change_between(double a, double b, const Box& region) {
  if (!natural(problem_, model_, region, ws_).continuous) return std::nullopt;
  std::vector<double> xa = midpoint(region), xb = xa;
  xa[time_var()] = a;
  xb[time_var()] = b;
  PointValue va, vb;
  Box wa, wb;
  if (auto f = certify(xa, &va, &wa)) return f;
  if (auto f = certify(xb, &vb, &wb)) return f;
  if (va.sign * vb.sign < 0 && both_inside(wa, wb, region))
    return Found{Witness{wa, va.at.expr, false, false, wb, vb.at.expr}, std::nullopt, 0.0, TimeRange{a, b}};
  return std::nullopt;
}

std::optional<Found> WitnessFinder::sign_change_across(const Box& box, double resolution) {
  if (constraint_.kind != Constraint::Kind::NotZero) return std::nullopt;
  const Interval dom = time_domain();
  const Interval t = box[time_var()];
  double w = t.width();
  if (!(w > 0)) w = resolution;
  for (double k : {1.0, 4.0}) {
    const double a = std::max(dom.lo(), t.lo() - k * w), b = std::min(dom.hi(), t.hi() + k * w);
    if (!(a < b)) continue;
    Box wide = box;
    wide[time_var()] = Interval(a, b);
    if (auto f = sign_change_between(a, b, wide)) return f;
  }
  return std::nullopt;
}

std::optional<Found> WitnessFinder::sign_change_over(const Box& domain) {
  if (constraint_.kind != Constraint::Kind::NotZero) return std::nullopt;
  const Interval dom = time_domain();
  return sign_change_between(dom.lo(), dom.hi(), domain);
}

std::optional<Found> WitnessFinder::refined(const Box& box, const std::vector<Interval>& g) {
  if (constraint_.kind == Constraint::Kind::NotZero) return std::nullopt;
  for (Side side : {Side::Upper, Side::Lower}) {
    if (!has_side(constraint_, side)) continue;
    std::vector<double> full = corner(box, g, side, false);
    // Only the variables with room to move are optimised: COBYLA is not
    // dependable on zero-width bounds.
    std::vector<std::uint32_t> moving;
    std::vector<double> lb, ub, z, step;
    for (std::uint32_t v : model_.vars) {
      const Interval dom = problem_.vars[v].inner.is_empty() ? problem_.vars[v].outer : problem_.vars[v].inner;
      const Interval b = intersect(box[v], dom);
      if (b.is_empty()) return std::nullopt;
      full[v] = std::clamp(full[v], b.lo(), b.hi());
      if (!(b.lo() < b.hi())) continue;
      moving.push_back(v);
      lb.push_back(b.lo());
      ub.push_back(b.hi());
      z.push_back(full[v]);
      step.push_back(0.25 * (b.hi() - b.lo()));
    }
    if (moving.empty()) continue;
    const NodeId bound = bound_node(constraint_, side);
    // How far the point lies beyond the bound (positive: violated), in
    // doubles: only a guide for the search.
    const std::function<double(const double*)> objective = [&](const double* y) {
      for (std::size_t j = 0; j < moving.size(); ++j) full[moving[j]] = y[j];
      forward_point(problem_.dag, full, ws_, model_.cone);
      const double e = ws_.point[constraint_.expr];
      const double b = ws_.point[bound];
      const double r = side == Side::Upper ? e - b : b - e;
      return std::isfinite(r) ? r : -1e300;
    };
    const int evaluations =
        policy_.cobyla_evaluations + policy_.cobyla_evaluations_per_var * static_cast<int>(z.size());
    maximise_cobyla(objective, lb, ub, step, evaluations, z);
    for (std::size_t j = 0; j < moving.size(); ++j) full[moving[j]] = z[j];
    if (auto f = certify(full)) return f;
  }
  return std::nullopt;
}

}  // namespace ivm::steps
