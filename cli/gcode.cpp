#include "cli/gcode.hpp"

#include "cli/check.hpp"
#include "cli/json.hpp"
#include "cli/output.hpp"
#include "cli/plot.hpp"
#include "cli/units.hpp"
#include "cli/verify.hpp"
#include "gcode/block_spec.hpp"
#include "gcode/reader.hpp"
#include "parser/spec.hpp"
#include "verifier/verifier.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <numbers>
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
// Points per full turn of an arc in the tool path plot (a picture, not a proof).
constexpr double kArcPlotPointsPerTurn = 72;
// The tool table the machine may give: machine_tool_table_1 .. this.
constexpr int kToolTableSize = 99;

std::string num(double x) { return fmt::format("{:.10g}", x); }

const char* kind_name(gcode::Kind k) {
  switch (k) {
    case gcode::Kind::traverse: return "traverse";
    case gcode::Kind::feed_line: return "feed_line";
    case gcode::Kind::arc: return "arc";
    case gcode::Kind::dwell: return "dwell";
  }
  return "?";
}

std::string trimmed(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r\f\v");
  if (a == std::string::npos) return {};
  return s.substr(a, s.find_last_not_of(" \t\r\f\v") - a + 1);
}

// ---- the machine: a template Problem per block shape -------------------------

// A compiled template and where its parameters and time are.
struct ShapeModel {
  Problem problem;
  std::vector<std::size_t> params;  // indices in problem.vars, in parameter_names order
  std::size_t duration = 0;         // gcode_d
};

struct Machine {
  std::string path;  // absolute
  std::array<ShapeModel, gcode::kShapes> shapes;
  gcode::Options reader_options;
};

ShapeModel compile_shape(Shape shape, const std::string& machine_path, const std::vector<std::string>& only) {
  ShapeModel m{compile_spec(gcode::block_template(shape, machine_path), machine_path + " (block template)"), {}, 0};
  auto index = [&](const std::string& name) {
    const int i = m.problem.find_var("gcode_" + name);
    if (i < 0) throw std::logic_error("block template without parameter gcode_" + name);
    return static_cast<std::size_t>(i);
  };
  for (const std::string& name : gcode::parameter_names(shape)) m.params.push_back(index(name));
  m.duration = index(gcode::kDurationName);
  if (m.problem.vars[m.problem.time_var].name != gcode::kTimeName)
    throw BadOption("machine file " + machine_path + " declares its own time: the block spec gives T");
  if (!only.empty()) select_constraints(m.problem, only);
  return m;
}

