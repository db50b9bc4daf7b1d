#include "optimizer/optimizer.hpp"

#include "core/law.hpp"
#include "optimizer/objective.hpp"
#include "parser/law.hpp"
#include "verifier/bounders.hpp"
#include "verifier/scheduler.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <set>
#include <thread>

namespace ivm::opt {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();
// The objective's bound on each segment of the law: first to this share of
// the estimated peak (within this many boxes), then, on the segments that
// may hold the peak, to alpha / 2 (within the finer count).
constexpr double kCoarseShare = 1e-2;
constexpr std::size_t kCoarseBoxes = 400;
constexpr std::size_t kFineBoxes = 20000;
// Lower bounds of the best law: boxes of free values per step, and per
// instant when deciding to alpha, and the instants per step then.
constexpr std::size_t kLowerBoxes = 128;
constexpr std::size_t kDecideBoxes = 2048;
constexpr int kDecideInstants = 8;
// The terms of the objective within this share of the largest at a point,
// whose worst corners the decision bounds.
constexpr double kNearShare = 0.05;

// ---- boxes of free values ---------------------------------------------------------

// Joins boxes that touch along one variable and agree in the others (the
// halves a bisection left), so that a law may cross from one to the other.
std::vector<Box> merged(std::vector<Box> boxes) {
  for (bool joined = true; joined;) {
    joined = false;
    for (std::size_t i = 0; i < boxes.size() && !joined; ++i)
      for (std::size_t j = i + 1; j < boxes.size() && !joined; ++j) {
        int differ = -1, count = 0;
        for (std::size_t v = 0; v < boxes[i].size(); ++v)
          if (boxes[i][v] != boxes[j][v]) differ = static_cast<int>(v), ++count;
        if (count != 1) continue;
        const Interval &a = boxes[i][differ], &b = boxes[j][differ];
        if (a.hi() == b.lo() || b.hi() == a.lo()) {
          boxes[i][differ] = hull(a, b);
          boxes.erase(boxes.begin() + static_cast<std::ptrdiff_t>(j));
          joined = true;
        }
      }
  }
  return boxes;
}

bool inside(const std::vector<double>& x, const Box& b) {
  for (std::size_t v = 0; v < b.size(); ++v)
    if (!(b[v].lo() <= x[v] && x[v] <= b[v].hi())) return false;
  return true;
}

// Does the segment from a to b stay in one box of `boxes`?
bool segment_inside(const std::vector<double>& a, const std::vector<double>& b, const std::vector<Box>& boxes) {
  for (const Box& box : boxes)
    if (inside(a, box) && inside(b, box)) return true;
  return false;
}

std::vector<Box> intersections(const std::vector<Box>& a, const std::vector<Box>& b) {
  std::vector<Box> out;
  for (const Box& x : a)
    for (const Box& y : b) {
      Box z(x.size());
      bool empty = false;
      for (std::size_t v = 0; v < x.size(); ++v) {
        z[v] = intersect(x[v], y[v]);
        empty |= z[v].is_empty();
      }
      if (!empty) out.push_back(std::move(z));
    }
  return out;
}

// Candidate values inside boxes: a lattice of `per` points per variable
// (all the points for one variable; 3 per variable beyond), the widest
// boxes first, at most `cap` in all.
std::vector<std::vector<double>> candidates(std::vector<Box> boxes, int per, std::size_t cap) {
  std::sort(boxes.begin(), boxes.end(), [](const Box& a, const Box& b) { return a[0].width() > b[0].width(); });
  std::vector<std::vector<double>> out;
  for (const Box& b : boxes) {
    const int k = b.size() == 1 ? per : 3;
    std::size_t total = 1;
    for (std::size_t v = 0; v < b.size(); ++v) total *= static_cast<std::size_t>(k);
    for (std::size_t idx = 0; idx < total && out.size() < cap; ++idx) {
      std::vector<double> x(b.size());
      std::size_t rest = idx;
      for (std::size_t v = 0; v < b.size(); ++v) {
        const double f = (static_cast<double>(rest % k) + 0.5) / k;
        rest /= k;
        x[v] = b[v].is_degenerate() ? b[v].lo() : b[v].lo() + (b[v].hi() - b[v].lo()) * f;
      }
      out.push_back(std::move(x));
    }
  }
  return out;
}

// ---- the steps ----------------------------------------------------------------------

std::vector<Interval> uniform_steps(const Interval& time, double dt) {
  const double width = time.hi() - time.lo();
  const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(width / dt - 1e-9)));
  std::vector<Interval> steps;
  double prev = time.lo();
  for (std::size_t k = 1; k <= n; ++k) {
    const double f = static_cast<double>(k) / static_cast<double>(n);
    const double x = k == n ? time.hi() : std::clamp(time.lo() * (1 - f) + time.hi() * f, time.lo(), time.hi());
    if (x > prev) steps.emplace_back(prev, x);
    prev = std::max(prev, x);
  }
  return steps;
}

// An instant of `step` at which every free value is excluded (and the
// constraints that exclude them), among the instants where the boxes of
// `set` were excluded and the step's ends and middle: at such an instant no
// value, so no law, satisfies the constraints. `boxes` counts the work.
std::optional<std::pair<double, std::vector<std::string>>> infeasible_instant(const Problem& p, const Interval& step,
                                                                              const StepSet& set,
                                                                              const AdmissibleOptions& options,
                                                                              std::size_t& boxes) {
  constexpr std::size_t kInstants = 16;
  std::vector<double> instants{step.lo(), step.mid(), step.hi()};
  for (const double t : set.excluded_at) {
    if (instants.size() >= kInstants) break;
    if (std::find(instants.begin(), instants.end(), t) == instants.end()) instants.push_back(t);
  }
  // Only instants of the real time range make a claim: a step's end may lie
  // beyond it by a rounding (the steps are cut from its outer enclosure).
  const Interval real = p.vars[p.time_var].inner;
  for (double& t : instants) t = real.is_empty() ? NAN : std::clamp(t, real.lo(), real.hi());
  for (const double t : instants) {
    if (std::isnan(t)) continue;
    const StepSet at = admissible_set(p, Interval(t), options);
    boxes += at.boxes;
    if (at.infeasible()) {
      std::set<std::string> names(at.excluded_by.begin(), at.excluded_by.end());
      return std::pair{t, std::vector<std::string>(names.begin(), names.end())};
    }
  }
  return std::nullopt;
}

// ---- the plan -----------------------------------------------------------------------

struct Plan {
  std::vector<std::vector<std::vector<double>>> cand;  // per row, per candidate: the free values
  std::vector<std::size_t> chosen;                      // per row
};

