// `optimize --plot` (cli/plot.hpp): the objective along T for the optimised
// law and for fixed values, then each free variable's law in its admissible
// set.
#include "cli/plot.hpp"

#include "cli/gnuplot.hpp"
#include "cli/verify.hpp"
#include "verifier/bounders.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace ivm::cli {

using namespace gnuplot;

namespace {

// The law's values at `when`, one per column.
std::vector<double> law_at(const Law& law, double when) {
  std::vector<double> out(law.names.size());
  for (std::size_t j = 0; j < out.size(); ++j) out[j] = law.at(j, when);
  return out;
}

// The objective at one point (double evaluation, uncertain values at their
// midpoints): what the figure draws between the certified bounds.
double objective_at(const Problem& p, const std::vector<std::size_t>& free_vars, double t, const std::vector<double>& x,
                    std::vector<double>& point, Workspace& ws) {
  point[p.time_var] = t;
  for (std::size_t j = 0; j < free_vars.size(); ++j) point[free_vars[j]] = x[j];
  forward_point(p.dag, point, ws);
  return ws.point[p.objective->expr];
}

// Is x in an admissible box of the step that holds instant t?
bool admissible_at(const opt::OptimizeReport& r, double t, const std::vector<double>& x) {
  for (const opt::StepResult& s : r.steps) {
    if (t < s.time.lo() || t > s.time.hi()) continue;
    for (const Box& b : s.admissible) {
      bool in = true;
      for (std::size_t j = 0; j < x.size(); ++j) in &= b[j].lo() <= x[j] && x[j] <= b[j].hi();
      if (in) return true;
    }
  }
  return false;
}

std::string axis_label(const std::string& name, const std::string& unit) {
  return unit.empty() ? name : name + " [" + unit + "]";
}

}  // namespace

