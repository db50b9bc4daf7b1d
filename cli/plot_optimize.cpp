// `optimize --plot` (cli/plot.hpp): the objective's worst case over the
// uncertain values along T for the optimised law and for fixed values (the
// seed's Figure 3), then each free variable's law in its admissible set.
#include "cli/plot.hpp"

#include "cli/gnuplot.hpp"
#include "cli/verify.hpp"
#include "core/law.hpp"
#include "optimizer/objective.hpp"
#include "verifier/scheduler.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace ivm::cli {

using namespace gnuplot;

namespace {

// The worst-case curves are drawn per time slice: about this many in all,
// at least one per step.
constexpr std::size_t kWorstCaseSlices = 300;
// Each slice's bound: maximise to this share of the span the view will
// show (about half a pixel of a panel), within this many boxes. A bound the
// budget leaves looser is still certified, only higher.
constexpr double kWorstCaseShare = 2e-3;
constexpr std::size_t kWorstCaseBoxes = 16;

// The slices of the worst-case curves: each step cut into equal slices,
// about kWorstCaseSlices in all, so that no slice is across a row of the
// law (where its segment's problem changes) or across a step (where the
// admissible sets change). The slices of step k are
// slices[first[k] .. first[k + 1]).
struct Slicing {
  std::vector<Interval> slices;
  std::vector<std::size_t> first;
};

Slicing slice_steps(const std::vector<opt::StepResult>& steps) {
  const std::size_t per_step = std::max<std::size_t>(1, (kWorstCaseSlices + steps.size() - 1) / steps.size());
  Slicing out;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    out.first.push_back(out.slices.size());
    const Interval t = steps[k].time;
    // Both ends of a slice from the same expression: consecutive slices
    // meet exactly, and together cover the step.
    const auto at = [&](std::size_t i) { return i == per_step ? t.hi() : t.lo() + t.width() * i / per_step; };
    for (std::size_t i = 0; i < per_step; ++i) out.slices.push_back(Interval(at(i), at(i + 1)));
  }
  out.first.push_back(out.slices.size());
  return out;
}

// Is x in an admissible box of step s?
bool admissible_on(const opt::StepResult& s, const std::vector<double>& x) {
  for (const Box& b : s.admissible) {
    bool in = true;
    for (std::size_t j = 0; j < x.size(); ++j) in &= b[j].lo() <= x[j] && x[j] <= b[j].hi();
    if (in) return true;
  }
  return false;
}

// What the curves of the figure are: per slice, a certified upper bound of
// the objective over the slice and every uncertain value (NaN where the
// curve is not drawn). curves[0] is the law's, curves[1 + f] fixed[f]'s.
struct WorstCases {
  std::vector<std::vector<double>> curves;
};

// The law's bound on the slices of step k, on the law's segment k (the
// free variables replaced by the law the machine runs): no higher than
// the step's certified bound, which holds on every slice of the step too.
void law_worst_case(const Problem& p, const opt::OptimizeReport& r, const BoundLaw& law, const Slicing& sl,
                    std::size_t k, double tolerance, std::vector<double>& out) {
  const LawSegment seg = law_segment(p, law, k);
  if (seg.empty) return;
  const opt::ObjectiveModel om(seg.problem);
  Workspace ws(seg.problem.dag);
  Box box = seg.problem.domain();
  const Interval step_time = box[p.time_var];
  for (std::size_t i = sl.first[k]; i < sl.first[k + 1]; ++i) {
    box[p.time_var] = intersect(step_time, sl.slices[i]);
    if (box[p.time_var].is_empty()) continue;
    const double upper = opt::maximise(seg.problem, om, box, tolerance, kWorstCaseBoxes, ws).upper;
    const double bound = std::min(upper, r.steps[k].objective_upper);
    out[i] = std::isfinite(bound) ? bound : NAN;
  }
}

// A fixed value's bound on the slices of step k, where it is admissible.
void fixed_worst_case(const Problem& p, const opt::ObjectiveModel& om, const opt::OptimizeReport& r,
                      const Slicing& sl, std::size_t k, const std::vector<double>& x, double tolerance,
                      Workspace& ws, std::vector<double>& out) {
  if (!admissible_on(r.steps[k], x)) return;
  Box box = p.domain();
  for (std::size_t j = 0; j < x.size(); ++j) box[r.free_vars[j]] = Interval(x[j]);
  for (std::size_t i = sl.first[k]; i < sl.first[k + 1]; ++i) {
    box[p.time_var] = sl.slices[i];
    const double upper = opt::maximise(p, om, box, tolerance, kWorstCaseBoxes, ws).upper;
    out[i] = std::isfinite(upper) ? upper : NAN;
  }
}

