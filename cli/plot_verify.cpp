// `verify --plot` (cli/plot.hpp): per constraint, its enclosure along T as
// a band of time slices coloured by what the run found there, against its
// limits, with its witnesses and its violated and undecided time ranges.
#include "cli/plot.hpp"

#include "cli/gnuplot.hpp"
#include "cli/output.hpp"
#include "cli/verify.hpp"
#include "verifier/bounders.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace ivm::cli {

using namespace gnuplot;

namespace {

namespace fs = std::filesystem;

constexpr int kSlices = 240;
constexpr std::size_t kTwoColumnsFrom = 6;

// The state of a time slice, and its colour in the band, its edges and the
// shaded spans. The two colours of a violation differ in hue and in
// lightness (orange, dark red), so that a violation found somewhere in a
// range is not taken at a glance for one at every instant, and neither for
// the black limits.
enum Class { kClassProven = 0, kClassViolated = 1, kClassProvenViolated = 2, kClassUndecided = 3, kClassCount = 4 };
constexpr const char* kColor[kClassCount] = {"#4c78a8", "#f28e2b", "#8b0000", "#9a9a9a"};
// What the legend calls each class.
constexpr const char* kClassName[kClassCount] = {"enclosure", "certified violation", "violated at every instant",
                                                 "undecided"};
// The legend's own area right of each panel (characters): wide enough for
// its longest entry, the same for every panel so that the panels of a
// column line up.
constexpr int kKeyMargin = 31;

bool overlaps(const std::vector<TimeRange>& ranges, double lo, double hi) {
  for (const auto& r : ranges)
    if (r.lo <= hi && lo <= r.hi) return true;
  return false;
}

// The enclosure of the constraint's expression over one time slice and all
// uncertain ranges: natural evaluation intersected with the mean-value form.
Interval slice_enclosure(const Problem& p, const Constraint& c, Box box, Workspace& ws,
                         const std::vector<NodeId>& nodes, const std::vector<std::uint32_t>& vars) {
  forward_gradient(p.dag, box, ws, nodes, vars);
  Interval e = ws.values[c.expr];
  std::vector<Interval> g(vars.size());
  const Interval* row = gradient_row(ws, c.expr, vars.size());
  for (std::size_t j = 0; j < vars.size(); ++j) g[j] = row[j];
  if (!ws.continuous) return e;
  Box m(box.size());
  for (std::size_t i = 0; i < box.size(); ++i) m[i] = Interval(box[i].mid());
  forward(p.dag, m, ws, nodes);
  RoundingUpward up;
  Interval acc = ws.values[c.expr];
  for (std::size_t j = 0; j < vars.size(); ++j) acc += g[j] * (box[vars[j]] - m[vars[j]]);
  const Interval r = intersect(e, acc);
  return r.is_empty() ? e : r;
}

struct Slice {
  double t0, t1;
  Interval e;       // the enclosure over the slice (empty: undefined throughout)
  int cls;          // Class
  Interval lo, hi;  // the bounds' enclosures over the slice
};

// What one panel draws, and the view it is drawn in.
struct Panel {
  std::vector<Slice> slices;
  double view_lo = 0, view_hi = 0;
  struct Point {
    double t, v;
  };
  std::vector<Point> witnesses;
  bool witness_undefined = false;
};

// The view: the hull of the finite values drawn (enclosure ends, limits, the
// zero of `!= 0`, witness values), with a margin; unbounded ends are drawn to
// its edges.
void choose_view(Panel& panel, const Constraint& c, const ConstraintReport& r) {
  double lo = INFINITY, hi = -INFINITY;
  const auto take = [&](double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  };
  for (const Slice& s : panel.slices) {
    if (!s.e.is_empty()) take(s.e.lo()), take(s.e.hi());
    if (c.lo != kNoNode && !s.lo.is_empty()) take(s.lo.lo());
    if (c.hi != kNoNode && !s.hi.is_empty()) take(s.hi.hi());
  }
  if (c.kind == Constraint::Kind::NotZero) take(0);
  if (r.witness) {
    if (!r.witness->value.is_empty()) take(r.witness->value.lo()), take(r.witness->value.hi());
    if (r.witness->other && !r.witness->other_value.is_empty())
      take(r.witness->other_value.lo()), take(r.witness->other_value.hi());
  }
  if (lo > hi) lo = -1, hi = 1;  // nothing finite to show
  double pad = (hi - lo) * 0.06;
  if (!(pad > 0)) pad = lo == 0 ? 1 : std::fabs(lo) * 0.1;
  if (std::isfinite(lo - pad) && std::isfinite(hi + pad)) lo -= pad, hi += pad;
  panel.view_lo = lo;
  panel.view_hi = hi;
}

double clip(const Panel& panel, double v) { return std::clamp(v, panel.view_lo, panel.view_hi); }

// A drawable value of an enclosure: its midpoint, or its finite end.
double point_value(const Panel& panel, const Interval& v) {
  if (v.is_bounded()) return clip(panel, v.mid());
  if (std::isfinite(v.lo())) return clip(panel, v.lo());
  if (std::isfinite(v.hi())) return clip(panel, v.hi());
  return clip(panel, 0);
}

Panel compute_panel(const Problem& p, const Constraint& c, const ConstraintReport& r) {
  Panel panel;
  const Interval time = p.vars[p.time_var].outer;
  const Box domain = p.domain();
  Workspace ws(p.dag), wb(p.dag);
  const std::vector<NodeId> nodes = cone(p.dag, std::vector<NodeId>{c.expr});
  std::vector<std::uint32_t> vars;
  for (NodeId id : nodes)
    if (p.dag.node(id).op == Op::Var) vars.push_back(static_cast<std::uint32_t>(p.dag.node(id).k));
  std::vector<NodeId> bound_roots;
  if (c.lo != kNoNode) bound_roots.push_back(c.lo);
  if (c.hi != kNoNode) bound_roots.push_back(c.hi);
  const std::vector<NodeId> bound_nodes = cone(p.dag, bound_roots);
  const std::vector<TimeRange>& proven = r.proven_violated;
  for (int s = 0; s < kSlices; ++s) {
    const double lo = time.lo() + time.width() * s / kSlices;
    const double hi = s == kSlices - 1 ? time.hi() : time.lo() + time.width() * (s + 1) / kSlices;
    Box box = domain;
    box[p.time_var] = Interval(lo, hi);
    Slice slice{lo, hi, slice_enclosure(p, c, box, ws, nodes, vars), kClassProven, Interval::empty(), Interval::empty()};
    slice.cls = overlaps(proven, lo, hi)       ? kClassProvenViolated
                : overlaps(r.violated, lo, hi) ? kClassViolated
                : overlaps(r.unknown, lo, hi)  ? kClassUndecided
                                               : kClassProven;
    if (!bound_nodes.empty()) {
      forward(p.dag, box, wb, bound_nodes);
      if (c.lo != kNoNode) slice.lo = wb.values[c.lo];
      if (c.hi != kNoNode) slice.hi = wb.values[c.hi];
    }
    panel.slices.push_back(slice);
  }
  choose_view(panel, c, r);
  if (r.witness) {
    const Witness& w = *r.witness;
    panel.witness_undefined = w.undefined || w.value.is_empty();
    // An undefined witness sits on the limit it breaks (or the zero line).
    const auto value = [&](const Interval& v) {
      if (!v.is_empty()) return point_value(panel, v);
      const Slice& s = panel.slices[0];
      if (c.hi != kNoNode && !s.hi.is_empty()) return point_value(panel, s.hi);
      if (c.lo != kNoNode && !s.lo.is_empty()) return point_value(panel, s.lo);
      return clip(panel, 0);
    };
    panel.witnesses.push_back({w.point[p.time_var].mid(), value(w.value)});
    if (w.other) panel.witnesses.push_back({w.other->at(p.time_var).mid(), value(w.other_value)});
  }
  return panel;
}

// Band data of one class: for each slice two rows `T lo hi` (a step), runs
// of consecutive slices of the class separated by a blank line (one polygon
// each). Unbounded ends are the view's edges.
std::string band_data(const Panel& panel, int cls) {
  std::string out;
  bool in_run = false;
  for (const Slice& s : panel.slices) {
    if (s.cls != cls || s.e.is_empty()) {
      if (in_run) out += "\n";
      in_run = false;
      continue;
    }
    const double lo = std::isfinite(s.e.lo()) ? clip(panel, s.e.lo()) : panel.view_lo;
    const double hi = std::isfinite(s.e.hi()) ? clip(panel, s.e.hi()) : panel.view_hi;
    out += fmt::format("{} {} {}\n{} {} {}\n", num(s.t0), num(lo), num(hi), num(s.t1), num(lo), num(hi));
    in_run = true;
  }
  return out;
}

// A step line along T, two rows `T v` per slice from `value` (NaN: not
// drawn there), runs separated by a blank line (gnuplot breaks the line).
template <class Value>
std::string step_line(const Panel& panel, Value value) {
  std::string out;
  bool in_run = false;
  for (const Slice& s : panel.slices) {
    const double v = value(s);
    if (!std::isfinite(v)) {
      if (in_run) out += "\n";
      in_run = false;
      continue;
    }
    out += fmt::format("{} {}\n{} {}\n", num(s.t0), num(v), num(s.t1), num(v));
    in_run = true;
  }
  return out;
}

// A limit as a step line along T (the upper bound's upper end, the lower
// bound's lower end, per slice); broken where the limit is unbounded.
std::string limit_data(const Panel& panel, bool upper) {
  return step_line(panel, [&](const Slice& s) -> double {
    const Interval& b = upper ? s.hi : s.lo;
    return b.is_empty() ? NAN : upper ? b.hi() : b.lo();
  });
}

// The band's edges of one class, its lower ends then its upper ends, as step
// lines drawn over the fill: a tight enclosure in a view that also holds
// limits far away is thinner than a pixel, and its fill alone would not
// show; the edges are drawn where the enclosure's ends are, nothing wider.
// An end that is unbounded or outside the view has no edge (the fill goes to
// the view's edge there).
std::string edge_data(const Panel& panel, int cls) {
  std::string out;
  for (const bool upper : {false, true}) {
    out += step_line(panel, [&](const Slice& s) -> double {
      if (s.cls != cls || s.e.is_empty()) return NAN;
      const double v = upper ? s.e.hi() : s.e.lo();
      return panel.view_lo <= v && v <= panel.view_hi ? v : NAN;
    });
    out += "\n";
  }
  return out.size() > 2 ? out : std::string();
}

// The set-up of one panel: its title, its axes' labels and ranges.
std::string panel_axes(const Problem& p, const Constraint& c, const ConstraintReport& r, const Panel& panel) {
  const Interval time = p.vars[p.time_var].outer;
  const std::string& tname = p.vars[p.time_var].name;
  const std::string& tunit = p.vars[p.time_var].unit;
  std::string script =
      fmt::format("set title {} noenhanced\n", quoted(c.name + ": " + c.text + "  [" + verdict_name(r.verdict) + "]"));
  // noenhanced: names and units are shown as written (no '_' subscripts, no '^' superscripts).
  script += "set xlabel " + quoted(tunit.empty() ? tname + " (trajectory parameter)" : tname + " [" + tunit + "]") +
            " noenhanced\n";
  script += "set ylabel " + quoted(c.unit.empty() ? "value of " + c.expr_text : c.name + " [" + c.unit + "]") +
            " noenhanced\n";
  script += fmt::format("set xrange [{}:{}]\nset yrange [{}:{}]\n", num(time.lo()), num(time.hi()), num(panel.view_lo),
                        num(panel.view_hi));
  return script;
}

// The parts of the sorted ranges `from` outside every range of `removed`.
std::vector<TimeRange> outside(const std::vector<TimeRange>& from, const std::vector<TimeRange>& removed) {
  std::vector<TimeRange> out;
  for (TimeRange t : from) {
    for (const TimeRange& cut : removed) {
      if (cut.hi <= t.lo || t.hi <= cut.lo) continue;
      if (t.lo < cut.lo) out.push_back({t.lo, cut.lo});
      t.lo = cut.hi;
      if (t.lo >= t.hi) break;
    }
    if (t.lo < t.hi) out.push_back(t);
  }
  return out;
}

// Violated and undecided time ranges as shaded spans over the whole panel,
// behind the curves: a violation 1e-6 wide is invisible in the band itself.
// A range violated at every instant is shaded in its own colour only, not
// under the colour of the certified violation that holds it too: two
// transparent colours over each other would make a third the legend does
// not name.
std::string shaded_spans(const ConstraintReport& r, const Interval& time) {
  std::string script = "unset object\n";
  const auto spans = [&](const std::vector<TimeRange>& ranges, int cls) {
    for (const auto& t : ranges) {
      const double w = std::max(t.hi - t.lo, time.width() / 400);  // at least a visible sliver
      script += fmt::format("set object rect from {}, graph 0 to {}, graph 1 behind "
                            "fc rgb '{}' fs transparent solid 0.25 noborder\n",
                            num(t.lo), num(std::min(t.lo + w, time.hi())), kColor[cls]);
    }
  };
  spans(r.unknown, kClassUndecided);
  spans(outside(r.violated, r.proven_violated), kClassViolated);
  spans(r.proven_violated, kClassProvenViolated);
  return script;
}

// The data files of one panel, in the private directory.
struct PanelFiles {
  const PrivateDir& dir;
  std::size_t ci;
  const std::string& for_path;
  std::string write(const std::string& what, const std::string& data) const {
    const fs::path file = dir.path() / fmt::format("c{}_{}.dat", ci, what);
    write_private(file, data, for_path);
    return quoted(file.string());
  }
};

// The band, one element per class and its edges (no legend entries of their
// own); which classes it has in `present`.
void add_band(std::vector<std::string>& items, const Panel& panel, const PanelFiles& files, bool (&present)[kClassCount]) {
  for (int k = 0; k < kClassCount; ++k) {
    const std::string data = band_data(panel, k);
    if (data.empty()) continue;
    present[k] = true;
    items.push_back(fmt::format("{} using 1:2:3 with filledcurves lc rgb '{}' notitle",
                                files.write(fmt::format("band{}", k), data), kColor[k]));
    const std::string edges = edge_data(panel, k);
    if (!edges.empty())
      items.push_back(fmt::format("{} using 1:2 with lines lw 1.5 lc rgb '{}' notitle",
                                  files.write(fmt::format("edge{}", k), edges), kColor[k]));
  }
}

// The limits (and the zero of `!= 0`) and the witnesses.
void add_limits_and_witnesses(std::vector<std::string>& items, const Constraint& c, const Panel& panel,
                              const PanelFiles& files) {
  if (c.kind == Constraint::Kind::NotZero) items.push_back("0 with lines lw 2 lc rgb 'black' title 'zero (forbidden)'");
  for (const bool upper : {false, true}) {
    if ((upper ? c.hi : c.lo) == kNoNode) continue;
    const std::string data = limit_data(panel, upper);
    if (data.empty()) continue;
    const std::string name = upper ? "upper" : "lower";
    items.push_back(fmt::format("{} using 1:2 with lines lw 2 {}lc rgb 'black' title '{} bound'",
                                files.write(name, data), upper ? "" : "dt 2 ", name));
  }
  if (panel.witnesses.empty()) return;
  std::string data;
  for (const auto& w : panel.witnesses) data += fmt::format("{} {}\n", num(w.t), num(w.v));
  const char* title = panel.witness_undefined       ? "witness (undefined there)"
                      : panel.witnesses.size() > 1 ? "witness (sign change)"
                                                   : "witness";
  items.push_back(fmt::format("{} using 1:2 with points pt 7 ps 1.3 lc rgb 'black' title '{}'",
                              files.write("witness", data), title));
}

// One panel's plot command: the legend's first entry, the band, the limits,
// the witnesses, then the legend entries of the classes present.
std::string panel_plot(const Problem& p, std::size_t ci, const ConstraintReport& r, const PanelFiles& files) {
  const Constraint& c = p.constraints[ci];
  const Panel panel = compute_panel(p, c, r);
  std::string script = panel_axes(p, c, r, panel) + shaded_spans(r, p.vars[p.time_var].outer);
  std::vector<std::string> items;
  items.push_back(fmt::format("keyentry with filledcurves lc rgb '{}' title '{}'", kColor[kClassProven],
                              kClassName[kClassProven]));
  bool present[kClassCount] = {};
  add_band(items, panel, files, present);
  add_limits_and_witnesses(items, c, panel, files);
  const bool shaded[kClassCount] = {false, !r.violated.empty(), !r.proven_violated.empty(), !r.unknown.empty()};
  for (int k = kClassViolated; k < kClassCount; ++k)
    if (present[k] || shaded[k])
      items.push_back(fmt::format("keyentry with filledcurves lc rgb '{}' title '{}'", kColor[k], kClassName[k]));
  return script + plot_command(items);
}

}  // namespace

