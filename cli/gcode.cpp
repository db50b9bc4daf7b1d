#include "cli/gcode.hpp"

#include "cli/gcode_block.hpp"
#include "cli/gcode_machine.hpp"

#include "cli/check.hpp"
#include "cli/json.hpp"
#include "cli/output.hpp"
#include "cli/plot.hpp"
#include "cli/units.hpp"
#include "cli/verify.hpp"
#include "gcode/block_spec.hpp"
#include "gcode/linuxcnc_files.hpp"
#include "gcode/reader.hpp"
#include "parser/spec.hpp"
#include "verifier/finding.hpp"
#include "verifier/verifier.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

namespace ivm::cli {

namespace {

namespace fs = std::filesystem;
using gcode::Piece;
using gcode::Shape;

// Blocks read ahead per worker thread: enough to keep the threads busy
// between two reports, few enough that memory stays flat.
constexpr std::size_t kBlocksPerWorker = 64;

std::string num(double x) { return fmt::format("{:.10g}", x); }

// ---- the run ------------------------------------------------------------------------

// Counts and outputs of the blocks reported so far. The text report's lines
// go out as the blocks are reported (nothing of them is kept: memory stays
// flat however many blocks fail).
struct Tally {
  std::size_t safe = 0, violated = 0, unknown = 0;
  bool text = true;  // to stdout (not with --json -)
  std::size_t json_blocks = 0;
  std::unique_ptr<ToolpathPlot> plot;  // with --plot
  // --emit-spec: the blocks of each line so far, by file (a loop runs a line
  // again, a cycle makes several blocks of it).
  std::map<std::pair<std::string, std::size_t>, std::size_t> on_line;
  Verdict verdict() const { return verdict_of(violated > 0, unknown > 0); }
};

// One line of JSON. A comment of the program may hold bytes that are not
// UTF-8 (the reader keeps them): they become U+FFFD instead of an error.
std::string json_text(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

// The spec file of a line's k-th block (k from 1): line_NNNNN.ivm for its
// first, line_NNNNN_K.ivm for the others (a dwell and a move on one line,
// the motions of a canned cycle, a line a loop runs again); a subroutine
// file's lines have its name in front: STEM_line_NNNNN.ivm.
std::string emitted_name(const std::string& file, std::size_t line, std::size_t k) {
  const std::string stem = file.empty() ? "" : fs::path(file).stem().string() + "_";
  return k <= 1 ? fmt::format("{}line_{:05}.ivm", stem, line) : fmt::format("{}line_{:05}_{}.ivm", stem, line, k);
}

// The whole program read once before anything is verified: bad G-code is
// found before any output. Returns the number of blocks and the program's
// time.
struct ProgramSize {
  std::size_t blocks = 0;
  double seconds = 0;
};
// More motions than this are no program to verify block by block (a loop
// that runs without end makes them without end).
constexpr std::size_t kMaxBlocks = 100000000;

ProgramSize count_blocks(const std::string& path, const gcode::Options& options,
                         const std::optional<gcode::FrontendOptions>& frontend) {
  const std::unique_ptr<gcode::PieceSource> source = gcode::open_program(path, options, frontend);
  std::size_t n = 0;
  double clock = 0;
  while (const std::optional<Piece> piece = source->next()) {
    // Numbers the reader accepts may still overflow a path length or a time
    // (X1e300): no spec can be written for such a block.
    clock += piece->duration;
    const Interval d = gcode::block_duration(*piece);
    bool finite = std::isfinite(clock) && d.is_bounded() && d.lo() > 0;
    for (const double x : gcode::block_parameters(*piece)) finite &= std::isfinite(x);
    // At the block's line, in the file it was read from.
    const std::string& file = piece->file.empty() ? path : piece->file;
    const std::size_t column = gcode::first_word_column(piece->source);
    if (!finite)
      throw gcode::GcodeError(file, piece->line, column, "a number too large: the block's path or time overflows");
    if (++n > kMaxBlocks)
      throw gcode::GcodeError(file, piece->line, column,
                              "more than 100 million motions: not a program to verify block by block");
  }
  return {n, clock};
}

// Verifies the blocks of `batch` on `workers` threads, each with its own
// copy of the machine's templates.
void verify_batch(std::vector<Block>& batch, std::vector<BlockOutcome>& outcomes,
                  std::vector<std::array<ShapeModel, gcode::kShapes>>& workers, const VerifyOptions& options) {
  outcomes.assign(batch.size(), {});
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&](std::array<ShapeModel, gcode::kShapes>& shapes) {
    try {
      for (std::size_t k; (k = next.fetch_add(1)) < batch.size();) {
        if (options.interrupt && options.interrupt->load()) {
          outcomes[k].interrupted = true;  // Ctrl-C: the rest of the batch is not verified
          continue;
        }
        outcomes[k] = verify_block(shapes[static_cast<std::size_t>(gcode::shape_of(batch[k].piece))], batch[k], options);
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next.store(batch.size());
    }
  };
  const std::size_t n_threads = std::min(workers.size(), batch.size());
  std::vector<std::thread> threads;
  for (std::size_t w = 1; w < n_threads; ++w) threads.emplace_back(work, std::ref(workers[w]));
  work(workers[0]);
  for (std::thread& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
}

void report_block(const Block& b, const BlockOutcome& o, Tally& tally, SpooledOutput& json, const GcodeCommand& command,
                  const Machine& machine) {
  (o.verdict == Verdict::Safe ? tally.safe : o.verdict == Verdict::Violated ? tally.violated : tally.unknown)++;
  if (tally.text)
    for (const std::string& line : o.lines) std::printf("%s\n", line.c_str());
  if (!command.json_path.empty()) json.append((tally.json_blocks++ ? ",\n" : "") + json_text(o.json));
  if (tally.plot) tally.plot->add(b.piece, o.verdict);
  if (!command.emit_dir.empty())
    write_output(b.spec, gcode::block_spec(b.piece, machine.path));
}

void prepare_emit_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw BadOption("--emit-spec: cannot create the directory '" + dir + "'");
  check_output_path((fs::path(dir) / "line_00001.ivm").string());
}

}  // namespace

// The program and the machine's files, for check_distinct_outputs.
std::vector<std::pair<std::string, std::string>> gcode_inputs(const std::string& program,
                                                              const std::vector<std::string>& machine_files) {
  auto inputs = source_inputs(machine_files, "the machine file");
  inputs.emplace_back("the program", program);
  return inputs;
}

void refuse_empty_program(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return;  // the reader says why it cannot read it
  std::ifstream in(path, std::ios::binary);
  if (!in) return;
  for (char c; in.get(c);)
    if (c != ' ' && c != '\t' && c != '\r' && c != '\n') return;
  throw BadOption(path + " is empty: no G-code to verify");
}

std::size_t check_program(const std::string& path, const gcode::Options& options,
                          const std::optional<gcode::FrontendOptions>& frontend) {
  return count_blocks(path, options, frontend).blocks;
}

std::optional<gcode::FrontendOptions> frontend_of(const GcodeCommand& command) {
  if (command.interpreter != "linuxcnc") {
    if (!command.ini_path.empty()) throw BadOption("--ini is for --interpreter linuxcnc");
    return std::nullopt;
  }
  gcode::FrontendOptions f;
  if (!command.ini_path.empty()) {
    read_input_file(command.ini_path);  // a missing ini is "PATH: error: ..."
    f.ini = command.ini_path;
  }
  if (const char* python = std::getenv("IVM_PYTHON"); python && *python) f.python = python;
  return f;
}

namespace {

// The reader's options of the command, or exit 3 (a bad tool table or
// parameter file is bad input, with its file:line).
std::optional<gcode::Options> command_options(const GcodeCommand& command, const gcode::Options& machine) {
  try {
    return program_options(command, machine);
  } catch (const gcode::GcodeError& e) {
    std::fprintf(stderr, "%s\n", e.format().c_str());
    return std::nullopt;
  }
}

}  // namespace

std::vector<std::pair<std::string, std::string>> command_inputs(const GcodeCommand& command,
                                                                const std::vector<std::string>& machine_files) {
  auto inputs = gcode_inputs(command.program_path, machine_files);
  if (!command.tool_table_path.empty()) inputs.emplace_back("the tool table", command.tool_table_path);
  if (!command.var_file_path.empty()) inputs.emplace_back("the parameter file", command.var_file_path);
  return inputs;
}

int run_gcode(const GcodeCommand& command) {
  if (command.optimize) return run_gcode_optimize(command);
  check_output_path(command.json_path);  // before the run, not after
  if (!command.plot_path.empty()) check_plot_path(command.plot_path);
  refuse_empty_program(command.program_path);
  const Machine machine = load_machine(command.machine_path, command.only);
  check_distinct_outputs({{"--json", command.json_path}, {"--plot", command.plot_path}},
                         command_inputs(command, machine_includes(machine)));
  const std::optional<gcode::Options> reader_options = command_options(command, machine.reader_options);
  if (!reader_options) return kBadInput;
  const std::optional<gcode::FrontendOptions> frontend = frontend_of(command);
  ProgramSize size;
  try {
    size = count_blocks(command.program_path, *reader_options, frontend);
  } catch (const gcode::GcodeError& e) {
    std::fprintf(stderr, "%s\n", e.format().c_str());
    return kBadInput;
  }
  if (!command.emit_dir.empty()) prepare_emit_dir(command.emit_dir);

  const unsigned n_workers = command.threads ? command.threads : std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::array<ShapeModel, gcode::kShapes>> workers(n_workers, machine.shapes);
  VerifyOptions options;
  options.threads = 1;  // the blocks are the parallel tasks
  options.resolution = command.resolution;
  options.max_boxes_per_constraint = command.max_boxes;
  options.interrupt = WatchInterrupts::flag();
  const WatchInterrupts watch;

  const auto start = std::chrono::steady_clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  std::unique_ptr<gcode::PieceSource> reader;
  try {
    reader = gcode::open_program(command.program_path, *reader_options, frontend);
  } catch (const gcode::GcodeError& e) {
    std::fprintf(stderr, "%s\n", e.format().c_str());
    return kBadInput;
  }
  Tally tally;
  tally.text = command.json_path != "-";
  if (tally.text)
    std::printf("%s on %s: %zu blocks, program time %s s\n", command.program_path.c_str(),
                command.machine_path.c_str(), size.blocks, num(size.seconds).c_str());
  if (!command.plot_path.empty()) tally.plot = std::make_unique<ToolpathPlot>(command.plot_path);
  // The JSON report: the blocks as they are reported, the summary last.
  SpooledOutput json(command.json_path);
  json.append("{\"blocks\": [\n");
  double clock = 0;  // program time at the next block's start
  std::size_t done = 0;
  bool interrupted = false;
  std::vector<Block> batch;
  std::vector<BlockOutcome> outcomes;
  {
    ProgressLine progress("gcode");
    while (!interrupted) {
      batch.clear();
      while (batch.size() < kBlocksPerWorker * n_workers) {
        std::optional<Piece> piece = reader->next();
        if (!piece) break;
        Block b{std::move(*piece), clock, {}, {}};
        clock += b.piece.duration;
        b.d = gcode::block_duration(b.piece);
        if (!command.emit_dir.empty()) {
          const std::size_t k = ++tally.on_line[{b.piece.file, b.piece.line}];
          b.spec = (fs::path(command.emit_dir) / emitted_name(b.piece.file, b.piece.line, k)).string();
        }
        batch.push_back(std::move(b));
      }
      if (batch.empty()) break;
      verify_batch(batch, outcomes, workers, options);
      // The blocks in program order up to the first one Ctrl-C cut short;
      // that one and the rest are "not verified", not hundreds of lines of
      // "undecided".
      std::size_t reported = 0;
      while (reported < batch.size() && !outcomes[reported].interrupted) {
        report_block(batch[reported], outcomes[reported], tally, json, command, machine);
        ++reported;
      }
      std::fflush(stdout);
      done += reported;
      interrupted = reported < batch.size() || WatchInterrupts::flag()->load();
      progress.show(size.blocks ? static_cast<double>(done) / static_cast<double>(size.blocks) : 1.0, seconds(),
                    fmt::format("{} of {} blocks", done, size.blocks));
    }
  }
  const std::size_t unverified = size.blocks - done;
  // Blocks not verified are undecided (a violation found still settles it).
  const Verdict verdict = verdict_of(tally.violated > 0, tally.unknown > 0 || unverified > 0);
  const double elapsed = seconds();

  const std::string text =
      fmt::format("verdict: {} ({} blocks: {} safe, {} violated, {} unknown{}); {:.3g} s\n", verdict_name(verdict),
                  size.blocks, tally.safe, tally.violated, tally.unknown,
                  unverified ? fmt::format(", {} not verified (interrupted)", unverified) : std::string(), elapsed);
  OutputFailures failed;
  if (!command.json_path.empty()) {
    nlohmann::json summary = {{"program", command.program_path}, {"machine", command.machine_path},
                              {"verdict", verdict_name(verdict)}, {"blocks", size.blocks},
                              {"safe", tally.safe}, {"violated", tally.violated}, {"unknown", tally.unknown},
                              {"not_verified", unverified}, {"program_time", clock}, {"seconds", elapsed}};
    json.append("\n],\n\"summary\": " + json_text(summary) + "}\n");
    if (command.json_path == "-")
      json.publish();
    else
      failed.attempt([&] { json.publish(); });
  }
  if (tally.text) std::fputs(text.c_str(), stdout);
  if (tally.plot) failed.attempt([&] { tally.plot->write(command.program_path + " on " + command.machine_path); });
  if (const int code = failed.report()) return code;
  switch (verdict) {
    case Verdict::Safe: return kSafe;
    case Verdict::Violated: return kViolated;
    case Verdict::Unknown: return kUnknown;
  }
  return kInternal;
}

}  // namespace ivm::cli
