// `ivmotion gcode PROGRAM --machine M --optimize --table FILE.csv --emit OUT.ngc`:
// the law of the spin about the tool axis along a G-code program, block
// after block, written as a table and as a new program (docs/gcode.md, "The
// spin law back into the program").
//
// The law itself is solved stretch by stretch (cli/gcode_stretches.hpp);
// this file reads the program, sets the options and writes the outputs. A
// block that lasts no time keeps the spin it is reached with.
#include "cli/gcode.hpp"

#include "cli/gcode_machine.hpp"
#include "cli/gcode_stretches.hpp"
#include "cli/output.hpp"
#include "cli/verify.hpp"
#include "gcode/block_spec.hpp"
#include "gcode/emit.hpp"
#include "optimizer/optimizer.hpp"
#include "parser/law.hpp"
#include "parser/spec.hpp"  // read_input_file

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace ivm::cli {

namespace {

// Seconds per step of the law when --dt is not given.
constexpr double kDefaultDt = 1.0;

std::string num(double x) { return fmt::format("{:.10g}", x); }

std::string label(const gcode::Piece& p) {
  std::string s = p.source;
  const std::size_t a = s.find_first_not_of(" \t");
  s = a == std::string::npos ? "" : s.substr(a);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.pop_back();
  return fmt::format("line {} ({})", p.line, s);
}

// Appends a block's law (with its notes) to the program's, its times moved
// from the block's own time to the program's (t0 + T, rounded: the
// program's clock is for the table, the emitter and reports). The block's
// closing row is the next block's first (same time and value; that one
// carries the step's bounds), so it is left out unless `closing`. A row
// that the program's clock cannot tell from the previous one (a step of
// nanoseconds after hours of program) replaces it: times must increase.
void append_block_law(Law& program, const Law& block, double t0, bool closing) {
  if (program.names.empty()) {
    program.time_name = block.time_name;
    program.names = block.names;
    program.note_names = block.note_names;
  }
  const std::size_t rows = closing ? block.rows() : block.rows() - 1;
  for (std::size_t r = 0; r < rows; ++r) {
    const Decimal t = shortest_decimal(t0 + block.times[r].nearest);
    if (program.rows() >= 2 && !(t.nearest > program.times.back().nearest)) program.drop_last_row();
    program.add_row(t, block.values[r], r < block.notes.size() ? block.notes[r] : std::vector<std::string>{});
  }
}

}  // namespace

int run_gcode_optimize(const GcodeCommand& command) {
  if (command.table_path.empty() || command.emit_path.empty())
    throw BadOption("--optimize needs --table FILE.csv and --emit OUT.ngc");
  if (!command.plot_path.empty() || !command.emit_dir.empty() || !command.only.empty() || command.resolution > 0 ||
      command.max_boxes > 0)
    throw BadOption("--optimize takes --table, --emit, --dt, --alpha, --max-rate, --threads and --json only");
  if (command.interpreter != "builtin" || !command.ini_path.empty())
    throw BadOption("--optimize reads the program with the built-in reader (it writes it back line for line): "
                    "no --interpreter linuxcnc");
  check_output_path(command.table_path);
  check_output_path(command.emit_path);
  check_output_path(command.json_path);
  refuse_empty_program(command.program_path);
  // The templates with gspin free, one per block shape, bound to each block
  // in turn (as `gcode` verifies): no spec text compiled per block.
  const Machine machine = load_machine(command.machine_path, {}, gcode::Spin::free);
  check_distinct_outputs({{"--table", command.table_path}, {"--emit", command.emit_path}, {"--json", command.json_path}},
                         command_inputs(command, machine_includes(machine)));
  std::vector<gcode::Piece> pieces;
  gcode::Options reader_options;
  try {
    reader_options = program_options(command, machine.reader_options);
    check_program(command.program_path, reader_options);
    pieces = gcode::read_file(command.program_path, reader_options);
    // A program --emit cannot write back (O-words, parameters, G88) is
    // refused now, not after the whole optimisation.
    std::ostream discard(nullptr);  // writes nothing
    gcode::emit_with_spin(command.program_path, reader_options, Law{}, discard);
  } catch (const gcode::GcodeError& e) {
    std::fprintf(stderr, "%s\n", e.format().c_str());
    return kBadInput;
  }
  const double dt = command.dt > 0 ? command.dt : kDefaultDt;
  double program_time = 0, steps = 0;
  for (const gcode::Piece& p : pieces) {
    program_time += p.duration;
    if (p.duration > 0) steps += std::max(1.0, std::ceil(p.duration / dt));
  }
  // Every step is a search and a row of the table: a bound on the work, as
  // in `optimize` (a tiny --dt would otherwise exhaust the memory).
  constexpr double kMaxSteps = 100000;
  if (steps > kMaxSteps)
    throw BadOption(fmt::format("--dt {} makes {} steps over the program's {} s (at most 100000)", num(dt),
                                num(steps), num(program_time)));

  SpinLawOptions options;
  options.base.alpha = command.alpha;
  options.base.max_rate = command.max_rate;
  // No refinement rounds per block: a block is short, its law joins the
  // next one's, and the rounds tripled the time of blocks not decided to
  // alpha (fiveaxis.ngc --dt 4: 1.28 s without, 2.18 s with).
  options.base.refine_rounds = 0;
  options.base.interrupt = WatchInterrupts::flag();
  options.dt = dt;
  options.threads = command.threads ? command.threads : std::max(1u, std::thread::hardware_concurrency());
  const WatchInterrupts watch;

  // The blocks that last some time, on the program's clock.
  std::vector<SpinBlock> timed;
  double clock = 0;
  for (const gcode::Piece& p : pieces) {
    const double t0 = clock;
    clock += p.duration;
    if (!(p.duration > 0)) continue;  // no time: the spin it is reached with
    SpinBlock b;
    b.piece = &p;
    b.t0 = t0;
    b.t1 = clock;
    b.d = gcode::block_duration(p);
    // The steps over the block's time range as bound (T in [0, d.hi]).
    b.steps = static_cast<std::size_t>(std::max(1.0, std::ceil(b.d.hi() / dt)));
    timed.push_back(std::move(b));
  }

  const auto started = std::chrono::steady_clock::now();
  std::optional<ProgressLine> progress_line(std::in_place, "gcode --optimize");
  std::mutex progress_mutex;
  options.progress = [&](double share) {
    const std::lock_guard<std::mutex> lock(progress_mutex);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (progress_line) progress_line->show(share, s, fmt::format("{} blocks", pieces.size()));
  };
  const SpinLaw solved = solve_spin_law(timed, machine.shapes, options);
  {
    const std::lock_guard<std::mutex> lock(progress_mutex);
    progress_line.reset();  // the line ends before the report
  }
  const std::size_t n_solved = std::min(solved.failed, timed.size());
  int code = kSafe;
  std::string failure;
  nlohmann::json failed_block;  // the block the run stopped at, if any
  if (solved.failed != SpinLaw::kNone) {
    const SpinBlock& b = timed[solved.failed];
    const opt::OptimizeReport& r = b.report;
    const bool infeasible = r.outcome == opt::OptimizeReport::Outcome::Infeasible;
    code = infeasible ? kViolated : kUnknown;
    std::string why = r.reason;
    if (infeasible) {
      why = "every value of gspin is excluded by";
      for (const std::string& c : r.excluded_by) why += " " + c;
    }
    // The block's own time, said in the program's.
    const std::string where = r.where.is_empty()        ? std::string()
                              : r.where.is_degenerate() ? fmt::format(" at T = {} s", num(b.t0 + r.where.lo()))
                                                        : fmt::format(" for T in [{}, {}] s", num(b.t0 + r.where.lo()),
                                                                      num(b.t0 + r.where.hi()));
    failure = fmt::format("{}: {}{}: {}", label(*b.piece), infeasible ? "infeasible" : "undecided", where, why);
    failed_block = {{"line", b.piece->line}, {"source", b.piece->source}, {"time", {b.t0, b.t1}},
                    {"outcome", infeasible ? "infeasible" : "undecided"}, {"reason", why}};
  }
  // The table: each block's rows but its closing one, which is the next
  // block's first row; the last block's closing row ends it.
  Law law;
  double peak = -INFINITY;
  nlohmann::json blocks = nlohmann::json::array();
  for (std::size_t k = 0; k < n_solved; ++k) {
    const SpinBlock& b = timed[k];
    // Each law starts where the previous one ends, or the table would join
    // two laws that were not certified together.
    if (k > 0 && b.start != timed[k - 1].end())
      throw std::logic_error(fmt::format("gcode --optimize: the law of line {} starts at gspin = {}, not where the "
                                         "previous one ends ({})", b.piece->line, b.start, timed[k - 1].end()));
    if (b.report.law.values.front()[0].text != b.start)
      throw std::logic_error(fmt::format("gcode --optimize: the law of line {} does not start at its start",
                                         b.piece->line));
    append_block_law(law, opt::law_with_bounds(b.report), b.t0, k + 1 == n_solved);
    peak = std::max(peak, b.report.peak_law);
    nlohmann::json jb = {{"line", b.piece->line}, {"source", b.piece->source}, {"time", {b.t0, b.t1}},
                         {"outcome", "law"}, {"rows", b.report.law.rows()}, {"stretch", b.stretch},
                         {"spin", {b.start, b.end()}}};
    jb["peak_objective"] = std::isfinite(b.report.peak_law) ? nlohmann::json(b.report.peak_law) : nlohmann::json(nullptr);
    blocks.push_back(std::move(jb));
  }
  if (!failed_block.is_null()) blocks.push_back(std::move(failed_block));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  std::string text = fmt::format(
      "{} on {}: {} blocks, program time {} s; optimise gspin block by block, in {} stretch{} (docs/gcode.md)\n",
      command.program_path, command.machine_path, pieces.size(), num(program_time), solved.stretches,
      solved.stretches == 1 ? "" : "es");
  nlohmann::json j = {{"program", command.program_path}, {"machine", command.machine_path},
                      {"stretches", solved.stretches}, {"blocks", blocks}};
  OutputFailures failed;
  if (code == kSafe && law.rows() > 0) {
    const std::string csv = write_law_csv(law);
    std::ostringstream program;
    gcode::EmitStats stats;
    try {
      stats = gcode::emit_with_spin(command.program_path, reader_options, law, program, command.axis_tolerance);
    } catch (const gcode::GcodeError& e) {
      std::fprintf(stderr, "%s\n", e.format().c_str());
      return kBadInput;
    }
    failed.attempt([&] { write_output(command.table_path, csv); });
    failed.attempt([&] { write_output(command.emit_path, program.str()); });
    text += fmt::format("law: {} rows over {} blocks, every block's law certified ({})\n", law.rows(), n_solved,
                        command.table_path);
    if (std::isfinite(peak)) text += fmt::format("peak of the machine's objective: <= {}\n", format_upper(peak, 10));
    text += fmt::format("emitted: {} ({} motion blocks written for {}); verify it with: ivmotion gcode {} --machine {}\n",
                        command.emit_path, stats.sub_blocks, stats.blocks, command.emit_path, command.machine_path);
    j["outcome"] = "law";
    j["rows"] = law.rows();
    j["peak_objective"] = std::isfinite(peak) ? nlohmann::json(peak) : nlohmann::json(nullptr);
    j["table"] = command.table_path;
    j["emitted"] = command.emit_path;
  } else if (code == kSafe) {
    // Nothing to optimise: the spin stays 0 (one row), the program is
    // written back as it is, so that the next step of a script finds both.
    const std::string original = read_input_file(command.program_path);
    failed.attempt([&] { write_output(command.table_path, "T,gspin,objective_bound,best_lower_bound,admissible\n0,0,,,\n"); });
    failed.attempt([&] { write_output(command.emit_path, original); });
    text += fmt::format("no block lasts any time: nothing to optimise; the spin stays 0 ({}), the program is written "
                        "back unchanged ({})\n",
                        command.table_path, command.emit_path);
    j["outcome"] = "empty";
    j["table"] = command.table_path;
    j["emitted"] = command.emit_path;
  } else {
    text += failure + "\nno table and no program written\n";
    j["outcome"] = code == kViolated ? "infeasible" : "undecided";
  }
  text += fmt::format("{:.3g} s\n", seconds);
  j["seconds"] = seconds;
  write_report(command.json_path, j.dump(2) + "\n", text, failed);
  if (const int f = failed.report()) return f;
  return code;
}

}  // namespace ivm::cli
