// How the reports of every subcommand write a quantity's unit.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace ivm::cli {

// " m" after a number in text, or nothing without a unit.
inline std::string in_unit(const std::string& unit) { return unit.empty() ? std::string() : " " + unit; }

// The unit in JSON: its name, or null without a unit.
inline nlohmann::json unit_json(const std::string& unit) {
  if (unit.empty()) return nullptr;
  return unit;
}

}  // namespace ivm::cli
