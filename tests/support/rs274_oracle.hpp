// LinuxCNC's standalone interpreter as the oracle of the G-code reader: the
// machine both are given (tool table and work offsets in inches, exact in
// rs274's 4-decimal output), rs274's canonical calls read back as motions in
// the machine frame, and the block-by-block comparison with the reader's
// pieces (docs/gcode.md, "The oracle test"). Shared by the reader's oracle
// test and the G-code fuzzer.
#pragma once

#include "gcode/reader.hpp"
#include "support/rs274.hpp"

#include <string>
#include <vector>

namespace ivm::test {

// rs274 prints 4 decimals: a printed value is within half a unit of the last
// place, in the program's units (or degrees).
constexpr double kRs274Printed = 0.5e-4 + 1e-9;

// The reader's options for the machine rs274 is given (with or without the
// work offsets G54 .. G59.3), and rs274's tool table and parameter file.
gcode::Options oracle_machine_options(bool with_offsets);
std::string oracle_tool_table();
std::string oracle_var_file(bool with_offsets);

// A motion rs274 printed, in the machine frame in mm (as the reader's pieces).
struct OracleMotion {
  std::string call;  // STRAIGHT_TRAVERSE, STRAIGHT_FEED, ARC_FEED, DWELL
  gcode::Point3 end, centre;
  gcode::Rotary rotary;
  gcode::Plane plane = gcode::Plane::xy;
  int turn = 0;
  double rate = 0;   // the last SET_FEED_RATE, program units (or degrees) per minute
  double scale = 1;  // mm per program unit at the time
  double dwell = 0;
  std::string line;  // as printed, for messages
};

struct OracleRun {
  std::vector<OracleMotion> motions;
  bool ok = false;
  std::string error;  // rs274's message when it stopped on an error
  std::string output;
};

// rs274 on a program file, its canonical calls read back.
OracleRun run_rs274(const std::string& program, bool with_offsets);

// The differences between the reader's pieces and rs274's motions, one
// message each (empty: they agree): the same sequence of calls, end points,
// rotary ends, centres, rotation, plane and feed, within half a unit of the
// fourth decimal; consecutive pieces join exactly.
std::vector<std::string> oracle_differences(const std::string& name, const std::vector<gcode::Piece>& pieces,
                                            const OracleRun& run);

}  // namespace ivm::test
