#pragma once

#include "core/problem.hpp"
#include "verifier/verifier.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace ivm::cli {

// A bad command-line option discovered after parsing (exit code 3).
class BadOption : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct VerifyCommand {
  VerifyOptions options;
  std::string json_path;
  std::string plot_path;
  // --law TABLE.csv: the free variables follow the table (linear
  // interpolation between rows); "" for none.
  std::string law_path;
  std::vector<std::string> fixes;  // NAME=VALUE
  // --only NAME,...: the constraints to verify and plot (a vector
  // constraint's name selects all its components); empty: all.
  std::vector<std::string> only;
};

// Applies each --fix NAME=VALUE to `problem`; throws BadOption with the
// reason when one is malformed or refused (fix_variable).
void apply_fixes(Problem& problem, const std::vector<std::string>& fixes);

// --only NAME,...: keeps the constraints named (a vector constraint's name
// keeps all its components, "legs" for "legs[1]", "legs[2]", ...), in the
// spec's order; throws BadOption for a name that matches none.
void select_constraints(Problem& problem, const std::vector<std::string>& only);

// `ivmotion verify`: runs the verifier, prints the summary, writes the JSON
// report and the plot. Returns the exit code.
int run_verify(Problem& problem, const VerifyCommand& command);

}  // namespace ivm::cli
