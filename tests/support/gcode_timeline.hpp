// A G-code program as a function of time (the reader's pieces one after
// another) and the check that two programs follow the same tool-tip path in
// the same time: what a program written back with a spin law must keep.
// Used by tests/test_gcode_emit.cpp and tests/test_gcode_optimize_e2e.cpp.
#pragma once

#include "gcode/reader.hpp"

#include <vector>

namespace ivm::test::timeline {

// The program as a function of time: the piece at t and its fraction.
struct Timeline {
  std::vector<gcode::Piece> pieces;
  std::vector<double> start;  // program time of each piece
  double total = 0;
  explicit Timeline(std::vector<gcode::Piece> p);
  // The position at time t (pieces that last no time are skipped).
  gcode::Point3 position(double t) const;
  gcode::Rotary rotary(double t) const;
};

double distance(const gcode::Point3& a, const gcode::Point3& b);

// The same total duration, the same position within 1e-5 at 20 001 instants,
// and every block end of `in` at a block end of `out`.
void expect_same_path(const Timeline& in, const Timeline& out);

}  // namespace ivm::test::timeline