void write_plot(const Problem& p, const VerifyReport& report, const std::string& path) {
  const bool svg = ends_with(path, ".svg");
  const std::size_t n = p.constraints.size();
  const std::size_t cols = n >= kTwoColumnsFrom ? 2 : 1, rows = std::max<std::size_t>(1, (n + cols - 1) / cols);
  const int width = static_cast<int>(cols) * (cols == 1 ? kPanelWidthOneColumn : kPanelWidthTwoColumns);
  const int height = static_cast<int>(rows) * kPanelHeight + 40;

  const HoldSignals hold;  // no interrupt between here and the removal of `dir`
  const PrivateDir dir(path);
  std::string script;
  script += terminal(svg, width, height);
  script += fmt::format("set multiplot layout {},{} rowsfirst title {} noenhanced\n", rows, cols,
                        quoted(p.file + ": enclosures along " + p.vars[p.time_var].name));
  script += "set style fill solid 0.6 noborder\nset grid\n";
  // The legend in an area of its own right of the view, top down: never over
  // the curves, the axis labels or the ticks.
  script += fmt::format("set key outside right top vertical Left reverse font ',8' samplen 2\nset rmargin {}\n",
                        kKeyMargin);
  if (n == 0) script += "unset border\nunset tics\nset key off\nset label 'no constraints' at graph 0.5, 0.5 center\nplot [0:1] [0:1] NaN notitle\n";
  for (std::size_t ci = 0; ci < n; ++ci) script += panel_plot(p, ci, report.constraints[ci], PanelFiles{dir, ci, path});
  render(dir, std::move(script), hold, path);
}

}  // namespace ivm::cli
