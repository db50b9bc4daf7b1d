#include "optimizer/steps.hpp"

#include "optimizer/free_boxes.hpp"
#include "verifier/scheduler.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <utility>

namespace ivm::opt {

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

InstantSearch infeasible_instant(const Problem& p, const Interval& step, const StepSet& set,
                                 const AdmissibleOptions& options) {
  constexpr std::size_t kInstants = 16;
  InstantSearch out;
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
    out.boxes += at.boxes;
    if (at.infeasible()) {
      const std::set<std::string> names(at.excluded_by.begin(), at.excluded_by.end());
      out.instant = t;
      out.excluded_by.assign(names.begin(), names.end());
      return out;
    }
  }
  return out;
}

StepFate step_fate(const Problem& p, const Interval& step, StepSet set, double min_dt, std::size_t steps_now,
                   const AdmissibleOptions& options) {
  StepFate fate;
  if (!set.admissible.empty()) {
    fate.admissible = merged(std::move(set.admissible));
    return fate;
  }
  const bool smallest = (step.hi() - step.lo()) / 2 < min_dt || !(step.lo() < step.mid() && step.mid() < step.hi()) ||
                        steps_now > 200000;
  if (!smallest) {
    fate.kind = StepFate::Kind::Halved;
    return fate;
  }
  // Every value excluded at some instant of the step is not yet an instant
  // without any: each value may be excluded at another instant, and a law
  // that moves could pass (a band narrower than the step's motion).
  // Infeasible is a proof only at one instant where every free value is
  // excluded: tried at the instants of the exclusions.
  fate.kind = StepFate::Kind::Undecided;
  fate.end = PhaseEnd::undecided(step, "no admissible value proven, down to the smallest step");
  if (set.infeasible()) {
    fate.end.reason = "every free value is excluded at some instant of the step, but no instant excludes them all "
                      "(a law that moves may pass): undecided down to the smallest step";
    InstantSearch proof = infeasible_instant(p, step, set, options);
    fate.boxes = proof.boxes;
    if (proof.instant) {
      fate.kind = StepFate::Kind::Infeasible;
      fate.end = PhaseEnd::infeasible(Interval(*proof.instant), std::move(proof.excluded_by),
                                      "no admissible value at this instant: every free value is excluded");
    }
  }
  return fate;
}

namespace {

// The admissible sets of the pending steps, on the threads; a step without
// one is halved (its halves pending) until it reaches the smallest width.
StepsPhase settle(const Run& run, std::vector<StepResult> steps, std::vector<char> pending, double min_dt,
                  const AdmissibleOptions& options) {
  StepsPhase out;
  const Problem& problem = run.problem;
  // The steps left without admissible values at the smallest width: the
  // first one proven infeasible, and the first one undecided.
  std::optional<PhaseEnd> infeasible, undecided;
  for (;;) {
    std::vector<std::size_t> todo;
    for (std::size_t k = 0; k < steps.size(); ++k)
      if (pending[k]) todo.push_back(k);
    if (todo.empty()) break;
    run.phase("admissible sets", todo.size());
    std::vector<StepSet> sets(todo.size());
    steps::run_tasks(
        problem.dag, todo.size(), run.threads, std::chrono::milliseconds(0),
        [&](std::size_t t, Workspace&) {
          if (run.stopped()) return;
          sets[t] = admissible_set(problem, steps[todo[t]].time, options);
          run.done_one();
        },
        [] {});
    if (run.stopped()) {
      out.end = PhaseEnd::interrupted();
      return out;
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
      out.boxes += s.boxes;
      StepFate fate = step_fate(problem, steps[k].time, std::move(s), min_dt, steps.size(), options);
      out.boxes += fate.boxes;
      switch (fate.kind) {
        case StepFate::Kind::Kept:
          steps[k].admissible = std::move(fate.admissible);
          next.push_back(steps[k]);
          next_pending.push_back(0);
          break;
        case StepFate::Kind::Halved:
          ++out.halved;
          for (StepResult& half : halves(steps[k])) {
            next.push_back(std::move(half));
            next_pending.push_back(1);
          }
          break;
        case StepFate::Kind::Infeasible:
          if (!infeasible) infeasible = std::move(fate.end);
          break;
        case StepFate::Kind::Undecided:
          if (!undecided) undecided = std::move(fate.end);
          break;
      }
    }
    steps = std::move(next);
    pending = std::move(next_pending);
  }
  if (infeasible) out.end = std::move(*infeasible);
  else if (undecided) out.end = std::move(*undecided);
  out.steps = std::move(steps);
  return out;
}

}  // namespace

std::vector<StepResult> halves(const StepResult& step) {
  const Interval t = step.time;
  return {{Interval(t.lo(), t.mid()), {}, Interval::inf(), -Interval::inf(), true},
          {Interval(t.mid(), t.hi()), {}, Interval::inf(), -Interval::inf(), true}};
}

StepsPhase admissible_steps(const Run& run, const Interval& time, double dt, double min_dt,
                            const AdmissibleOptions& options) {
  std::vector<StepResult> steps;
  for (const Interval& s : uniform_steps(time, dt)) steps.push_back({s, {}, Interval::inf(), -Interval::inf(), false});
  std::vector<char> pending(steps.size(), 1);
  return settle(run, std::move(steps), std::move(pending), min_dt, options);
}

std::vector<std::size_t> steps_to_refine(const std::vector<StepResult>& steps, double above, double min_dt,
                                         std::size_t at_most) {
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const Interval t = steps[k].time;
    if (steps[k].objective_upper > above && (t.hi() - t.lo()) / 2 >= min_dt && t.lo() < t.mid() && t.mid() < t.hi())
      out.push_back(k);
  }
  if (out.size() > at_most) {
    // The highest bounds, then in time order again.
    std::stable_sort(out.begin(), out.end(),
                     [&](std::size_t a, std::size_t b) { return steps[a].objective_upper > steps[b].objective_upper; });
    out.resize(at_most);
    std::sort(out.begin(), out.end());
  }
  return out;
}

StepsPhase halve_steps(const Run& run, const std::vector<StepResult>& steps, const std::vector<std::size_t>& which,
                       double min_dt, const AdmissibleOptions& options) {
  std::vector<StepResult> next;
  std::vector<char> pending;
  std::size_t w = 0;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (w < which.size() && which[w] == k) {
      ++w;
      for (StepResult& half : halves(steps[k])) {
        next.push_back(std::move(half));
        pending.push_back(1);
      }
    } else {
      next.push_back(steps[k]);
      pending.push_back(0);
    }
  }
  StepsPhase out = settle(run, std::move(next), std::move(pending), min_dt, options);
  out.halved += which.size();
  return out;
}

}  // namespace ivm::opt
