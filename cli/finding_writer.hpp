// The two writers of a finding (verifier/finding.hpp): its text and its
// JSON, for every subcommand that reports constraints. `verify` writes each
// finding as its entry of lines (FindingText::entry); `gcode` puts the
// block's findings that fail alike on one line, told with the same phrases
// (cli/gcode_block.cpp). What differs between them is only how times are
// told: the Clock.
//
// Unit tests: tests/verifier/test_finding_writer.cpp.
#pragma once

#include "verifier/finding.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ivm::cli {

// How a report tells the times of a finding. `verify` tells the spec's own
// time ("T = 0.5 s", "T in [0, 0.1] s", [[0, 0.1]]); `gcode` tells shares of
// the block in text ("50% of the block") and the program's time in JSON.
struct Clock {
  std::function<std::string(double)> instant;                              // "T = 0.5 s"
  std::function<std::string(const std::vector<TimeRange>&)> ranges;        // "T in [0, 0.1], [0.3, 0.4] s"
  std::function<nlohmann::json(const std::vector<TimeRange>&)> ranges_json;  // [[0, 0.1], [0.3, 0.4]]
};

// The clock of the spec's time variable: its name and unit, at most four
// ranges shown (then "and N more"), each rounded outward.
Clock spec_clock(const Problem& p);

// Writes the text of findings of runs of one problem (its variables name
// the witness). Phrases start with a blank where they continue a sentence.
class FindingText {
 public:
  FindingText(const Problem& p, Clock clock) : problem_(p), clock_(std::move(clock)) {}

  // `verify`'s entry of a finding: "  NAME  VERDICT  what it found", then
  // for a violation its continuation lines (where, the witness, what is
  // undecided), aligned under the verdict's text. `width` is the name
  // column's width. Ends with a newline.
  std::string entry(const Finding& f, std::size_t width) const;

  // " over its upper bound 0.95 m" for a broken bound; `its` is "its", or
  // "their" for a group of constraints that break the same bound.
  std::string bound_broken(const Finding& f, std::string_view its) const;
  // " by at least 0.0215 m": the certified excess beyond it.
  std::string excess(const Finding& f) const;
  // " at T = 0.5 s": the witness's instant.
  std::string at_witness(const Finding& f) const;
  // "violated somewhere in T in [0.5, 0.6] s" (the ranges that hold a
  // counterexample) and "violated at every instant of ..." (proven ones).
  std::string somewhere(const Finding& f) const;
  std::string everywhere(const Finding& f) const;
  // "undecided for T in [0.5, 0.6] s", "undecided" when no range is left.
  std::string undecided(const Finding& f) const;

  // The budget note: " (box budget of 3000 exhausted: raise --max-boxes)",
  // or " (mapping of the violated ranges stopped at its budget)", or "".
  // Without the box count (Budget::Shared) for a line that several
  // constraints share, each with its own budget.
  enum class Budget { Own, Shared };
  std::string budget_note(const Finding& f, Budget budget = Budget::Own) const;

 private:
  std::string failure(const Finding& f) const;
  std::string safe(const Finding& f) const;
  std::string limits(const Finding& f) const;
  std::string witness(const Finding& f) const;

  const Problem& problem_;
  Clock clock_;
};

// What the JSON of a constraint holds: `gcode` (Brief) its verdict, range,
// unit, the bound broken and the time ranges; `verify` (Run) also the run's
// details: boxes and budget, the constraint's text, the witness, the margin.
enum class JsonDetail { Brief, Run };

// The JSON object of a finding (docs/cli.md lists its fields).
nlohmann::json finding_json(const Problem& p, const Finding& f, const Clock& clock, JsonDetail detail);

// "upper" / "lower", as the JSON names a side.
const char* side_name(Side side) noexcept;

}  // namespace ivm::cli
