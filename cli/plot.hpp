// `--plot FILE.svg|FILE.png` of verify, optimize and gcode, drawn by gnuplot
// (cli/gnuplot.hpp). verify: each constraint's enclosure along T as a band
// against its limits, with its witnesses, violated time ranges in orange
// (dark red where violated at every instant) and undecided ones in grey (one
// panel per constraint, of a fixed size, its legend right of it; two columns
// from 6 constraints on).
#pragma once

#include "cli/output.hpp"
#include "core/problem.hpp"
#include "optimizer/optimizer.hpp"
#include "verifier/verifier.hpp"

#include <array>
#include <string>

namespace ivm::cli {

// Before the run: throws BadOption("cannot write 'PATH': REASON") unless the
// path ends in .svg or .png and can be written (check_output_path).
void check_plot_path(const std::string& path);

// Computes the enclosure bands and renders them to `path`, whole or not at
// all. gnuplot's script, data and own temporary files live in a private
// temporary directory that is always removed. Throws BadOption when a file
// cannot be written, std::runtime_error when gnuplot fails.
void write_plot(const Problem& problem, const VerifyReport& report, const std::string& path);

// `optimize --plot`: the seed paper's Figure 3 (the objective along T for
// the optimised law and for several fixed values of the free variable, with
// the law's certified bound per step), then per free variable the law inside
// its admissible band. Same rules for files and failures as write_plot.
void write_optimize_plot(const Problem& problem, const opt::OptimizeReport& report, const std::string& path);

// `gcode --plot`: the tool path in two views (XY, XZ), each block coloured
// by its verdict. `paths` holds gnuplot data ("x y z" rows, a blank line
// between blocks) of the safe, violated and unknown blocks, spooled (null or
// empty: none). Same rules for files and failures as write_plot.
void write_toolpath_plot(const std::string& title, const std::array<SpooledOutput*, 3>& paths, const std::string& path);

}  // namespace ivm::cli