// The estimated worst case of the objective along the linear law from a to
// b over `step` (uncertain values at their midpoints): the edge's cost.
double edge_cost(const Problem& p, const ObjectiveModel& om, const std::vector<std::size_t>& free_vars,
                 const Interval& step, const std::vector<double>& a, const std::vector<double>& b, Workspace& ws) {
  std::vector<double> x = steps::midpoint(p.domain());
  double worst = -kInf;
  for (int s = 0; s <= 2; ++s) {
    const double f = s / 2.0;
    x[p.time_var] = step.lo() + (step.hi() - step.lo()) * f;
    for (std::size_t j = 0; j < free_vars.size(); ++j) x[free_vars[j]] = a[j] + (b[j] - a[j]) * f;
    double v = 0;  // no objective: every admissible law is as good
    if (p.objective) {
      forward_point(p.dag, x, ws, om.model.cone);
      v = ws.point[om.constraint.expr];
    }
    worst = std::max(worst, std::isnan(v) ? kInf : v);
  }
  return worst;
}

// The edges between consecutive rows' candidates, per step k, and their
// costs: the estimated worst case of the objective along the edge (at both
// ends and halfway). The ends' values are computed once per candidate, on the
// threads; the halfway value only for the edges the path search could still
// use (below), once, whatever the replanning.
struct EdgeCosts {
  std::vector<std::vector<double>> start, end;  // per step: per candidate of its first / last row
  std::vector<std::vector<double>> cost;        // per step: [i * n + j]; NaN: not computed yet
  std::vector<std::vector<char>> usable;        // per step: inside an admissible box, within the rate
};

EdgeCosts edge_costs(const Problem& p, const ObjectiveModel& om, const std::vector<std::size_t>& free_vars,
                     const std::vector<StepResult>& steps, const std::vector<std::vector<Box>>& boxes,
                     double max_rate, const Plan& plan, unsigned threads) {
  EdgeCosts e;
  e.start.resize(steps.size());
  e.end.resize(steps.size());
  e.cost.resize(steps.size());
  e.usable.resize(steps.size());
  steps::run_tasks(
      p.dag, steps.size(), threads, std::chrono::milliseconds(0),
      [&](std::size_t k, Workspace& ws) {
        const auto& from = plan.cand[k];
        const auto& to = plan.cand[k + 1];
        const Interval& t = steps[k].time;
        const double dt = t.hi() - t.lo();
        for (const auto& a : from) e.start[k].push_back(edge_cost(p, om, free_vars, Interval(t.lo()), a, a, ws));
        for (const auto& b : to) e.end[k].push_back(edge_cost(p, om, free_vars, Interval(t.hi()), b, b, ws));
        e.cost[k].assign(from.size() * to.size(), std::numeric_limits<double>::quiet_NaN());
        e.usable[k].assign(from.size() * to.size(), 0);
        for (std::size_t i = 0; i < from.size(); ++i)
          for (std::size_t j = 0; j < to.size(); ++j) {
            const auto &a = from[i], &b = to[j];
            bool fast = false;
            if (max_rate > 0)
              for (std::size_t v = 0; v < a.size(); ++v) fast |= std::fabs(b[v] - a[v]) > max_rate * dt;
            e.usable[k][i * to.size() + j] = !fast && segment_inside(a, b, boxes[k]);
          }
      },
      [] {});
  return e;
}

// The bottleneck shortest path over the rows' candidates (smallest largest
// edge cost, then smallest sum); false when no path exists. An edge's
// halfway value is computed only when the edge could still improve the best
// path into its end (the ends' values alone bound its cost from below).
bool plan_path(const Problem& p, const ObjectiveModel& om, const std::vector<std::size_t>& free_vars,
               const std::vector<StepResult>& steps, EdgeCosts& e,
               const std::set<std::tuple<std::size_t, std::size_t, std::size_t>>& banned, Plan& plan, Workspace& ws) {
  const std::size_t rows = steps.size() + 1;
  std::vector<std::vector<std::pair<double, double>>> best(rows);  // (bottleneck, sum)
  std::vector<std::vector<std::size_t>> from(rows);
  best[0].assign(plan.cand[0].size(), {-kInf, 0.0});
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k + 1 < rows; ++k) {
    const std::size_t nj = plan.cand[k + 1].size();
    best[k + 1].assign(nj, {kInf, kInf});
    from[k + 1].assign(nj, 0);
    // The best paths first, so that the bound prunes the rest.
    order.resize(plan.cand[k].size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return best[k][a] < best[k][b]; });
    for (const std::size_t i : order) {
      if (best[k][i].first == kInf) continue;
      for (std::size_t j = 0; j < nj; ++j) {
        const std::size_t at = i * nj + j;
        if (!e.usable[k][at] || banned.count({k, i, j})) continue;
        // The edge's cost is at least its ends' values: a path through it
        // that cannot beat the best one into j is not costed.
        const double ends = std::max(e.start[k][i], e.end[k][j]);
        if (!(std::pair<double, double>{std::max(best[k][i].first, ends), best[k][i].second + ends} <
              best[k + 1][j]))
          continue;
        if (std::isnan(e.cost[k][at])) {
          const auto &a = plan.cand[k][i], &b = plan.cand[k + 1][j];
          std::vector<double> mid(a.size());
          for (std::size_t v = 0; v < a.size(); ++v) mid[v] = a[v] + (b[v] - a[v]) / 2;
          const double halfway = edge_cost(p, om, free_vars, Interval(steps[k].time.mid()), mid, mid, ws);
          e.cost[k][at] = std::max({e.start[k][i], e.end[k][j], halfway});
        }
        const double c = e.cost[k][at];
        const std::pair<double, double> val{std::max(best[k][i].first, c), best[k][i].second + c};
        if (val < best[k + 1][j]) {
          best[k + 1][j] = val;
          from[k + 1][j] = i;
        }
      }
    }
  }
  const auto& last = best[rows - 1];
  const auto it = std::min_element(last.begin(), last.end());
  if (it == last.end() || it->first == kInf) return false;
  plan.chosen.assign(rows, 0);
  plan.chosen[rows - 1] = static_cast<std::size_t>(it - last.begin());
  for (std::size_t k = rows - 1; k > 0; --k) plan.chosen[k - 1] = from[k][plan.chosen[k]];
  return true;
}

