#include "verifier/search.hpp"

#include "verifier/bisector.hpp"
#include "verifier/bounders.hpp"

#include <algorithm>

namespace ivm::steps {

RunState::RunState(const Problem& p, const VerifyOptions& o) : problem(p), options(o), policy(o.policy) {
  start = Clock::now();
  if (o.time_limit > 0) {
    has_deadline = true;
    deadline = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.time_limit));
  }
  const Interval time = p.vars[p.time_var].outer;
  // Shares of the width, computed without overflow for the widest ranges.
  const double share = policy.default_resolution_share;
  resolution = o.resolution > 0 ? o.resolution : share * time.hi() - share * time.lo();
  mapping_resolution = std::max(resolution, policy.mapping_share * time.hi() - policy.mapping_share * time.lo());
}

void RunState::request_stop(const std::string& why) {
  std::lock_guard<std::mutex> lock(stop_mutex);
  if (!stop.exchange(true)) stop_reason = why;
}

bool RunState::should_stop() {
  if (stop.load(std::memory_order_relaxed)) return true;
  if (options.interrupt && options.interrupt->load(std::memory_order_relaxed)) {
    request_stop("interrupted");
    return true;
  }
  if (has_deadline && Clock::now() > deadline) {
    request_stop("time limit reached");
    return true;
  }
  return false;
}

void RunState::add_decided(double share) {
  double cur = decided.load(std::memory_order_relaxed);
  while (!decided.compare_exchange_weak(cur, cur + share, std::memory_order_relaxed)) {
  }
}

Search::Search(RunState& run, const ConstraintPlan& plan, Workspace& ws)
    : run_(run), plan_(plan), ws_(ws), ctx_{run.problem, plan.model, run.policy, run.resolution} {}

SliceResult Search::run(const Box& root, std::size_t budget, double weight) {
  std::vector<Cell> stack;
  stack.push_back({root, 0, weight});
  bool mapping = false;
  while (!stack.empty()) {
    Cell cell = std::move(stack.back());
    stack.pop_back();
    // The box budget is per task (constraint x slice), so that where it runs
    // out never depends on the other threads. Past the first witness the
    // verdict is known: only a bounded effort goes on mapping the violated
    // time ranges, and what stops then is that mapping.
    const bool over_budget = result_.boxes >= budget;
    if (over_budget) (mapping ? result_.mapping_stopped : result_.budget_exhausted) = true;
    if (over_budget || run_.should_stop()) {
      leave_unevaluated(cell.box);
      for (; !stack.empty(); stack.pop_back()) leave_unevaluated(stack.back().box);
      break;
    }
    if (result_.witness && !mapping) {
      mapping = true;
      budget = std::min(budget, result_.boxes + plan_.mapping_budget);
    }
    ++result_.boxes;
    run_.total_boxes.fetch_add(1, std::memory_order_relaxed);
    const double w = cell.weight;
    Cell left, right;
    if (apply(decide(ctx_, std::move(cell), ws_), left, right)) {
      stack.push_back(std::move(right));  // the earlier half first: depth-first in time order
      stack.push_back(std::move(left));
    } else {
      run_.add_decided(w);
    }
  }
  return std::move(result_);
}

SliceResult Search::probe(const Box& domain, bool& settled) {
  ++result_.boxes;
  run_.total_boxes.fetch_add(1, std::memory_order_relaxed);
  Cell left, right;
  settled = !apply(decide(ctx_, Cell{domain, 0, 1.0}, ws_), left, right);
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
  if (run_.options.first_violation) run_.request_stop("first violation found (--first)");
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
