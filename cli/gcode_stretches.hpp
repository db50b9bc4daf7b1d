// The law of the spin gspin along a G-code program for `ivmotion gcode
// --optimize`, computed stretch by stretch in parallel (docs/gcode.md,
// "Stretches").
//
// Each block that lasts some time is one optimisation (ivm::opt::optimize)
// of its shape's template (compiled once per shape with `gspin` free, bound
// to the block and its numbers folded in: cli/gcode_machine.hpp), its law
// pinned at its start where the previous block's law ended, so that the laws
// join into one continuous law of program time. The blocks are cut into
// stretches of at least kStretchSteps steps and two blocks. A stretch's
// first block (its head) is optimised with a free start: where its law
// starts is the value at the boundary, the previous stretch's last block is
// pinned to end there, and the stretches run in parallel. A join that cannot
// be made makes the two stretches one. Every law is the optimiser's,
// certified segment by segment; the stretches and every optimisation's
// pinned ends depend on the program and the options only, so the law is the
// same for any thread count.
#pragma once

#include "cli/gcode_machine.hpp"
#include "gcode/reader.hpp"
#include "optimizer/optimizer.hpp"

#include <array>
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace ivm::cli {

// A stretch has at least this many steps (and two blocks), unless it is the
// program's last: long enough that its work outweighs the join, short
// enough that a program of a few dozen steps keeps two threads busy.
inline constexpr std::size_t kStretchSteps = 8;

// A block that lasts some time, and its law once solved.
struct SpinBlock {
  const gcode::Piece* piece = nullptr;
  double t0 = 0, t1 = 0;  // program time at its ends (for the table and reports)
  Interval d;             // gcode::block_duration: its own time runs over [0, d]
  std::size_t steps = 1;  // steps of its law: ceil(duration / dt), at least 1
  std::size_t stretch = 0;  // the stretch it was solved in (after joins given up)
  std::string start;        // its law's first value, decimal text
  opt::OptimizeReport report;
  bool solved() const { return report.outcome == opt::OptimizeReport::Outcome::Law; }
  // Its law's last value (solved only).
  const std::string& end() const { return report.law.values.back()[0].text; }
};

struct SpinLawOptions {
  opt::OptimizeOptions base;  // alpha, max_rate, interrupt; dt and threads are set per block
  double dt = 1;              // seconds per step
  unsigned threads = 1;       // at least 1
  // Called from any thread with the share of the program's steps done.
  std::function<void(double)> progress;
};

struct SpinLaw {
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  // The first block in program order left without a law (its report says
  // why), or kNone: then every block has one, each starting where the
  // previous one ends.
  std::size_t failed = kNone;
  std::size_t stretches = 0;  // as solved, after joins given up
};

// Solves the blocks' laws (in place) on the machine's templates, which must
// have gspin free.
SpinLaw solve_spin_law(std::vector<SpinBlock>& blocks, const std::array<ShapeModel, gcode::kShapes>& shapes,
                       const SpinLawOptions& options);

}  // namespace ivm::cli