// A number of the machine file for the reader (rates, tool lengths,
// offsets), or nothing when the machine does not define it: the midpoint of
// its enclosure, which must be finite (and > 0 when `positive`). The reader
// takes doubles: these numbers define the program's path and times, the
// proof is then about that path.
std::optional<double> machine_number(const Problem& p, const std::string& name, const std::string& machine,
                                     bool positive) {
  Interval x;
  try {
    x = p.enclose_constant(name);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
  if (x.is_empty() || !std::isfinite(x.lo()) || !std::isfinite(x.hi()) || (positive && !(x.lo() > 0)))
    throw BadOption("machine file " + machine + ": " + name + " must be a finite number" + (positive ? " > 0" : ""));
  return x.mid();
}

// The names of the work offsets' systems, in Options::work_offsets' order.
constexpr const char* kWorkSystems[9] = {"g54", "g55", "g56", "g57", "g58", "g59", "g59_1", "g59_2", "g59_3"};

// machine_g55_x .. machine_g55_c (mm, degrees), each 0 when not defined.
gcode::WorkOffset work_offset(const Problem& p, const std::string& system, const std::string& machine) {
  auto get = [&](const char* axis) {
    return machine_number(p, "machine_" + system + "_" + axis, machine, false).value_or(0.0);
  };
  gcode::WorkOffset o;
  o.linear = {get("x"), get("y"), get("z")};
  o.rotary = {get("a"), get("b"), get("c")};
  return o;
}

Machine load_machine(const std::string& path, const std::vector<std::string>& only) {
  read_input_file(path);  // a missing file is "PATH: error: ..." on its own
  Machine m;
  m.path = fs::absolute(path).lexically_normal().string();
  if (m.path.find_first_of("\"\n") != std::string::npos)
    throw BadOption("machine file '" + path + "': a path with a double quote cannot be included in a block spec");
  for (std::size_t s = 0; s < gcode::kShapes; ++s) m.shapes[s] = compile_shape(static_cast<Shape>(s), m.path, only);
  const Problem& p = m.shapes[0].problem;
  auto rate = [&](const char* name) {
    const auto x = machine_number(p, name, path, true);
    if (!x) throw BadOption("machine file " + path + " defines no constant " + name + " (docs/gcode.md, \"Machine files\")");
    return *x;
  };
  m.reader_options.rapid_feed = rate("machine_rapid_feed");
  m.reader_options.rapid_rotary_feed = rate("machine_rapid_rotary_feed");
  for (int tool = 1; tool <= kToolTableSize; ++tool)
    if (const auto length = machine_number(p, fmt::format("machine_tool_table_{}", tool), path, false))
      m.reader_options.tool_lengths[tool] = *length;
  for (std::size_t k = 0; k < std::size(kWorkSystems); ++k)
    m.reader_options.work_offsets[k] = work_offset(p, kWorkSystems[k], path);
  return m;
}

// The files a machine's block specs read besides their template: the
// machine file and what it includes.
std::vector<std::string> machine_includes(const Machine& m) {
  const std::vector<std::string>& s = m.shapes[0].problem.sources;
  return std::vector<std::string>(s.begin() + (s.empty() ? 0 : 1), s.end());
}

// ---- one block ----------------------------------------------------------------

// A block: its piece, where it starts in the program's clock (for reports
// only: its spec runs on its own time T in [0, d]), and its duration d.
struct Block {
  Piece piece;
  double t0 = 0;  // program time at its start, s
  Interval d;     // gcode::block_duration: its own time range is [0, d]
  std::string spec;  // --emit-spec: the file its spec is written to
  bool lasts() const { return piece.duration > 0; }
  // The program time at its end, for reports.
  double t1() const { return t0 + piece.duration; }
};

// Program time of the block's own instants, rounded outward (reports only).
TimeRange program_time(const Block& b, const TimeRange& local) {
  RoundingUpward up;
  return {-(-b.t0 - local.lo), b.t0 + local.hi};
}

struct BlockOutcome {
  Verdict verdict = Verdict::Safe;
  std::vector<std::string> findings;  // what is not safe, one phrase per constraint
  nlohmann::json json;
};

// A share of the block in percent, with the digits that tell `lo` from `hi`.
std::pair<std::string, std::string> percents(double lo, double hi) {
  std::string a, b;
  for (int digits = 3; digits <= 9 && a == b; ++digits) {
    a = fmt::format("{:.{}g}%", lo, digits);
    b = fmt::format("{:.{}g}%", hi, digits);
  }
  return {a, b};
}

// "30% to 41% of the block" for time ranges of the block.
std::string share_of_block(const Block& b, const std::vector<TimeRange>& ranges) {
  if (!b.lasts()) return "at the block's instant";
  auto share = [&](double t) { return std::clamp(100 * t / b.d.mid(), 0.0, 100.0); };
  std::string s;
  const std::size_t shown = std::min<std::size_t>(ranges.size(), 3);
  for (std::size_t i = 0; i < shown; ++i) {
    const auto [lo, hi] = percents(share(ranges[i].lo), share(ranges[i].hi));
    s += (i ? ", " : "") + (lo == hi ? lo : lo + " to " + hi);
  }
  if (ranges.size() > shown) s += fmt::format(" (and {} more ranges)", ranges.size() - shown);
  return s + " of the block";
}

std::string violation_phrase(const Problem& p, const Constraint& c, const ConstraintReport& r, const Block& b) {
  const std::string cu = in_unit(c.unit);
  std::string s = r.name;
  if (r.witness && r.witness->undefined) {
    s += " undefined";
  } else if (r.broken_bound != 0 && r.witness) {
    const bool upper = r.broken_bound > 0;
    Workspace ws(p.dag);
    forward(p.dag, r.witness->point, ws);
    const Interval bound = ws.values[upper ? c.hi : c.lo];
    s += fmt::format(" {} its {} bound {}{} by at least {}{}", upper ? "over" : "under", upper ? "upper" : "lower",
                     num(upper ? bound.hi() : bound.lo()), cu, format_lower(r.excess, 4), cu);
    // Where that excess is (the witness): the margin holds there, not over
    // the whole range below.
    if (b.lasts()) s += " at " + share_of_block(b, {TimeRange{r.witness->point[p.time_var].mid(), r.witness->point[p.time_var].mid()}});
  } else {
    s += " violated";
  }
  if (!b.lasts()) return s + " at the block's instant";
  if (!r.proven_violated.empty()) return s + "; violated at every instant of " + share_of_block(b, r.proven_violated);
  return s + "; violated somewhere in " + share_of_block(b, r.violated);
}

// Time ranges of a block in the JSON, in program time; a block that lasts
// no time is verified over a placeholder range (block_duration): its ranges
// are its instant.
nlohmann::json block_ranges_json(const Block& b, const std::vector<TimeRange>& ranges) {
  if (!b.lasts() && !ranges.empty()) return ranges_json({TimeRange{b.t0, b.t0}});
  std::vector<TimeRange> program;
  for (const TimeRange& r : ranges) program.push_back(program_time(b, r));
  return ranges_json(program);
}

// The block's values in its shape's template: its numbers as exact doubles
// (degenerate domains), its duration's enclosure, T over [0, d]: a proof
// covers [0, d.hi], a witness lies in [0, d.lo], where every duration the
// enclosure allows still runs.
void set_block(ShapeModel& m, const Block& b) {
  const std::vector<double> values = gcode::block_parameters(b.piece);
  auto set = [](Variable& v, Interval outer, Interval inner) {
    v.outer = outer;
    v.inner = inner;
    v.lo_bound = v.hi_bound = Interval::empty();
  };
  for (std::size_t i = 0; i < values.size(); ++i) set(m.problem.vars[m.params[i]], values[i], values[i]);
  // A duration that is no double is one real in its enclosure: a witness
  // keeps the whole enclosure (an empty inner domain), so what it certifies
  // holds for the true duration.
  set(m.problem.vars[m.duration], b.d, b.d.is_degenerate() ? b.d : Interval::empty());
  set(m.problem.vars[m.problem.time_var], Interval(0.0, b.d.hi()), Interval(0.0, b.d.lo()));
}

BlockOutcome verify_block(ShapeModel& m, const Block& b, const VerifyOptions& options) {
  set_block(m, b);
  const Problem& p = m.problem;
  const VerifyReport report = verify(p, options);
  BlockOutcome out;
  out.verdict = report.verdict;
  nlohmann::json cons = nlohmann::json::array();
  for (std::size_t i = 0; i < report.constraints.size(); ++i) {
    const ConstraintReport& r = report.constraints[i];
    const Constraint& c = p.constraints[i];
    nlohmann::json jc = {{"name", r.name}, {"verdict", verdict_name(r.verdict)}, {"range", range_json(r.range)},
                         {"unit", unit_json(c.unit)}};
    if (r.verdict == Verdict::Violated) {
      out.findings.push_back(violation_phrase(p, c, r, b));
      if (r.broken_bound) {
        jc["bound"] = r.broken_bound > 0 ? "upper" : "lower";
        jc["excess"] = r.excess;
      }
      jc["violated"] = block_ranges_json(b, r.violated);
      jc["proven_violated"] = block_ranges_json(b, r.proven_violated);
    }
    if (!r.unknown.empty()) jc["unknown"] = block_ranges_json(b, r.unknown);
    if (r.verdict == Verdict::Unknown) {
      std::string where = "at the block's instant";
      if (b.lasts()) where = r.unknown.empty() ? "(the run stopped)" : "for " + share_of_block(b, r.unknown);
      out.findings.push_back(r.name + " undecided " + where +
                             (r.budget_exhausted ? " (box budget exhausted: raise --max-boxes)" : ""));
    }
    cons.push_back(std::move(jc));
  }
  const Piece& pc = b.piece;
  out.json = {{"line", pc.line}, {"source", pc.source}, {"kind", kind_name(pc.kind)}, {"time", {b.t0, b.t1()}},
              {"verdict", verdict_name(report.verdict)}, {"constraints", std::move(cons)}};
  out.json["n"] = pc.n ? nlohmann::json(*pc.n) : nlohmann::json(nullptr);
  if (!b.lasts()) out.json["instant"] = true;
  if (!b.spec.empty()) out.json["spec"] = b.spec;
  return out;
}

// ---- the run ------------------------------------------------------------------------

// The tool path of the blocks by verdict, as gnuplot data (x y z rows, a
// blank line between blocks), spooled to temporary files: a long program's
// path does not fit in memory (100 000 blocks held 120 MB as text).
struct PathData {
  std::array<std::unique_ptr<SpooledOutput>, 3> by_verdict;  // safe, violated, unknown; made by start()
  void start(const std::string& plot_path) {
    for (auto& d : by_verdict) d = std::make_unique<SpooledOutput>(plot_path);
  }
  std::array<SpooledOutput*, 3> spools() const {
    return {by_verdict[0].get(), by_verdict[1].get(), by_verdict[2].get()};
  }
  void add(const Piece& p, Verdict v) {
    SpooledOutput& spool = *by_verdict[static_cast<std::size_t>(v)];
    std::string d;
    const int n = p.kind == gcode::Kind::arc
                      ? std::clamp(static_cast<int>(std::ceil(p.sweep / (2 * std::numbers::pi) * kArcPlotPointsPerTurn)), 4, 100000)
                      : 1;
    for (int k = 0; k <= n; ++k) {
      const gcode::Point3 q = gcode::position_at(p, static_cast<double>(k) / n);
      d += fmt::format("{} {} {}\n", q.x, q.y, q.z);
    }
    d += "\n";
    spool.append(d);
  }
};

// Counts and outputs of the blocks reported so far.
struct Tally {
  std::size_t safe = 0, violated = 0, unknown = 0;
  std::string text;
  std::size_t json_blocks = 0;
  PathData path;
  Verdict verdict() const {
    return violated ? Verdict::Violated : unknown ? Verdict::Unknown : Verdict::Safe;
  }
};

// One line of JSON. A comment of the program may hold bytes that are not
// UTF-8 (the reader keeps them): they become U+FFFD instead of an error.
std::string json_text(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

std::string block_label(const Piece& p) { return fmt::format("line {} ({})", p.line, trimmed(p.source)); }

// The spec file of a line's k-th block (k from 1): line_NNNNN.ivm for its
// first, line_NNNNN_K.ivm for the others (a dwell and a move on one line,
// the motions of a canned cycle).
std::string emitted_name(std::size_t line, std::size_t k) {
  return k <= 1 ? fmt::format("line_{:05}.ivm", line) : fmt::format("line_{:05}_{}.ivm", line, k);
}

// The whole program read once before anything is verified: bad G-code is
// found before any output. Returns the number of blocks.
std::size_t count_blocks(const std::string& path, const gcode::Options& options) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw gcode::GcodeError(path, 0, "cannot read the program: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw gcode::GcodeError(path, 0, "cannot open the program");
  gcode::Reader reader(in, path, options);
  std::size_t n = 0;
  double clock = 0;
  while (const std::optional<Piece> piece = reader.next()) {
    // Numbers the reader accepts may still overflow a path length or a time
    // (X1e300): no spec can be written for such a block.
    clock += piece->duration;
    const Interval d = gcode::block_duration(*piece);
    bool finite = std::isfinite(clock) && d.is_bounded() && d.lo() > 0;
    for (const double x : gcode::block_parameters(*piece)) finite &= std::isfinite(x);
    if (!finite) throw gcode::GcodeError(path, piece->line, "a number too large: the block's path or time overflows");
    ++n;
  }
  return n;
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
      for (std::size_t k; (k = next.fetch_add(1)) < batch.size();)
        outcomes[k] = verify_block(shapes[static_cast<std::size_t>(gcode::shape_of(batch[k].piece))], batch[k], options);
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
  for (const std::string& f : o.findings) tally.text += block_label(b.piece) + ": " + f + "\n";
  if (!command.json_path.empty()) json.append((tally.json_blocks++ ? ",\n" : "") + json_text(o.json));
  if (!command.plot_path.empty()) tally.path.add(b.piece, o.verdict);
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

std::size_t check_program(const std::string& path, const gcode::Options& options) {
  return count_blocks(path, options);
}

MachineFile load_machine_file(const std::string& path) {
  Machine m = load_machine(path, {});
  return {m.path, m.reader_options, machine_includes(m)};
}

int run_gcode(const GcodeCommand& command) {
  if (command.optimize) return run_gcode_optimize(command);
  check_output_path(command.json_path);  // before the run, not after
  if (!command.plot_path.empty()) check_plot_path(command.plot_path);
  const Machine machine = load_machine(command.machine_path, command.only);
  check_distinct_outputs({{"--json", command.json_path}, {"--plot", command.plot_path}},
                         gcode_inputs(command.program_path, machine_includes(machine)));
  std::size_t total = 0;
  try {
    total = count_blocks(command.program_path, machine.reader_options);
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
  std::ifstream in(command.program_path, std::ios::binary);
  gcode::Reader reader(in, command.program_path, machine.reader_options);
  Tally tally;
  if (!command.plot_path.empty()) tally.path.start(command.plot_path);
  // The JSON report: the blocks as they are reported, the summary last.
  SpooledOutput json(command.json_path);
  json.append("{\"blocks\": [\n");
  double clock = 0;  // program time at the next block's start
  std::size_t last_line = 0, on_line = 0;  // the blocks of a line so far, for --emit-spec names
  std::size_t done = 0;
  bool interrupted = false;
  std::vector<Block> batch;
  std::vector<BlockOutcome> outcomes;
  {
    ProgressLine progress("gcode");
    while (!interrupted) {
      batch.clear();
      while (batch.size() < kBlocksPerWorker * n_workers) {
        std::optional<Piece> piece = reader.next();
        if (!piece) break;
        Block b{std::move(*piece), clock, {}, {}};
        clock += b.piece.duration;
        b.d = gcode::block_duration(b.piece);
        on_line = b.piece.line == last_line ? on_line + 1 : 1;
        last_line = b.piece.line;
        if (!command.emit_dir.empty()) b.spec = (fs::path(command.emit_dir) / emitted_name(b.piece.line, on_line)).string();
        batch.push_back(std::move(b));
      }
      if (batch.empty()) break;
      verify_batch(batch, outcomes, workers, options);
      for (std::size_t k = 0; k < batch.size(); ++k) report_block(batch[k], outcomes[k], tally, json, command, machine);
      done += batch.size();
      interrupted = WatchInterrupts::flag()->load();
      progress.show(total ? static_cast<double>(done) / static_cast<double>(total) : 1.0, seconds(),
                    fmt::format("{} of {} blocks", done, total));
    }
  }
  const std::size_t unverified = total - done;
  const Verdict verdict = unverified && tally.verdict() == Verdict::Safe ? Verdict::Unknown : tally.verdict();
  const double elapsed = seconds();

  std::string text = fmt::format("{} on {}: {} blocks, program time {} s\n", command.program_path,
                                 command.machine_path, total, num(clock)) +
                     tally.text;
  text += fmt::format("verdict: {} ({} blocks: {} safe, {} violated, {} unknown{}); {:.3g} s\n", verdict_name(verdict),
                      total, tally.safe, tally.violated, tally.unknown,
                      unverified ? fmt::format(", {} not verified (interrupted)", unverified) : std::string(),
                      elapsed);
  OutputFailures failed;
  if (!command.json_path.empty()) {
    nlohmann::json summary = {{"program", command.program_path}, {"machine", command.machine_path},
                              {"verdict", verdict_name(verdict)}, {"blocks", total},
                              {"safe", tally.safe}, {"violated", tally.violated}, {"unknown", tally.unknown},
                              {"not_verified", unverified}, {"program_time", clock}, {"seconds", elapsed}};
    json.append("\n],\n\"summary\": " + json_text(summary) + "}\n");
    if (command.json_path == "-")
      json.publish();
    else
      failed.attempt([&] { json.publish(); });
  }
  if (command.json_path != "-") std::fputs(text.c_str(), stdout);
  if (!command.plot_path.empty())
    failed.attempt([&] {
      write_toolpath_plot(command.program_path + " on " + command.machine_path, tally.path.spools(),
                          command.plot_path);
    });
  if (const int code = failed.report()) return code;
  switch (verdict) {
    case Verdict::Safe: return kSafe;
    case Verdict::Violated: return kViolated;
    case Verdict::Unknown: return kUnknown;
  }
  return kInternal;
}

}  // namespace ivm::cli
