// `--plot FILE.svg|FILE.png` of verify, optimize and gcode, drawn by gnuplot
// (cli/gnuplot.hpp). verify: each constraint's enclosure along T as a band
// against its limits, with its witnesses, violated time ranges in orange
// (dark red where violated at every instant) and undecided ones in grey (one
// panel per constraint, of a fixed size, its legend right of it; two columns
// from 6 constraints on).
#pragma once

#include "cli/output.hpp"
#include "core/problem.hpp"
#include "gcode/reader.hpp"
#include "optimizer/optimizer.hpp"
#include "verifier/verifier.hpp"

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace ivm::cli {

// Before the run: throws BadOption("cannot write 'PATH': REASON") unless the
// path ends in .svg or .png and can be written (check_output_path).
void check_plot_path(const std::string& path);

// Computes the enclosure bands and renders them to `path`, whole or not at
// all. gnuplot's script, data and own temporary files live in a private
// temporary directory that is always removed. Throws BadOption when a file
// cannot be written, std::runtime_error when gnuplot fails.
void write_plot(const Problem& problem, const VerifyReport& report, const std::string& path);

// `optimize --plot`: the seed paper's Figure 3 (the objective's worst case
// over the uncertain values along T, certified per time slice, for the
// optimised law and for several fixed values of the free variable, with the
// law's certified bound per step), then per free variable the law inside its
// admissible band. The worst cases are computed on `threads` threads (0: all
// cores). Same rules for files and failures as write_plot.
void write_optimize_plot(const Problem& problem, const opt::OptimizeReport& report, const std::string& path,
                         unsigned threads);

// `gcode --plot`: the tool path in two views (XY, XZ), each block coloured
// by its verdict, rapids (G0) dashed and thin, feeds (G1, G2, G3) solid; the
// violated program lines labelled with their line number beside their
// path, at most kMaxLineLabels of them (the title says how many more).
// The path is spooled to temporary files as the blocks are reported: a long
// program's path does not fit in memory (100 000 blocks held 120 MB as text).
class ToolpathPlot {
 public:
  static constexpr std::size_t kMaxLineLabels = 20;

  explicit ToolpathPlot(std::string plot_path);
  ~ToolpathPlot();
  ToolpathPlot(const ToolpathPlot&) = delete;
  ToolpathPlot& operator=(const ToolpathPlot&) = delete;

  // A block as it is reported, in program order.
  void add(const gcode::Piece& piece, Verdict verdict);
  // Draws what was added. Same rules for files and failures as write_plot.
  void write(const std::string& title) const;

  // A violated line's label: its text and where it is drawn.
  struct LineLabel {
    std::string file;  // the piece's file ("" for the program)
    std::size_t line = 0;
    std::string text;  // "line 12", or "sub.ngc:12" for a subroutine file's line
    gcode::Point3 at;  // the middle of the line's first violated piece
  };

 private:
  void label(const gcode::Piece& piece, Verdict verdict);

  std::string path_;
  // Per verdict (safe, violated, unknown) and motion (feed, rapid), made on
  // first use; gnuplot data, "x y z" rows, a blank line between blocks.
  std::array<std::unique_ptr<SpooledOutput>, 6> spools_;
  gcode::Point3 lo_{INFINITY, INFINITY, INFINITY}, hi_{-INFINITY, -INFINITY, -INFINITY};  // the path's extent
  std::vector<LineLabel> labels_;
  // Violated lines past the cap. A line counts once per run of its pieces
  // (a canned cycle's moves are one), so a line a loop runs again counts again.
  std::size_t unlabelled_ = 0;
  std::string current_file_;   // the line of the last piece added,
  std::size_t current_line_ = 0;
  bool current_counted_ = false;  // and whether its run was counted violated
};

}  // namespace ivm::cli