// The tolerance of the slices' bounds: a share of the span the view shows
// at least, from the lowest step bound of the law to the highest of its
// step bounds and the best fixed value's peak (all drawn); 0 (maximise's
// own, 1e-3 of the value) when that span is empty or unknown.
double slice_tolerance(const opt::OptimizeReport& r) {
  double lo = INFINITY, hi = r.best_fixed ? r.peak_fixed : -INFINITY;
  for (const opt::StepResult& s : r.steps)
    if (std::isfinite(s.objective_upper)) lo = std::min(lo, s.objective_upper), hi = std::max(hi, s.objective_upper);
  const double span = hi - lo;
  return std::isfinite(span) && span > 0 ? kWorstCaseShare * span : 0.0;
}

// Every curve's worst case, a task per curve and step on the run's threads.
WorstCases worst_cases(const Problem& p, const opt::OptimizeReport& r, const Slicing& sl,
                       const std::vector<std::vector<double>>& fixed, unsigned threads) {
  WorstCases w;
  w.curves.assign(1 + fixed.size(), std::vector<double>(sl.slices.size(), NAN));
  const opt::ObjectiveModel om(p);
  const double tolerance = slice_tolerance(r);
  const BoundLaw law{r.law, r.free_vars};
  const std::size_t steps = r.steps.size();
  steps::run_tasks(
      p.dag, w.curves.size() * steps, threads ? threads : std::max(1u, std::thread::hardware_concurrency()),
      std::chrono::milliseconds(0),
      [&](std::size_t task, Workspace& ws) {
        const std::size_t c = task / steps, k = task % steps;
        if (c == 0) law_worst_case(p, r, law, sl, k, tolerance, w.curves[0]);
        else fixed_worst_case(p, om, r, sl, k, fixed[c - 1], tolerance, ws, w.curves[c]);
      },
      [] {});
  return w;
}

// A curve as gnuplot data: a step line, constant on each slice, broken
// where it is not drawn. Returns false when nothing of it is drawn.
bool step_line(const Slicing& sl, const std::vector<double>& values, std::string& data) {
  bool any = false;
  for (std::size_t i = 0; i < sl.slices.size(); ++i) {
    if (!std::isfinite(values[i])) {
      data += "\n";
      continue;
    }
    any = true;
    data += fmt::format("{} {}\n{} {}\n", num(sl.slices[i].lo()), num(values[i]), num(sl.slices[i].hi()),
                        num(values[i]));
  }
  return any;
}

// The values a view of the objective must hold: lowest and highest.
struct Extent {
  double lo = INFINITY, hi = -INFINITY;
  void add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
};

// The y range of the objective's panel: every curve drawn, whole, with a
// small margin above and below (not from 0: the curves' differences are
// what the figure shows).
std::pair<double, double> fitted_range(const Extent& e) {
  if (!(e.lo <= e.hi)) return {0, 1};
  const double span = e.hi - e.lo;
  const double pad = span > 0 ? 0.05 * span : std::max(1e-3 * std::fabs(e.hi), 1e-9);
  return {e.lo - pad, e.hi + pad};
}

std::string axis_label(const std::string& name, const std::string& unit) {
  return unit.empty() ? name : name + " [" + unit + "]";
}

// The fixed values drawn: the best one (when there is one) and a spread
// over the first free variable's range.
std::vector<std::vector<double>> fixed_values(const Problem& p, const opt::OptimizeReport& r) {
  std::vector<std::vector<double>> fixed;
  if (r.best_fixed) fixed.push_back(*r.best_fixed);
  const Interval dom = p.vars[r.free_vars[0]].outer;
  if (r.free_vars.size() == 1 && dom.is_bounded())
    for (int i = 0; i < 6; ++i) fixed.push_back({dom.lo() + dom.width() * (i + 0.5) / 6});
  return fixed;
}

