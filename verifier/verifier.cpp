// The generic motion verifier: how a run is put together from its parts.
//
// Each constraint is first decided on the whole domain (the probe, whose
// time range is shaved from both ends); what it leaves of the time range is
// cut along the policy's fixed time slices, one search per
// (constraint, slice), run on the thread scheduler; `!= 0` constraints with
// no witness then try a sign change over the whole time range; the report
// aggregates it all. The slices are fixed in number whatever the thread
// count, and each search is sequential, so every --threads N gives the same
// verdicts and witnesses. The parts: model.hpp (constraint model, cells,
// budgets), bounders.hpp, contractor.hpp, witness.hpp, bisector.hpp,
// decide.hpp, search.hpp, scheduler.hpp, report.hpp; policy.hpp names every
// tuning constant.
#include "verifier/verifier.hpp"

#include "verifier/range.hpp"
#include "verifier/finding.hpp"
#include "verifier/report.hpp"
#include "verifier/scheduler.hpp"
#include "verifier/search.hpp"

#include <algorithm>
#include <memory>
#include <thread>

namespace ivm {

const char* verdict_name(Verdict v) noexcept {
  switch (v) {
    case Verdict::Safe: return "safe";
    case Verdict::Violated: return "violated";
    case Verdict::Unknown: return "unknown";
  }
  return "?";
}

namespace {

using steps::SliceResult;

// The fixed time slices of [lo, hi]: interpolated as lo (1 - f) + hi f, which
// cannot overflow however wide the range, kept inside it and increasing.
std::vector<Interval> time_slices(const Interval& time, int count) {
  std::vector<double> cuts{time.lo()};
  for (int s = 1; s < count; ++s) {
    const double f = static_cast<double>(s) / count;
    const double x = std::clamp(time.lo() * (1 - f) + time.hi() * f, time.lo(), time.hi());
    if (x > cuts.back() && x < time.hi()) cuts.push_back(x);
  }
  cuts.push_back(time.hi());
  std::vector<Interval> slices;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) slices.emplace_back(cuts[i], cuts[i + 1]);
  return slices;
}

}  // namespace

VerifyReport verify(const Problem& problem, const VerifyOptions& options) {
  steps::RunState run(problem, options);
  const steps::SearchPolicy& policy = run.policy;

  std::vector<steps::ConstraintPlan> plans;
  plans.reserve(problem.constraints.size());
  for (std::size_t ci = 0; ci < problem.constraints.size(); ++ci) {
    const std::size_t budget = options.box_budgets.empty() ? options.max_boxes_per_constraint
                                                           : std::max<std::size_t>(1, options.box_budgets.at(ci));
    plans.push_back(steps::make_plan(problem, problem.constraints[ci], budget, policy));
  }

  const std::vector<Interval> slices = time_slices(problem.vars[problem.time_var].outer, policy.time_slices);
  const std::size_t n_tasks = plans.size() * slices.size();
  std::vector<SliceResult> results(n_tasks);
  const Box domain = problem.domain();

  // The whole domain first: a constraint that its first box settles costs
  // one box; only the others are sliced (in the calling thread, in the
  // spec's order, so the result never depends on the threads).
  std::vector<SliceResult> probed(plans.size());
  std::vector<char> sliced(plans.size(), 1);
  std::vector<Interval> time_left(plans.size(), domain[problem.time_var]);
  // The progress of the run: one task per (constraint, slice), of equal
  // shares; a constraint the probe settles has all its tasks done.
  run.control.plan_tasks(std::vector<double>(n_tasks, 1.0 / static_cast<double>(std::max<std::size_t>(1, n_tasks))));
  {
    Workspace ws(problem.dag);
    for (std::size_t ci = 0; ci < plans.size() && !run.control.should_stop(); ++ci) {
      bool settled = false;
      probed[ci] = steps::Search(run, plans[ci], ws).probe(domain, settled, time_left[ci]);
      if (settled) {
        sliced[ci] = 0;
        for (std::size_t si = 0; si < slices.size(); ++si) run.control.task_progress(ci * slices.size() + si, 1.0);
      }
    }
  }

  // No thread at all when the probes decided everything (an easy question
  // pays no thread start-up).
  const bool any_sliced = std::find(sliced.begin(), sliced.end(), 1) != sliced.end();
  std::unique_ptr<steps::Monitor> monitor;
  if (options.progress && any_sliced) {
    monitor = std::make_unique<steps::Monitor>(
        [&] {
          VerifyProgress pr;
          pr.fraction_done = run.control.fraction_done();
          pr.boxes = run.control.cells();
          pr.seconds = run.control.seconds();
          try {
            options.progress(pr);
          } catch (...) {
            run.control.request_stop("internal error");
            throw;
          }
        },
        std::chrono::milliseconds(200));
  }

  // Tasks are claimed in the order of the spec file (an interrupted run has
  // proven the first constraints).
  auto run_task = [&](std::size_t t, Workspace& ws) {
    const std::size_t ci = t / slices.size(), si = t % slices.size();
    if (!sliced[ci]) return;
    // Only where the probe left something to prove: the rest of the slice
    // holds the constraint.
    Box root = domain;
    root[problem.time_var] = intersect(slices[si], time_left[ci]);
    if (root[problem.time_var].is_empty()) {
      run.control.task_progress(t, 1.0);
      return;
    }
    // The probe's box is counted against the first slice's share.
    std::size_t budget = plans[ci].slice_budget(si, slices.size());
    if (si == 0 && budget > 0) --budget;
    results[t] = steps::Search(run, plans[ci], ws).run(root, budget, t);
  };
  const unsigned threads = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  steps::run_tasks(problem.dag, any_sliced ? n_tasks : 0, threads, std::chrono::milliseconds(1), run_task,
                   [&] { run.control.request_stop("internal error"); });
  if (monitor) monitor->finish();

  // Sign changes over the whole time range, for the `!=` constraints whose
  // searches found no witness.
  std::vector<SliceResult> whole(plans.size());
  Workspace ws(problem.dag);  // for the sign changes and the safe ranges
  for (std::size_t ci = 0; ci < plans.size(); ++ci) {
    bool found = probed[ci].witness.has_value();
    for (std::size_t si = 0; si < slices.size(); ++si) found |= results[ci * slices.size() + si].witness.has_value();
    if (!found) whole[ci] = steps::Search(run, plans[ci], ws).sign_change_over(domain);
  }

  VerifyReport report;
  for (std::size_t ci = 0; ci < plans.size(); ++ci) {
    // The constraint's results: its slices when the probe did not settle it,
    // and its probe.
    std::vector<const SliceResult*> parts;
    if (sliced[ci])
      for (std::size_t si = 0; si < slices.size(); ++si) parts.push_back(&results[ci * slices.size() + si]);
    parts.push_back(&probed[ci]);
    ConstraintReport cr = steps::aggregate(problem.constraints[ci].name, parts, whole[ci], problem.time_var);
    cr.vars = plans[ci].model.vars;
    cr.max_boxes = plans[ci].max_boxes;
    if (cr.verdict == Verdict::Safe && steps::reaches_a_bound(problem, plans[ci].model, domain, cr.range, ws))
      cr.range = steps::tightened_range(problem, plans[ci].model, domain, cr.range, ws);
    report.boxes += cr.boxes;
    report.constraints.push_back(std::move(cr));
  }
  report.verdict = run_verdict(report.constraints);
  report.stopped = run.control.stopped();
  report.stop_reason = run.control.stop_reason();
  report.seconds = run.control.seconds();
  return report;
}

}  // namespace ivm
