// What the files of the built-in interpreter (gcode/interpreter.hpp) share:
// the numbers of LinuxCNC's parameters that hold its state, G codes counted
// in tenths, and the axes of a position as a piece's point and rotary axes.
#pragma once

#include "gcode/interpreter.hpp"

#include <cmath>
#include <string>

namespace ivm::gcode::detail {

// Parameters (LinuxCNC's numbering): the G28 and G30 positions, the G92
// offsets and whether they apply, the coordinate system, the work offsets
// (system k at kWorkOffsets + 20 k, k from 1), the current position.
inline constexpr int kG28 = 5161, kG30 = 5181, kG92Applied = 5210, kG92 = 5211, kCoordSystem = 5220,
                     kWorkOffsets = 5201;
inline constexpr int kPosition = 5420, kToolNumber = 5400, kToolOffsets = 5401, kToolDiameter = 5410;

// A G code counted in tenths (G90.1 is 901) as written: "G90.1".
inline std::string g_name(int tenths) {
  return "G" + std::to_string(tenths / 10) + (tenths % 10 ? "." + std::to_string(tenths % 10) : "");
}

inline bool is_cycle(int code) { return code == 730 || (code >= 740 && code <= 890 && code != 760 && code != 800); }

inline Point3 point_of(const Axes& a) { return {a.v[0], a.v[1], a.v[2]}; }
inline Rotary rotary_of(const Axes& a) { return {a.v[3], a.v[4], a.v[5]}; }

// A whole number that fits an int (converting anything else would be undefined).
inline bool is_tool_number(double v) { return v >= 0 && v <= 1e9 && v == std::floor(v); }

}  // namespace ivm::gcode::detail
