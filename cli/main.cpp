// The ivmotion command: check | verify | optimize | gcode (docs/cli.md).
#include "cli/check.hpp"
#include "cli/gcode.hpp"
#include "cli/optimize.hpp"
#include "cli/output.hpp"
#include "cli/verify.hpp"
#include "gcode/reader.hpp"
#include "parser/spec.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <cstdio>
#include <string>
#include <string_view>
#include <exception>
#include <vector>
#include <iostream>

#ifndef IVM_VERSION
#define IVM_VERSION "0.0.0"
#endif

namespace {

// A finite number > 0 (CLI::PositiveNumber lets "nan" through).
const CLI::Validator kFinitePositive(
    [](std::string& text) -> std::string {
      try {
        std::size_t used = 0;
        const double x = std::stod(text, &used);
        if (used == text.size() && std::isfinite(x) && x > 0) return {};
      } catch (const std::exception&) {
      }
      return "must be a finite number > 0, not '" + text + "'";
    },
    "POSITIVE");

int bad_input(const std::string& message) {
  std::fprintf(stderr, "ivmotion: error: %s\n", message.c_str());
  return ivm::cli::kBadInput;
}

// A command line CLI11 rejects: its message with our prefix, and where to
// find the options of the subcommand being parsed.
int usage_error(const CLI::App& app, const CLI::ParseError& e) {
  const auto picked = app.get_subcommands();
  const std::string help = picked.empty() ? "ivmotion --help' for the subcommands"
                                          : "ivmotion " + picked.front()->get_name() + " --help' for the options";
  std::fprintf(stderr, "ivmotion: error: %s\nrun '%s\n", e.what(), help.c_str());
  return ivm::cli::kBadInput;
}

// The edit distance of a and b (insertions, deletions, substitutions and
// swaps of neighbours): for a suggestion when a subcommand is misspelt.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

// A first word that is no subcommand: named, with the nearest subcommand
// when one is close (CLI11 says only "A subcommand is required").
std::optional<std::string> unknown_subcommand(const CLI::App& app, std::string_view word) {
  if (word.empty() || word.front() == '-') return std::nullopt;
  std::string best;
  std::size_t best_distance = 3;  // at most 2 edits away
  for (const CLI::App* sub : app.get_subcommands({})) {
    if (sub->get_name() == word) return std::nullopt;
    const std::size_t d = edit_distance(word, sub->get_name());
    if (d < best_distance) best_distance = d, best = sub->get_name();
  }
  std::string message = "unknown subcommand '" + std::string(word) + "'";
  message += best.empty() ? "; the subcommands are check, verify, optimize and gcode" : "; did you mean '" + best + "'?";
  return message;
}

// The NAME of a --fix NAME=VALUE given more than once, or "" (a malformed
// --fix is reported by run_verify).
std::string fixed_twice(const std::vector<std::string>& fixes) {
  std::vector<std::string> names;
  for (const std::string& f : fixes) {
    const std::size_t eq = f.find('=');
    if (eq == std::string::npos || eq == 0) continue;
    const std::string name = f.substr(0, eq);
    for (const std::string& n : names)
      if (n == name) return name;
    names.push_back(name);
  }
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ivm::cli;
  // `ivmotion --version` alone answers before the command line parser is
  // built (its construction is most of what the process costs then).
  if (argc == 2 && std::string_view(argv[1]) == "--version") {
    std::printf("ivmotion %s\n", IVM_VERSION);
    return 0;
  }
  CLI::App app{"ivmotion: certified verification of robot trajectories with interval analysis"};
  app.set_version_flag("--version", std::string("ivmotion ") + IVM_VERSION);
  app.require_subcommand(1);

  std::string spec_path, json_path;
  auto* check = app.add_subcommand("check", "parse and compile SPEC; print each constraint's enclosure over the whole domain");
  check->add_option("SPEC", spec_path, "spec file (.ivm)")->required();
  check->add_option("--json", json_path, "write the JSON report to FILE ('-' for stdout)");

  VerifyCommand vc;
  auto* verify = app.add_subcommand("verify", "prove every constraint over the whole trajectory, or find a certified violation");
  verify->add_option("SPEC", spec_path, "spec file (.ivm)")->required();
  verify->add_option("--json", json_path, "write the JSON report to FILE ('-' for stdout)");
  verify->add_option("--plot", vc.plot_path, "draw each constraint along T into FILE.svg or FILE.png (gnuplot)");
  verify->add_option("--resolution", vc.options.resolution, "time width under which a box is left undecided (default 1e-6 of the time range)")
      ->check(kFinitePositive);
  verify->add_option("--threads", vc.options.threads, "worker threads (default: all cores)")
      ->check(CLI::Range(1u, 4096u));
  verify->add_option("--time-limit", vc.options.time_limit, "stop after SECONDS and report what is proven so far")
      ->check(kFinitePositive);
  verify->add_option("--max-boxes", vc.options.max_boxes_per_constraint,
                     "boxes one constraint may process before what is left stays unknown (default 1e6, fewer for costly constraints)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 50));
  verify->add_option("--fix", vc.fixes, "fix a free (or uncertain) variable: NAME=VALUE, VALUE a number or constant expression (phi=pi/4); once per NAME");
  verify->add_option("--law", vc.law_path, "the free variables follow TABLE.csv (columns T, phi, ...; linear between rows)");
  verify->add_flag("--first", vc.options.first_violation, "stop at the first certified violation");
  verify->add_option("--only", vc.only, "verify and plot only these constraints (NAME,...)")->delimiter(',');

  OptimizeCommand oc;
  auto* optimize = app.add_subcommand("optimize", "compute a certified time law of the free variables (a CSV table)");
  optimize->add_option("SPEC", spec_path, "spec file (.ivm)")->required();
  optimize->add_option("--table", oc.table_path, "write the law to FILE.csv (written only when a law is certified)")
      ->required();
  optimize->add_option("--json", json_path, "write the JSON report to FILE ('-' for stdout)");
  optimize->add_option("--plot", oc.plot_path,
                       "draw the objective along T (law and fixed values) and the law in its admissible band "
                       "into FILE.svg or FILE.png (gnuplot)");
  optimize->add_option("--dt", oc.options.dt, "time step (default 1/100 of the time range)")->check(kFinitePositive);
  optimize->add_option("--min-dt", oc.options.min_dt, "smallest step after halvings (default dt/64)")
      ->check(kFinitePositive);
  optimize->add_option("--alpha", oc.options.alpha, "tolerance on the objective (default 1e-3 of each step's bound)")
      ->check(kFinitePositive);
  optimize->add_option("--max-rate", oc.options.max_rate, "largest |d free / d T| of the law (default: none)")
      ->check(kFinitePositive);
  optimize->add_option("--refine-rounds", oc.options.refine_rounds,
                       "rounds that halve the steps holding the peak when the law is not within alpha of the "
                       "proven bound (default 4; 0: none)")
      ->check(CLI::Range(0, 16));
  optimize->add_option("--threads", oc.options.threads, "worker threads (default: all cores)")
      ->check(CLI::Range(1u, 4096u));
  optimize->add_option("--fix", oc.fixes, "fix a free (or uncertain) variable: NAME=VALUE; once per NAME");
  optimize->add_option("--start", oc.starts,
                       "the law's first row: NAME=DECIMAL for every free variable (e.g. where an earlier law ends)");
  optimize->add_option("--end", oc.ends,
                       "the law's last row: NAME=DECIMAL for every free variable (e.g. where a later law starts)");

  GcodeCommand gc;
  auto* gcode = app.add_subcommand("gcode", "verify every block of a G-code program on a machine, by program line");
  gcode->add_option("PROGRAM", gc.program_path, "G-code program (.ngc)")->required();
  gcode->add_option("--machine", gc.machine_path, "machine file (robots/NAME_machine.ivm)")->required();
  gcode->add_option("--json", gc.json_path, "write the JSON report (per block and summary) to FILE ('-' for stdout)");
  gcode->add_option("--plot", gc.plot_path, "draw the tool path (XY and XZ views) coloured by verdict into FILE.svg or FILE.png");
  gcode->add_option("--emit-spec", gc.emit_dir, "write each block's spec to DIR/line_NNNNN.ivm (rerun with ivmotion verify)");
  gcode->add_option("--threads", gc.threads, "worker threads, one block each (default: all cores)")
      ->check(CLI::Range(1u, 4096u));
  gcode->add_option("--resolution", gc.resolution, "per block: time width under which a box is left undecided (default 1e-6 of the block)")
      ->check(kFinitePositive);
  gcode->add_option("--max-boxes", gc.max_boxes, "per block: boxes one constraint may process (as verify)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 50));
  gcode->add_option("--only", gc.only, "verify only these constraints of the machine (NAME,...)")->delimiter(',');
  gcode->add_option("--tool-table", gc.tool_table_path,
                    "LinuxCNC tool table (T P Z D per line) for T, M6, M61 and G43 H, instead of the machine's");
  gcode->add_option("--tool-table-units", gc.tool_table_units, "units of the tool table's lengths: mm (default) or in")
      ->check(CLI::IsMember({"mm", "in"}));
  gcode->add_option("--var-file", gc.var_file_path,
                    "LinuxCNC parameter file (NUMBER VALUE per line): work offsets, G28/G30 positions, G92");
  gcode->add_option("--var-file-units", gc.var_file_units, "units of the parameter file's lengths: mm (default) or in")
      ->check(CLI::IsMember({"mm", "in"}));
  gcode->add_option("--interpreter", gc.interpreter,
                    "who reads the program: builtin (default) or linuxcnc (LinuxCNC's own interpreter, for cutter "
                    "compensation; needs the package linuxcnc-uspace)")
      ->check(CLI::IsMember({"builtin", "linuxcnc"}));
  gcode->add_option("--ini", gc.ini_path, "--interpreter linuxcnc: the machine's LinuxCNC ini ([RS274NGC] settings)");
  gcode->add_option("--subroutine-path", gc.subroutine_path,
                    "directory searched for NAME.ngc of o<name> call (repeatable; the program's own directory first)");
  auto* optimize_flag = gcode->add_flag("--optimize", gc.optimize,
                  "optimise the spin gspin about the tool axis block after block (needs --table and --emit)");
  // Options of --optimize only: without it they would be silently ignored.
  gcode->add_option("--table", gc.table_path, "--optimize: write the law of gspin over program time to FILE.csv")
      ->needs(optimize_flag);
  gcode->add_option("--emit", gc.emit_path, "--optimize: write the program with the law in its A B C words to OUT.ngc")
      ->needs(optimize_flag);
  gcode->add_option("--dt", gc.dt, "--optimize: seconds per step of the law (default 1; at least one step per block)")
      ->check(kFinitePositive)
      ->needs(optimize_flag);
  gcode->add_option("--alpha", gc.alpha, "--optimize: tolerance on the objective (as optimize)")
      ->check(kFinitePositive)
      ->needs(optimize_flag);
  gcode->add_option("--max-rate", gc.max_rate, "--optimize: largest |d gspin / dt| (rad/s)")
      ->check(kFinitePositive)
      ->needs(optimize_flag);
  gcode->add_option("--axis-tolerance", gc.axis_tolerance,
                    "--optimize: degrees the written program's tool axis may leave the program's (default 0.01)")
      ->check(kFinitePositive)
      ->needs(optimize_flag);

  if (argc >= 2)
    if (const std::optional<std::string> unknown = unknown_subcommand(app, argv[1])) {
      std::fprintf(stderr, "ivmotion: error: %s\nrun 'ivmotion --help' for the subcommands\n", unknown->c_str());
      return kBadInput;
    }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion&) {
    std::printf("ivmotion %s\n", IVM_VERSION);
    return 0;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return usage_error(app, e);
  }
  if (*verify)
    if (const std::string twice = fixed_twice(vc.fixes); !twice.empty())
      return bad_input("--fix " + twice + " given twice");
  if (*optimize)
    if (const std::string twice = fixed_twice(oc.fixes); !twice.empty())
      return bad_input("--fix " + twice + " given twice");

  try {
    if (*gcode) return run_gcode(gc);
    ivm::Problem problem = ivm::compile_spec_file(spec_path);
    if (*check) {
      check_output_path(json_path);
      check_distinct_outputs({{"--json", json_path}}, source_inputs(problem.sources, "the spec"));
      return run_check(problem, json_path);
    }
    if (*optimize) {
      oc.json_path = json_path;
      return run_optimize(problem, oc);
    }
    vc.json_path = json_path;
    return run_verify(problem, vc);
  } catch (const ivm::SpecError& e) {
    std::fputs(e.format().c_str(), stderr);
    return kBadInput;
  } catch (const ivm::gcode::GcodeError& e) {  // a program that changed while gcode read it again
    std::fprintf(stderr, "%s\n", e.format().c_str());
    return kBadInput;
  } catch (const BadOption& e) {
    return bad_input(e.what());
  } catch (const std::bad_alloc&) {
    std::fputs("ivmotion: internal error: out of memory\n", stderr);
    return kInternal;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ivmotion: internal error: %s\n", e.what());
    return kInternal;
  }
}
