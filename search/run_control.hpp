// One run's control, shared by every search of the run (the verifier's
// slices, the optimiser's phases, later the cluster's tasks): the time limit,
// Ctrl-C, a stop any part may request with its reason, and the counters the
// progress line reads. Thread-safe.
// Unit tests: tests/search/test_box_search.cpp.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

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

  Clock::time_point start() const { return start_; }
  double seconds() const;

  // Progress: cells decided so far, and the share of the run's volume
  // decided (each search adds the weight of what it settles).
  void count_cell() { cells_.fetch_add(1, std::memory_order_relaxed); }
  std::size_t cells() const { return cells_.load(std::memory_order_relaxed); }
  void add_decided(double share);
  double decided() const { return decided_.load(std::memory_order_relaxed); }

 private:
  const std::atomic<bool>* interrupt_;
  Clock::time_point start_, deadline_;
  bool has_deadline_ = false;
  std::atomic<bool> stop_{false};
  std::string reason_;
  mutable std::mutex reason_mutex_;
  std::atomic<std::size_t> cells_{0};
  std::atomic<double> decided_{0};
};

}  // namespace ivm::search
