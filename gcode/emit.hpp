// Writing a program back with a spin law (docs/gcode.md, "The spin law back
// into the program"): every motion block of an RS274NGC program is split at
// the law's row instants that fall inside it, and every sub-block carries in
// its A B C words the orientation R(A, B, C) * Rz(phi(t)) re-extracted in
// LinuxCNC genhexkins' convention R = Rz(C) Ry(B) Rx(A): the platform spun
// by phi about the tool axis, the tool tip's path unchanged.
#pragma once

#include "core/law.hpp"
#include "gcode/reader.hpp"

#include <array>
#include <ostream>
#include <string>
#include <vector>

namespace ivm::gcode {


// Rotation matrices, row-major, for R = Rz(C) Ry(B) Rx(A) (angles in degrees).
using Matrix3 = std::array<std::array<double, 3>, 3>;
Matrix3 genhex_rotation(const Rotary& angles);
Matrix3 multiply(const Matrix3& a, const Matrix3& b);
Matrix3 rot_z(double radians);

// The angles of R, the branch nearest to `previous` (each angle unwrapped by
// 360 degrees, and of the two branches (A, B, C), (A + 180, 180 - B, C + 180)
// the nearer one), so that the controller never spins the platform round.
// Within 1e-6 of B = +-90 degrees (gimbal lock: only C - A or C + A is
// determined) A stays at previous.a.
Rotary genhex_angles(const Matrix3& r, const Rotary& previous);

struct EmitStats {
  std::size_t blocks = 0;      // motion blocks read
  std::size_t sub_blocks = 0;  // motion blocks written
};

// Reads the program at `program_path` (with the machine's `options`, as
// ivmotion gcode reads it) and writes it to `out` with the spin law applied
// (`spin`: program time in s -> the spin about the tool axis in radians, its
// first column; constant before its first row and after its last; no rows:
// no spin):
// every line that is not a motion block as it is; a motion line as its words
// that are not the motion's (modal codes, M, S, T, comments) on a line of
// their own, then its sub-blocks, in the program's own frame and units.
// Every sub-block keeps the tool axis (the platform's z axis, which the
// spin leaves where it is at the rows) within `axis_tolerance` degrees of the
// program's: the controller moves A B C linearly between the written ends,
// and R(A, B, C) Rz(phi) re-extracted moves otherwise, so a sub-block is
// halved until the written angles follow closely enough (0: no such check).
// Throws GcodeError (bad program, a law that does not cover the program, a
// block whose tool axis cannot be kept).
constexpr double kDefaultAxisTolerance = 0.01;  // degrees
EmitStats emit_with_spin(const std::string& program_path, const Options& options, const Law& spin,
                         std::ostream& out, double axis_tolerance = kDefaultAxisTolerance);

}  // namespace ivm::gcode