// What the panels put in the picture: the data files (written into the
// private directory once it exists), the script, and the widest legend
// entry, which the legend's margin is made to hold.
struct Figure {
  std::vector<std::pair<std::string, std::string>> files;  // name, content
  std::string script;
  std::size_t widest_entry = 0;

  // A data file, by its name in the private directory (the script's
  // working directory).
  std::string file(const std::string& what, std::string content) {
    files.emplace_back(what + ".dat", std::move(content));
    return gnuplot::quoted(files.back().first);
  }
  // A legend entry, quoted for the script.
  std::string entry(const std::string& title) {
    widest_entry = std::max(widest_entry, title.size());
    return gnuplot::quoted(title);
  }
};

// The objective's panel, the seed's Figure 3: the worst case along T of the
// law and of the fixed values, and the law's certified bound per step.
void objective_panel(const Problem& p, const opt::OptimizeReport& r, unsigned threads, Figure& fig) {
  const Variable& tv = p.vars[p.time_var];
  const Variable& first = p.vars[r.free_vars[0]];
  const Slicing sl = slice_steps(r.steps);
  const std::vector<std::vector<double>> fixed = fixed_values(p, r);
  const WorstCases w = worst_cases(p, r, sl, fixed, threads);
  Extent extent;
  for (const std::vector<double>& c : w.curves)
    for (double v : c) extent.add(v);
  std::string bound;
  for (const opt::StepResult& s : r.steps) {
    extent.add(s.objective_upper);
    const std::string v = std::isfinite(s.objective_upper) ? num(s.objective_upper) : "NaN";
    bound += fmt::format("{} {}\n{} {}\n", num(s.time.lo()), v, num(s.time.hi()), v);
  }
  std::vector<std::string> items;
  const char* palette[] = {"#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"};
  for (std::size_t f = 0; f < fixed.size(); ++f) {
    std::string curve;
    if (!step_line(sl, w.curves[1 + f], curve)) continue;
    std::string label = first.name + " = " + fmt::format("{:.3g}", fixed[f][0]);
    if (!first.unit.empty()) label += " " + first.unit;
    label += r.best_fixed && f == 0 ? " (best fixed, worst case)" : " (fixed, worst case)";
    items.push_back(fmt::format("{} using 1:2 with lines lw 1.2 lc rgb '{}' title {}",
                                fig.file(fmt::format("fixed{}", f), std::move(curve)), palette[f % 7],
                                fig.entry(label)));
  }
  std::string law;
  step_line(sl, w.curves[0], law);
  items.push_back(fmt::format("{} using 1:2 with lines lw 2.5 lc rgb '#1f3b73' title {}",
                              fig.file("law", std::move(law)), fig.entry("optimised law (worst case)")));
  items.push_back(fmt::format("{} using 1:2 with lines lw 1.5 dt 2 lc rgb 'black' title {}",
                              fig.file("bound", std::move(bound)), fig.entry("certified bound (law)")));
  const auto [lo, hi] = fitted_range(extent);
  fig.script += fmt::format("set title {} noenhanced\n",
                            gnuplot::quoted("worst case of " + p.objective->text + " over the uncertain values along " +
                                            tv.name + ": the optimised law and fixed values of " + first.name +
                                            " (where admissible)"));
  fig.script += "set ylabel " + gnuplot::quoted(axis_label(p.objective->text, p.objective->unit)) + " noenhanced\n";
  fig.script += fmt::format("set yrange [{}:{}]\n", num(lo), num(hi));
  fig.script += plot_command(items);
}

