#include "verifier/scheduler.hpp"

#include <atomic>
#include <exception>
#include <vector>

namespace ivm::steps {

namespace {

// Joins the threads when the scope ends, however it ends (an exception must
// not destroy a joinable std::thread: that aborts the process).
class JoinGuard {
 public:
  explicit JoinGuard(std::vector<std::thread>& threads) : threads_(threads) {}
  ~JoinGuard() {
    for (auto& t : threads_)
      if (t.joinable()) t.join();
  }
  JoinGuard(const JoinGuard&) = delete;
  JoinGuard& operator=(const JoinGuard&) = delete;

 private:
  std::vector<std::thread>& threads_;
};

}  // namespace

void run_tasks(const Dag& dag, std::size_t n, unsigned threads, std::chrono::steady_clock::duration solo,
               const std::function<void(std::size_t, Workspace&)>& task, const std::function<void()>& on_failure) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  std::exception_ptr failure;
  std::mutex failure_mutex;
  std::atomic<std::size_t> next{0};
  auto fail = [&](std::exception_ptr e) {
    {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = e;
    }
    next.store(n);
    on_failure();
  };
  auto drain = [&](Workspace& ws) {
    for (std::size_t k; (k = next.fetch_add(1)) < n;) task(k, ws);
  };
  {
    std::vector<std::thread> workers;
    JoinGuard join(workers);  // after the catch below has stopped the run
    try {
      Workspace ws(dag);
      for (std::size_t k; (k = next.load()) < n;) {
        if (threads > 1 && workers.empty() && Clock::now() - start > solo) {
          for (unsigned w = 1; w < threads; ++w)
            workers.emplace_back([&] {
              try {
                Workspace mine(dag);
                drain(mine);
              } catch (...) {
                fail(std::current_exception());
              }
            });
        }
        if (!workers.empty()) {
          drain(ws);
        } else if (next.compare_exchange_strong(k, k + 1)) {
          task(k, ws);  // one task at a time until the workers exist
        }
      }
    } catch (...) {
      fail(std::current_exception());
    }
  }  // joins the workers
  if (failure) std::rethrow_exception(failure);
}

Monitor::Monitor(std::function<void()> tick, std::chrono::milliseconds period)
    : tick_(std::move(tick)), period_(period) {
  thread_ = std::thread([this] {
    try {
      std::unique_lock<std::mutex> lock(mutex_);
      while (running_) {
        wake_.wait_for(lock, period_);
        if (!running_) break;
        tick_();
      }
    } catch (...) {
      failure_ = std::current_exception();
    }
  });
}

Monitor::~Monitor() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void Monitor::finish() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_ = false;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (failure_) std::rethrow_exception(failure_);
}

}  // namespace ivm::steps
