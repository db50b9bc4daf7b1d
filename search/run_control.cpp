#include "search/run_control.hpp"

#include <algorithm>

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

void RunControl::plan_tasks(const std::vector<double>& shares) {
  shares_ = shares;
  progress_ = std::make_unique<std::atomic<double>[]>(shares.size());
  for (std::size_t k = 0; k < shares.size(); ++k) progress_[k].store(0, std::memory_order_relaxed);
  n_tasks_ = shares.size();
}

void RunControl::task_progress(std::size_t task, double fraction) {
  if (task >= n_tasks_) return;
  std::atomic<double>& p = progress_[task];
  double cur = p.load(std::memory_order_relaxed);
  while (fraction > cur && !p.compare_exchange_weak(cur, fraction, std::memory_order_relaxed)) {
  }
}

double RunControl::fraction_done() const {
  double done = 0;
  for (std::size_t k = 0; k < n_tasks_; ++k) done += shares_[k] * std::min(1.0, progress_[k].load(std::memory_order_relaxed));
  return done;
}

}  // namespace ivm::search
