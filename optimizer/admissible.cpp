#include "optimizer/admissible.hpp"

#include "search/box_search.hpp"
#include "verifier/bounders.hpp"
#include "verifier/search.hpp"

#include <algorithm>
#include <cmath>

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
  steps::SliceResult r = steps::Search(run, plan, ws).run(root, budget);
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

namespace {

// A box of the full variable space, with its depth: a wide box of free
// values is given few boxes to decide (it is usually split or excluded), a
// narrow one up to the whole budget.
struct FreeCell {
  Box box;
  int depth = 0;
};

// Decides boxes of free values for admissible_set: each is admissible (every
// constraint holds on it), excluded (one fails for all its free values) or,
// when neither, split along its relatively widest free range down to the
// resolution, where it stays undecided.
class FreeBoxDecider {
 public:
  FreeBoxDecider(const Problem& p, const AdmissibleOptions& options, const std::vector<std::size_t>& free_vars,
                 StepSet& out)
      : p_(p), options_(options), free_vars_(free_vars), out_(out), vo_(search_options(out.time)), run_(p, vo_),
        ws_(p.dag) {
    for (const Constraint& c : p.constraints) plans_.push_back(steps::make_plan(p, c, options.max_boxes, run_.policy));
  }

  // How a box of free values stands against every constraint: Holds,
  // Excludes (`by` names the constraint, `at` the instant) or Open. A wide
  // box (small depth) gets a small search budget.
  Standing classify(const Box& box, int depth, std::string& by, double& at) {
    bool all_hold = true;
    const std::size_t budget = std::min<std::size_t>(options_.max_boxes, std::size_t{16} << std::min(depth, 30));
    // Searches only on boxes of free values narrow enough to be worth them.
    bool narrow = true;
    for (std::size_t v : free_vars_) narrow &= box[v].width() <= p_.vars[v].outer.width() * options_.search_share;
    for (const steps::ConstraintPlan& plan : plans_) {
      // Once one constraint is open the box is split (or left undecided)
      // whatever the others say: they get only the cheap tests, which may
      // still exclude it.
      const Standing s = stand(run_, plan, box, budget, narrow && all_hold, free_vars_, out_.boxes, ws_, at);
      if (s == Standing::Excludes) {
        by = plan.model.c->name;
        return Standing::Excludes;
      }
      if (s == Standing::Open) all_hold = false;
    }
    return all_hold ? Standing::Holds : Standing::Open;
  }

  search::Step<FreeCell> decide(FreeCell cell) {
    const Box& box = cell.box;
    std::string excluded_by;
    double excluded_at = 0;
    switch (classify(box, cell.depth, excluded_by, excluded_at)) {
      case Standing::Excludes:
        exclude(box, excluded_by, excluded_at);
        return search::Step<FreeCell>::settled();
      case Standing::Holds:
        out_.admissible.push_back(free_part(box));
        return search::Step<FreeCell>::settled();
      case Standing::Open:
        break;
    }
    const int var = widest_free(box);
    if (var < 0) {
      undecided_.push_back(box);
      return search::Step<FreeCell>::settled();
    }
    const Interval b = box[var];
    FreeCell left{box, cell.depth + 1}, right{box, cell.depth + 1};
    left.box[var] = Interval(b.lo(), b.mid());
    right.box[var] = Interval(b.mid(), b.hi());
    return search::Step<FreeCell>::split(std::move(left), std::move(right));
  }

  // The border contracted (AdmissibleOptions::border_share), then the
  // undecided boxes recorded.
  void contract_borders() {
    // With one free variable the border is two ends per admissible interval;
    // with more it is a surface of resolution-wide boxes, too many to cut.
    const bool contract = free_vars_.size() == 1 && options_.border_share > 0;
    for (Box& u : undecided_) {
      if (!contract) {
        out_.undecided.push_back(free_part(u));
        continue;
      }
      for (std::size_t v : free_vars_) {
        if (touches(u, v, true)) walk(u, v, true);
        if (touches(u, v, false)) walk(u, v, false);
      }
      if (!u.empty()) out_.undecided.push_back(free_part(u));
    }
  }

