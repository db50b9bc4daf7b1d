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

// The state of a time slice, and its colour in the band and the shaded spans.
enum Class { kClassProven = 0, kClassViolated = 1, kClassProvenViolated = 2, kClassUndecided = 3, kClassCount = 4 };
constexpr const char* kColor[kClassCount] = {"#4c78a8", "#d62728", "#8b0000", "#9a9a9a"};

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

// A limit as a step line along T (the upper bound's upper end, the lower
// bound's lower end, per slice); broken where the limit is unbounded.
std::string limit_data(const Panel& panel, bool upper) {
  std::string out;
  bool in_run = false;
  for (const Slice& s : panel.slices) {
    const Interval& b = upper ? s.hi : s.lo;
    const double v = b.is_empty() ? NAN : upper ? b.hi() : b.lo();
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

}  // namespace

void write_plot(const Problem& p, const VerifyReport& report, const std::string& path) {
  const Interval time = p.vars[p.time_var].outer;
  const std::string& tname = p.vars[p.time_var].name;
  const std::string& tunit = p.vars[p.time_var].unit;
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
                        quoted(p.file + ": enclosures along " + tname));
  script += "set style fill solid 0.6 noborder\nset grid\n";
  script += "set key outside below center horizontal font ',8' samplen 2\n";
  if (n == 0) script += "unset border\nunset tics\nset key off\nset label 'no constraints' at graph 0.5, 0.5 center\nplot [0:1] [0:1] NaN notitle\n";
  for (std::size_t ci = 0; ci < n; ++ci) {
    const Constraint& c = p.constraints[ci];
    const ConstraintReport& r = report.constraints[ci];
    const Panel panel = compute_panel(p, c, r);
    const auto file = [&](const std::string& what) { return dir.path() / fmt::format("c{}_{}.dat", ci, what); };

    script += fmt::format("set title {} noenhanced\n", quoted(c.name + ": " + c.text + "  [" + verdict_name(r.verdict) + "]"));
    // noenhanced: names and units are shown as written (no '_' subscripts, no '^' superscripts).
    script += "set xlabel " + quoted(tunit.empty() ? tname + " (trajectory parameter)" : tname + " [" + tunit + "]") +
              " noenhanced\n";
    script += "set ylabel " + quoted(c.unit.empty() ? "value of " + c.expr_text : c.name + " [" + c.unit + "]") +
              " noenhanced\n";
    script += fmt::format("set xrange [{}:{}]\nset yrange [{}:{}]\n", num(time.lo()), num(time.hi()), num(panel.view_lo),
                          num(panel.view_hi));
    // Violated and undecided time ranges also as shaded spans over the whole
    // panel: a violation 1e-6 wide is invisible in the band itself.
    script += "unset object\n";
    const std::vector<TimeRange>& proven = r.proven_violated;
    const auto spans = [&](const std::vector<TimeRange>& ranges, const char* color) {
      for (const auto& t : ranges) {
        const double w = std::max(t.hi - t.lo, time.width() / 400);  // at least a visible sliver
        script += fmt::format("set object rect from {}, graph 0 to {}, graph 1 behind "
                              "fc rgb '{}' fs transparent solid 0.25 noborder\n",
                              num(t.lo), num(std::min(t.lo + w, time.hi())), color);
      }
    };
    spans(r.unknown, kColor[kClassUndecided]);
    spans(r.violated, kColor[kClassViolated]);
    spans(proven, kColor[kClassProvenViolated]);

    // The legend's first entry, then the band (one element per class, no
    // legend entry of their own), the limits, the witnesses, then the legend
    // entries of the classes present.
    std::vector<std::string> items;
    items.push_back(fmt::format("keyentry with filledcurves lc rgb '{}' title 'enclosure'", kColor[kClassProven]));
    bool present[kClassCount] = {};
    for (int k = 0; k < kClassCount; ++k) {
      const std::string data = band_data(panel, k);
      if (data.empty()) continue;
      present[k] = true;
      write_private(file(fmt::format("band{}", k)), data, path);
      items.push_back(fmt::format("{} using 1:2:3 with filledcurves lc rgb '{}' notitle",
                                  quoted(file(fmt::format("band{}", k)).string()), kColor[k]));
    }
    if (c.kind == Constraint::Kind::NotZero) items.push_back("0 with lines lw 2 lc rgb 'black' title 'zero (forbidden)'");
    for (const bool upper : {false, true}) {
      if ((upper ? c.hi : c.lo) == kNoNode) continue;
      const std::string data = limit_data(panel, upper);
      if (data.empty()) continue;
      const std::string name = upper ? "upper" : "lower";
      write_private(file(name), data, path);
      items.push_back(fmt::format("{} using 1:2 with lines lw 2 {}lc rgb 'black' title '{} bound'",
                                  quoted(file(name).string()), upper ? "" : "dt 2 ", name));
    }
    if (!panel.witnesses.empty()) {
      std::string data;
      for (const auto& w : panel.witnesses) data += fmt::format("{} {}\n", num(w.t), num(w.v));
      write_private(file("witness"), data, path);
      const char* title = panel.witness_undefined   ? "witness (undefined there)"
                          : panel.witnesses.size() > 1 ? "witness (sign change)"
                                                       : "witness";
      items.push_back(fmt::format("{} using 1:2 with points pt 7 ps 1.3 lc rgb 'black' title '{}'",
                                  quoted(file("witness").string()), title));
    }
    if (present[kClassViolated] || !r.violated.empty())
      items.push_back(fmt::format("keyentry with filledcurves lc rgb '{}' title 'certified violation'", kColor[kClassViolated]));
    if (present[kClassProvenViolated] || !proven.empty())
      items.push_back(fmt::format("keyentry with filledcurves lc rgb '{}' title 'proven violated'", kColor[kClassProvenViolated]));
    if (present[kClassUndecided] || !r.unknown.empty())
      items.push_back(fmt::format("keyentry with filledcurves lc rgb '{}' title 'undecided'", kColor[kClassUndecided]));
    script += plot_command(items);
  }
  render(dir, std::move(script), hold, path);
}

}  // namespace ivm::cli
