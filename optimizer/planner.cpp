#include "optimizer/planner.hpp"

#include "optimizer/scenarios.hpp"
#include "verifier/bounders.hpp"
#include "verifier/scheduler.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <span>
#include <utility>

namespace ivm::opt {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

double point_cost(const Run& run, double t, const FreeValues& x, Workspace& ws) {
  const Problem& p = run.problem;
  if (!p.objective) return 0;  // every admissible law is as good
  thread_local std::vector<double> point;
  auto value_at = [&](std::span<const double> scenario) {
    point.assign(scenario.begin(), scenario.end());
    point[p.time_var] = t;
    for (std::size_t j = 0; j < run.free_vars.size(); ++j) point[run.free_vars[j]] = x[j];
    forward_point(p.dag, point, ws, run.objective.model.cone);
    return ws.point[run.objective.constraint.expr];
  };
  double worst = -kInf;
  if (run.scenarios)
    for (const std::span<const Scenarios::Point> list : run.scenarios->at(t))
      for (const Scenarios::Point& s : list) {
        const double v = value_at(s);
        if (std::isnan(v)) return kInf;
        worst = std::max(worst, v);
      }
  if (worst == -kInf) {
    const double v = value_at(steps::midpoint(p.domain()));
    worst = std::isnan(v) ? kInf : v;
  }
  return worst;
}

double edge_cost(const Run& run, const Interval& step, const FreeValues& a, const FreeValues& b, Workspace& ws) {
  double worst = -kInf;
  FreeValues x(a.size());
  for (int s = 0; s <= 2; ++s) {
    const double f = s / 2.0;
    for (std::size_t j = 0; j < a.size(); ++j) x[j] = a[j] + (b[j] - a[j]) * f;
    worst = std::max(worst, point_cost(run, step.lo() + (step.hi() - step.lo()) * f, x, ws));
  }
  return worst;
}

EdgeCosts edge_costs(const Run& run, const std::vector<StepResult>& steps,
                     const std::vector<std::vector<FreeValues>>& cand, double max_rate) {
  EdgeCosts e;
  e.start.resize(steps.size());
  e.end.resize(steps.size());
  e.cost.resize(steps.size());
  e.usable.resize(steps.size());
  steps::run_tasks(
      run.problem.dag, steps.size(), run.threads, std::chrono::milliseconds(0),
      [&](std::size_t k, Workspace& ws) {
        const auto& from = cand[k];
        const auto& to = cand[k + 1];
        const Interval& t = steps[k].time;
        const double dt = t.hi() - t.lo();
        for (const auto& a : from) e.start[k].push_back(edge_cost(run, Interval(t.lo()), a, a, ws));
        for (const auto& b : to) e.end[k].push_back(edge_cost(run, Interval(t.hi()), b, b, ws));
        e.cost[k].assign(from.size() * to.size(), std::numeric_limits<double>::quiet_NaN());
        e.usable[k].assign(from.size() * to.size(), 0);
        for (std::size_t i = 0; i < from.size(); ++i)
          for (std::size_t j = 0; j < to.size(); ++j) {
            const auto &a = from[i], &b = to[j];
            bool fast = false;
            if (max_rate > 0)
              for (std::size_t v = 0; v < a.size(); ++v) fast |= std::fabs(b[v] - a[v]) > max_rate * dt;
            e.usable[k][i * to.size() + j] = !fast && segment_inside(a, b, steps[k].admissible);
          }
      },
      [] {});
  return e;
}

std::optional<std::vector<std::size_t>> plan_path(const Run& run, const std::vector<StepResult>& steps,
                                                  const std::vector<std::vector<FreeValues>>& cand, EdgeCosts& e,
                                                  const BannedEdges& banned) {
  Workspace ws(run.problem.dag);
  const std::size_t rows = steps.size() + 1;
  std::vector<std::vector<std::pair<double, double>>> best(rows);  // (bottleneck, sum)
  std::vector<std::vector<std::size_t>> from(rows);
  best[0].assign(cand[0].size(), {-kInf, 0.0});
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k + 1 < rows; ++k) {
    const std::size_t nj = cand[k + 1].size();
    best[k + 1].assign(nj, {kInf, kInf});
    from[k + 1].assign(nj, 0);
    // The best paths first, so that the bound prunes the rest.
    order.resize(cand[k].size());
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
          const auto &a = cand[k][i], &b = cand[k + 1][j];
          FreeValues mid(a.size());
          for (std::size_t v = 0; v < a.size(); ++v) mid[v] = a[v] + (b[v] - a[v]) / 2;
          const double halfway = edge_cost(run, Interval(steps[k].time.mid()), mid, mid, ws);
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
  if (it == last.end() || it->first == kInf) return std::nullopt;
  std::vector<std::size_t> chosen(rows, 0);
  chosen[rows - 1] = static_cast<std::size_t>(it - last.begin());
  for (std::size_t k = rows - 1; k > 0; --k) chosen[k - 1] = from[k][chosen[k]];
  return chosen;
}

std::vector<FreeValues> refine_rows(const Run& run, const std::vector<StepResult>& steps, const RowsToRefine& how,
                                    std::vector<FreeValues> rows) {
  const Problem& p = run.problem;
  const std::vector<std::size_t>& free_vars = run.free_vars;
  if (!p.objective || steps.empty()) return rows;
  constexpr int kSamples = 8;
  // The largest and the mean sampled value along segment k.
  auto cost = [&](std::size_t k, Workspace& ws) {
    double worst = -kInf, sum = 0;
    FreeValues x(free_vars.size());
    const Interval& t = steps[k].time;
    for (int s = 0; s <= kSamples; ++s) {
      const double f = static_cast<double>(s) / kSamples;
      for (std::size_t j = 0; j < free_vars.size(); ++j) x[j] = rows[k][j] + (rows[k + 1][j] - rows[k][j]) * f;
      const double v = point_cost(run, t.lo() + (t.hi() - t.lo()) * f, x, ws);
      worst = std::max(worst, v);
      sum += v;
    }
    return std::pair<double, double>{worst, sum / (kSamples + 1)};
  };
  auto allowed = [&](std::size_t k) {
    if (!segment_inside(rows[k], rows[k + 1], steps[k].admissible)) return false;
    if (how.max_rate <= 0) return true;
    const double dt = steps[k].time.hi() - steps[k].time.lo();
    for (std::size_t v = 0; v < rows[k].size(); ++v)
      if (std::fabs(rows[k + 1][v] - rows[k][v]) > how.max_rate * dt * 0.999) return false;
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
              p.dag, count, run.threads, std::chrono::milliseconds(0),
              [&](std::size_t i, Workspace& ws) {
                const std::size_t r = parity + 2 * i;
                if ((r == 0 && how.first_pinned) || (r == steps.size() && how.last_pinned)) return;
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
  return rows;
}

}  // namespace ivm::opt
