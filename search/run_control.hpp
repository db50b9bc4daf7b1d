// One run's control, shared by every search of the run (the verifier's
// slices, the optimiser's phases, later the cluster's tasks): the time limit,
// Ctrl-C, a stop any part may request with its reason, and the counters the
// progress line reads. Thread-safe.
// Unit tests: tests/search/test_box_search.cpp.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace ivm::search {

using Clock = std::chrono::steady_clock;

class RunControl {
 public:
  // `interrupt` (may be null) is the flag Ctrl-C sets; `time_limit` in
  // seconds, 0 for none.
  explicit RunControl(const std::atomic<bool>* interrupt = nullptr, double time_limit = 0);
  RunControl(const RunControl&) = delete;
  RunControl& operator=(const RunControl&) = delete;

  // The first reason given is the one reported.
  void request_stop(const std::string& why);
  // A stop was requested, the interrupt is set, or the deadline is past
  // (the latter two become a stop with their reason).
  bool should_stop();
  // A stop was requested (without polling the interrupt or the clock).
  bool stopped() const { return stop_.load(std::memory_order_relaxed); }
  std::string stop_reason() const;
  // The interrupt flag, for a nested run (a verification inside a phase of
  // the optimiser) that makes its own control.
  const std::atomic<bool>* interrupt_flag() const { return interrupt_; }

  Clock::time_point start() const { return start_; }
  double seconds() const;

  // Progress: cells decided so far.
  void count_cell() { cells_.fetch_add(1, std::memory_order_relaxed); }
  std::size_t cells() const { return cells_.load(std::memory_order_relaxed); }

  // Progress by task: the run is cut into tasks with their shares of it
  // (summing to 1), each reporting how far it is, 0 to 1. A task that
  // decides its volume, or spends its budget of cells, is done: so how far
  // it is counts both (the larger), and a hard remainder that ends on its
  // budget does not read as "almost done" for ever. Set the tasks before
  // any is reported; tasks() is 0 until then.
  void plan_tasks(const std::vector<double>& shares);
  std::size_t tasks() const { return n_tasks_; }
  // Raises task k's progress to `fraction` (never lowers it).
  void task_progress(std::size_t task, double fraction);
  // The sum of the shares times the progress.
  double fraction_done() const;

 private:
  const std::atomic<bool>* interrupt_;
  Clock::time_point start_, deadline_;
  bool has_deadline_ = false;
  std::atomic<bool> stop_{false};
  std::string reason_;
  mutable std::mutex reason_mutex_;
  std::atomic<std::size_t> cells_{0};
  std::size_t n_tasks_ = 0;
  std::vector<double> shares_;
  std::unique_ptr<std::atomic<double>[]> progress_;
};

}  // namespace ivm::search
