// `--plot FILE.svg|FILE.png`: each constraint's enclosure along T as a band
// against its limits, with its witnesses, violated time ranges in red and
// undecided ones in grey, drawn by gnuplot (one panel per constraint, of a
// fixed size; two columns from 6 constraints on).
#pragma once

#include "core/problem.hpp"
#include "verifier/verifier.hpp"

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

}  // namespace ivm::cli
