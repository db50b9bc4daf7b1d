// What the plots of every subcommand share (cli/plot.hpp): a private
// temporary directory for gnuplot's script and data, the pieces of a script
// (terminal, plot command, quoting) and the run of gnuplot that turns it
// into the picture, written whole or not at all.
#pragma once

#include "cli/output.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace ivm::cli::gnuplot {

// Fixed panel size (pixels): a plot of 20 constraints is as legible as one of 1.
constexpr int kPanelHeight = 320;
constexpr int kPanelWidthOneColumn = 960, kPanelWidthTwoColumns = 720;

bool ends_with(const std::string& s, const std::string& suffix);

// gnuplot string literal (single quotes: no escapes but '' for ').
std::string quoted(const std::string& s);

// A double as gnuplot reads it back exactly.
std::string num(double x);

// A private temporary directory (under $TMPDIR), removed with everything in
// it when the object dies.
class PrivateDir {
 public:
  explicit PrivateDir(const std::string& for_path);
  ~PrivateDir();
  PrivateDir(const PrivateDir&) = delete;
  PrivateDir& operator=(const PrivateDir&) = delete;
  const std::filesystem::path& path() const { return dir_; }

 private:
  std::filesystem::path dir_;
};

// A file of the private directory. A failure is a failure to write the plot
// (the disk is full, the file size limit is reached): bad output.
void write_private(const std::filesystem::path& file, const std::string& content, const std::string& for_path);

// The terminal lines of a picture of `width` x `height` pixels, on stdout.
std::string terminal(bool svg, int width, int height);

// One `plot` command of the items, a line each.
std::string plot_command(const std::vector<std::string>& items);

// Ends the multiplot, runs gnuplot on the script and writes the picture to
// `path` whole.
void render(const PrivateDir& dir, std::string script, const HoldSignals& hold, const std::string& path);

}  // namespace ivm::cli::gnuplot
