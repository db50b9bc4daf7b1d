#include "cli/optimize.hpp"

#include "cli/check.hpp"
#include "cli/output.hpp"
#include "cli/plot.hpp"
#include "cli/verify.hpp"
#include "parser/law.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <unistd.h>

namespace ivm::cli {

namespace {

std::string num(double x) { return fmt::format("{:.10g}", x); }

nlohmann::json bound_json(double x) {
  if (!std::isfinite(x)) return nullptr;
  return x;
}

std::string time_range(const Interval& t) { return "[" + num(t.lo()) + ", " + num(t.hi()) + "]"; }

// The seed's decision to alpha, in words: what no law can beat, and whether
// the law is proven within alpha of it.
// Under a rate limit the bound is that of laws of any rate: a law of the
// rate can be far above it, and the line says so.
std::string optimality_text(const opt::OptimizeReport& r, double max_rate) {
  if (!std::isfinite(r.best_peak_lower))
    return fmt::format("optimality: no lower bound of the best law's peak could be proven (alpha {})\n", num(r.alpha));
  const double gap = (Interval(r.peak_law) - Interval(r.best_peak_lower)).hi();
  return fmt::format("optimality: no admissible law {}peaks below {} (proven); the law is within {} of it, {} alpha {}\n",
                     max_rate > 0 ? "of any rate " : "", format_lower(r.best_peak_lower, 10), format_upper(gap, 10),
                     r.decided ? "within" : "NOT proven within", num(r.alpha));
}

// --start (or --end) NAME=DECIMAL, once for each free variable: the values in
// the order of the free variables (empty without the option).
std::vector<std::string> pinned_values(const Problem& p, const std::vector<std::size_t>& free_vars,
                                       const std::vector<std::string>& pins, const std::string& flag) {
  if (pins.empty()) return {};
  std::vector<std::string> values(free_vars.size());
  for (const std::string& s : pins) {
    const std::size_t eq = s.find('=');
    if (eq == std::string::npos) throw BadOption(flag + " '" + s + "' is not NAME=DECIMAL");
    const std::string name = s.substr(0, eq), value = s.substr(eq + 1);
    std::size_t j = 0;
    while (j < free_vars.size() && p.vars[free_vars[j]].name != name) ++j;
    if (j == free_vars.size()) throw BadOption(flag + " " + name + ": not a free variable of " + p.file);
    if (!values[j].empty()) throw BadOption(flag + " " + name + " is given twice");
    if (!decimal::valid(value)) throw BadOption(flag + " " + name + "=" + value + ": not a decimal number");
    const double x = std::strtod(value.c_str(), nullptr);
    const Interval& domain = p.vars[free_vars[j]].inner;
    if (!(domain.lo() <= x && x <= domain.hi())) throw BadOption(flag + " " + name + "=" + value + " lies outside its domain");
    values[j] = value;
  }
  for (std::size_t j = 0; j < free_vars.size(); ++j)
    if (values[j].empty()) throw BadOption(flag + " needs a value for " + p.vars[free_vars[j]].name + " too");
  return values;
}

}  // namespace

int run_optimize(Problem& problem, const OptimizeCommand& command) {
  apply_fixes(problem, command.fixes);
  const std::vector<std::size_t> free_vars = opt::free_variables(problem);
  if (free_vars.empty()) throw BadOption(problem.file + " has no free variable to optimise (declare one with `free`)");
  const Interval time = problem.vars[problem.time_var].outer;
  const double width = time.hi() - time.lo();
  const opt::OptimizeOptions& o0 = command.options;
  if (o0.dt > 0 && o0.dt > width) throw BadOption("--dt " + num(o0.dt) + " is longer than the time range");
  if (o0.min_dt > 0 && o0.dt > 0 && o0.min_dt > o0.dt) throw BadOption("--min-dt is larger than --dt");
  // Every step is a search and a row of the table: a bound on the work.
  constexpr double kMaxSteps = 100000;
  if (o0.dt > 0 && width / o0.dt > kMaxSteps)
    throw BadOption("--dt " + num(o0.dt) + " makes more than 100000 steps");
  if (o0.min_dt > 0 && width / o0.min_dt > kMaxSteps)
    throw BadOption("--min-dt " + num(o0.min_dt) + " allows more than 100000 steps");
  check_output_path(command.table_path);
  check_output_path(command.json_path);
  if (!command.plot_path.empty()) check_plot_path(command.plot_path);
  check_distinct_outputs({{"--table", command.table_path}, {"--json", command.json_path}, {"--plot", command.plot_path}},
                         source_inputs(problem.sources, "the spec"));

  opt::OptimizeOptions options = command.options;
  options.start = pinned_values(problem, free_vars, command.starts, "--start");
  options.end = pinned_values(problem, free_vars, command.ends, "--end");
  options.interrupt = WatchInterrupts::flag();
  const bool tty = isatty(fileno(stderr));
  const auto start = std::chrono::steady_clock::now();
  bool printed = false;
  double last = 0;
  options.progress = [&](const char* phase, double f) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (s < 1.0 || (!tty && printed && s - last < 5.0) || (tty && s - last < 0.2)) return;
    last = s;
    std::fprintf(stderr, "%soptimize: %s %.0f%%, %.1f s%s", tty ? "\r" : "", phase, 100.0 * f, s,
                 tty ? "        " : "\n");
    std::fflush(stderr);
    printed = true;
  };
  const opt::OptimizeReport r = [&] {
    const WatchInterrupts watch;
    return opt::optimize(problem, options);
  }();
  if (printed && tty) std::fputs("\n", stderr);

