// The thread scheduler of a run: tasks claimed from a shared counter in
// order, and a monitor that reports progress. Which thread runs a task, and
// when, never changes its result (each task is sequential and owns its
// result slot), so every thread count gives the same report.
// Unit tests: tests/verifier/test_scheduler.cpp.
#pragma once

#include "core/dag.hpp"

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>

namespace ivm::steps {

// Runs task(k, ws) for k = 0 .. n-1, each once, in increasing order of
// claim, on up to `threads` threads, each with its own Workspace of `dag`.
// The calling thread starts at once; the other workers are started only if
// the run outlasts `solo` (a small question pays no thread start-up). The
// first exception of any task calls `on_failure` (to stop the others, which
// then claim nothing more) and is rethrown once every thread has joined.
void run_tasks(const Dag& dag, std::size_t n, unsigned threads, std::chrono::steady_clock::duration solo,
               const std::function<void(std::size_t, Workspace&)>& task, const std::function<void()>& on_failure);

// Calls `tick` about every `period` from its own thread until it is
// destroyed (which wakes it at once: a short run does not wait for a tick).
// An exception from `tick` ends the monitor and is kept for rethrow().
class Monitor {
 public:
  Monitor(std::function<void()> tick, std::chrono::milliseconds period);
  ~Monitor();
  Monitor(const Monitor&) = delete;
  Monitor& operator=(const Monitor&) = delete;
  // Stops the thread, then rethrows what `tick` threw, if anything.
  void finish();

 private:
  std::function<void()> tick_;
  std::chrono::milliseconds period_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool running_ = true;
  std::exception_ptr failure_;
  std::thread thread_;
};

}  // namespace ivm::steps
