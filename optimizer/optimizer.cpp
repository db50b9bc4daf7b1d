// `ivmotion optimize`: the phases in order (optimizer/run.hpp lists them),
// each a function of values returning a value with how it ended; the run
// stops on the first phase that does not go on, and the report is built
// from what the phases returned.
#include "optimizer/optimizer.hpp"

#include "optimizer/candidates.hpp"
#include "optimizer/certify.hpp"
#include "optimizer/fixed_value.hpp"
#include "optimizer/lower_bound.hpp"
#include "optimizer/run.hpp"
#include "optimizer/scenarios.hpp"
#include "optimizer/steps.hpp"

#include <algorithm>
#include <chrono>
#include <optional>
#include <thread>
#include <utility>

namespace ivm::opt {

namespace {

constexpr std::size_t kRefineGrowth = 2;

// Phases 2 to 5 on the steps as they are: candidates, the certified law,
// the lower bounds. The steps receive their bounds, the report the law,
// alpha and the work done.
PhaseEnd plan_round(const Run& run, std::vector<StepResult>& steps, const CandidateOptions& co,
                    const OptimizeOptions& options, OptimizeReport& report) {
  // The plan's estimates take the worst case over a few uncertain values
  // per step, not the nominal value alone.
  const Scenarios scenarios = worst_scenarios(run, steps);
  Run planning = run;
  planning.scenarios = &scenarios;

  // 2. Candidate values at each row, pinned rows alone.
  const CandidatesPhase cand = candidate_rows(planning, steps, co);
  if (!cand.end.goes_on()) return cand.end;

  // 3, 4. Plan, certify the interpolated law, plan again without the
  // segments that could not be proven; the law's peak to alpha.
  CertifiedLaw law =
      certify_law(planning, steps, cand.rows, {options.max_rate, options.alpha, options.start, options.end});
  report.boxes += law.boxes;
  report.replans += law.replans;
  for (std::size_t k = 0; k < steps.size(); ++k) steps[k].objective_upper = law.upper[k];
  if (!law.end.goes_on()) return law.end;

  // 5. What no law can do better than.
  const LowerBounds lower = lower_bounds(run, steps, law.peak_at, law.alpha, law.law);
  for (std::size_t k = 0; k < steps.size(); ++k) steps[k].best_lower = lower.best_lower[k];
  if (!lower.end.goes_on()) return lower.end;
  report.alpha = law.alpha;
  report.law = std::move(law.law.law);
  return PhaseEnd::go_on();
}

}  // namespace

OptimizeReport optimize(const Problem& problem, const OptimizeOptions& options) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  OptimizeReport report;
  report.free_vars = free_variables(problem);
  const Interval time = problem.vars[problem.time_var].outer;
  const double dt = options.dt > 0 ? options.dt : (time.hi() - time.lo()) / 100;
  const double min_dt = options.min_dt > 0 ? options.min_dt : dt / 64;
  const ObjectiveModel objective(problem);
  std::vector<steps::ConstraintModel> constraints;
  for (const Constraint& c : problem.constraints) constraints.push_back(steps::make_model(problem, c));
  Progress progress(options.progress);
  search::RunControl control(options.interrupt);
  const Run run{problem,
                objective,
                constraints,
                report.free_vars,
                options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency()),
                &control,
                &progress};
  // The steps as known so far: reported unless the run is interrupted.
  std::vector<StepResult> steps;
  auto finish = [&](const PhaseEnd& end) {
    using Outcome = OptimizeReport::Outcome;
    report.outcome = end.kind == PhaseEnd::Kind::GoOn         ? Outcome::Law
                     : end.kind == PhaseEnd::Kind::Infeasible ? Outcome::Infeasible
                                                              : Outcome::Undecided;
    report.where = end.where;
    report.excluded_by = end.excluded_by;
    report.reason = end.reason;
    if (end.kind != PhaseEnd::Kind::Interrupted) report.steps = std::move(steps);
    report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return report;
  };

  // 1. The steps and their admissible sets.
  StepsPhase stepped = admissible_steps(run, time, dt, min_dt, options.admissible);
  report.boxes += stepped.boxes;
  report.steps_halved = stepped.halved;
  if (!stepped.end.goes_on()) return finish(stepped.end);
  steps = std::move(stepped.steps);
  const std::size_t first_steps = steps.size();

  CandidateOptions co;
  co.per_box = options.candidates;
  co.max_rate = options.max_rate;
  co.first = pinned_row(options.start, report.free_vars.size(), "start");
  co.last = pinned_row(options.end, report.free_vars.size(), "end");
  // The best round so far (its steps and law): a later round that ends
  // otherwise (interrupted, a law it cannot certify) or peaks higher leaves
  // it standing.
  struct Round {
    std::vector<StepResult> steps;
    Law law;
    double alpha = 0;
    PeakDecision decision;
  };
  std::optional<Round> kept;
  auto keep_best = [&](Round r) {
    // What any round proved holds for every law, whichever law is kept.
    const double proven =
        std::max(r.decision.best_peak_lower, kept ? kept->decision.best_peak_lower : -Interval::inf());
    if (!kept || r.decision.peak_law < kept->decision.peak_law) kept = std::move(r);
    PeakDecision& d = kept->decision;
    d.best_peak_lower = proven;
    d.decided = decided_to_alpha(d.peak_law, proven, kept->alpha);
  };
  for (int round = 0;; ++round) {
    const PhaseEnd end = plan_round(run, steps, co, options, report);
    if (!end.goes_on()) {
      if (!kept) return finish(end);
      break;
    }
    keep_best({steps, report.law, report.alpha, decide_peak(steps, report.alpha)});
    // Not decided to alpha: the steps that hold the peak (their bound in the
    // upper half of the gap between the peak and what is proven, and more
    // than alpha above the latter) are halved, and the law planned again.
    // Shorter steps let the law follow the pointwise best more closely, and
    // a constraint's border that moves within a step costs less. At most
    // options.refine_rounds rounds, and never more than kRefineGrowth times the
    // first round's steps. Not under a rate limit: what is proven there is
    // for laws of any rate, which shorter steps do not bring the law to.
    if (kept->decision.decided || round >= options.refine_rounds || options.max_rate > 0) break;
    const PeakDecision& d = kept->decision;
    const double above = std::max(d.best_peak_lower + kept->alpha,
                                  d.peak_law - std::max(kept->alpha, (d.peak_law - d.best_peak_lower) / 2));
    const std::size_t room = first_steps * kRefineGrowth > steps.size() ? first_steps * kRefineGrowth - steps.size() : 0;
    const std::vector<std::size_t> named = steps_to_refine(steps, above, min_dt, room);
    if (named.empty()) break;
    StepsPhase halved = halve_steps(run, steps, named, min_dt, options.admissible);
    report.boxes += halved.boxes;
    report.steps_halved += halved.halved;
    if (!halved.end.goes_on()) break;
    ++report.refine_rounds;
    steps = std::move(halved.steps);
  }
  steps = std::move(kept->steps);
  report.law = std::move(kept->law);
  report.alpha = kept->alpha;
  report.peak_law = kept->decision.peak_law;
  report.best_peak_lower = kept->decision.best_peak_lower;
  report.decided = kept->decision.decided;
  if (run.stopped()) return finish(PhaseEnd::interrupted());

  // 6. The best fixed value, for the gain.
  const FixedValue fixed = best_fixed_value(run, steps, options.alpha);
  report.boxes += fixed.boxes;
  if (!fixed.end.goes_on()) return finish(fixed.end);
  report.best_fixed = fixed.value;
  report.peak_fixed = fixed.peak;
  report.fixed_lower = fixed.lower;

  // 7. Never worse than the best fixed value: the plan chose on estimates,
  // which can rank a moving law below the constant one where the certified
  // peaks say otherwise (a rate limit of 0.01 with +-0.2 mm on the joint
  // centres did). The constant law at that value, certified like any law,
  // then replaces the plan's.
  if (fixed.value && fixed.peak < report.peak_law && options.start.empty() && options.end.empty()) {
    // Inside the free domains as written: the value may sit on an outer
    // bound, a rounding beyond -pi, where the table must not go.
    FreeValues value = *fixed.value;
    for (std::size_t j = 0; j < value.size(); ++j) {
      const Interval& in = problem.vars[report.free_vars[j]].inner;
      if (!in.is_empty()) value[j] = std::clamp(value[j], in.lo(), in.hi());
    }
    const std::vector<std::vector<FreeValues>> constant(steps.size() + 1, {value});
    CertifiedLaw c = certify_law(run, steps, constant, {options.max_rate, options.alpha, {}, {}, false});
    report.boxes += c.boxes;
    if (run.stopped()) return finish(PhaseEnd::interrupted());
    const double peak = c.end.goes_on() ? *std::max_element(c.upper.begin(), c.upper.end()) : Interval::inf();
    if (peak < report.peak_law) {
      for (std::size_t k = 0; k < steps.size(); ++k) steps[k].objective_upper = c.upper[k];
      report.law = std::move(c.law.law);
      report.peak_law = peak;
      report.decided = decided_to_alpha(peak, report.best_peak_lower, report.alpha);
    }
  }
  return finish(PhaseEnd::go_on());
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
