// The files a LinuxCNC machine keeps beside its programs, read into the
// reader's Options: the tool table (FILE.tbl) and the parameter file
// (FILE.var, the persistent numbered parameters: work offsets, G28 / G30
// positions, G92 offsets, the coordinate system in use).
#pragma once

#include "gcode/reader.hpp"

#include <string>

namespace ivm::gcode {

// A tool table as LinuxCNC writes it: one tool a line, `T1 P1 Z1.5 D0.25
// ;comment`, the letters in any order (T the tool, P its pocket, Z its
// length, D its diameter; X Y A B C U V W I J Q, offsets LinuxCNC uses on
// other machines, are read and not used), lengths in `mm_per_unit` mm (1,
// or 25.4 for a table in inches). Its tools replace the ones of `options`
// with the same number. Throws GcodeError(path, line, column, ...) for bad input.
void read_tool_table(const std::string& path, double mm_per_unit, Options& options);

// A parameter file: `NUMBER VALUE` a line (blank lines allowed), lengths in
// `mm_per_unit` mm (the machine's units). Throws GcodeError for bad input.
void read_var_file(const std::string& path, double mm_per_unit, Options& options);

}  // namespace ivm::gcode
