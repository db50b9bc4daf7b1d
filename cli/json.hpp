// How the JSON reports of every subcommand write intervals and time ranges.
#pragma once

#include "core/interval.hpp"
#include "verifier/verifier.hpp"

#include <nlohmann/json.hpp>

#include <vector>

namespace ivm::cli {

// [lo, hi], or null for an empty interval.
inline nlohmann::json range_json(const Interval& r) {
  if (r.is_empty()) return nullptr;
  return {r.lo(), r.hi()};
}

// [[lo, hi], ...]
inline nlohmann::json ranges_json(const std::vector<TimeRange>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (const TimeRange& t : v) a.push_back({t.lo, t.hi});
  return a;
}

}  // namespace ivm::cli