 private:
  void exclude(const Box& box, const std::string& by, double at) {
    out_.excluded.push_back(free_part(box));
    out_.excluded_by.push_back(by);
    out_.excluded_at.push_back(at);
  }

  // Does an admissible box end where u starts along v (`from_below`), or
  // start where u ends, and hold u's other free ranges?
  bool touches(const Box& u, std::size_t v, bool from_below) const {
    if (u.empty()) return false;
    const std::size_t jv = column(v);
    for (const Box& a : out_.admissible) {
      if (from_below ? a[jv].hi() != u[v].lo() : a[jv].lo() != u[v].hi()) continue;
      bool holds_rest = true;
      for (std::size_t j = 0; j < free_vars_.size(); ++j)
        if (j != jv) holds_rest &= a[j].lo() <= u[free_vars_[j]].lo() && u[free_vars_[j]].hi() <= a[j].hi();
      if (holds_rest) return true;
    }
    return false;
  }

  // Bisection of u along v from its admissible side: the slice next to the
  // set is tried, half of what is left; an admissible one joins the set and
  // u shrinks by it, one excluded ends the walk (the set ends where u
  // starts), one open is halved. u is emptied when it all joins or is excluded.
  void walk(Box& u, std::size_t v, bool from_below) {
    const double finest = p_.vars[v].outer.width() * options_.border_share;
    double lo = u[v].lo(), hi = u[v].hi();  // still undecided
    double reach = from_below ? hi : lo;    // the far end of the slice tried
    for (;;) {
      const double near = from_below ? lo : hi;
      const double cut = near + (reach - near) / 2;
      if (!(std::fabs(reach - near) > finest) || !(std::min(near, reach) < cut && cut < std::max(near, reach))) break;
      Box slice = u;
      slice[v] = from_below ? Interval(lo, cut) : Interval(cut, hi);
      std::string by;
      double at = 0;
      const Standing s = classify(slice, 30, by, at);
      if (s == Standing::Holds) {
        out_.admissible.push_back(free_part(slice));
        (from_below ? lo : hi) = cut;
      } else if (s == Standing::Excludes) {
        exclude(slice, by, at);
        (from_below ? lo : hi) = cut;
        break;
      } else {
        reach = cut;
      }
    }
    if (!(lo < hi)) {
      u.clear();
      return;
    }
    u[v] = Interval(lo, hi);
  }

  std::size_t column(std::size_t v) const {
    return static_cast<std::size_t>(std::find(free_vars_.begin(), free_vars_.end(), v) - free_vars_.begin());
  }

  Box free_part(const Box& b) const {
    Box f;
    for (std::size_t v : free_vars_) f.push_back(b[v]);
    return f;
  }

  // The relatively widest free range, while it is wider than the
  // resolution; -1 when none is.
  int widest_free(const Box& box) const {
    int best = -1;
    double best_share = 0;
    for (std::size_t v : free_vars_) {
      const double dom = p_.vars[v].outer.width();
      const double share = dom > 0 ? box[v].width() / dom : 0;
      const double cut = box[v].mid();
      if (share > options_.resolution_share && share > best_share && box[v].lo() < cut && cut < box[v].hi()) {
        best_share = share;
        best = static_cast<int>(v);
      }
    }
    return best;
  }

  const Problem& p_;
  const AdmissibleOptions& options_;
  const std::vector<std::size_t>& free_vars_;
  StepSet& out_;
  const VerifyOptions vo_;
  steps::RunState run_;
  std::vector<steps::ConstraintPlan> plans_;
  Workspace ws_;
  std::vector<Box> undecided_;  // at the resolution, in the full variable space
};

}  // namespace

StepSet admissible_set(const Problem& p, const Interval& step, const AdmissibleOptions& options) {
  StepSet out;
  out.time = step;
  const std::vector<std::size_t> free_vars = free_variables(p);
  Box root = p.domain();
  root[p.time_var] = step;
  search::DepthFirst<FreeCell> open;
  open.push({std::move(root), 0});
  FreeBoxDecider decider(p, options, free_vars, out);
  search::Limits limits;  // ends at the resolution
  search::explore(open, decider, limits);
  decider.contract_borders();
  return out;
}

}  // namespace ivm::opt
