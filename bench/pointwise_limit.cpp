// The pointwise limit of an optimisation with one free variable (issue 19's
// measure for `ivmotion optimize`): at each instant T, the least over the
// admissible free values x of the objective's worst case W(T, x) over the
// uncertain values; its largest over T. No law, whatever its rate, can peak
// below it, so a certified law's peak divided by it measures how far the law
// is from the best possible.
//
// Computed densely, in doubles, not certified: a grid of instants, a grid of
// free values, then a golden-section refinement around the best grid value.
// Both approximations err on the low side of the limit (the gap a law shows
// against it is, if anything, overstated):
//  - W(T, x) is the largest of the objective at the uncertain values' middle
//    and at each term's worst corner (the end of each uncertain range where
//    the term's magnitude grows, by its gradient's signs): exact when the
//    terms are affine in the uncertain values (forces), second order
//    otherwise (the joint-centre tolerances);
//  - x is admissible when every constraint holds at the uncertain values'
//    middle and at its critical corners, which admits a little more than the
//    certified sets do.
// Usage: pointwise_limit SPEC [INSTANTS] [VALUES]  (defaults 200, 720)
// Prints one JSON object: limit, T, x (the free value), instants, values.
// With PROBE_T=t PROBE_X=x in the environment: the worst case at (t, x) and
// the best value at t instead (to see how far a law's row is from it).
#include "optimizer/lower_bound.hpp"
#include "optimizer/objective.hpp"
#include "parser/spec.hpp"
#include "verifier/bounders.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace {

using namespace ivm;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Model {
  const Problem& p;
  const opt::ObjectiveModel objective;
  std::vector<steps::ConstraintModel> constraints;
  std::size_t free_var = 0;
  Workspace ws;

  explicit Model(const Problem& problem) : p(problem), objective(problem), ws(problem.dag) {
    for (const Constraint& c : p.constraints) constraints.push_back(steps::make_model(p, c));
    const std::vector<std::size_t> free = opt::free_variables(p);
    if (free.size() != 1) throw std::runtime_error("pointwise_limit: the spec must have exactly one free variable");
    free_var = free[0];
  }

  Box point(double t, double x) const {
    Box b = p.domain();
    for (std::size_t v = 0; v < b.size(); ++v) {
      const Interval real = p.vars[v].inner.is_empty() ? p.vars[v].outer : p.vars[v].inner;
      b[v] = Interval(real.mid());
    }
    b[p.time_var] = Interval(t);
    b[free_var] = Interval(x);
    return b;
  }

  bool holds(const steps::ConstraintModel& m, const Box& at) {
    const steps::Enclosure e = steps::natural(p, m, at, ws);
    return !e.undefined && judge(*m.c, e.expr, e.lo, e.hi) != Judgement::Violated;
  }

  bool admissible(double t, double x) {
    const Box at = point(t, x);
    for (const steps::ConstraintModel& m : constraints)
      if (!holds(m, at)) return false;
    for (const opt::ConstraintCorner& c : opt::constraint_corners(p, constraints, at, ws))
      if (!holds(*c.model, c.at)) return false;
    return true;
  }

  // The objective with the uncertain values at their middle.
  double middle(double t, double x) {
    const steps::Enclosure e = steps::natural(p, objective.model, point(t, x), ws);
    return e.defined && !e.expr.is_empty() ? e.expr.mid() : kInf;
  }

  // The worst case: the middle and every term's worst corner.
  double worst(double t, double x) {
    const Box at = point(t, x);
    double w = middle(t, x);
    const std::vector<opt::TermCorner> corners = opt::worst_corners(p, objective, at, 1.0, ws);
    const double c = opt::corner_lower(p, objective, corners, {free_var}, {Interval(x)}, ws);
    return std::isfinite(c) ? std::max(w, c) : w;
  }
};

struct Best {
  double value = kInf;
  double x = NAN;
};

// The least worst case over the admissible free values at instant t: the
// grid values in the order of their middle value (a lower bound of their
// worst case, so the scan stops once it passes the best worst case found),
// then a golden-section search between the best one's neighbours.
Best least_worst(Model& m, double t, const std::vector<double>& grid) {
  std::vector<double> mid(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) mid[i] = m.middle(t, grid[i]);
  std::vector<std::size_t> order(grid.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return mid[a] < mid[b]; });
  Best best;
  std::size_t at = grid.size();
  for (std::size_t i : order) {
    if (mid[i] >= best.value) break;
    if (!m.admissible(t, grid[i])) continue;
    const double w = m.worst(t, grid[i]);
    if (w < best.value) best = {w, grid[i]}, at = i;
  }
  if (at == grid.size()) return best;
  double lo = grid[at > 0 ? at - 1 : at], hi = grid[at + 1 < grid.size() ? at + 1 : at];
  const double g = (std::sqrt(5.0) - 1) / 2;
  auto value = [&](double x) { return m.admissible(t, x) ? m.worst(t, x) : kInf; };
  double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
  double fa = value(a), fb = value(b);
  for (int k = 0; k < 40; ++k) {
    if (fa < fb) hi = b, b = a, fb = fa, a = hi - g * (hi - lo), fa = value(a);
    else lo = a, a = b, fa = fb, b = lo + g * (hi - lo), fb = value(b);
  }
  for (const auto& [x, f] : {std::pair{a, fa}, std::pair{b, fb}})
    if (f < best.value) best = {f, x};
  return best;
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 2) {
    std::fprintf(stderr, "usage: pointwise_limit SPEC [INSTANTS] [VALUES]\n");
    return 3;
  }
  const Problem problem = compile_spec_file(argv[1]);
  const int instants = argc > 2 ? std::stoi(argv[2]) : 200;
  const int values = argc > 3 ? std::stoi(argv[3]) : 720;
  Model m(problem);
  const Interval time = problem.vars[problem.time_var].inner;
  const Interval dom = problem.vars[m.free_var].inner;
  std::vector<double> grid(values + 1);
  for (int i = 0; i <= values; ++i) grid[i] = dom.lo() + dom.width() * i / values;
  if (const char* probe = std::getenv("PROBE_T")) {
    const double t = std::atof(probe), x = std::atof(std::getenv("PROBE_X"));
    std::printf("T %.6f x %.6f mid %.4f worst %.4f adm %d\n", t, x, m.middle(t, x), m.worst(t, x), m.admissible(t, x));
    const Best b = least_worst(m, t, grid);
    std::printf("best x %.6f worst %.4f\n", b.x, b.value);
    return 0;
  }
  double limit = -kInf, at_t = NAN, at_x = NAN;
  auto try_instant = [&](double t) {
    const Best b = least_worst(m, t, grid);
    if (b.value > limit && std::isfinite(b.value)) limit = b.value, at_t = t, at_x = b.x;
  };
  for (int i = 0; i <= instants; ++i) try_instant(time.lo() + time.width() * i / instants);
  // Finer around the largest: the limit's peak lies between grid instants.
  const double h = time.width() / instants;
  const double centre = at_t;
  for (int i = -20; i <= 20; ++i) try_instant(std::clamp(centre + h * i / 20, time.lo(), time.hi()));
  std::printf("{\"limit\": %.10g, \"T\": %.10g, \"x\": %.10g, \"instants\": %d, \"values\": %d}\n", limit, at_t, at_x,
              instants, values);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "pointwise_limit: %s\n", e.what());
  return 3;
}
