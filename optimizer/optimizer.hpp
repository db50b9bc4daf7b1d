// `ivmotion optimize`: a certified time law for the free variables (the
// seed paper's section 6.2, for any number of free variables).
//
// 1. Admissible sets (optimizer/admissible.hpp) per time step; a step with
//    none is halved down to the minimal step.
// 2. The law's rows are chosen jointly: candidate values at each row (in the
//    admissible sets of both steps it joins), a bottleneck shortest path over
//    them whose edges stay inside one admissible box of their step and
//    honour the largest rate, with the objective's estimated worst case along
//    the edge as its cost.
// 3. The law the machine runs (linear between rows, with the decimals the
//    table prints) is then verified segment by segment (core/law.hpp, the
//    verifier); a segment that is not proven safe removes its edge and the
//    path is planned again. Each segment's certified objective bound is that
//    of the interpolated law; each step also gets a proven lower bound of the
//    best worst case any law can have there.
#pragma once

#include "core/law.hpp"
#include "optimizer/admissible.hpp"
#include "verifier/verifier.hpp"

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ivm::opt {

struct OptimizeOptions {
  double dt = 0;        // time step; 0: 1/100 of the time range
  double min_dt = 0;    // smallest step after halvings; 0: dt / 64
  double alpha = 0;     // tolerance on the objective; 0: 1e-3 of the law's peak
  double max_rate = 0;  // largest |d free / d T| of the law; 0: none
  unsigned threads = 0;  // 0: all cores
  int candidates = 8;    // values per admissible interval and row
  // Rounds that halve the steps holding the peak when the law is not
  // decided to alpha, and plan again (--refine-rounds); 0: none.
  int refine_rounds = 4;
  // The law's first row, one value per free variable, as a decimal text
  // (e.g. where the law of a previous piece ends); empty: chosen freely.
  // A value outside the admissible set of the first step leaves the run
  // undecided there.
  std::vector<std::string> start;
  // The law's last row, likewise (a law that must end where the next
  // piece's law can start); empty: chosen freely. A value outside the
  // admissible set of the last step leaves the run undecided there.
  std::vector<std::string> end;
  AdmissibleOptions admissible;
  const std::atomic<bool>* interrupt = nullptr;
  // Called from the worker threads with the phase ("admissible sets",
  // "law") and the share of its work done (0..1).
  std::function<void(const char*, double)> progress;
};

struct StepResult {
  Interval time;
  std::vector<Box> admissible;  // boxes of free values (free variables only)
  double objective_upper = Interval::inf();  // certified, for the interpolated law on the step
  double best_lower = -Interval::inf();      // proven: no law's worst case on the step is below it
  bool halved = false;                       // the step comes from halving a longer one
};

struct OptimizeReport {
  enum class Outcome { Law, Infeasible, Undecided };
  Outcome outcome = Outcome::Undecided;
  std::vector<std::size_t> free_vars;
  Law law;                           // Law: the certified law, a column per free variable
  std::vector<StepResult> steps;                 // per segment (rows - 1)
  // Infeasible / Undecided: where, and why.
  Interval where = Interval::empty();
  std::vector<std::string> excluded_by;  // Infeasible: the constraints that exclude every free value
  std::string reason;
  // Peaks of the objective: the law's (certified), the best fixed value's
  // (certified for that value; the value chosen by estimates), and the value.
  double peak_law = Interval::inf();
  // The seed's decision to alpha for the law as a whole: no admissible law
  // has a peak below best_peak_lower (proven: the largest of the steps'
  // best_lower); decided when peak_law - best_peak_lower <= alpha (the
  // tolerance used: --alpha, or 1e-3 of the law's peak).
  double best_peak_lower = -Interval::inf();
  double alpha = 0;
  bool decided = false;
  std::optional<std::vector<double>> best_fixed;
  double peak_fixed = Interval::inf();
  // Proven: no fixed value admissible on every step peaks below it.
  double fixed_lower = -Interval::inf();
  std::size_t boxes = 0;
  std::size_t steps_halved = 0;
  std::size_t replans = 0;
  // Rounds that halved the steps not decided to alpha and planned again.
  std::size_t refine_rounds = 0;
  double seconds = 0;
};

OptimizeReport optimize(const Problem& problem, const OptimizeOptions& options);

// The law with the table's notes (the law table's format, docs/optimizer.md):
// per row the certified objective bound and proven lower bound of its step
// and the admissible ranges of the step (the last row's notes are empty).
// Written with write_law_csv (parser/law.hpp).
Law law_with_bounds(const OptimizeReport& report);

}  // namespace ivm::opt
