// `ivmotion gcode PROGRAM --machine MACHINE.ivm`: every block of a G-code
// program verified on a machine (docs/gcode.md, docs/cli.md).
#pragma once

#include "gcode/linuxcnc_frontend.hpp"
#include "gcode/reader.hpp"

#include <cstddef>
#include <optional>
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

  // What a LinuxCNC machine keeps beside its programs (gcode/linuxcnc_files.hpp).
  std::string tool_table_path;         // --tool-table FILE.tbl
  std::string tool_table_units = "mm";  // --tool-table-units mm|in
  std::string var_file_path;           // --var-file FILE.var
  std::string var_file_units = "mm";   // --var-file-units mm|in
  std::vector<std::string> subroutine_path;  // --subroutine-path DIR (repeatable)
  // --interpreter builtin|linuxcnc: who reads the program (the built-in
  // reader, or LinuxCNC's own interpreter, gcode/linuxcnc_frontend.hpp),
  // --ini FILE the user's LinuxCNC ini for the latter.
  std::string interpreter = "builtin";
  std::string ini_path;

  // --optimize: the law of the spin gspin along the program, block after
  // block, written as a table and as a new program (cli/gcode_optimize.cpp).
  bool optimize = false;
  std::string table_path;  // --table FILE.csv
  std::string emit_path;   // --emit OUT.ngc
  double dt = 0;           // --dt: seconds per step (0: the default)
  double alpha = 0;        // --alpha, --max-rate: as ivmotion optimize
  double max_rate = 0;
  // --axis-tolerance: degrees the tool axis of the program written back may
  // leave the program's (gcode/emit.hpp).
  double axis_tolerance = 0.01;
};

// Reads the program (whole, before anything is verified or written: bad
// G-code is exit 3 with nothing written), then verifies its blocks in
// parallel and reports them in program order. Returns the exit code. Throws
// SpecError for a bad machine file, BadOption for a bad option or output.
int run_gcode(const GcodeCommand& command);

// The reader's options of a command: the machine's, then its tool table and
// parameter files and its subroutine path. Throws GcodeError for a bad file.
gcode::Options program_options(const GcodeCommand& command, gcode::Options machine);
// The program and the machine's files as inputs of check_distinct_outputs.
std::vector<std::pair<std::string, std::string>> gcode_inputs(const std::string& program,
                                                              const std::vector<std::string>& machine_files);
// gcode_inputs with the command's tool table and parameter file.
std::vector<std::pair<std::string, std::string>> command_inputs(const GcodeCommand& command,
                                                                const std::vector<std::string>& machine_files);
// The front end of the command: nothing for the built-in reader.
std::optional<gcode::FrontendOptions> frontend_of(const GcodeCommand& command);
// The program read whole, as run_gcode does before anything else: throws
// GcodeError for bad G-code (or a block whose numbers overflow). Returns its
// number of blocks.
// A program file with nothing but blanks is bad input (BadOption): there is
// nothing to verify, and a safe verdict would mislead.
void refuse_empty_program(const std::string& path);

std::size_t check_program(const std::string& path, const gcode::Options& options,
                          const std::optional<gcode::FrontendOptions>& frontend = std::nullopt);

// `ivmotion gcode --optimize` (docs/gcode.md, "The spin law back into the
// program"): exit 0 with the table and the program written, 1 infeasible,
// 2 undecided (naming the program line), 3 bad input.
int run_gcode_optimize(const GcodeCommand& command);

}  // namespace ivm::cli
