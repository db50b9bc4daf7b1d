// What the phases of `ivmotion optimize` share (optimizer/optimizer.cpp runs
// them in order; docs/optimizer.md explains the method): the problem with its
// models, the threads, the interrupt and the progress line (Run), and how a
// phase ends (PhaseEnd): go on to the next phase, or stop the run
// (interrupted, infeasible, undecided; where and why). Each phase takes
// values and returns a value holding its PhaseEnd; the orchestrator stops on
// the first that does not go on.
//
// The phases: steps.hpp (uniform steps, halving, admissible sets),
// candidates.hpp (candidate values per row), planner.hpp (edge costs, the
// bottleneck path, row refinement), certify.hpp (the law verified segment by
// segment, its maxima, replanning), lower_bound.hpp (proven lower bounds, the
// decision to alpha), fixed_value.hpp (the best fixed value); free_boxes.hpp
// holds what they share about boxes of free values.
// Unit tests: tests/optimizer/.
#pragma once

#include "core/problem.hpp"
#include "optimizer/objective.hpp"
#include "search/run_control.hpp"
#include "verifier/model.hpp"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace ivm::opt {

class Scenarios;

// The objective's bound on each piece (a segment of the law, a step at a
// fixed value): first to this share of the estimated peak (within this many
// boxes), then, on the pieces that may hold the peak, to alpha / 2 (within
// the finer count).
inline constexpr double kCoarseShare = 1e-2;
inline constexpr std::size_t kCoarseBoxes = 400;
inline constexpr std::size_t kFineBoxes = 20000;

// The progress of a run: phases of n tasks, each task done reported as the
// share of its phase done (0..1). Thread-safe.
class Progress {
 public:
  explicit Progress(std::function<void(const char*, double)> report) : report_(std::move(report)) {}
  // A new phase of `n` tasks.
  void phase(const char* name, std::size_t n) {
    std::lock_guard<std::mutex> lock(mutex_);
    name_ = name;
    total_ = n;
    done_ = 0;
  }
  void done_one() {
    const std::size_t d = ++done_;
    if (report_) {
      std::lock_guard<std::mutex> lock(mutex_);
      report_(name_, std::min(1.0, static_cast<double>(d) / static_cast<double>(std::max<std::size_t>(1, total_))));
    }
  }

 private:
  std::function<void(const char*, double)> report_;
  const char* name_ = "";
  std::atomic<std::size_t> total_{0}, done_{0};
  std::mutex mutex_;
};

// What every phase reads: the problem, its objective and constraint models,
// its free variables (the columns of every row of free values), the threads,
// the run control (Ctrl-C and a stop any phase requests; null: never
// stopped) and the progress (null: none reported).
struct Run {
  const Problem& problem;
  const ObjectiveModel& objective;
  const std::vector<steps::ConstraintModel>& constraints;
  const std::vector<std::size_t>& free_vars;
  unsigned threads = 1;
  search::RunControl* control = nullptr;
  Progress* progress = nullptr;
  // The uncertain values the planner's estimates take their worst case
  // over (optimizer/scenarios.hpp); null: their middles.
  const Scenarios* scenarios = nullptr;

  bool stopped() const { return control && control->should_stop(); }
  void phase(const char* name, std::size_t n) const {
    if (progress) progress->phase(name, n);
  }
  void done_one() const {
    if (progress) progress->done_one();
  }
};

// How a phase ended.
struct PhaseEnd {
  enum class Kind {
    GoOn,         // the next phase runs
    Interrupted,  // the interrupt flag was seen: the run is undecided, "interrupted"
    Infeasible,   // proven: no law (where: the instant, excluded_by: the constraints)
    Undecided,    // no law found (where and reason)
  };
  Kind kind = Kind::GoOn;
  Interval where = Interval::empty();
  std::vector<std::string> excluded_by;
  std::string reason;

  bool goes_on() const { return kind == Kind::GoOn; }
  static PhaseEnd go_on() { return {}; }
  static PhaseEnd interrupted() { return {Kind::Interrupted, Interval::empty(), {}, "interrupted"}; }
  static PhaseEnd undecided(const Interval& where, std::string reason) {
    return {Kind::Undecided, where, {}, std::move(reason)};
  }
  static PhaseEnd infeasible(const Interval& where, std::vector<std::string> excluded_by, std::string reason) {
    return {Kind::Infeasible, where, std::move(excluded_by), std::move(reason)};
  }
};

}  // namespace ivm::opt
