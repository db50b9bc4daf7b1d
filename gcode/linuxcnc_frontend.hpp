// The LinuxCNC front end: a program read by LinuxCNC's own interpreter (the
// Python module `gcode` of package linuxcnc-uspace, the one LinuxCNC's
// preview uses), run in a process of its own (gcode/linuxcnc_frontend.py,
// built into ivmotion), its motions turned into the same pieces as the
// built-in reader's (docs/gcode.md, "The LinuxCNC front end"). For what the
// built-in reader does not do, above all cutter radius compensation, and
// for LinuxCNC's exact behaviour with a user's ini (subroutine paths,
// remaps, features).
#pragma once

#include "gcode/reader.hpp"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ivm::gcode {

struct FrontendOptions {
  std::string ini;  // the user's LinuxCNC ini, "" for none
  // The Python interpreter that has LinuxCNC's module (Debian's own).
  std::string python = "/usr/bin/python3";
};

// The script the front end runs (gcode/linuxcnc_frontend.py).
extern const char* const kLinuxcncFrontendScript;

// Streams the pieces of a program as LinuxCNC's interpreter runs it, in the
// machine frame of `options` (its tool table, work offsets, G28 / G30
// positions and parameters are handed to LinuxCNC; rates time the pieces as
// the built-in reader does). Memory stays flat: the motions are read from
// the other process as they come. Throws GcodeError for a program LinuxCNC
// refuses (its message, at its line), or when the front end cannot run (no
// LinuxCNC: what to install).
class LinuxcncReader {
 public:
  LinuxcncReader(const std::string& program, const Options& options, const FrontendOptions& frontend);
  ~LinuxcncReader();
  LinuxcncReader(const LinuxcncReader&) = delete;
  LinuxcncReader& operator=(const LinuxcncReader&) = delete;

  std::optional<Piece> next();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// The pieces a motion source gives, whichever reads the program.
class PieceSource {
 public:
  virtual ~PieceSource() = default;
  virtual std::optional<Piece> next() = 0;
};

// The program read by the built-in reader, or by LinuxCNC's (when
// `frontend` is given). Throws GcodeError when the program cannot be opened.
std::unique_ptr<PieceSource> open_program(const std::string& path, const Options& options,
                                          const std::optional<FrontendOptions>& frontend);

}  // namespace ivm::gcode
