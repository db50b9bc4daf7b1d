#include "cli/verify.hpp"

#include "cli/check.hpp"
#include "cli/json.hpp"
#include "cli/output.hpp"
#include "cli/units.hpp"
#include "cli/plot.hpp"
#include "core/law.hpp"
#include "parser/law.hpp"
#include "verifier/law.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <memory>
#include <cstdio>
#include <unistd.h>

namespace ivm::cli {

namespace {


std::string num(double x) { return fmt::format("{:.10g}", x); }

std::string time_ranges(const std::vector<TimeRange>& r, std::size_t max_shown = 4) {
  std::string s;
  for (std::size_t i = 0; i < r.size() && i < max_shown; ++i) {
    if (i) s += ", ";
    s += "[" + format_lower(r[i].lo, 8) + ", " + format_upper(r[i].hi, 8) + "]";
  }
  if (r.size() > max_shown) s += fmt::format(" and {} more", r.size() - max_shown);
  return s;
}

// "e3x = 1e-04 m (upper end), dz = -1e-05 m (lower end), dx = 3e-05 m"
// "e3x = 0.0001 m (upper end), dz = -1e-05 m (lower end), phi = 0.4 rad;
// other uncertainties at their midpoints": a machinist reads the tolerance
// corner first. Uncertain quantities strictly inside their range are only
// listed when few.
std::string describe_point(const Problem& p, const Box& w, const std::vector<std::uint32_t>& vars) {
  std::vector<std::string> at_end, inside;
  for (std::uint32_t v : vars) {
    if (v == p.time_var || p.vars[v].hidden()) continue;
    const Variable& var = p.vars[v];
    const double x = w[v].mid();
    std::string where;
    if (!var.outer.is_degenerate() && var.inner.is_bounded()) {
      if (x == var.inner.hi()) where = " (upper end)";
      else if (x == var.inner.lo()) where = " (lower end)";
    }
    const std::string item = var.name + " = " + num(x) + in_unit(var.unit) + where;
    (where.empty() && var.kind == VarKind::Uncertain ? inside : at_end).push_back(item);
  }
  std::string s;
  auto list = [&s](const std::vector<std::string>& items) {
    for (const auto& item : items) s += (s.empty() ? "" : ", ") + item;
  };
  list(at_end);
  if (inside.size() <= 6) list(inside);
  else
    s += std::string(s.empty() ? "" : "; ") + std::to_string(inside.size()) +
         (s.empty() ? " uncertainties" : " other uncertainties") + " inside their ranges (values in --json)";
  return s;
}

nlohmann::json point_json(const Problem& p, const Box& w) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < p.vars.size(); ++i)
    if (!p.vars[i].hidden()) j[p.vars[i].name] = w[i].mid();
  return j;
}

// The bounds of a constraint over the whole domain (they may depend on
// time and uncertain names).
struct Limits {
  Interval lo = Interval::entire(), hi = Interval::entire();
};
Limits limits_over_domain(const Problem& p, const Constraint& c) {
  Limits l;
  if (c.kind != Constraint::Kind::Bounds) return l;
  Workspace ws(p.dag);
  forward(p.dag, p.domain(), ws);
  if (c.lo != kNoNode) l.lo = ws.values[c.lo];
  if (c.hi != kNoNode) l.hi = ws.values[c.hi];
  return l;
}

// A certified lower bound of the distance from the range to the limits (the
// smaller of the two sides), rounded downward; NaN when it is not positive.
double safety_margin(const Constraint& c, const Interval& range, const Limits& l) {
  if (range.is_empty()) return std::nan("");
  double m = Interval::inf();
  if (c.kind == Constraint::Kind::NotZero) {
    m = range.mig();
  } else {
    if (c.hi != kNoNode) m = std::min(m, certified_margin(Side::Upper, range, l.hi));  // H - e
    if (c.lo != kNoNode) m = std::min(m, certified_margin(Side::Lower, range, l.lo));  // e - L
  }
  return m > 0 && std::isfinite(m) ? m : std::nan("");
}

std::string limits_text(const Constraint& c, const Limits& l, const std::string& unit) {
  if (c.kind == Constraint::Kind::NotZero) return "limit != 0";
  auto bound = [&](const Interval& b, bool upper) {
    if (b.is_degenerate() || (b.is_bounded() && b.width() < 1e-9 * std::max(1.0, b.mag())))
      return num(upper ? b.lo() : b.hi());
    return show(b, 6);
  };
  std::string s;
  if (c.lo != kNoNode && c.hi != kNoNode)
    s = "limits " + bound(l.lo, false) + (c.lo_strict ? " < " : " <= ") + ".." + (c.hi_strict ? " < " : " <= ") +
        bound(l.hi, true);
  else if (c.hi != kNoNode)
    s = std::string("limit ") + (c.hi_strict ? "< " : "<= ") + bound(l.hi, true);
  else
    s = std::string("limit ") + (c.lo_strict ? "> " : ">= ") + bound(l.lo, false);
  return s + unit;
}