// The rows of a planned path moved, one at a time, to lower the largest
// estimated cost of the two segments they join (densely sampled), while
// every segment stays inside one admissible box of its step and within the
// largest rate: the candidates are a finite set, and the law's peak sits
// between them. Point refinement only; the law is certified afterwards.
void refine_rows(const Problem& p, const ObjectiveModel& om, const std::vector<std::size_t>& free_vars,
                 const std::vector<StepResult>& steps, const std::vector<std::vector<Box>>& boxes, double max_rate,
                 bool first_pinned, bool last_pinned, unsigned threads, std::vector<std::vector<double>>& rows) {
  if (!p.objective || steps.empty()) return;
  constexpr int kSamples = 8;
  // The largest and the mean sampled value along segment k.
  auto cost = [&](std::size_t k, Workspace& ws) {
    double worst = -kInf, sum = 0;
    std::vector<double> x = steps::midpoint(p.domain());
    const Interval& t = steps[k].time;
    for (int s = 0; s <= kSamples; ++s) {
      const double f = static_cast<double>(s) / kSamples;
      x[p.time_var] = t.lo() + (t.hi() - t.lo()) * f;
      for (std::size_t j = 0; j < free_vars.size(); ++j) x[free_vars[j]] = rows[k][j] + (rows[k + 1][j] - rows[k][j]) * f;
      forward_point(p.dag, x, ws, om.model.cone);
      const double v = std::isnan(ws.point[om.constraint.expr]) ? kInf : ws.point[om.constraint.expr];
      worst = std::max(worst, v);
      sum += v;
    }
    return std::pair<double, double>{worst, sum / (kSamples + 1)};
  };
  auto allowed = [&](std::size_t k) {
    if (!segment_inside(rows[k], rows[k + 1], boxes[k])) return false;
    if (max_rate <= 0) return true;
    const double dt = steps[k].time.hi() - steps[k].time.lo();
    for (std::size_t v = 0; v < rows[k].size(); ++v)
      if (std::fabs(rows[k + 1][v] - rows[k][v]) > max_rate * dt * 0.999) return false;
    return true;
  };
  // The cost of the segments that row r joins: their largest value, then
  // the sum of their means (a move that keeps the largest, at the far end
  // of a segment, and lowers the rest lets the next rows follow).
  auto around = [&](std::size_t r, Workspace& ws) {
    std::pair<double, double> c{-kInf, 0.0};
    for (std::size_t k : {r - 1, r})
      if (k < steps.size()) {  // r - 1 wraps around for r = 0
        const auto [worst, mean] = cost(k, ws);
        c.first = std::max(c.first, worst);
        c.second += mean;
      }
    return c;
  };
  // Inside the free variables' domains as written (their inner enclosure:
  // -pi is a bound, not the double just below it).
  auto in_domain = [&](std::size_t r) {
    for (std::size_t j = 0; j < free_vars.size(); ++j) {
      const Interval& in = p.vars[free_vars[j]].inner;
      if (!in.is_empty() && !(in.lo() <= rows[r][j] && rows[r][j] <= in.hi())) return false;
    }
    return true;
  };
  auto fits = [&](std::size_t r) {
    return in_domain(r) && (r == 0 || allowed(r - 1)) && (r == steps.size() || allowed(r));
  };
  // Rows of one parity share no segment: each pass moves the even rows on
  // the threads, then the odd ones (the same result for any thread count).
  for (std::size_t j = 0; j < free_vars.size(); ++j) {
    const double width = p.vars[free_vars[j]].outer.width();
    for (double delta = width / 64; delta > width * 1e-6; delta /= 2)
      for (int pass = 0; pass < 4; ++pass) {
        std::atomic<bool> moved{false};
        for (std::size_t parity : {0, 1}) {
          const std::size_t count = (rows.size() - parity + 1) / 2;
          steps::run_tasks(
              p.dag, count, threads, std::chrono::milliseconds(0),
              [&](std::size_t i, Workspace& ws) {
                const std::size_t r = parity + 2 * i;
                if ((r == 0 && first_pinned) || (r == steps.size() && last_pinned)) return;
                const double keep = rows[r][j];
                std::pair<double, double> best = around(r, ws);
                double arg = keep;
                for (double step : {-delta, delta}) {
                  rows[r][j] = keep + step;
                  if (!fits(r)) continue;
                  const std::pair<double, double> c = around(r, ws);
                  if (c < best) best = c, arg = rows[r][j];
                }
                rows[r][j] = arg;
                if (arg != keep) moved = true;
              },
              [] {});
        }
        if (!moved) break;
      }
  }
}

// ---- texts of the table --------------------------------------------------------------

// The row times as decimals: the spec's exact ends where known, so that the
// table covers the time range; interior rows the shortest decimal that reads
// back as the step's end (0.24, not 0.23999999999999999: the law is the
// one the decimals spell, whatever they are).
std::vector<Decimal> time_rows(const Problem& p, const std::vector<StepResult>& steps) {
  const Variable& t = p.vars[p.time_var];
  auto exact = [](const std::string& text, double x) {
    return *decimal_number(text.empty() ? *decimal::of_double(x) : text);
  };
  std::vector<Decimal> out{exact(t.lo_exact, t.outer.lo())};
  for (std::size_t k = 0; k + 1 < steps.size(); ++k) out.push_back(shortest_decimal(steps[k].time.hi()));
  out.push_back(exact(t.hi_exact, t.outer.hi()));
  return out;
}

// A row value as the table prints it: 12 digits (the law certified is the
// one these texts describe), unless they read back outside the variable's
// domain (a value at its end, -pi say, rounded outwards): then the shortest
// text that reads back as the value itself.
std::string value_text(double x, const Interval& domain) {
  std::string text = fmt::format("{:.12g}", x);
  const double back = std::strtod(text.c_str(), nullptr);
  if (!(domain.lo() <= back && back <= domain.hi())) text = fmt::format("{}", x);
  return text;
}

// ---- lower bounds ------------------------------------------------------------------

// A point of the uncertain values where a constraint comes closest to
// failing near a law's value (each end of its range where its expression
// grows towards a bound it has): an admissible law must satisfy the
// constraint there too, so a box of free values that fails it there is no
// admissible law's.
struct ConstraintCorner {
  const steps::ConstraintModel* model;
  Box at;
};

std::vector<ConstraintCorner> constraint_corners(const Problem& p,
                                                 const std::vector<steps::ConstraintModel>& constraints,
                                                 const Box& point, Workspace& ws) {
  std::vector<ConstraintCorner> out;
  std::vector<Interval> g;
  for (const steps::ConstraintModel& m : constraints) {
    if (m.c->kind != Constraint::Kind::Bounds) continue;
    const steps::Enclosure e = steps::natural_with_gradient(p, m, point, ws, g);
    if (!e.defined || g.size() != m.vars.size()) continue;
    for (const Side side : {Side::Upper, Side::Lower}) {
      if (!has_side(*m.c, side)) continue;
      const double towards = direction(side);
      ConstraintCorner x{&m, point};
      bool moved = false;
      for (std::size_t j = 0; j < m.vars.size(); ++j) {
        const Variable& var = p.vars[m.vars[j]];
        if (var.kind != VarKind::Uncertain || var.inner.is_empty()) continue;
        const double slope = towards * g[j].mid();
        if (slope == 0) continue;
        x.at[m.vars[j]] = Interval(slope > 0 ? var.inner.hi() : var.inner.lo());
        moved = true;
      }
      if (moved) out.push_back(std::move(x));
    }
  }
  return out;
}

