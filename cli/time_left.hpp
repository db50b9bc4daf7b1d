// The time a long command has left, from how far it is along: the rate of
// progress over the recent past (the last quarter of the run, at least two
// seconds), not the average since the start. A search decides most of its
// volume at once and spends the rest of its time on a hard remainder; the
// average rate would then promise "about 1 s left" for a minute.
// Unit tests: tests/search/test_time_left.cpp.
#pragma once

#include <optional>
#include <vector>

namespace ivm::cli {

class TimeLeft {
 public:
  // How far the command is (0 to 1) after `seconds`.
  void add(double seconds, double fraction);
  // Seconds left at the recent rate; nothing while the recent past is too
  // short, or nothing moved in it.
  std::optional<double> estimate() const;

 private:
  struct Sample {
    double seconds, fraction;
  };
  std::vector<Sample> samples_;   // one per kSampleEvery at most
  std::optional<Sample> latest_;
};

}  // namespace ivm::cli
