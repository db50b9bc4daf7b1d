#pragma once

#include "core/problem.hpp"
#include "optimizer/optimizer.hpp"

#include <string>
#include <vector>

namespace ivm::cli {

struct OptimizeCommand {
  opt::OptimizeOptions options;
  std::string table_path;  // --table FILE.csv (required)
  std::string json_path;
  std::string plot_path;  // --plot FILE.svg|FILE.png (drawn only when a law is certified)
  std::vector<std::string> fixes;  // NAME=VALUE
  std::vector<std::string> starts;  // --start NAME=DECIMAL: the law's first row
  std::vector<std::string> ends;    // --end NAME=DECIMAL: the law's last row
};

// `ivmotion optimize`: computes and certifies the law, writes the table
// (whole or not at all; none unless a law is certified), the JSON report and
// the summary. Returns the exit code.
int run_optimize(Problem& problem, const OptimizeCommand& command);

}  // namespace ivm::cli
