#include "cli/verify.hpp"

#include "cli/check.hpp"
#include "cli/finding_writer.hpp"
#include "cli/output.hpp"
#include "cli/units.hpp"
#include "cli/plot.hpp"
#include "core/law.hpp"
#include "parser/law.hpp"
#include "verifier/law.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <csignal>
#include <memory>
#include <cstdio>
#include <unistd.h>

namespace ivm::cli {

void select_constraints(Problem& problem, const std::vector<std::string>& only) {
  auto base = [](const std::string& name) { return name.substr(0, name.find('[')); };
  std::vector<Constraint> kept;
  for (const std::string& want : only) {
    if (want.empty()) throw BadOption("--only: empty constraint name");
    bool found = false;
    for (const Constraint& c : problem.constraints) found |= c.name == want || base(c.name) == want;
    if (!found) {
      std::string names;
      for (const Constraint& c : problem.constraints)
        if (names.find(" " + base(c.name) + ",") == std::string::npos) names += " " + base(c.name) + ",";
      if (!names.empty()) names.pop_back();
      throw BadOption("--only " + want + ": no constraint named '" + want + "' (constraints:" + names + ")");
    }
  }
  for (const Constraint& c : problem.constraints)
    for (const std::string& want : only)
      if (c.name == want || base(c.name) == want) {
        kept.push_back(c);
        break;
      }
  problem.constraints = std::move(kept);
}

void apply_fixes(Problem& problem, const std::vector<std::string>& fixes) {
  for (const std::string& f : fixes) {
    const auto eq = f.find('=');
    if (eq == std::string::npos || eq == 0)
      throw BadOption("--fix " + f + ": expected NAME=VALUE");
    try {
      fix_variable(problem, f.substr(0, eq), f.substr(eq + 1));
    } catch (const std::invalid_argument& e) {
      throw BadOption(e.what());
    }
  }
}

int run_verify(Problem& problem, const VerifyCommand& command) {
  apply_fixes(problem, command.fixes);
  if (!command.only.empty()) select_constraints(problem, command.only);
  BoundLaw laws;
  if (!command.law_path.empty()) {
    std::vector<std::string> fixed;
    for (const std::string& f : command.fixes) fixed.push_back(f.substr(0, f.find('=')));
    laws = bind_law(problem, read_law_table(command.law_path), fixed);
    if (laws.empty()) throw BadOption("--law " + command.law_path + ": the spec has no free variable left to follow it");
  }
  check_output_path(command.json_path);  // before the run, not after
  if (!command.plot_path.empty()) check_plot_path(command.plot_path);
  auto inputs = source_inputs(problem.sources, "the spec");
  inputs.emplace_back("the law table", command.law_path);
  check_distinct_outputs({{"--json", command.json_path}, {"--plot", command.plot_path}}, inputs);

  VerifyOptions options = command.options;
  options.interrupt = WatchInterrupts::flag();
  // The progress line (it ends its line when the run is over).
  auto progress = std::make_unique<ProgressLine>("verify");
  options.progress = [&](const VerifyProgress& pr) {
    progress->show(pr.fraction_done, pr.seconds, fmt::format("{} boxes", pr.boxes));
  };
  const VerifyReport report = [&] {
    const WatchInterrupts watch;
    return laws.empty() ? verify(problem, options) : verify_law(problem, laws, options);
  }();
  progress.reset();

  // JSON report.
  nlohmann::json j;
  j["verdict"] = verdict_name(report.verdict);
  j["file"] = problem.file;
  nlohmann::json cons = nlohmann::json::array();
  std::string text = fmt::format("{}: {} constraints over {} in {}{}\n", problem.file, problem.constraints.size(),
                                 problem.vars[problem.time_var].name, show_domain(problem.vars[problem.time_var]),
                                 in_unit(problem.vars[problem.time_var].unit));
  if (!laws.empty()) {
    std::string names;
    nlohmann::json jl = {{"file", command.law_path}, {"segments", laws.segments()}};
    for (const std::size_t v : laws.vars) {
      names += (names.empty() ? "" : ", ") + problem.vars[v].name;
      jl["variables"].push_back(problem.vars[v].name);
    }
    j["law"] = jl;
    text += fmt::format("{} {} the law of {} ({} segments)\n", names, laws.vars.size() == 1 ? "follows" : "follow",
                        command.law_path, laws.segments());
  }
  std::size_t width = 14;  // the name column holds the longest name
  for (const auto& r : report.constraints) width = std::max(width, r.name.size());
  const Clock clock = spec_clock(problem);
  const FindingText writer(problem, clock);
  for (const Finding& f : make_findings(problem, report)) {
    cons.push_back(finding_json(problem, f, clock, JsonDetail::Run));
    text += writer.entry(f, width);
  }
  j["constraints"] = cons;
  nlohmann::json units = nlohmann::json::object();
  for (const Variable& v : problem.vars)
    if (!v.unit.empty()) units[v.name] = v.unit;
  if (!units.empty()) j["units"] = units;
  j["stats"] = {{"boxes", report.boxes}, {"seconds", report.seconds}};
  if (report.stopped) j["stopped"] = report.stop_reason;

  std::size_t n_safe = 0, n_viol = 0, n_unk = 0;
  for (const auto& r : report.constraints)
    (r.verdict == Verdict::Safe ? n_safe : r.verdict == Verdict::Violated ? n_viol : n_unk)++;
  text += fmt::format("verdict: {} ({} safe, {} violated, {} unknown); {} boxes, {:.3g} s{}\n",
                      verdict_name(report.verdict), n_safe, n_viol, n_unk, report.boxes, report.seconds,
                      report.stopped ? " (stopped: " + report.stop_reason + ")" : "");

  OutputFailures failed;  // a failed output never stops the others: exit 3 (docs/verifier.md)
  write_report(command.json_path, j.dump(2) + "\n", text, failed);
  if (!command.plot_path.empty())
    failed.attempt([&] { write_plot(laws.empty() ? problem : law_problem(problem, laws), report, command.plot_path); });
  if (const int code = failed.report()) return code;
  switch (report.verdict) {
    case Verdict::Safe: return kSafe;
    case Verdict::Violated: return kViolated;
    case Verdict::Unknown: return kUnknown;
  }
  return kInternal;
}

}  // namespace ivm::cli
