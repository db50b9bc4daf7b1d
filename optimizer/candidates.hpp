// Phase 2 of optimize: the candidate values of each row of the law (the
// instants between steps), inside the admissible sets of both steps the row
// joins: a lattice in each admissible box, the value best for the objective
// at the row's instant in each box, and the previous row's candidates
// carried on (unchanged, and as far as the largest rate allows either way)
// where they stay admissible. A pinned row (--start, --end) has that value
// only. Unit tests: tests/optimizer/test_candidates.cpp.
#pragma once

#include "optimizer/free_boxes.hpp"
#include "optimizer/optimizer.hpp"
#include "optimizer/run.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace ivm::opt {

// The law's first or last row as --start / --end give it (decimal texts, one
// per free variable; `which` names it in errors): nullopt without texts.
// Throws std::invalid_argument for a wrong count or a text that is not a
// decimal.
std::optional<FreeValues> pinned_row(const std::vector<std::string>& texts, std::size_t free_count, const char* which);

struct CandidateOptions {
  int per_box = 8;       // lattice values per admissible interval and row (--candidates)
  double max_rate = 0;   // largest |d free / d T|; 0: none
  std::optional<FreeValues> first, last;  // pinned rows
};

// The phase: per row of the law (steps + 1 of them), its candidates.
// Undecided when a pinned value is not admissible on its step, or when a
// row has no candidate (the admissible values of the steps it joins do not
// overlap).
struct CandidatesPhase {
  PhaseEnd end;
  std::vector<std::vector<FreeValues>> rows;  // per row, per candidate
};
CandidatesPhase candidate_rows(const Run& run, const std::vector<StepResult>& steps, const CandidateOptions& options);

}  // namespace ivm::opt
