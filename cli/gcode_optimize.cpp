// `ivmotion gcode PROGRAM --machine M --optimize --table FILE.csv --emit OUT.ngc`:
// the law of the spin about the tool axis along a G-code program, block
// after block, written as a table and as a new program (docs/gcode.md, "The
// spin law back into the program").
//
// Each block that lasts some time is one optimisation (ivm::opt::optimize)
// of its block spec with `gspin` free (gcode/block_spec.hpp, Spin::free):
// the machine composes R = Rz(C) Ry(B) Rx(A) Rz(gspin). The law's first row
// is pinned where the previous block's law ended (--start), so that the
// laws join into one continuous law of program time; the first block's
// start is free. A block that lasts no time keeps the spin it is reached
// with. The blocks are sequential (each needs the previous one's end); the
// threads work inside each optimisation.
#include "cli/gcode.hpp"

#include "cli/output.hpp"
#include "cli/verify.hpp"
#include "gcode/block_spec.hpp"
#include "gcode/emit.hpp"
#include "optimizer/optimizer.hpp"
#include "parser/spec.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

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

// The lines of a law table: the header, then one line per row.
std::vector<std::string> table_lines(const std::string& csv) {
  std::vector<std::string> lines;
  std::istringstream in(csv);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

struct BlockLaw {
  std::size_t line = 0;
  double t0 = 0, t1 = 0;
  std::size_t rows = 0;
  double peak = 0;
};

}  // namespace