// Units: the constraint's after its values (range, bound, excess), the time
// line's after every time, each variable's after its witness coordinate.
// `width` is the name column's width.
std::string summary_line(const Problem& p, const Constraint& c, const ConstraintReport& r, std::size_t width) {
  const std::string cu = in_unit(c.unit), tu = in_unit(p.vars[p.time_var].unit);
  const std::string& t_name = p.vars[p.time_var].name;
  const std::string pad(width + 13, ' ');  // continuation lines start where the verdict's text does
  std::string s = fmt::format("  {:<{}} {:<9}", r.name, width,
                              r.verdict == Verdict::Violated ? "VIOLATED" : verdict_name(r.verdict));
  auto budget_note = [&] {
    if (r.budget_exhausted) return fmt::format(" (box budget of {} exhausted: raise --max-boxes)", r.max_boxes);
    if (r.mapping_stopped) return std::string(" (mapping of the violated ranges stopped at its budget)");
    return std::string();
  };
  if (r.verdict == Verdict::Safe) {
    const Limits l = limits_over_domain(p, c);
    s += " range " + show(r.range) + cu + "; " + limits_text(c, l, cu);
    const double m = safety_margin(c, r.range, l);
    if (!std::isnan(m)) s += "; margin " + format_lower(m, 4) + cu;
    return s + "\n";
  }
  if (r.verdict == Verdict::Unknown)
    return s + " undecided for " + t_name + " in " + time_ranges(r.unknown) + tu + "; range " + show(r.range) + cu +
           budget_note() + "\n";
  const Witness& w = *r.witness;
  const double t = w.point[p.time_var].mid();
  if (w.undefined) {
    s += fmt::format(" expression undefined at {} = {}{}", t_name, num(t), tu);
  } else if (c.kind == Constraint::Kind::NotZero) {
    if (w.other)
      s += fmt::format(" crosses zero: {}{} at {} = {}{}, {}{} at {} = {}{}", show(w.value, 6), cu, t_name, num(t),
                       tu, show(w.other_value, 6), cu, t_name, num(w.other->at(p.time_var).mid()), tu);
    else
      s += fmt::format(" is zero at {} = {}{}", t_name, num(t), tu);
  } else {
    const bool upper = r.broken_bound == Side::Upper;
    Workspace ws(p.dag);
    forward(p.dag, w.point, ws);
    const Interval bound = ws.values[upper ? c.hi : c.lo];
    s += fmt::format(" {} its {} bound {}{} by at least {}{} at {} = {}{}", upper ? "over" : "under",
                     upper ? "upper" : "lower", num(upper ? bound.hi() : bound.lo()), cu,
                     format_lower(r.excess, 4), cu, t_name, num(t), tu);
  }
  if (w.maybe_undefined) s += " (or undefined there)";
  s += "\n" + pad + "violated somewhere in " + t_name + " in " + time_ranges(r.violated) + tu;
  if (!r.proven_violated.empty())
    s += "\n" + pad + "violated at every instant of " + t_name + " in " + time_ranges(r.proven_violated) + tu;
  const std::string at = describe_point(p, w.point, r.vars);
  if (!at.empty()) s += "\n" + pad + "witness: " + at;
  if (!r.unknown.empty() || r.budget_exhausted || r.mapping_stopped) {
    s += "\n" + pad + "undecided";
    if (!r.unknown.empty()) s += " for " + t_name + " in " + time_ranges(r.unknown) + tu;
    s += budget_note();
  }
  return s + "\n";
}

}  // namespace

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
                                 problem.vars[problem.time_var].name, show(problem.vars[problem.time_var].outer),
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
  for (std::size_t i = 0; i < report.constraints.size(); ++i) {
    const ConstraintReport& r = report.constraints[i];
    const Constraint& c = problem.constraints[i];
    nlohmann::json jc = {{"name", r.name}, {"verdict", verdict_name(r.verdict)}, {"range", range_json(r.range)},
                         {"boxes", r.boxes}, {"text", c.text}, {"unit", unit_json(c.unit)},
                         {"expression", c.expr_text}};
    if (r.witness) {
      jc["witness"] = point_json(problem, r.witness->point);
      jc["witness_value"] = range_json(r.witness->value);
      if (r.witness->undefined) jc["undefined"] = true;
      if (r.witness->maybe_undefined) jc["maybe_undefined"] = true;
      if (r.witness->other) {
        jc["witness_other"] = point_json(problem, *r.witness->other);
        jc["witness_other_value"] = range_json(r.witness->other_value);
      }
      if (r.broken_bound) {
        jc["bound"] = r.broken_bound == Side::Upper ? "upper" : "lower";
        jc["excess"] = r.excess;
      }
      jc["violated"] = ranges_json(r.violated);
      jc["proven_violated"] = ranges_json(r.proven_violated);
    }
    if (r.verdict == Verdict::Safe) {
      const double m = safety_margin(c, r.range, limits_over_domain(problem, c));
      if (!std::isnan(m)) jc["margin"] = m;
    }
    if (r.budget_exhausted) jc["budget_exhausted"] = true;
    if (r.mapping_stopped) jc["mapping_stopped"] = true;
    jc["max_boxes"] = r.max_boxes;
    if (!r.unknown.empty()) jc["unknown"] = ranges_json(r.unknown);
    cons.push_back(jc);
    text += summary_line(problem, c, r, width);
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
