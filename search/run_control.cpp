#include "search/run_control.hpp"

namespace ivm::search {

RunControl::RunControl(const std::atomic<bool>* interrupt, double time_limit)
    : interrupt_(interrupt), start_(Clock::now()) {
  if (time_limit > 0) {
    has_deadline_ = true;
    deadline_ = start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(time_limit));
  }
}

void RunControl::request_stop(const std::string& why) {
  std::lock_guard<std::mutex> lock(reason_mutex_);
  if (!stop_.exchange(true)) reason_ = why;
}

bool RunControl::should_stop() {
  if (stopped()) return true;
  if (interrupt_ && interrupt_->load(std::memory_order_relaxed)) {
    request_stop("interrupted");
    return true;
  }
  if (has_deadline_ && Clock::now() > deadline_) {
    request_stop("time limit reached");
    return true;
  }
  return false;
}

std::string RunControl::stop_reason() const {
  std::lock_guard<std::mutex> lock(reason_mutex_);
  return reason_;
}

double RunControl::seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

void RunControl::add_decided(double share) {
  double cur = decided_.load(std::memory_order_relaxed);
  while (!decided_.compare_exchange_weak(cur, cur + share, std::memory_order_relaxed)) {
  }
}

}  // namespace ivm::search
