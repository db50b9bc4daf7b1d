// The verifier's search of one constraint over one box (a time slice, or
// the whole domain for the probe), with its box budget: depth-first on the
// one box search (search/box_search.hpp), deciding each cell with decide()
// and recording what the decisions found in a SliceResult.
// Unit tests: tests/verifier/test_search.cpp.
#pragma once

#include "verifier/decide.hpp"
#include "verifier/model.hpp"
#include "verifier/policy.hpp"
#include "verifier/report.hpp"
#include "verifier/verifier.hpp"

#include "search/run_control.hpp"

namespace ivm::steps {

using Clock = search::Clock;

// Shared by all searches of one run: its settings and its run control (stop
// flag, time limit, Ctrl-C, the counters of the progress line).
struct RunState {
  const Problem& problem;
  const VerifyOptions& options;
  SearchPolicy policy;
  double resolution = 0;          // time width under which a cell is not split in time
  double mapping_resolution = 0;  // ... nor for mapping violated ranges (SearchPolicy::mapping_share)
  search::RunControl control;

  // Reads the policy, the resolutions, the interrupt and the time limit from
  // the options.
  RunState(const Problem& p, const VerifyOptions& o);
};

class Search {
 public:
  Search(RunState& run, const ConstraintPlan& plan, Workspace& ws);

  // The depth-first search of `root`, with at most `budget` boxes; `task`
  // is its index among the run control's tasks, which it tells how far it
  // is (kNoTask: it tells nothing).
  static constexpr std::size_t kNoTask = static_cast<std::size_t>(-1);
  SliceResult run(const Box& root, std::size_t budget, std::size_t task = kNoTask);

  // The root decision alone on the whole domain, its time range shaved: a
  // question that its first box settles costs one box, not one per time
  // slice. `settled` is false when the box would be split: the slices then
  // take over (a witness found on the way is kept), each on its share of
  // `time_left`, the hull of the times the decision could not prove (the
  // rest holds the constraint).
  SliceResult probe(const Box& domain, bool& settled, Interval& time_left);

  // `!= 0`: a certified sign change between the two ends of the whole time
  // range proves a zero that every slice may miss (it can sit on a slice
  // boundary, where no sign is certain).
  SliceResult sign_change_over(const Box& domain);

 private:
  friend class CellDecider;
  // Records one decision; returns the cells to search next (none, or two).
  bool apply(Decision&& d, Cell& left, Cell& right);
  void record(Found&& f);
  void leave_unevaluated(const Box& box);
  void add_time_range(std::vector<TimeRange>& v, const Box& box) const;

  RunState& run_;
  const ConstraintPlan& plan_;
  Workspace& ws_;
  DecideContext ctx_;
  SliceResult result_;
};

}  // namespace ivm::steps