int run_gcode_optimize(const GcodeCommand& command) {
  if (command.table_path.empty() || command.emit_path.empty())
    throw BadOption("--optimize needs --table FILE.csv and --emit OUT.ngc");
  if (!command.plot_path.empty() || !command.emit_dir.empty() || !command.only.empty() || command.resolution > 0 ||
      command.max_boxes > 0)
    throw BadOption("--optimize takes --table, --emit, --dt, --alpha, --max-rate, --threads and --json only");
  check_output_path(command.table_path);
  check_output_path(command.emit_path);
  check_output_path(command.json_path);
  const MachineFile machine = load_machine_file(command.machine_path);
  std::vector<gcode::Piece> pieces;
  try {
    check_program(command.program_path, machine.reader_options);
    pieces = gcode::read_file(command.program_path, machine.reader_options);
  } catch (const gcode::GcodeError& e) {
    std::fprintf(stderr, "%s\n", e.format().c_str());
    return kBadInput;
  }
  const double dt = command.dt > 0 ? command.dt : kDefaultDt;
  double program_time = 0;
  for (const gcode::Piece& p : pieces) program_time += p.duration;

  opt::OptimizeOptions base;
  base.alpha = command.alpha;
  base.max_rate = command.max_rate;
  base.threads = command.threads;
  base.interrupt = WatchInterrupts::flag();
  const WatchInterrupts watch;

  const auto started = std::chrono::steady_clock::now();
  std::vector<std::string> table;     // the concatenated law, header first
  std::string last_row;               // the last block's closing row
  std::optional<std::string> spin;    // the law's value where it stands (decimal text)
  std::vector<BlockLaw> laws;
  nlohmann::json blocks = nlohmann::json::array();
  double clock = 0, peak = -INFINITY;
  int code = kSafe;
  std::string failure;
  for (const gcode::Piece& p : pieces) {
    const double t0 = clock;
    clock += p.duration;
    if (!(p.duration > 0)) continue;  // no time: the spin it is reached with
    Problem problem = compile_spec(gcode::block_spec(p, t0, machine.path, gcode::Spin::free),
                                   fmt::format("{}:{} (block spec)", command.program_path, p.line));
    opt::OptimizeOptions o = base;
    const double width = problem.vars[problem.time_var].outer.hi() - problem.vars[problem.time_var].outer.lo();
    o.dt = width / std::max(1.0, std::ceil(width / dt));
    if (spin) o.start = {*spin};
    const opt::OptimizeReport r = opt::optimize(problem, o);
    nlohmann::json jb = {{"line", p.line}, {"source", p.source}, {"time", {t0, clock}}};
    if (r.outcome != opt::OptimizeReport::Outcome::Law) {
      const bool infeasible = r.outcome == opt::OptimizeReport::Outcome::Infeasible;
      code = infeasible ? kViolated : kUnknown;
      std::string why = r.reason;
      if (infeasible) {
        why = "every value of gspin is excluded by";
        for (const std::string& c : r.excluded_by) why += " " + c;
      }
      const std::string where =
          r.where.is_empty() ? std::string() : fmt::format(" for T in [{}, {}] s", num(r.where.lo()), num(r.where.hi()));
      failure = fmt::format("{}: {}{}: {}", label(p), infeasible ? "infeasible" : "undecided", where, why);
      jb["outcome"] = infeasible ? "infeasible" : "undecided";
      jb["reason"] = why;
      blocks.push_back(jb);
      break;
    }
    // The block's rows: its first row replaces the previous block's closing
    // one (same time and value, and it carries the step's bounds).
    const std::vector<std::string> lines = table_lines(opt::law_table(problem, r));
    if (table.empty()) table.push_back(lines[0]);
    table.insert(table.end(), lines.begin() + 1, lines.end() - 1);
    last_row = lines.back();
    spin = r.values.back()[0];
    peak = std::max(peak, r.peak_law);
    laws.push_back({p.line, t0, clock, r.times.size(), r.peak_law});
    jb["outcome"] = "law";
    jb["rows"] = r.times.size();
    jb["peak_objective"] = std::isfinite(r.peak_law) ? nlohmann::json(r.peak_law) : nlohmann::json(nullptr);
    blocks.push_back(jb);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  std::string text = fmt::format("{} on {}: {} blocks, program time {} s; optimise gspin block by block\n",
                                 command.program_path, command.machine_path, pieces.size(), num(program_time));
  nlohmann::json j = {{"program", command.program_path}, {"machine", command.machine_path}, {"blocks", blocks}};
  OutputFailures failed;
  if (code == kSafe && !table.empty()) {
    table.push_back(last_row);
    gcode::SpinLaw law;
    for (std::size_t k = 1; k < table.size(); ++k) {
      const std::string& row = table[k];
      const std::size_t c1 = row.find(','), c2 = row.find(',', c1 + 1);
      law.t.push_back(std::strtod(row.substr(0, c1).c_str(), nullptr));
      law.phi.push_back(std::strtod(row.substr(c1 + 1, c2 - c1 - 1).c_str(), nullptr));
    }
    std::string csv;
    for (const std::string& l : table) csv += l + "\n";
    std::ostringstream program;
    gcode::EmitStats stats;
    try {
      stats = gcode::emit_with_spin(command.program_path, machine.reader_options, law, program);
    } catch (const gcode::GcodeError& e) {
      std::fprintf(stderr, "%s\n", e.format().c_str());
      return kBadInput;
    }
    failed.attempt([&] { write_output(command.table_path, csv); });
    failed.attempt([&] { write_output(command.emit_path, program.str()); });
    text += fmt::format("law: {} rows over {} blocks, every block's law certified ({})\n", law.t.size(), laws.size(),
                        command.table_path);
    if (std::isfinite(peak)) text += fmt::format("peak of the machine's objective: <= {}\n", format_upper(peak, 10));
    text += fmt::format("emitted: {} ({} motion blocks written for {}); verify it with: ivmotion gcode {} --machine {}\n",
                        command.emit_path, stats.sub_blocks, stats.blocks, command.emit_path, command.machine_path);
    j["outcome"] = "law";
    j["rows"] = law.t.size();
    j["peak_objective"] = std::isfinite(peak) ? nlohmann::json(peak) : nlohmann::json(nullptr);
    j["table"] = command.table_path;
    j["emitted"] = command.emit_path;
  } else if (code == kSafe) {
    text += "no block lasts any time: nothing to optimise, nothing written\n";
    j["outcome"] = "empty";
  } else {
    text += failure + "\nno table and no program written\n";
    j["outcome"] = code == kViolated ? "infeasible" : "undecided";
  }
  text += fmt::format("{:.3g} s\n", seconds);
  j["seconds"] = seconds;
  if (command.json_path == "-") {
    write_output("-", j.dump(2) + "\n");
  } else {
    if (!command.json_path.empty()) failed.attempt([&] { write_output(command.json_path, j.dump(2) + "\n"); });
    std::fputs(text.c_str(), stdout);
  }
  if (const int f = failed.report()) return f;
  return code;
}

}  // namespace ivm::cli
