#include "cli/time_left.hpp"

#include <algorithm>

namespace ivm::cli {

namespace {
constexpr double kShortestWindow = 2.0;  // seconds
constexpr double kWindowShare = 0.25;    // of the time run so far
constexpr double kSampleEvery = 0.1;     // seconds: the history kept (a command may report per block)
}  // namespace

void TimeLeft::add(double seconds, double fraction) {
  fraction = std::clamp(fraction, 0.0, 1.0);
  if (latest_) fraction = std::max(fraction, latest_->fraction);
  latest_ = Sample{seconds, fraction};
  if (samples_.empty() || seconds - samples_.back().seconds >= kSampleEvery) samples_.push_back(*latest_);
}

std::optional<double> TimeLeft::estimate() const {
  if (!latest_) return std::nullopt;
  const Sample& now = *latest_;
  const double window = std::max(kShortestWindow, kWindowShare * now.seconds);
  // The latest sample at least `window` before now.
  const Sample* then = nullptr;
  for (auto it = samples_.rbegin(); it != samples_.rend(); ++it)
    if (it->seconds <= now.seconds - window) {
      then = &*it;
      break;
    }
  if (!then) return std::nullopt;
  const double rate = (now.fraction - then->fraction) / (now.seconds - then->seconds);
  if (!(rate > 0)) return std::nullopt;
  return (1 - now.fraction) / rate;
}

}  // namespace ivm::cli
