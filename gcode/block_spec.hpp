// One G-code block as a spec: the block's own time T, from 0 to its duration
// d, and the program axes gx, gy, gz (mm), ga, gb, gc (degrees) as exact
// functions of T, then the machine file (docs/gcode.md, "Machine files").
// The functions are those of position_at / rotary_at in reader.hpp, with
// s = T / d.
//
// The same text serves twice: with the block's numbers written as 17-digit
// literals (the spec `--emit-spec` writes, which a user reruns with
// `ivmotion verify`), and with the numbers replaced by parameter names (a
// template compiled once per shape, whose parameters are then given the
// block's doubles as degenerate domains, and the duration its enclosure).
// Both enclose the same function.
#pragma once

#include "core/interval.hpp"
#include "gcode/reader.hpp"

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace ivm::gcode {

// What the formulas of a block look like.
enum class Shape {
  line,    // traverse, feed line, dwell or a block that moves nothing: every axis linear in s
  arc_xy,  // G17 arc or helix
  arc_zx,  // G18
  arc_yz,  // G19
};
constexpr std::size_t kShapes = 4;

Shape shape_of(const Piece& piece);

// The numbers of a block's formulas, in the order of parameter_names(shape):
// the piece's doubles, which define its path exactly.
std::vector<double> block_parameters(const Piece& piece);
const std::vector<std::string>& parameter_names(Shape shape);

// The block's own time: T runs from 0 to the block's duration d, whatever
// the block's place in the program (the program's clock is for reports: a
// long program's absolute time would round a short block's duration away).
// `block_duration` encloses the real duration of the piece's numbers: its
// path length (from the doubles of its formulas) over its rate (rate x 25.4
// under G20), 60 / F in G93, P for a dwell. A block that lasts no time (it
// moves nothing: its pose is constant) gets the placeholder [1, 1] s, since
// a time range must have a width; its pose, and its zero speeds, hold at
// the instant. Guarded; finite and > 0 unless the numbers overflow.
Interval block_duration(const Piece& piece);
// An arc's planar length as LinuxCNC's planner times it, enclosed, from
// its start and end radii and its sweep (their intervals): r0 x sweep for a
// circle, else its fit of the spiral's arc length, the mean of sqrt(r^2 +
// k^2) at both ends times the sweep, k = (r1 - r0) / sweep.
Interval arc_planar_length(const Piece& p, const Interval& r0, const Interval& r1, const Interval& sweep);
// The duration's parameter in the template (gcode_d) and in the spec text.
inline constexpr const char* kDurationName = "d";

// The spin about the tool axis, `gspin` (rad), that the machine files compose
// after A B C (R = Rz(C) Ry(B) Rx(A) Rz(gspin)): a constant 0 for `ivmotion
// gcode` (it folds away), a free variable in [-pi, pi] for `ivmotion gcode
// --optimize`, which chooses its law.
enum class Spin { zero, free };
inline constexpr const char* kSpinName = "gspin";

// The block's spec with its numbers as literals: comments naming the program
// line, the duration `gcode_d` as a constant written from the block's
// numbers (its path over its rate), `time T in [0, gcode_d] unit "s";`, the
// lets gx .. gc, the include of `machine_path` (written as given: make it
// absolute or relative to where the spec will be), `end`.
std::string block_spec(const Piece& piece, const std::string& machine_path, Spin spin = Spin::zero);

// The template of a shape: every parameter an uncertain variable (with a
// placeholder domain, to be replaced by the block's value), gcode_d too (to
// be replaced by block_duration), T in [0, 1] (to be replaced by [0, d]).
std::string block_template(Shape shape, const std::string& machine_path, Spin spin = Spin::zero);

// The name of the time variable and of the program axes in block specs.
inline constexpr const char* kTimeName = "T";

}  // namespace ivm::gcode