  const std::string t_name = problem.vars[problem.time_var].name;
  std::string names;
  for (std::size_t v : free_vars) names += (names.empty() ? "" : ", ") + problem.vars[v].name;
  nlohmann::json j;
  j["file"] = problem.file;
  j["free"] = nlohmann::json::array();
  for (std::size_t v : free_vars) j["free"].push_back(problem.vars[v].name);
  std::string text = fmt::format("{}: optimise {} over {} in {} ({} steps, {} halved)\n", problem.file, names, t_name,
                                 show(time), r.steps.size(), r.steps_halved);
  int code = kUnknown;
  switch (r.outcome) {
    case opt::OptimizeReport::Outcome::Law: {
      j["outcome"] = "law";
      code = kSafe;
      nlohmann::json rows = nlohmann::json::array();
      for (std::size_t k = 0; k < r.law.rows(); ++k) {
        nlohmann::json row = {{"T", r.law.times[k].text}};
        for (std::size_t i = 0; i < free_vars.size(); ++i) row[problem.vars[free_vars[i]].name] = r.law.values[k][i].text;
        if (k < r.steps.size()) {
          const opt::StepResult& s = r.steps[k];
          row["objective_bound"] = bound_json(s.objective_upper);
          row["best_lower_bound"] = bound_json(s.best_lower);
          nlohmann::json adm = nlohmann::json::array();
          for (const Box& b : s.admissible) {
            nlohmann::json jb = nlohmann::json::array();
            for (const Interval& x : b) jb.push_back({x.lo(), x.hi()});
            adm.push_back(jb);
          }
          row["admissible"] = adm;
          if (s.halved) row["halved"] = true;
        }
        rows.push_back(row);
      }
      j["law"] = rows;
      j["peak_objective"] = bound_json(r.peak_law);
      text += fmt::format("law: {} rows, every segment of the interpolated law verified", r.law.rows());
      if (!command.table_path.empty()) text += " (" + command.table_path + ")";
      text += "\n";
      if (problem.objective) {
        text += fmt::format("peak of the objective {}: law <= {}", problem.objective->text, format_upper(r.peak_law, 10));
        if (r.best_fixed) {
          std::string at;
          for (std::size_t i = 0; i < free_vars.size(); ++i)
            at += (at.empty() ? "" : ", ") + problem.vars[free_vars[i]].name + " = " + num((*r.best_fixed)[i]);
          const double gain = 100.0 * (r.peak_fixed - r.peak_law) / std::fabs(r.peak_fixed);
          text += fmt::format("; best fixed {}: <= {} (no fixed value below {}, proven); gain {:.1f}%", at,
                              format_upper(r.peak_fixed, 10), format_lower(r.fixed_lower, 10), gain);
          j["best_fixed"] = nlohmann::json::object();
          for (std::size_t i = 0; i < free_vars.size(); ++i)
            j["best_fixed"][problem.vars[free_vars[i]].name] = (*r.best_fixed)[i];
          j["peak_objective_fixed"] = bound_json(r.peak_fixed);
          j["fixed_lower_bound"] = bound_json(r.fixed_lower);
        } else {
          text += "; no fixed value is admissible over the whole range";
        }
        text += "\n";
        text += optimality_text(r, command.options.max_rate);
        j["best_peak_lower"] = bound_json(r.best_peak_lower);
        j["alpha"] = r.alpha;
        j["decided_to_alpha"] = r.decided;
      }
      break;
    }
    case opt::OptimizeReport::Outcome::Infeasible: {
      j["outcome"] = "infeasible";
      code = kViolated;
      std::string by;
      for (const std::string& c : r.excluded_by) by += (by.empty() ? "" : ", ") + c;
      const std::string when = r.where.is_degenerate() ? "at " + t_name + " = " + num(r.where.lo())
                                                         : "for " + t_name + " in " + time_range(r.where);
      text += fmt::format("infeasible: no admissible {} {}: every value is excluded by {}\n", names, when, by);
      j["where"] = {r.where.lo(), r.where.hi()};
      j["excluded_by"] = r.excluded_by;
      break;
    }
    case opt::OptimizeReport::Outcome::Undecided:
      j["outcome"] = "undecided";
      code = kUnknown;
      // Interrupted: no time range to name (it would print [nan, nan]).
      text += r.where.is_empty() ? fmt::format("undecided: {}\n", r.reason)
                                 : fmt::format("undecided for {} in {}: {}\n", t_name, time_range(r.where), r.reason);
      if (!command.table_path.empty()) text += "no table written\n";
      if (!r.where.is_empty()) j["where"] = {r.where.lo(), r.where.hi()};
      j["reason"] = r.reason;
      break;
  }
  j["stats"] = {{"boxes", r.boxes},       {"seconds", r.seconds},     {"steps", r.steps.size()},
                {"halved", r.steps_halved}, {"replans", r.replans}, {"refine_rounds", r.refine_rounds}};
  text += fmt::format("{} boxes, {:.3g} s\n", r.boxes, r.seconds);

  OutputFailures failed;
  if (r.outcome == opt::OptimizeReport::Outcome::Law && !command.table_path.empty())
    failed.attempt([&] { write_output(command.table_path, write_law_csv(opt::law_with_bounds(r))); });
  if (r.outcome == opt::OptimizeReport::Outcome::Law && !command.plot_path.empty())
    failed.attempt([&] { write_optimize_plot(problem, r, command.plot_path, command.options.threads); });
  write_report(command.json_path, j.dump(2) + "\n", text, failed);
  if (const int f = failed.report()) return f;
  return code;
}

}  // namespace ivm::cli
