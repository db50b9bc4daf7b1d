// One G-code block as a spec: the time T of the block and the program axes
// gx, gy, gz (mm), ga, gb, gc (degrees) as exact functions of T, then the
// machine file (docs/gcode.md, "Machine files"). The functions are those of
// position_at / rotary_at in reader.hpp, with s = (T - t0) / (t1 - t0).
//
// The same text serves twice: with the block's numbers written as 17-digit
// literals (the spec `--emit-spec` writes, which a user reruns with
// `ivmotion verify`), and with the numbers replaced by parameter names (a
// template compiled once per shape, whose parameters are then given the
// block's doubles as degenerate domains). Both enclose the same function.
#pragma once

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

// The numbers of a block's formulas, in the order of parameter_names(shape).
// `t0` is the block's start in program time (s). A block that lasts no time
// (it moves nothing: its pose is constant) gets t1 = t0 + 1 s, since a time
// range must have a width; its pose, and its zero speeds, hold at the instant.
std::vector<double> block_parameters(const Piece& piece, double t0);
const std::vector<std::string>& parameter_names(Shape shape);
// The end of the block's time range (see block_parameters).
double block_end(const Piece& piece, double t0);

// The block's spec with its numbers as literals: comments naming the program
// line, `time T in [t0, t1] unit "s";`, the lets gx .. gc, the include of
// `machine_path` (written as given: make it absolute or relative to where the
// spec will be), `end`.
std::string block_spec(const Piece& piece, double t0, const std::string& machine_path);

// The template of a shape: every parameter an uncertain variable (with a
// placeholder domain, to be replaced by the block's value), T in [0, 1].
std::string block_template(Shape shape, const std::string& machine_path);

// The name of the time variable and of the program axes in block specs.
inline constexpr const char* kTimeName = "T";

}  // namespace ivm::gcode
