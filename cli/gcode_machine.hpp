// The machine of `ivmotion gcode`: its file compiled once per block shape
// into a template (gcode/block_spec.hpp), and the numbers the reader takes
// from it (rates, tool table, work offsets, G28 / G30 positions).
#pragma once

#include "cli/gcode.hpp"
#include "core/problem.hpp"
#include "gcode/block_spec.hpp"

#include <array>
#include <string>
#include <vector>

namespace ivm::cli {

// A compiled template and where its parameters and time are.
struct ShapeModel {
  Problem problem;
  std::vector<std::size_t> params;  // indices in problem.vars, in parameter_names order
  std::size_t duration = 0;         // gcode_d
};

struct Machine {
  std::string path;  // absolute
  std::array<ShapeModel, gcode::kShapes> shapes;
  gcode::Options reader_options;
};

// Compiles the machine's templates (the constraints of `only`, or all), the
// spin gspin a constant 0 (`gcode`) or free (`gcode --optimize`). Throws
// SpecError for a bad machine file, BadOption for a bad option.
Machine load_machine(const std::string& path, const std::vector<std::string>& only,
                     gcode::Spin spin = gcode::Spin::zero);

// Binds a block to its shape's template: its numbers as exact doubles
// (degenerate domains), its duration's enclosure `d` (gcode::block_duration),
// T over [0, d]: a proof covers [0, d.hi], a witness lies in [0, d.lo],
// where every duration the enclosure allows still runs.
void bind_block(ShapeModel& m, const gcode::Piece& piece, const Interval& d);

// The bound template with the block's numbers and duration written in as
// constants (with_constants, core/law.hpp): what the block's own spec
// compiles to, for work that evaluates it many times (`gcode --optimize`:
// evaluating the numbers as variables cost about 10 % per optimisation).
// `gcode` verifies on the bound template itself: its few evaluations per
// block would not repay the rebuild.
Problem folded_block(const ShapeModel& m);

// The files a machine's block specs read besides their template: the
// machine file and what it includes.
std::vector<std::string> machine_includes(const Machine& m);

}  // namespace ivm::cli
