#include "optimizer/fixed_value.hpp"

#include "optimizer/certify.hpp"
#include "verifier/scheduler.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

namespace ivm::opt {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

FixedChoice choose_fixed_value(const Run& run, const std::vector<StepResult>& steps, const std::vector<Box>& common) {
  const Problem& problem = run.problem;
  Workspace ws(problem.dag);
  double best = kInf;
  FreeValues chosen;
  auto estimate = [&](const FreeValues& x) {
    Box b = problem.domain();
    for (std::size_t j = 0; j < x.size(); ++j) b[run.free_vars[j]] = Interval(x[j]);
    double worst = -kInf;
    for (const StepResult& s : steps) {
      b[problem.time_var] = s.time;
      worst = std::max(worst, estimate_maximum(problem, run.objective, b, 4, ws));
    }
    return worst;
  };
  for (const FreeValues& x : lattice(common, 16, 64)) {
    const double worst = estimate(x);
    if (worst < best) best = worst, chosen = x;
  }
  // Then moved while that lowers its estimated peak, inside the common
  // boxes (the lattice alone can miss the best value by 1/32 of a box).
  for (std::size_t j = 0; j < chosen.size(); ++j) {
    const double width = problem.vars[run.free_vars[j]].outer.width();
    for (double delta = width / 64; delta > width * 1e-6; delta /= 2)
      for (bool moved = true; moved;) {
        moved = false;
        for (double step : {-delta, delta}) {
          FreeValues x = chosen;
          x[j] += step;
          bool in = false;
          for (const Box& c : common) in |= inside(x, c);
          if (!in) continue;
          const double worst = estimate(x);
          if (worst < best) best = worst, chosen = x, moved = true;
        }
      }
  }
  return {chosen, best};
}

FixedValue best_fixed_value(const Run& run, const std::vector<StepResult>& steps, double alpha_option) {
  const Problem& problem = run.problem;
  FixedValue out;
  std::vector<Box> common = steps[0].admissible;
  for (std::size_t k = 1; k < steps.size() && !common.empty(); ++k) common = intersections(common, steps[k].admissible);
  if (common.empty() || !problem.objective) return out;
  const FixedChoice choice = choose_fixed_value(run, steps, common);
  const FreeValues& chosen = choice.value;
  if (chosen.empty()) return out;
  // Its peak as the law's: per step, coarse, then to alpha / 2 where the
  // peak may be.
  auto step_maximum = [&](std::size_t k, double tolerance, std::size_t max_boxes) {
    Box b = problem.domain();
    for (std::size_t j = 0; j < chosen.size(); ++j) b[run.free_vars[j]] = Interval(chosen[j]);
    b[problem.time_var] = steps[k].time;
    Workspace sws(problem.dag);
    return maximise(problem, run.objective, b, tolerance, max_boxes, sws);
  };
  std::vector<double> uppers(steps.size()), lowers(steps.size());
  std::mutex m;
  run.phase("the best fixed value", steps.size());
  steps::run_tasks(
      problem.dag, steps.size(), run.threads, std::chrono::milliseconds(0),
      [&](std::size_t k, Workspace&) {
        if (run.stopped()) return;
        const Maximum mx = step_maximum(k, kCoarseShare * std::fabs(choice.estimate), kCoarseBoxes);
        uppers[k] = mx.upper;
        lowers[k] = mx.lower;
        std::lock_guard<std::mutex> lock(m);
        out.boxes += mx.boxes;
      },
      [] {});
  const RefinedPeak peak = refine_peak(run, alpha_option, lowers, uppers, step_maximum, false);
  out.boxes += peak.boxes;
  if (run.stopped()) {
    out.end = PhaseEnd::interrupted();
    return out;
  }
  out.value = chosen;
  out.peak = *std::max_element(peak.uppers.begin(), peak.uppers.end());
  return out;
}

}  // namespace ivm::opt
