// Output files are written whole or not at all: to a temporary file in the
// same directory, then renamed over the target. Their paths are checked
// before the run, and a write that fails after the run never stops the other
// outputs (docs/verifier.md, "Output files").
#pragma once

#include "cli/time_left.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace ivm::cli {

// Exit codes of every subcommand (SPEC.md section 3).
enum ExitCode : int { kSafe = 0, kViolated = 1, kUnknown = 2, kBadInput = 3, kInternal = 4 };

// Throws BadOption("cannot write 'PATH': REASON") unless `path` can be
// written: its directory exists and is writable, and it is not a directory.
// "" (no output) and "-" (stdout) always pass.
void check_output_path(const std::string& path);

// Throws BadOption("OPTION1 and OPTION2 name the same file") when two of the
// outputs (option, path) are one file: only the last written would be left.
// Empty paths and "-" are skipped. `inputs` are files that are read (the
// program, the spec): an output onto one of them is refused likewise.
void check_distinct_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                            const std::vector<std::pair<std::string, std::string>>& inputs = {});

// The inputs of a compiled spec for check_distinct_outputs: `what` for its
// file, "a file that WHAT includes" for the others.
std::vector<std::pair<std::string, std::string>> source_inputs(const std::vector<std::string>& sources,
                                                               const std::string& what);

// Writes `content` to `path` atomically; "-" means stdout. Throws BadOption
// ("cannot write 'PATH': REASON") on failure, and then leaves the previous
// file as it was and no temporary file behind. An existing target that is not
// a regular file (/dev/null, a FIFO) is written in place.
void write_output(const std::string& path, const std::string& content);

// An output too large to hold in memory (the JSON report of a long G-code
// program): appended to a private temporary file during the run, then
// written to `path` whole by publish() (as write_output, "-" for stdout).
// "" is no output: nothing is kept. An append that fails (disk full) makes
// publish throw BadOption; the target is then left as it was.
class SpooledOutput {
 public:
  explicit SpooledOutput(std::string path);
  ~SpooledOutput();
  SpooledOutput(const SpooledOutput&) = delete;
  SpooledOutput& operator=(const SpooledOutput&) = delete;
  void append(const std::string& text);
  void publish();
  // The same, to another file than the one it was made for (a plot's data
  // file in its private directory).
  void publish_to(const std::string& path);
  bool empty() const { return bytes_ == 0; }

 private:
  std::string path_;
  std::FILE* spool_ = nullptr;
  int failed_ = 0;
  std::size_t bytes_ = 0;
};

// SIGINT, SIGTERM, SIGHUP and SIGQUIT are held while an object lives (and
// delivered when it dies), so that no temporary file outlives an interrupt.
// `previous()` is the mask to give a child process.
class HoldSignals {
 public:
  HoldSignals();
  ~HoldSignals();
  HoldSignals(const HoldSignals&) = delete;
  HoldSignals& operator=(const HoldSignals&) = delete;
  const sigset_t& previous() const { return old_; }

 private:
  sigset_t old_;
};

// The outputs written after a run: a failure is recorded and the next output
// is still written. report() prints each failure (one line, on stderr) and
// returns the exit code they call for: 0 if none, kInternal if some output
// failed for an internal reason (gnuplot itself), else kBadInput.
// Ctrl-C while an object lives sets its flag (the run then stops and reports
// what it has proven) instead of killing the process; the default action is
// back when it dies.
class WatchInterrupts {
 public:
  WatchInterrupts();
  ~WatchInterrupts();
  WatchInterrupts(const WatchInterrupts&) = delete;
  WatchInterrupts& operator=(const WatchInterrupts&) = delete;
  static const std::atomic<bool>* flag();
};

// The progress line of a long run on stderr: nothing in the first second,
// then, on a terminal, one line rewritten in place (on a pipe, one line every
// 5 s), with an estimate of the time left from the share done so far:
// "COMMAND: 12.5% decided, DETAIL, 3.2 s, about 22 s left".
class ProgressLine {
 public:
  explicit ProgressLine(std::string command);
  ~ProgressLine();  // ends the line on a terminal
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  void show(double fraction_done, double seconds, const std::string& detail);

 private:
  std::string command_;
  bool tty_ = false;
  bool printed_ = false;
  double last_ = 0;
  TimeLeft left_;
};

class OutputFailures {
 public:
  void attempt(const std::function<void()>& write) noexcept;
  int report() const;

 private:
  std::vector<std::pair<int, std::string>> failures_;
};

// A command's report: with `--json -` the JSON on stdout instead of the text;
// otherwise the JSON written to its file (if any; a failure goes to `failed`)
// and the text on stdout.
void write_report(const std::string& json_path, const std::string& json, const std::string& text,
                  OutputFailures& failed);

}  // namespace ivm::cli