// Free variable j's panel: the law inside the admissible band.
void law_panel(const Problem& p, const opt::OptimizeReport& r, std::size_t j, Figure& fig) {
  const Variable& fv = p.vars[r.free_vars[j]];
  std::string boxes, curve;
  double lo = INFINITY, hi = -INFINITY;
  for (const opt::StepResult& s : r.steps)
    for (const Box& b : s.admissible) {
      boxes += fmt::format("{} {} {} {} {} {}\n", num(s.time.mid()), num(b[j].mid()), num(s.time.lo()),
                           num(s.time.hi()), num(b[j].lo()), num(b[j].hi()));
      lo = std::min(lo, b[j].lo()), hi = std::max(hi, b[j].hi());
    }
  for (std::size_t k = 0; k < r.law.rows(); ++k)
    curve += fmt::format("{} {}\n", num(r.law.times[k].nearest), num(r.law.values[k][j].nearest));
  if (boxes.empty()) boxes = "NaN NaN NaN NaN NaN NaN\n";
  if (!(lo < hi)) lo = fv.outer.lo(), hi = fv.outer.hi();
  const double pad = 0.04 * (hi - lo);
  fig.script += fmt::format(
      "set title {} noenhanced\n",
      gnuplot::quoted("the law of " + fv.name + " (linear between the table's rows) in its admissible set"));
  fig.script += "set ylabel " + gnuplot::quoted(axis_label(fv.name, fv.unit)) + " noenhanced\n";
  fig.script += fmt::format("set yrange [{}:{}]\n", num(lo - pad), num(hi + pad));
  fig.script += fmt::format(
      "plot {} using 1:2:3:4:5:6 with boxxyerror fs solid 0.35 noborder lc rgb '#4c78a8' title {}, \\\n"
      "     {} using 1:2 with linespoints lw 2 pt 7 ps 0.4 lc rgb '#d62728' title {}\n",
      fig.file(fmt::format("band{}", j), std::move(boxes)), fig.entry("admissible (certified per step)"),
      fig.file(fmt::format("rows{}", j), std::move(curve)), fig.entry("law (table rows)"));
}

// The panels share the T axis: the same range and the same margins, so that
// an instant is at the same column in every panel whatever its tick labels
// and legend. The left margin holds tick labels of up to about 8 characters
// and the axis label; the right one the legend, its widest entry (in the
// legend's smaller font, about 0.7 of a margin character) and its sample.
constexpr int kLeftMargin = 12;  // characters
int right_margin(std::size_t widest_entry) {
  return std::max(24, 8 + static_cast<int>(std::ceil(0.7 * static_cast<double>(widest_entry))));
}

// The multiplot's set-up: its title (the spec's name, not the path it was
// given by), the legend, the shared T axis and margins.
std::string figure_setup(const Problem& p, const opt::OptimizeReport& r, std::size_t panels, std::size_t widest_entry) {
  const Interval time = p.vars[p.time_var].outer;
  const Variable& tv = p.vars[p.time_var];
  const std::string spec = std::filesystem::path(p.file).filename().string();
  std::string script = fmt::format(
      "set multiplot layout {},1 title {} noenhanced\n", panels,
      gnuplot::quoted(spec + ": the optimised law of " + p.vars[r.free_vars[0]].name +
                      (r.free_vars.size() > 1 ? " (and the other free variables)" : "")));
  script += "set grid\nset key outside right top vertical font ',8' samplen 2 noenhanced\n";
  script += fmt::format("set lmargin {}\nset rmargin {}\n", kLeftMargin, right_margin(widest_entry));
  script += fmt::format("set xrange [{}:{}]\n", num(time.lo()), num(time.hi()));
  script += "set xlabel " +
            gnuplot::quoted(tv.unit.empty() ? tv.name + " (trajectory parameter)" : axis_label(tv.name, tv.unit)) +
            " noenhanced\n";
  return script;
}

}  // namespace

void write_optimize_plot(const Problem& p, const opt::OptimizeReport& r, const std::string& path, unsigned threads) {
  if (r.outcome != opt::OptimizeReport::Outcome::Law || r.law.rows() < 2) return;
  const std::size_t panels = (p.objective ? 1 : 0) + r.free_vars.size();
  // The panels, computed before the signals are held: the worst cases take
  // a while, and Ctrl-C must still stop them.
  Figure fig;
  if (p.objective) objective_panel(p, r, threads, fig);
  for (std::size_t j = 0; j < r.free_vars.size(); ++j) law_panel(p, r, j, fig);

  const HoldSignals hold;
  const PrivateDir dir(path);
  for (const auto& [name, content] : fig.files) write_private(dir.path() / name, content, path);
  std::string script = terminal(ends_with(path, ".svg"), kPanelWidthOneColumn,
                                static_cast<int>(panels) * kPanelHeight + 40);
  script += figure_setup(p, r, panels, fig.widest_entry);
  script += "cd " + gnuplot::quoted(dir.path().string()) + "\n";  // where the data files are
  render(dir, script + fig.script, hold, path);
}

}  // namespace ivm::cli