// A proven lower bound of the worst case of the objective for any law, at
// one instant and one set of uncertain values: `point` holds them (every
// variable but the free ones a single value). Any law passes through some
// free value at that instant, and its worst case over the uncertain values
// is at least its value at `point`; a box Q of free values where some
// constraint fails at `point` is no admissible law's (+inf).
// The smallest lower end of the objective over the boxes Q, by best-first
// branch and bound (the box with the smallest bound is split until that
// bound reaches `target`, or comes within `tolerance` of the values seen,
// or `max_boxes`), bounds every admissible law's worst case from below.
double best_lower(const Problem& p, const ObjectiveModel& om, const std::vector<steps::ConstraintModel>& constraints,
                  const std::vector<std::size_t>& free_vars, const Box& point, double target, double tolerance,
                  std::size_t max_boxes, const std::vector<TermCorner>& corners,
                  const std::vector<ConstraintCorner>& exclusions, bool until_target, Workspace& ws) {
  if (!p.objective) return 0;
  // Does some constraint fail for every free value of q, at `point` or at
  // one of the exclusion corners?
  auto excluded = [&](const Box& q) {
    Box at = point;
    for (std::size_t j = 0; j < free_vars.size(); ++j) at[free_vars[j]] = q[j];
    for (const steps::ConstraintModel& m : constraints) {
      const steps::Enclosure ce = steps::natural(p, m, at, ws);
      if (ce.undefined || judge(*m.c, ce.expr, ce.lo, ce.hi) == Judgement::Violated) return true;
    }
    for (const ConstraintCorner& x : exclusions) {
      Box cat = x.at;
      for (std::size_t j = 0; j < free_vars.size(); ++j) cat[free_vars[j]] = q[j];
      const steps::Enclosure ce = steps::natural(p, *x.model, cat, ws);
      if (ce.undefined || judge(*x.model->c, ce.expr, ce.lo, ce.hi) == Judgement::Violated) return true;
    }
    return false;
  };
  // (lower bound over Q, value seen at Q's midpoint).
  auto value = [&](const Box& q) -> std::pair<double, double> {
    Box at = point;
    for (std::size_t j = 0; j < free_vars.size(); ++j) at[free_vars[j]] = q[j];
    const Interval e = enclose_objective(p, om, at, ws);
    const double lower = e.is_empty() ? kInf : std::max(e.lo(), corner_lower(p, om, corners, free_vars, q, ws));
    // Whether the constraints exclude the box matters only below the target.
    if (lower < target && excluded(q)) return {kInf, kInf};
    Box mid(free_vars.size());
    for (std::size_t j = 0; j < free_vars.size(); ++j) at[free_vars[j]] = mid[j] = Interval(q[j].mid());
    const steps::Enclosure m = steps::natural(p, om.model, at, ws);
    // A value seen bounds the best law's from above only where the
    // constraints may hold.
    if (!m.defined || m.expr.is_empty() || excluded(mid)) return {lower, kInf};
    return {lower, std::max(m.expr.hi(), corner_lower(p, om, corners, free_vars, mid, ws))};
  };
  // A narrow box where the objective may be undefined: is it excluded by a
  // determinant bound, enclosed by the centred form (sharper than the
  // natural one that `value` tried, and dearer)?
  auto excluded_near_singularity = [&](const Box& q) {
    Box at = point;
    for (std::size_t j = 0; j < free_vars.size(); ++j) at[free_vars[j]] = q[j];
    for (const steps::ConstraintModel& m : constraints) {
      if (m.det == kNoNode) continue;
      const steps::Enclosure e = steps::natural(p, m, at, ws);
      const Interval d = intersect(e.expr, steps::centred_det(p, m, at, ws));
      if (d.is_empty() || judge(*m.c, d, e.lo, e.hi) == Judgement::Violated) return true;
    }
    return false;
  };
  using Open = std::pair<double, Box>;
  auto later = [](const Open& a, const Open& b) { return a.first > b.first; };  // min-heap on the bound
  Box root(free_vars.size());
  for (std::size_t j = 0; j < free_vars.size(); ++j) root[j] = p.vars[free_vars[j]].outer;
  std::vector<Open> open;
  double best_seen = kInf, bound = kInf;
  auto push = [&](Box q) {
    const auto [lo, seen] = value(q);
    best_seen = std::min(best_seen, seen);
    open.emplace_back(lo, std::move(q));
    std::push_heap(open.begin(), open.end(), later);
  };
  push(root);
  for (std::size_t boxes = 1; !open.empty();) {
    const double lo = open.front().first;
    // A box where the objective may be undefined (the interval solve
    // fails on wide boxes; near a singularity, where the constraints
    // exclude it) is split first, down to a resolution.
    const bool undefined = lo == -kInf;
    // A value seen below the target: no bound can reach it here, and the
    // bound is then wanted (`until_target`) only to a quarter of the gap.
    const double tol = until_target && best_seen < target ? std::max(tolerance, (target - best_seen) / 4) : tolerance;
    if (lo >= target || lo >= best_seen - tol || boxes >= max_boxes) {
      bound = lo;
      break;
    }
    std::pop_heap(open.begin(), open.end(), later);
    Box q = std::move(open.back().second);
    open.pop_back();
    int widest = -1;
    double w = 0;
    for (std::size_t j = 0; j < free_vars.size(); ++j) {
      const double s = q[j].width() / std::max(p.vars[free_vars[j]].outer.width(), 1e-300);
      if (s > w && (!undefined || s > 1.0 / 8192) && q[j].lo() < q[j].mid() && q[j].mid() < q[j].hi())
        w = s, widest = static_cast<int>(j);
    }
    if (widest < 0) {  // at the resolution: its bound stands
      if (undefined && excluded_near_singularity(q)) continue;
      bound = lo;
      break;
    }
    Box l = q, r = q;
    l[widest] = Interval(q[widest].lo(), q[widest].mid());
    r[widest] = Interval(q[widest].mid(), q[widest].hi());
    push(std::move(l));
    push(std::move(r));
    boxes += 2;
  }
  return bound;
}

// best_lower at `point` (an instant and real uncertain values) with each
// term of the objective at its worst corner, and each constraint also at its
// critical corner, both chosen for the law's value at that instant; wanted
// only as far as `target`, or to a share of the gap to it.
double law_lower(const Problem& p, const ObjectiveModel& om, const std::vector<steps::ConstraintModel>& constraints,
                 const std::vector<std::size_t>& free_vars, const BoundLaw& laws, Box point,
                 double target, double tolerance, std::size_t max_boxes, Workspace& ws) {
  for (std::size_t c = 0; c < laws.vars.size(); ++c)
    point[laws.vars[c]] = Interval(laws.law.enclose(c, point[p.time_var]).mid());
  const std::vector<TermCorner> corners = worst_corners(p, om, point, kNearShare, ws);
  const std::vector<ConstraintCorner> exclusions = constraint_corners(p, constraints, point, ws);
  return best_lower(p, om, constraints, free_vars, point, target, tolerance, max_boxes, corners, exclusions, true, ws);
}

