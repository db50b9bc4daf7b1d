// `ivmotion gcode PROGRAM --machine MACHINE.ivm`: every block of a G-code
// program verified on a machine (docs/gcode.md, docs/cli.md).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace ivm::cli {

struct GcodeCommand {
  std::string program_path;
  std::string machine_path;
  std::string json_path;  // "-" for stdout
  std::string plot_path;  // .svg or .png
  std::string emit_dir;   // --emit-spec: one spec file per block
  unsigned threads = 0;   // 0: all cores
  // Per block, as verify's options: 0 for the defaults.
  double resolution = 0;
  std::size_t max_boxes = 0;
  std::vector<std::string> only;  // --only NAME,...
};

// Reads the program (whole, before anything is verified or written: bad
// G-code is exit 3 with nothing written), then verifies its blocks in
// parallel and reports them in program order. Returns the exit code. Throws
// SpecError for a bad machine file, BadOption for a bad option or output.
int run_gcode(const GcodeCommand& command);

}  // namespace ivm::cli
