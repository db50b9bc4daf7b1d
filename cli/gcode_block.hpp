// One block of `ivmotion gcode`: its piece verified on the machine's
// template of its shape, and what the report says of it (one text line per
// group of constraints that fail alike, and its JSON).
#pragma once

#include "cli/gcode_machine.hpp"
#include "gcode/reader.hpp"
#include "verifier/verifier.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace ivm::cli {

// A block: its piece, where it starts in the program's clock (for reports
// only: its spec runs on its own time T in [0, d]), and its duration d.
struct Block {
  gcode::Piece piece;
  double t0 = 0;     // program time at its start, s
  Interval d;        // gcode::block_duration: its own time range is [0, d]
  std::string spec;  // --emit-spec: the file its spec is written to
  bool lasts() const { return piece.duration > 0; }
  double t1() const { return t0 + piece.duration; }  // the program time at its end, for reports
};

struct BlockOutcome {
  Verdict verdict = Verdict::Safe;
  // Ctrl-C cut its verification short (and found no violation): the block
  // is not verified, and not reported as undecided.
  bool interrupted = false;
  std::vector<std::string> lines;  // the text report's lines, with the block's label
  nlohmann::json json;
};

// Verifies the block on its shape's template (which it fills in).
BlockOutcome verify_block(ShapeModel& m, const Block& b, const VerifyOptions& options);

// "line 138 (N1340 G0 Z240.0)", or "sub.ngc:12 (G1 X1) called from line 40":
// where a block was written, its text with runs of blanks outside comments
// made one.
std::string block_label(const gcode::Piece& p);

const char* kind_name(gcode::Kind k);

}  // namespace ivm::cli