// The point of a step's lower bound: the instant and uncertain values where
// the law's own worst case was found on the step (`at`, from its certified
// maximum), or, without one, the step's middle instant with the uncertain
// values at their midpoints.
// A real value of variable v's domain: x, or the nearest end of its inner
// enclosure (a point of a maximum may sit on an outer bound, a rounding
// outside the domain, where no law is bound to anything).
Interval real_value(const Problem& p, std::size_t v, double x) {
  const Interval& real = p.vars[v].inner;
  if (real.is_empty()) return Interval(x);
  return Interval(x < real.lo() ? real.lo() : x > real.hi() ? real.hi() : x);
}

Box lower_point(const Problem& p, const Interval& step, const Box& at) {
  Box point = p.domain();
  const std::vector<double> c = steps::midpoint(point);
  for (std::size_t v = 0; v < point.size(); ++v)
    if (p.vars[v].kind != VarKind::Free) point[v] = real_value(p, v, at.empty() ? c[v] : at[v].mid());
  if (at.empty()) point[p.time_var] = real_value(p, p.time_var, step.mid());
  return point;
}

// The seed paper's decision to alpha, for the law as a whole: with the law's
// certified peak P as the running best bound, prove that no admissible law
// has a peak below P - alpha, i.e. that at some instant of some step every
// admissible free value gives at least P - alpha at some uncertain values.
// Only the segments whose certified bound reaches P - alpha can hold such an
// instant (elsewhere the law itself stays below it). On each, more instants
// (the law's worst one, then the step's ends and inner points) with the
// uncertain values of the law's worst case, and a larger budget; the steps'
// lower bounds only grow. Stops as soon as one reaches P - alpha.
template <class Stopped>
void decide_to_alpha(const Problem& p, const ObjectiveModel& om,
                     const std::vector<steps::ConstraintModel>& constraints, const std::vector<std::size_t>& free_vars,
                     unsigned threads, double alpha, const BoundLaw& laws,
                     const std::vector<Box>& peak_at, std::vector<StepResult>& steps, const Stopped& stopped) {
  if (!p.objective || steps.empty()) return;
  double peak = -kInf, reached = -kInf;
  for (const StepResult& s : steps) {
    peak = std::max(peak, s.objective_upper);
    reached = std::max(reached, s.best_lower);
  }
  if (!std::isfinite(peak)) return;
  const double target = (Interval(peak) - Interval(alpha)).lo();
  if (reached >= target) return;
  std::vector<std::size_t> candidates;
  for (std::size_t k = 0; k < steps.size(); ++k)
    if (steps[k].objective_upper >= target) candidates.push_back(k);
  // The highest bounds first: there the law is most likely at its best.
  std::sort(candidates.begin(), candidates.end(),
            [&](std::size_t a, std::size_t b) { return steps[a].objective_upper > steps[b].objective_upper; });
  std::atomic<bool> done{false};
  steps::run_tasks(
      p.dag, candidates.size(), threads, std::chrono::milliseconds(0),
      [&](std::size_t i, Workspace& ws) {
        const std::size_t k = candidates[i];
        if (done || stopped()) return;
        const Box base = lower_point(p, steps[k].time, peak_at[k]);
        std::vector<double> instants{base[p.time_var].mid()};
        for (int j = 0; j <= kDecideInstants; ++j)
          instants.push_back(steps[k].time.lo() + steps[k].time.width() * j / kDecideInstants);
        double best = steps[k].best_lower;
        for (double t : instants) {
          if (done || stopped()) break;
          Box point = base;
          point[p.time_var] = real_value(p, p.time_var, t);
          best = std::max(best, law_lower(p, om, constraints, free_vars, laws, point, target, alpha / 8,
                                          kDecideBoxes, ws));
          if (best >= target) done = true;
        }
        steps[k].best_lower = best;
      },
      [] {});
}

// ---- certified peaks ----------------------------------------------------------------

// The peak of the objective along pieces (the law's segments, or the steps
// at a fixed value) to alpha: every piece whose coarse bound lies above what
// is proven to be reached minus alpha / 2 is bounded again to alpha / 2
// (`piece_maximum(k, tolerance, max_boxes)`). Returns alpha (--alpha, or
// 1e-3 of the peak reached).
template <class Maximum_, class Stopped, class Count>
double refine_peak(const Dag& dag, unsigned threads, double alpha_option, const std::vector<double>& lowers,
                   std::vector<double>& uppers, const Maximum_& piece_maximum, const Stopped& stopped,
                   const Count& count) {
  const double reached = lowers.empty() ? 0.0 : *std::max_element(lowers.begin(), lowers.end());
  const double alpha = alpha_option > 0 ? alpha_option : 1e-3 * std::fabs(reached);
  std::vector<std::size_t> refine;
  for (std::size_t k = 0; k < uppers.size(); ++k)
    if (uppers[k] > reached + alpha / 2) refine.push_back(k);
  steps::run_tasks(
      dag, refine.size(), threads, std::chrono::milliseconds(0),
      [&](std::size_t i, Workspace&) {
        if (stopped()) return;
        const Maximum mx = piece_maximum(refine[i], alpha / 2, kFineBoxes);
        uppers[refine[i]] = std::min(uppers[refine[i]], mx.upper);
        count(mx.boxes);
      },
      [] {});
  return alpha;
}

// ---- progress -------------------------------------------------------------------------

class Progress {
 public:
  explicit Progress(const OptimizeOptions& o) : o_(o) {}
  // A new phase of `n` tasks.
  void phase(const char* name, std::size_t n) {
    std::lock_guard<std::mutex> lock(mutex_);
    name_ = name;
    total_ = n;
    done_ = 0;
  }
  void done_one() {
    const std::size_t d = ++done_;
    if (o_.progress) {
      std::lock_guard<std::mutex> lock(mutex_);
      o_.progress(name_, std::min(1.0, static_cast<double>(d) / static_cast<double>(std::max<std::size_t>(1, total_))));
    }
  }

 private:
  const OptimizeOptions& o_;
  const char* name_ = "";
  std::atomic<std::size_t> total_{0}, done_{0};
  std::mutex mutex_;
};

}  // namespace

