#include "optimizer/admissible.hpp"

#include "verifier/bounders.hpp"
#include "verifier/search.hpp"

namespace ivm::opt {

std::vector<std::size_t> free_variables(const Problem& p) {
  std::vector<std::size_t> out;
  for (std::size_t v = 0; v < p.vars.size(); ++v)
    if (p.vars[v].kind == VarKind::Free) out.push_back(v);
  return out;
}

namespace {

// How one constraint stands on a box of free values.
enum class Standing { Holds, Excludes, Open };

// The search's options for deciding boxes of free values: no mapping of the
// violated ranges (a witness is all that is needed), one thread.
VerifyOptions search_options(const Interval& step) {
  VerifyOptions o;
  o.threads = 1;
  o.policy.mapping_boxes = 0;
  o.policy.min_mapping_boxes = 0;
  o.policy.refine_leaves = false;
  o.resolution = (step.hi() - step.lo()) / 256;
  return o;
}

// A real value of a variable: the midpoint of its inner domain (a double
// the variable takes), or, when no double lies in its range (u = 0.1 +- 0:
// the real 0.1), the whole outer enclosure, which holds its real values.
Interval real_value(const Variable& v) {
  return v.inner.is_empty() ? v.outer : Interval(v.inner.mid());
}

// The time of a slab at the instant t of a step: t itself inside the inner
// time range; past its end, the hull of t and the inner end, which holds the
// real end of the range or lies within it (the steps are cut from the outer
// enclosure, whose ends may lie beyond the range's real ends by a rounding).
Interval real_instant(const Variable& time, double t) {
  const Interval in = time.inner;
  if (in.is_empty()) return time.outer;
  if (t > in.hi()) return Interval(in.hi(), t);
  if (t < in.lo()) return Interval(t, in.lo());
  return Interval(t);
}

// Does the constraint fail for every free value of `root` at the instant t,
// the uncertain values at a real value each? Then it fails at a real instant
// of the range for a real uncertain value: no free value of `root` is
// admissible there.
bool fails_everywhere_at(const Problem& p, const steps::ConstraintModel& m, const Box& root,
                         const std::vector<std::size_t>& free_vars, double t, Workspace& ws) {
  Box slab = root;
  for (std::size_t v = 0; v < slab.size(); ++v) slab[v] = real_value(p.vars[v]);
  for (std::size_t v : free_vars) slab[v] = root[v];
  slab[p.time_var] = real_instant(p.vars[p.time_var], t);
  const steps::Enclosure e = steps::natural(p, m, slab, ws);
  return e.undefined || judge(*m.c, e.expr, e.lo, e.hi) == Judgement::Violated;
}

// `excluded_at` receives the instant of an exclusion.
Standing stand(steps::RunState& run, const steps::ConstraintPlan& plan, const Box& root, std::size_t budget,
               bool search, const std::vector<std::size_t>& free_vars, std::size_t& boxes, Workspace& ws,
               double& excluded_at) {
  const Problem& p = run.problem;
  // The cheap tests first: an instant where every free value of the box
  // fails excludes it; the natural enclosure over the whole box may prove it.
  const Interval t = root[p.time_var];
  for (double at : {t.lo(), t.mid(), t.hi()})
    if (fails_everywhere_at(p, plan.model, root, free_vars, at, ws)) {
      excluded_at = at;
      return Standing::Excludes;
    }
  ++boxes;
  const steps::Enclosure whole = steps::natural(p, plan.model, root, ws);
  if (whole.defined && judge(*plan.model.c, whole.expr, whole.lo, whole.hi) == Judgement::Satisfied)
    return Standing::Holds;
  if (!search) return Standing::Open;
  steps::SliceResult r = steps::Search(run, plan, ws).run(root, budget, 0.0);
  boxes += r.boxes;
  if (r.witness) {
    // The witness's instant and uncertain values, with every free value of
    // the box: when the constraint fails for all of them there, the box is
    // excluded.
    Box slab = r.witness->point;
    for (std::size_t v : free_vars) slab[v] = root[v];
    const steps::Enclosure e = steps::natural(p, plan.model, slab, ws);
    if (e.undefined || judge(*plan.model.c, e.expr, e.lo, e.hi) == Judgement::Violated) {
      excluded_at = slab[p.time_var].mid();
      return Standing::Excludes;
    }
    return Standing::Open;
  }
  return r.unknown.empty() ? Standing::Holds : Standing::Open;
}

}  // namespace

StepSet admissible_set(const Problem& p, const Interval& step, const AdmissibleOptions& options) {
  StepSet out;
  out.time = step;
  const std::vector<std::size_t> free_vars = free_variables(p);
  const VerifyOptions vo = search_options(step);
  steps::RunState run(p, vo);
  std::vector<steps::ConstraintPlan> plans;
  for (const Constraint& c : p.constraints) plans.push_back(steps::make_plan(p, c, options.max_boxes, run.policy));
  Workspace ws(p.dag);

  Box root = p.domain();
  root[p.time_var] = step;
  // Boxes of the full variable space, with their depth: a wide box of free
  // values is given few boxes to decide (it is usually split or excluded),
  // a narrow one up to the whole budget.
  std::vector<std::pair<Box, int>> stack;
  stack.push_back({root, 0});
  auto free_part = [&](const Box& b) {
    Box f;
    for (std::size_t v : free_vars) f.push_back(b[v]);
    return f;
  };
  while (!stack.empty()) {
    auto [box, depth] = std::move(stack.back());
    stack.pop_back();
    bool all_hold = true;
    std::string excluded_by;
    double excluded_at = 0;
    const std::size_t budget = std::min<std::size_t>(options.max_boxes, std::size_t{16} << std::min(depth, 30));
    // Searches only on boxes of free values narrow enough to be worth them.
    bool narrow = true;
    for (std::size_t v : free_vars)
      narrow &= box[v].width() <= p.vars[v].outer.width() * options.search_share;
    for (const steps::ConstraintPlan& plan : plans) {
      // Once one constraint is open the box is split (or left undecided)
      // whatever the others say: they get only the cheap tests, which may
      // still exclude it.
      const Standing s = stand(run, plan, box, budget, narrow && all_hold, free_vars, out.boxes, ws, excluded_at);
      if (s == Standing::Excludes) {
        excluded_by = plan.model.c->name;
        break;
      }
      if (s == Standing::Open) all_hold = false;
    }
    if (!excluded_by.empty()) {
      out.excluded.push_back(free_part(box));
      out.excluded_by.push_back(excluded_by);
      out.excluded_at.push_back(excluded_at);
      continue;
    }
    if (all_hold) {
      out.admissible.push_back(free_part(box));
      continue;
    }
    // Split the relatively widest free range, while it is wider than the resolution.
    int best = -1;
    double best_share = 0;
    for (std::size_t v : free_vars) {
      const double dom = p.vars[v].outer.width();
      const double share = dom > 0 ? box[v].width() / dom : 0;
      const double cut = box[v].mid();
      if (share > options.resolution_share && share > best_share && box[v].lo() < cut && cut < box[v].hi()) {
        best_share = share;
        best = static_cast<int>(v);
      }
    }
    if (best < 0) {
      out.undecided.push_back(free_part(box));
      continue;
    }
    const Interval b = box[best];
    Box left = box, right = box;
    left[best] = Interval(b.lo(), b.mid());
    right[best] = Interval(b.mid(), b.hi());
    stack.push_back({std::move(right), depth + 1});
    stack.push_back({std::move(left), depth + 1});
  }
  return out;
}

}  // namespace ivm::opt
