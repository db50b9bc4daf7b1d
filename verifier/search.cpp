#include "verifier/search.hpp"

#include "search/box_search.hpp"
#include "verifier/bisector.hpp"
#include "verifier/bounders.hpp"

#include <algorithm>

namespace ivm::steps {

RunState::RunState(const Problem& p, const VerifyOptions& o)
    : problem(p), options(o), policy(o.policy), control(o.interrupt, o.time_limit) {
  const Interval time = p.vars[p.time_var].outer;
  // Shares of the width, computed without overflow for the widest ranges.
  const double share = policy.default_resolution_share;
  resolution = o.resolution > 0 ? o.resolution : share * time.hi() - share * time.lo();
  mapping_resolution = std::max(resolution, policy.mapping_share * time.hi() - policy.mapping_share * time.lo());
}

Search::Search(RunState& run, const ConstraintPlan& plan, Workspace& ws)
    : run_(run), plan_(plan), ws_(ws), ctx_{run.problem, plan.model, run.policy, run.resolution} {}

// Decides the cells of Search::run: past the first witness the verdict is
// known, and only a bounded effort (the plan's mapping budget) goes on
// mapping the violated time ranges. Tells the run control how far its task
// is: the share of its volume decided, or of its budget spent, the larger.
class CellDecider {
 public:
  CellDecider(Search& s, search::Limits& limits, std::size_t task) : s_(s), limits_(limits), task_(task) {}
  search::Step<Cell> decide(Cell cell) {
    const std::size_t decided = limits_.cells;  // this one included
    const double w = cell.weight;
    Cell left, right;
    const bool split = s_.apply(steps::decide(s_.ctx_, std::move(cell), s_.ws_), left, right);
    if (s_.result_.witness && !mapping_) {
      mapping_ = true;
      limits_.max_cells = std::min(limits_.max_cells, decided + s_.plan_.mapping_budget);
    }
    if (!split) volume_ += w;
    if (task_ != Search::kNoTask) {
      const double spent = static_cast<double>(decided) / static_cast<double>(std::max<std::size_t>(1, limits_.max_cells));
      s_.run_.control.task_progress(task_, std::max(volume_, spent));
    }
    if (split) return search::Step<Cell>::split(std::move(left), std::move(right));  // the earlier half first
    return search::Step<Cell>::settled();
  }
  bool mapping() const { return mapping_; }

 private:
  Search& s_;
  search::Limits& limits_;
  const std::size_t task_;
  bool mapping_ = false;
  double volume_ = 0;  // share of the root decided
};

SliceResult Search::run(const Box& root, std::size_t budget, std::size_t task) {
  // The box budget is per task (constraint x slice), so that where it runs
  // out never depends on the other threads.
  search::DepthFirst<Cell> open;
  open.push({root, 0, 1.0});
  search::Limits limits{budget, &run_.control};
  CellDecider decider(*this, limits, task);
  const search::Outcome o = search::explore(open, decider, limits);
  result_.boxes = o.cells;
  if (o.end == search::End::OverBudget) (decider.mapping() ? result_.mapping_stopped : result_.budget_exhausted) = true;
  open.drain([&](Cell&& c) { leave_unevaluated(c.box); });
  if (task != kNoTask) run_.control.task_progress(task, 1.0);
  return std::move(result_);
}

SliceResult Search::probe(const Box& domain, bool& settled, Interval& time_left) {
  ++result_.boxes;
  run_.control.count_cell();
  Cell left, right;
  DecideContext first = ctx_;
  first.first_cell = true;
  first.shave_tests = plan_.shave_tests;
  Decision d = decide(first, Cell{domain, 0, 1.0}, ws_);
  time_left = d.cell.box[run_.problem.time_var];
  settled = !apply(std::move(d), left, right);
  return std::move(result_);
}

SliceResult Search::sign_change_over(const Box& domain) {
  if (auto f = WitnessFinder(run_.problem, plan_.model, run_.policy, ws_).sign_change_over(domain))
    record(std::move(*f));
  return std::move(result_);
}

void Search::add_time_range(std::vector<TimeRange>& v, const Box& box) const {
  const Interval& t = box[run_.problem.time_var];
  add_range(v, t.lo(), t.hi());
}

void Search::record(Found&& f) {
  if (run_.options.first_violation) run_.control.request_stop("first violation found (--first)");
  if (f.instants) add_range(result_.violated, f.instants->lo, f.instants->hi);
  if (!result_.witness || better_witness(f.witness, f.excess, *result_.witness, result_.excess, run_.problem.time_var)) {
    result_.witness = std::move(f.witness);
    result_.excess = f.excess;
    result_.broken = f.broken;
  }
}

void Search::leave_unevaluated(const Box& box) {
  result_.range = hull(result_.range, natural(run_.problem, plan_.model, box, ws_).expr);
  add_time_range(result_.unknown, box);
}

// The range of the expression gathers what contractions removed, and the
// best enclosure of every cell that is not split (its children report the
// rest).
bool Search::apply(Decision&& d, Cell& left, Cell& right) {
  const std::size_t time_var = run_.problem.time_var;
  result_.range = hull(result_.range, d.removed);
  const Box& box = d.cell.box;
  switch (d.kind) {
    case Decision::Kind::Split:
      std::tie(left, right) = bisect(d.cell, d.var, time_var);
      return true;
    case Decision::Kind::Undecided:
      add_time_range(result_.unknown, box);
      break;
    case Decision::Kind::Proven: break;
    case Decision::Kind::Violated: {
      record(std::move(*d.found));
      // A witness is mapped: the time range where it fails is proven when it
      // fails all along it; else the cell is split in time, down to the
      // mapping resolution (the search's budget bounds that effort).
      const Interval t = box[time_var];
      if (!d.proven_everywhere && !d.leaf && t.width() > run_.mapping_resolution && t.lo() < t.mid() &&
          t.mid() < t.hi()) {
        std::tie(left, right) = bisect(d.cell, time_var, time_var);
        return true;
      }
      add_time_range(result_.violated, box);
      if (d.proven_everywhere) add_time_range(result_.proven_violated, box);
      break;
    }
  }
  result_.range = hull(result_.range, d.current);
  return false;
}

}  // namespace ivm::steps
