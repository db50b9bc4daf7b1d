// The scheduler (verifier/scheduler.hpp): every task runs exactly once on
// any number of threads, each thread with its own workspace; the first
// failure stops the claims and is rethrown after every thread has joined.
#include "verifier/scheduler.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace ivm;

namespace {

Dag small_dag() {
  DagBuilder b(1);
  b.unary(Op::Sin, b.variable(0));
  return b.finish();
}

}  // namespace

TEST(Scheduler, RunsEveryTaskOnceOnAnyThreadCount) {
  const Dag dag = small_dag();
  for (unsigned threads : {1u, 2u, 4u}) {
    std::vector<std::atomic<int>> runs(500);
    std::mutex m;
    std::set<const Workspace*> spaces;
    steps::run_tasks(dag, runs.size(), threads, std::chrono::milliseconds(0),
                     [&](std::size_t k, Workspace& ws) {
                       ++runs[k];
                       std::this_thread::sleep_for(std::chrono::microseconds(20));
                       std::lock_guard<std::mutex> lock(m);
                       spaces.insert(&ws);
                     },
                     [] {});
    for (auto& r : runs) ASSERT_EQ(r.load(), 1);
    EXPECT_LE(spaces.size(), threads);
  }
}

TEST(Scheduler, NoTaskNoWork) {
  const Dag dag = small_dag();
  int calls = 0;
  steps::run_tasks(dag, 0, 4, std::chrono::milliseconds(0), [&](std::size_t, Workspace&) { ++calls; }, [] {});
  EXPECT_EQ(calls, 0);
}

TEST(Scheduler, TheFirstFailureStopsTheClaimsAndIsRethrown) {
  const Dag dag = small_dag();
  for (unsigned threads : {1u, 3u}) {
    std::atomic<int> ran{0}, stopped{0};
    EXPECT_THROW(steps::run_tasks(dag, 10000, threads, std::chrono::milliseconds(0),
                                  [&](std::size_t k, Workspace&) {
                                    ++ran;
                                    if (k == 5) throw std::runtime_error("task 5");
                                  },
                                  [&] { ++stopped; }),
                 std::runtime_error);
    EXPECT_LT(ran.load(), 10000);
    EXPECT_GE(stopped.load(), 1);
  }
}

TEST(Scheduler, MonitorTicksUntilFinishedAndRethrows) {
  std::atomic<int> ticks{0};
  {
    steps::Monitor m([&] { ++ticks; }, std::chrono::milliseconds(1));
    while (ticks.load() < 3) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    m.finish();
  }
  const int after = ticks.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(ticks.load(), after);
  std::atomic<bool> ticked{false};
  steps::Monitor bad(
      [&] {
        ticked = true;
        throw std::runtime_error("tick");
      },
      std::chrono::milliseconds(1));
  while (!ticked.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_THROW(bad.finish(), std::runtime_error);
}