OptimizeReport optimize(const Problem& problem, const OptimizeOptions& options) {
  const Clock::time_point start = Clock::now();
  OptimizeReport report;
  report.free_vars = free_variables(problem);
  const Interval time = problem.vars[problem.time_var].outer;
  const double width = time.hi() - time.lo();
  const double dt = options.dt > 0 ? options.dt : width / 100;
  const double min_dt = options.min_dt > 0 ? options.min_dt : dt / 64;
  const unsigned threads = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  const ObjectiveModel om(problem);
  std::vector<steps::ConstraintModel> constraint_models;
  for (const Constraint& c : problem.constraints) constraint_models.push_back(steps::make_model(problem, c));
  Progress progress(options);
  auto stopped = [&] { return options.interrupt && options.interrupt->load(); };
  auto finish = [&](OptimizeReport::Outcome o) {
    report.outcome = o;
    report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return report;
  };

  // 1. Admissible sets, halving steps that have none.
  std::vector<StepResult> steps;
  for (const Interval& s : uniform_steps(time, dt)) steps.push_back({s, {}, kInf, -kInf, false});
  std::vector<char> pending(steps.size(), 1);
  // A step left without admissible values at the smallest width: the
  // first one proven infeasible, else the first one undecided; the others
  // go on, so that a proof later in time is not hidden by a doubt earlier.
  std::optional<OptimizeReport> infeasible, undecided;
  for (;;) {
    std::vector<std::size_t> todo;
    for (std::size_t k = 0; k < steps.size(); ++k)
      if (pending[k]) todo.push_back(k);
    if (todo.empty()) break;
    progress.phase("admissible sets", todo.size());
    std::vector<StepSet> sets(todo.size());
    steps::run_tasks(
        problem.dag, todo.size(), threads, std::chrono::milliseconds(0),
        [&](std::size_t t, Workspace&) {
          if (stopped()) return;
          sets[t] = admissible_set(problem, steps[todo[t]].time, options.admissible);
          progress.done_one();
        },
        [] {});
    if (stopped()) {
      report.reason = "interrupted";
      return finish(OptimizeReport::Outcome::Undecided);
    }
    std::vector<StepResult> next;
    std::vector<char> next_pending;
    for (std::size_t k = 0, t = 0; k < steps.size(); ++k) {
      if (!pending[k]) {
        next.push_back(steps[k]);
        next_pending.push_back(0);
        continue;
      }
      StepSet& s = sets[t++];
      report.boxes += s.boxes;
      if (!s.admissible.empty()) {
        steps[k].admissible = merged(std::move(s.admissible));
        next.push_back(steps[k]);
        next_pending.push_back(0);
        continue;
      }
      const Interval st = steps[k].time;
      const bool smallest =
          (st.hi() - st.lo()) / 2 < min_dt || !(st.lo() < st.mid() && st.mid() < st.hi()) || steps.size() > 200000;
      // Every value excluded at some instant of the step is not yet an
      // instant without any: each value may be excluded at another instant,
      // and a law that moves could pass (a band narrower than the step's
      // motion). Infeasible is a proof only at one instant where every free
      // value is excluded: tried at the instants of the exclusions.
      if (smallest) {
        OptimizeReport r;
        r.where = st;
        r.reason = "no admissible value proven, down to the smallest step";
        if (s.infeasible()) {
          r.reason = "every free value is excluded at some instant of the step, but no instant excludes them all "
                     "(a law that moves may pass): undecided down to the smallest step";
          if (const auto proof = infeasible_instant(problem, st, s, options.admissible, report.boxes)) {
            r.where = Interval(proof->first);
            r.excluded_by = proof->second;
            r.reason = "no admissible value at this instant: every free value is excluded";
            if (!infeasible) infeasible = std::move(r);
            continue;
          }
        }
        if (!undecided) undecided = std::move(r);
        continue;
      }
      ++report.steps_halved;
      for (const Interval& half : {Interval(st.lo(), st.mid()), Interval(st.mid(), st.hi())}) {
        next.push_back({half, {}, kInf, -kInf, true});
        next_pending.push_back(1);
      }
    }
    steps = std::move(next);
    pending = std::move(next_pending);
  }
  for (auto* failed : {&infeasible, &undecided})
    if (*failed) {
      report.where = (*failed)->where;
      report.excluded_by = (*failed)->excluded_by;
      report.reason = (*failed)->reason;
      return finish(failed == &infeasible ? OptimizeReport::Outcome::Infeasible : OptimizeReport::Outcome::Undecided);
    }

  // A pinned first or last row (its decimal texts are the table's values there).
  auto pinned_row = [&](const std::vector<std::string>& texts, const char* which) {
    std::optional<std::vector<double>> row;
    if (texts.empty()) return row;
    if (texts.size() != report.free_vars.size())
      throw std::invalid_argument(std::string("the law's ") + which + " needs one value per free variable");
    row.emplace();
    for (const std::string& text : texts) {
      if (!decimal_number(text))
        throw std::invalid_argument(std::string("the law's ") + which + " value '" + text + "' is not a decimal");
      row->push_back(std::strtod(text.c_str(), nullptr));
    }
    return row;
  };
  const std::optional<std::vector<double>> first_row = pinned_row(options.start, "start");
  const std::optional<std::vector<double>> last_row = pinned_row(options.end, "end");

  // 2. Candidates at each row: in the admissible sets of both steps it joins.
  Plan plan;
  plan.cand.resize(steps.size() + 1);
  std::vector<std::vector<Box>> boxes(steps.size());
  for (std::size_t k = 0; k < steps.size(); ++k) boxes[k] = steps[k].admissible;
  for (std::size_t r = 0; r <= steps.size(); ++r) {
    const std::vector<Box> at = r == 0               ? boxes[0]
                                : r == steps.size() ? boxes[r - 1]
                                                    : intersections(boxes[r - 1], boxes[r]);
    plan.cand[r] = candidates(at, options.candidates, 32);
    const std::optional<std::vector<double>>& pin = r == 0 ? first_row : r == steps.size() ? last_row : std::nullopt;
    if (pin) {
      // A pinned row: that value only, if admissible.
      plan.cand[r].clear();
      for (const Box& b : at)
        if (inside(*pin, b)) {
          plan.cand[r].push_back(*pin);
          break;
        }
      if (plan.cand[r].empty()) {
        report.where = steps[r == 0 ? 0 : r - 1].time;
        report.reason = r == 0 ? "the law's start value is not admissible on the first step"
                               : "the law's end value is not admissible on the last step";
        report.steps = steps;
        return finish(OptimizeReport::Outcome::Undecided);
      }
      continue;
    }
    // And in each box, the value best for the objective at the row's
    // instant (estimated on a grid): the law can follow the pointwise best.
    if (problem.objective) {
      Workspace ws(problem.dag);
      const double t = r < steps.size() ? steps[r].time.lo() : steps[r - 1].time.hi();
      for (const Box& b : at) {
        double best = kInf;
        std::vector<double> arg;
        for (const auto& x : candidates({b}, 64, 64)) {
          const double c = edge_cost(problem, om, report.free_vars, Interval(t), x, x, ws);
          if (c < best) best = c, arg = x;
        }
        if (!arg.empty()) plan.cand[r].push_back(arg);
      }
    }
    if (plan.cand[r].empty()) {
      report.where = Interval(steps[std::min(r, steps.size() - 1)].time.lo());
      report.reason = "the admissible values of the steps that meet there do not overlap: no continuous law";
      report.steps = steps;
      return finish(OptimizeReport::Outcome::Undecided);
    }
  }

  // Values carried on from the previous row (unchanged, and as far as the
  // largest rate allows either way) where they stay admissible, so that a
  // slow or constant law exists whenever the sets allow one. Those carried
  // from a candidate that a law from the first row can reach (within the
  // rate, inside the sets) come first: with a small --max-rate the lattices
  // are out of reach of each other, and a cap filled with their values would
  // lose the slow chain from a pinned start.
  std::vector<char> reach_prev(plan.cand[0].size(), 1);
  for (std::size_t r = 1; r <= steps.size(); ++r) {
    const double dt_r = steps[r - 1].time.hi() - steps[r - 1].time.lo();
    auto reachable_from = [&](const std::vector<double>& x, const std::vector<double>& y) {
      if (options.max_rate > 0)
        for (std::size_t v = 0; v < x.size(); ++v)
          if (std::fabs(y[v] - x[v]) > options.max_rate * dt_r * 0.999) return false;
      return segment_inside(x, y, boxes[r - 1]);
    };
    if (!(r == steps.size() && last_row)) {  // a pinned last row: that value only
      const std::vector<Box> at = r == steps.size() ? boxes[r - 1] : intersections(boxes[r - 1], boxes[r]);
      std::vector<std::vector<double>> first, rest;
      for (std::size_t i = 0; i < plan.cand[r - 1].size(); ++i) {
        const auto& x = plan.cand[r - 1][i];
        std::vector<std::vector<double>> moves{x};
        if (options.max_rate > 0)
          for (double sgn : {-1.0, 1.0}) {
            std::vector<double> y = x;
            for (double& c : y) c += sgn * options.max_rate * dt_r * 0.999;
            moves.push_back(y);
          }
        for (const auto& y : moves) {
          bool in_some = false;
          for (const Box& b : at) in_some |= inside(y, b);
          if (in_some && segment_inside(x, y, boxes[r - 1])) (reach_prev[i] ? first : rest).push_back(y);
        }
      }
      for (auto* list : {&first, &rest})
        for (auto& y : *list) {
          if (plan.cand[r].size() >= 64) break;
          if (std::find(plan.cand[r].begin(), plan.cand[r].end(), y) == plan.cand[r].end())
            plan.cand[r].push_back(std::move(y));
        }
    }
    std::vector<char> reach(plan.cand[r].size(), 0);
    for (std::size_t j = 0; j < plan.cand[r].size(); ++j)
      for (std::size_t i = 0; i < plan.cand[r - 1].size() && !reach[j]; ++i)
        reach[j] = reach_prev[i] && reachable_from(plan.cand[r - 1][i], plan.cand[r][j]);
    reach_prev = std::move(reach);
  }

  // 3. Plan, certify the interpolated law, and plan again without the
  // segments that could not be proven.
  EdgeCosts costs =
      edge_costs(problem, om, report.free_vars, steps, boxes, options.max_rate, plan, threads);
  std::set<std::tuple<std::size_t, std::size_t, std::size_t>> banned;
  const std::vector<Decimal> times = time_rows(problem, steps);
  for (int attempt = 0;; ++attempt) {
    Workspace ws(problem.dag);
    if (!plan_path(problem, om, report.free_vars, steps, costs, banned, plan, ws)) {
      report.where = time;
      report.reason = options.max_rate > 0 ? "no law within the admissible values and the largest rate"
                                           : "no law within the admissible values could be certified";
      report.steps = steps;
      return finish(OptimizeReport::Outcome::Undecided);
    }
    std::vector<std::vector<double>> rows(steps.size() + 1);
    for (std::size_t r = 0; r <= steps.size(); ++r) rows[r] = plan.cand[r][plan.chosen[r]];
    refine_rows(problem, om, report.free_vars, steps, boxes, options.max_rate, first_row.has_value(),
                last_row.has_value(), threads, rows);
    // The law the table will spell: its decimals are what is certified.
    BoundLaw laws;
    laws.vars = report.free_vars;
    laws.law.time_name = problem.vars[problem.time_var].name;
    for (std::size_t v : report.free_vars) laws.law.names.push_back(problem.vars[v].name);
    for (std::size_t r = 0; r <= steps.size(); ++r) {
      std::vector<Decimal> row;
      for (std::size_t j = 0; j < rows[r].size(); ++j)
        row.push_back(*decimal_number(r == 0 && first_row             ? options.start[j]
                                      : r == steps.size() && last_row ? options.end[j]
                                                                      : value_text(rows[r][j], problem.vars[report.free_vars[j]].outer)));
      laws.law.add_row(times[r], std::move(row));
    }
    for (std::size_t r = 1; r < laws.law.rows(); ++r)
      if (!(laws.law.times[r - 1].enclosure.hi() < laws.law.times[r].enclosure.lo()))
        throw std::logic_error("optimize: two rows of the law closer than a rounding");
    double estimate_peak = 0;
    for (std::size_t k = 0; k < steps.size(); ++k)
      estimate_peak = std::max(
          estimate_peak, std::fabs(edge_cost(problem, om, report.free_vars, steps[k].time, rows[k], rows[k + 1], ws)));
    if (!std::isfinite(estimate_peak)) estimate_peak = 0;  // maximise's own relative tolerance then
    // The certified maximum of the objective along segment k of the law.
    std::vector<char> proven(steps.size(), 0);
    std::vector<double> peak_lower(steps.size(), -kInf);  // the law reaches it on the segment
    // Where: the instant and uncertain values of that value (the segment's
    // problem has the same variables), where no law can do much better if
    // the law is good.
    std::vector<Box> peak_at(steps.size());
    auto segment_maximum = [&](std::size_t k, double tolerance, std::size_t max_boxes) {
      const LawSegment seg = law_segment(problem, laws, k);
      // The law's rows are the steps' ends, inside the time range: every
      // segment has instants of its own.
      if (seg.empty) throw std::logic_error("optimize: a segment of the law outside the time range");
      const ObjectiveModel som(seg.problem);
      Workspace sws(seg.problem.dag);
      Maximum mx = maximise(seg.problem, som, seg.problem.domain(), tolerance, max_boxes, sws);
      if (mx.lower > peak_lower[k] && mx.at.size() == problem.vars.size()) {
        peak_lower[k] = mx.lower;
        peak_at[k] = mx.at;
      }
      return mx;
    };
    std::mutex boxes_mutex;
    auto count = [&](std::size_t used) {
      std::lock_guard<std::mutex> lock(boxes_mutex);
      report.boxes += used;
      progress.done_one();
    };
    progress.phase("verifying the law", steps.size());
    steps::run_tasks(
        problem.dag, steps.size(), threads, std::chrono::milliseconds(0),
        [&](std::size_t k, Workspace&) {
          if (stopped()) return;
          VerifyOptions vo;
          vo.threads = 1;
          vo.interrupt = options.interrupt;
          const LawSegment seg = law_segment(problem, laws, k);
          if (seg.empty) throw std::logic_error("optimize: a segment of the law outside the time range");
          const VerifyReport vr = verify(seg.problem, vo);
          std::size_t used = vr.boxes;
          proven[k] = vr.verdict == Verdict::Safe;
          if (proven[k]) {
            // A coarse bound first: only the segments that may hold the
            // law's peak are refined to alpha (below).
            const Maximum mx = segment_maximum(k, kCoarseShare * std::fabs(estimate_peak), kCoarseBoxes);
            steps[k].objective_upper = mx.upper;
            used += mx.boxes;
          }
          count(used);
        },
        [] {});
    if (stopped()) {
      report.reason = "interrupted";
      return finish(OptimizeReport::Outcome::Undecided);
    }
    bool all = true;
    for (std::size_t k = 0; k < steps.size(); ++k)
      if (!proven[k]) {
        all = false;
        banned.insert({k, plan.chosen[k], plan.chosen[k + 1]});
      }
    if (all) {
      std::vector<double> uppers(steps.size());
      for (std::size_t k = 0; k < steps.size(); ++k) uppers[k] = steps[k].objective_upper;
      progress.phase("the law's peak", steps.size());
      const double alpha = refine_peak(problem.dag, threads, options.alpha, peak_lower, uppers, segment_maximum,
                                       stopped, count);
      for (std::size_t k = 0; k < steps.size(); ++k) steps[k].objective_upper = uppers[k];
      // Per segment: no law does better than this there.
      progress.phase("lower bounds", steps.size());
      steps::run_tasks(
          problem.dag, steps.size(), threads, std::chrono::milliseconds(0),
          [&](std::size_t k, Workspace& ws) {
            if (stopped()) return;
            steps[k].best_lower = best_lower(problem, om, constraint_models, report.free_vars,
                                             lower_point(problem, steps[k].time, peak_at[k]),
                                             steps[k].objective_upper - alpha, alpha / 4, kLowerBoxes, {}, {}, false, ws);
            count(0);
          },
          [] {});
      if (stopped()) {
        report.reason = "interrupted";
        return finish(OptimizeReport::Outcome::Undecided);
      }
      report.alpha = alpha;
      decide_to_alpha(problem, om, constraint_models, report.free_vars, threads, alpha, laws, peak_at, steps, stopped);
      if (stopped()) {
        report.reason = "interrupted";
        return finish(OptimizeReport::Outcome::Undecided);
      }
      report.law = std::move(laws.law);
      break;
    }
    ++report.replans;
    if (attempt >= 16) {
      report.where = time;
      report.reason = "no planned law could be certified on every segment";
      report.steps = steps;
      return finish(OptimizeReport::Outcome::Undecided);
    }
  }
  report.peak_law = -kInf;
  report.best_peak_lower = -kInf;
  for (const StepResult& s : steps) {
    report.peak_law = std::max(report.peak_law, s.objective_upper);
    report.best_peak_lower = std::max(report.best_peak_lower, s.best_lower);
  }
  report.decided = (Interval(report.peak_law) - Interval(report.best_peak_lower)).hi() <= report.alpha;

  // The best fixed value: admissible on every step, chosen by estimates,
  // its peak certified.
  std::vector<Box> common = steps[0].admissible;
  for (std::size_t k = 1; k < steps.size() && !common.empty(); ++k) common = intersections(common, steps[k].admissible);
  if (!common.empty() && problem.objective) {
    Workspace ws(problem.dag);
    double best = kInf;
    std::vector<double> chosen;
    auto estimate = [&](const std::vector<double>& x) {
      Box b = problem.domain();
      for (std::size_t j = 0; j < x.size(); ++j) b[report.free_vars[j]] = Interval(x[j]);
      double worst = -kInf;
      for (const StepResult& s : steps) {
        b[problem.time_var] = s.time;
        worst = std::max(worst, estimate_maximum(problem, om, b, 4, ws));
      }
      return worst;
    };
    for (const auto& x : candidates(common, 16, 64)) {
      const double worst = estimate(x);
      if (worst < best) best = worst, chosen = x;
    }
    // Then moved while that lowers its estimated peak, inside the common
    // boxes (the lattice alone can miss the best value by 1/32 of a box).
    for (std::size_t j = 0; j < chosen.size(); ++j) {
      const double width = problem.vars[report.free_vars[j]].outer.width();
      for (double delta = width / 64; delta > width * 1e-6; delta /= 2)
        for (bool moved = true; moved;) {
          moved = false;
          for (double step : {-delta, delta}) {
            std::vector<double> x = chosen;
            x[j] += step;
            bool in = false;
            for (const Box& c : common) in |= inside(x, c);
            if (!in) continue;
            const double worst = estimate(x);
            if (worst < best) best = worst, chosen = x, moved = true;
          }
        }
    }
    if (!chosen.empty()) {
      // Its peak as the law's: per step, coarse, then to alpha / 2 where
      // the peak may be.
      auto step_maximum = [&](std::size_t k, double tolerance, std::size_t max_boxes) {
        Box b = problem.domain();
        for (std::size_t j = 0; j < chosen.size(); ++j) b[report.free_vars[j]] = Interval(chosen[j]);
        b[problem.time_var] = steps[k].time;
        Workspace sws(problem.dag);
        return maximise(problem, om, b, tolerance, max_boxes, sws);
      };
      std::vector<double> uppers(steps.size()), lowers(steps.size());
      std::mutex m;
      progress.phase("the best fixed value", steps.size());
      steps::run_tasks(
          problem.dag, steps.size(), threads, std::chrono::milliseconds(0),
          [&](std::size_t k, Workspace&) {
            if (stopped()) return;
            const Maximum mx = step_maximum(k, kCoarseShare * std::fabs(best), kCoarseBoxes);
            uppers[k] = mx.upper;
            lowers[k] = mx.lower;
            std::lock_guard<std::mutex> lock(m);
            report.boxes += mx.boxes;
          },
          [] {});
      refine_peak(problem.dag, threads, options.alpha, lowers, uppers, step_maximum, stopped, [&](std::size_t used) {
        std::lock_guard<std::mutex> lock(m);
        report.boxes += used;
      });
      if (stopped()) {
        report.reason = "interrupted";
        return finish(OptimizeReport::Outcome::Undecided);
      }
      report.best_fixed = chosen;
      report.peak_fixed = *std::max_element(uppers.begin(), uppers.end());
    }
  }
  report.steps = std::move(steps);
  return finish(OptimizeReport::Outcome::Law);
}

Law law_with_bounds(const OptimizeReport& report) {
  Law law = report.law;
  law.note_names = {"objective_bound", "best_lower_bound", "admissible"};
  auto ranges = [&](const StepResult& s) {
    std::string out;
    for (const Box& b : s.admissible) {
      std::string one;
      for (const Interval& x : b) one += (one.empty() ? "" : " x ") + format_interval(x, 10);
      out += (out.empty() ? "" : " ") + one;
    }
    return out;
  };
  law.notes.assign(law.rows(), std::vector<std::string>(law.note_names.size()));
  for (std::size_t r = 0; r < law.rows() && r < report.steps.size(); ++r) {
    const StepResult& s = report.steps[r];
    law.notes[r] = {format_upper(s.objective_upper, 10), format_lower(s.best_lower, 10), ranges(s)};
  }
  return law;
}

}  // namespace ivm::opt
