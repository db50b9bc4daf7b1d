#include "cli/check.hpp"

#include "cli/output.hpp"
#include "cli/units.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

namespace ivm::cli {

std::string show(const Interval& x, int digits) { return format_interval(x, digits); }

std::string show_domain(const Variable& v) {
  if (v.outer.is_empty()) return show(v.outer);
  // The decimal as the reports print numbers (1e-05, as printf does), when
  // its 10 digits are the number itself; else the outward enclosure.
  auto end = [](const std::string& exact, double x, bool lower) {
    if (!exact.empty()) {
      const std::string printed = fmt::format("{:.10g}", std::strtod(exact.c_str(), nullptr));
      const auto same = decimal::compare(printed, exact);
      if (same && *same == 0) return printed;
    }
    return lower ? format_lower(x, 10) : format_upper(x, 10);
  };
  return "[" + end(v.lo_exact, v.outer.lo(), true) + ", " + end(v.hi_exact, v.outer.hi(), false) + "]";
}

namespace {
const char* kind_name(VarKind k) {
  switch (k) {
    case VarKind::Time: return "time";
    case VarKind::Uncertain: return "uncertain";
    case VarKind::Free: return "free";
  }
  return "?";
}
}  // namespace

int run_check(const Problem& problem, const std::string& json_path) {
  Workspace ws(problem.dag);
  forward(problem.dag, problem.domain(), ws);

  nlohmann::json report;
  report["file"] = problem.file;
  report["dag"] = {{"nodes", problem.dag.size()}, {"requested", problem.dag.requested()}};
  nlohmann::json vars = nlohmann::json::array();
  // The hidden time derivatives of free variables are not shown.
  for (const auto& v : problem.vars)
    if (!v.hidden())
      vars.push_back({{"name", v.name},
                      {"kind", kind_name(v.kind)},
                      {"domain", {v.outer.lo(), v.outer.hi()}},
                      {"unit", unit_json(v.unit)}});
  report["variables"] = vars;

  std::string text = fmt::format("{}: {} variables, {} constraints, DAG {} nodes ({} before sharing)\n",
                                 problem.file, vars.size(), problem.constraints.size(),
                                 problem.dag.size(), problem.dag.requested());
  for (const auto& v : problem.vars)
    if (!v.hidden()) text += fmt::format("  {:9} {} in {}{}\n", kind_name(v.kind), v.name, show_domain(v), in_unit(v.unit));

  nlohmann::json cons = nlohmann::json::array();
  for (const auto& c : problem.constraints) {
    const Interval r = ws.values[c.expr];
    // The JSON carries the exact doubles of the enclosure (they are the bounds);
    // the text prints them rounded outward.
    nlohmann::json jc = {{"name", c.name},
                         {"kind", c.kind == Constraint::Kind::NotZero ? "nonzero" : "bounds"},
                         {"text", c.text},
                         {"unit", unit_json(c.unit)},
                         {"expression", c.expr_text}};
    if (r.is_empty()) jc["range"] = nullptr;
    else jc["range"] = {r.lo(), r.hi()};
    cons.push_back(jc);
    text += fmt::format("  {}: range {}{}   ({})\n", c.name, show(r), in_unit(c.unit), c.text);
  }
  report["constraints"] = cons;
  if (!ws.domain_ok)
    text += "  note: some operation is only partly defined on the domain (the ranges cover its defined part)\n";
  report["domain_defined"] = ws.domain_ok;

  if (json_path == "-") {
    write_output("-", report.dump(2) + "\n");
  } else {
    if (!json_path.empty()) write_output(json_path, report.dump(2) + "\n");
    std::fputs(text.c_str(), stdout);
  }
  return kSafe;
}

}  // namespace ivm::cli
