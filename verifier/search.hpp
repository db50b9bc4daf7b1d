// The depth-first search of one constraint over one box (a time slice, or
// the whole domain for the probe), with its box budget: it asks decide() for
// each cell and records what the decisions found in a SliceResult.
// Unit tests: tests/verifier/test_search.cpp.
#pragma once

#include "verifier/decide.hpp"
#include "verifier/model.hpp"
#include "verifier/policy.hpp"
#include "verifier/report.hpp"
#include "verifier/verifier.hpp"

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace ivm::steps {

using Clock = std::chrono::steady_clock;

// Shared by all searches of one run: its settings, its stop flag, its
// counters for the progress line.
struct RunState {
  const Problem& problem;
  const VerifyOptions& options;
  SearchPolicy policy;
  double resolution = 0;          // time width under which a cell is not split in time
  double mapping_resolution = 0;  // ... nor for mapping violated ranges (SearchPolicy::mapping_share)
  Clock::time_point start, deadline;
  bool has_deadline = false;
  std::atomic<bool> stop{false};
  std::string stop_reason;
  std::mutex stop_mutex;
  std::atomic<std::size_t> total_boxes{0};
  std::atomic<double> decided{0};  // sum over constraints of decided time share

  // Reads the policy, the resolutions and the deadline from the options.
  RunState(const Problem& p, const VerifyOptions& o);

  void request_stop(const std::string& why);
  // Stop requested, interrupted, or past the deadline.
  bool should_stop();
  void add_decided(double share);
};

class Search {
 public:
  Search(RunState& run, const ConstraintPlan& plan, Workspace& ws);

  // The depth-first search of `root`, with at most `budget` boxes; `weight`
  // is the root's share of the run (progress).
  SliceResult run(const Box& root, std::size_t budget, double weight);

  // The root decision alone on the whole domain: a question that its first
  // box settles costs one box, not one per time slice. `settled` is false
  // when the box would be split: the slices then take over (a witness found
  // on the way is kept).
  SliceResult probe(const Box& domain, bool& settled);

  // `!= 0`: a certified sign change between the two ends of the whole time
  // range proves a zero that every slice may miss (it can sit on a slice
  // boundary, where no sign is certain).
  SliceResult sign_change_over(const Box& domain);

 private:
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