void write_optimize_plot(const Problem& p, const opt::OptimizeReport& r, const std::string& path) {
  if (r.outcome != opt::OptimizeReport::Outcome::Law || r.law.rows() < 2) return;
  const std::vector<std::size_t>& free_vars = r.free_vars;
  const Law& law = r.law;
  const Interval time = p.vars[p.time_var].outer;
  const Variable& tv = p.vars[p.time_var];
  const bool svg = ends_with(path, ".svg");
  const std::size_t panels = (p.objective ? 1 : 0) + free_vars.size();
  const int width = kPanelWidthOneColumn, height = static_cast<int>(panels) * kPanelHeight + 40;
  constexpr int kSamples = 600;

  const HoldSignals hold;
  const PrivateDir dir(path);
  std::string script;
  script += terminal(svg, width, height);
  script += fmt::format("set multiplot layout {},1 title {} noenhanced\n", panels,
                        gnuplot::quoted(p.file + ": the optimised law of " + p.vars[free_vars[0]].name +
                               (free_vars.size() > 1 ? " (and the other free variables)" : "")));
  script += "set grid\nset key outside right top vertical font ',8' samplen 2 noenhanced\n";
  script += fmt::format("set xrange [{}:{}]\n", num(time.lo()), num(time.hi()));
  script += "set xlabel " + gnuplot::quoted(tv.unit.empty() ? tv.name + " (trajectory parameter)" : axis_label(tv.name, tv.unit)) +
            " noenhanced\n";
  const auto file = [&](const std::string& what) { return (dir.path() / (what + ".dat")).string(); };

  if (p.objective) {
    // The seed's Figure 3: the objective along T for the law and for
    // several fixed values (drawn where that value is admissible).
    Workspace ws(p.dag);
    std::vector<double> point = steps::midpoint(p.domain());
    std::vector<std::string> items;
    double top = -INFINITY, bottom = INFINITY;
    std::string law_curve;
    for (int s = 0; s <= kSamples; ++s) {
      const double t = time.lo() + time.width() * s / kSamples;
      const double v = objective_at(p, free_vars, t, law_at(law, t), point, ws);
      if (std::isfinite(v)) top = std::max(top, v), bottom = std::min(bottom, v);
      law_curve += fmt::format("{} {}\n", num(t), std::isfinite(v) ? num(v) : "NaN");
    }
    std::string bound;
    for (const opt::StepResult& s : r.steps) {
      if (std::isfinite(s.objective_upper)) top = std::max(top, s.objective_upper);
      bound += fmt::format("{} {}\n{} {}\n", num(s.time.lo()), num(s.objective_upper), num(s.time.hi()),
                           num(s.objective_upper));
    }
    // Fixed values: the best one (when there is one) and a spread over the
    // first free variable's range, the others following the law.
    std::vector<std::vector<double>> fixed;
    if (r.best_fixed) fixed.push_back(*r.best_fixed);
    const Interval dom = p.vars[free_vars[0]].outer;
    if (free_vars.size() == 1 && dom.is_bounded())
      for (int i = 0; i < 6; ++i) fixed.push_back({dom.lo() + dom.width() * (i + 0.5) / 6});
    write_private(file("law"), law_curve, path);
    write_private(file("bound"), bound, path);
    const char* palette[] = {"#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"};
    for (std::size_t f = 0; f < fixed.size(); ++f) {
      std::string curve;
      bool any = false;
      for (int s = 0; s <= kSamples; ++s) {
        const double t = time.lo() + time.width() * s / kSamples;
        const double v = admissible_at(r, t, fixed[f]) ? objective_at(p, free_vars, t, fixed[f], point, ws) : NAN;
        any |= std::isfinite(v);
        curve += std::isfinite(v) ? fmt::format("{} {}\n", num(t), num(v)) : std::string("\n");
      }
      if (!any) continue;
      const std::string name = fmt::format("fixed{}", f);
      write_private(file(name), curve, path);
      std::string label = p.vars[free_vars[0]].name + " = " + fmt::format("{:.3g}", fixed[f][0]);
      if (!p.vars[free_vars[0]].unit.empty()) label += " " + p.vars[free_vars[0]].unit;
      label += r.best_fixed && f == 0 ? " (best fixed)" : " (fixed)";
      items.push_back(fmt::format("{} using 1:2 with lines lw 1.2 lc rgb '{}' title {}", gnuplot::quoted(file(name)),
                                  palette[f % 7], gnuplot::quoted(label)));
    }
    items.push_back(fmt::format("{} using 1:2 with lines lw 2.5 lc rgb '#1f3b73' title 'optimised law'",
                                gnuplot::quoted(file("law"))));
    items.push_back(fmt::format("{} using 1:2 with lines lw 1.5 dt 2 lc rgb 'black' title 'certified bound (law)'",
                                gnuplot::quoted(file("bound"))));
    if (!std::isfinite(top)) top = 1, bottom = 0;
    const double lo = std::min(0.0, bottom), hi = top + 0.25 * (top - lo);
    script += fmt::format("set title {} noenhanced\n",
                          gnuplot::quoted("objective " + p.objective->text + " along " + tv.name +
                                 " (uncertain values at their midpoints; fixed values where admissible)"));
    script += "set ylabel " + gnuplot::quoted(axis_label(p.objective->text, p.objective->unit)) + " noenhanced\n";
    script += fmt::format("set yrange [{}:{}]\n", num(lo), num(hi > lo ? hi : lo + 1));
    script += plot_command(items);
  }

  // Per free variable: the law inside the admissible band.
  for (std::size_t j = 0; j < free_vars.size(); ++j) {
    const Variable& fv = p.vars[free_vars[j]];
    std::string boxes, curve;
    double lo = INFINITY, hi = -INFINITY;
    for (const opt::StepResult& s : r.steps)
      for (const Box& b : s.admissible) {
        boxes += fmt::format("{} {} {} {} {} {}\n", num(s.time.mid()), num(b[j].mid()), num(s.time.lo()),
                             num(s.time.hi()), num(b[j].lo()), num(b[j].hi()));
        lo = std::min(lo, b[j].lo()), hi = std::max(hi, b[j].hi());
      }
    for (std::size_t k = 0; k < law.rows(); ++k)
      curve += fmt::format("{} {}\n", num(law.times[k].nearest), num(law.values[k][j].nearest));
    const std::string bname = fmt::format("band{}", j), lname = fmt::format("rows{}", j);
    write_private(file(bname), boxes.empty() ? std::string("NaN NaN NaN NaN NaN NaN\n") : boxes, path);
    write_private(file(lname), curve, path);
    if (!(lo < hi)) lo = fv.outer.lo(), hi = fv.outer.hi();
    const double pad = 0.04 * (hi - lo);
    script += fmt::format("set title {} noenhanced\n",
                          gnuplot::quoted("the law of " + fv.name + " (linear between the table's rows) in its admissible set"));
    script += "set ylabel " + gnuplot::quoted(axis_label(fv.name, fv.unit)) + " noenhanced\n";
    script += fmt::format("set yrange [{}:{}]\n", num(lo - pad), num(hi + pad));
    script += fmt::format(
        "plot {} using 1:2:3:4:5:6 with boxxyerror fs solid 0.35 noborder lc rgb '#4c78a8' "
        "title 'admissible (certified per step)', \\\n     {} using 1:2 with linespoints lw 2 pt 7 ps 0.4 "
        "lc rgb '#d62728' title 'law (table rows)'\n",
        gnuplot::quoted(file(bname)), gnuplot::quoted(file(lname)));
  }
  render(dir, std::move(script), hold, path);
}

}  // namespace ivm::cli
