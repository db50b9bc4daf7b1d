#pragma once

#include "core/problem.hpp"

#include <string>

namespace ivm::cli {

// `ivmotion check`: enclosure of every constraint's expression over the whole
// domain and the DAG size. Returns the exit code.
int run_check(const Problem& problem, const std::string& json_path);

// "[lo, hi]" printed outward with `digits` significant digits.
std::string show(const Interval& x, int digits = 10);
// A variable's domain as declared: its bounds' own decimals where the spec
// gives them exactly ([0, 1e-05], not the outward [0, 1.000000001e-05]),
// else its enclosure rounded outward.
std::string show_domain(const Variable& v);

}  // namespace ivm::cli
