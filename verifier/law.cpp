#include "verifier/law.hpp"

#include "verifier/model.hpp"
#include "verifier/report.hpp"

#include <algorithm>
#include <chrono>

namespace ivm {

namespace {

// A segment not run: every constraint undecided over its time range.
VerifyReport not_run(const Problem& segment, const std::string& why) {
  VerifyReport r;
  r.verdict = Verdict::Unknown;
  r.stopped = true;
  r.stop_reason = why;
  const Interval t = segment.vars[segment.time_var].outer;
  for (const Constraint& c : segment.constraints) {
    ConstraintReport cr;
    cr.name = c.name;
    cr.verdict = Verdict::Unknown;
    cr.unknown.push_back({t.lo(), t.hi()});
    r.constraints.push_back(std::move(cr));
  }
  return r;
}

// The law variables' coordinates of a witness point: their law at its instant.
void follow_laws(const BoundLaw& law, std::size_t time_var, Box& point) {
  for (std::size_t c = 0; c < law.vars.size(); ++c) point[law.vars[c]] = law.law.enclose(c, point[time_var]);
}

}  // namespace

VerifyReport verify_law(const Problem& problem, const BoundLaw& laws, const VerifyOptions& options) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  const std::size_t n = laws.segments();
  std::vector<VerifyReport> parts;
  std::string stopped;
  // Each constraint's box budget is for the whole run, as for a question
  // without a law (docs/cli.md): the segments share it, each taking what is
  // left over the segments left, so that what one does not use goes on.
  std::vector<std::size_t> budget, left;
  for (std::size_t k = 0; k < n; ++k) {
    LawSegment seg = law_segment(problem, laws, k);
    if (seg.empty) continue;
    if (budget.empty()) {
      const steps::SearchPolicy policy = options.policy;
      for (const Constraint& c : seg.problem.constraints)
        budget.push_back(steps::make_plan(seg.problem, c, options.max_boxes_per_constraint, policy).max_boxes);
      left = budget;
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (stopped.empty() && options.interrupt && options.interrupt->load()) stopped = "interrupted";
    if (stopped.empty() && options.time_limit > 0 && elapsed >= options.time_limit) stopped = "time limit reached";
    if (!stopped.empty()) {
      parts.push_back(not_run(seg.problem, stopped));
      continue;
    }
    VerifyOptions o = options;
    o.box_budgets.clear();
    for (const std::size_t b : left) o.box_budgets.push_back(std::max<std::size_t>(1, b / (n - k)));
    if (options.time_limit > 0) o.time_limit = options.time_limit - elapsed;
    if (options.progress)
      o.progress = [&options, k, n](const VerifyProgress& p) {
        VerifyProgress whole = p;
        whole.fraction_done = (static_cast<double>(k) + p.fraction_done) / static_cast<double>(n);
        options.progress(whole);
      };
    VerifyReport r = verify(seg.problem, o);
    for (std::size_t ci = 0; ci < r.constraints.size(); ++ci) {
      left[ci] -= std::min(left[ci], r.constraints[ci].boxes);
      r.constraints[ci].max_boxes = budget[ci];
    }
    for (ConstraintReport& c : r.constraints) {
      if (c.witness) {
        follow_laws(laws, problem.time_var, c.witness->point);
        if (c.witness->other) follow_laws(laws, problem.time_var, *c.witness->other);
      }
    }
    if (r.stopped) stopped = r.stop_reason;
    if (options.first_violation && r.verdict == Verdict::Violated && stopped.empty())
      stopped = "first violation found (--first)";
    parts.push_back(std::move(r));
  }
  VerifyReport out = merge_reports(parts, problem.time_var);
  // A law variable takes part in every constraint that depends on it.
  for (std::size_t ci = 0; ci < out.constraints.size(); ++ci) {
    std::vector<std::uint32_t>& vars = out.constraints[ci].vars;
    const Constraint& c = problem.constraints[ci];
    for (const std::size_t var : laws.vars) {
      const auto v = static_cast<std::uint32_t>(var);
      const bool uses = problem.dag.depends_on(c.expr, v) || (c.lo != kNoNode && problem.dag.depends_on(c.lo, v)) ||
                        (c.hi != kNoNode && problem.dag.depends_on(c.hi, v));
      if (uses && std::find(vars.begin(), vars.end(), v) == vars.end()) vars.push_back(v);
    }
    std::sort(vars.begin(), vars.end());
  }
  if (!stopped.empty() && !out.stopped) {
    out.stopped = true;
    out.stop_reason = stopped;
  }
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return out;
}

}  // namespace ivm
