#include "cli/plot.hpp"

#include "cli/output.hpp"
#include "cli/verify.hpp"

#include <fmt/core.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

namespace ivm::cli {

namespace {

constexpr int kSlices = 240;

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool overlaps(const std::vector<TimeRange>& ranges, double lo, double hi) {
  for (const auto& r : ranges)
    if (r.lo <= hi && lo <= r.hi) return true;
  return false;
}

// gnuplot string literal (single quotes: no escapes but '' for ').
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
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

}  // namespace

void check_plot_path(const std::string& path) {
  if (!ends_with(path, ".svg") && !ends_with(path, ".png"))
    throw BadOption("--plot " + path + ": the file name must end in .svg or .png");
}

void write_plot(const Problem& p, const VerifyReport& report, const std::string& path) {
  namespace fs = std::filesystem;
  const Interval time = p.vars[p.time_var].outer;
  const std::string& tname = p.vars[p.time_var].name;
  const std::string& tunit = p.vars[p.time_var].unit;
  char dir_tmpl[] = "/tmp/ivmotion_plot_XXXXXX";
  if (!mkdtemp(dir_tmpl)) throw std::runtime_error("cannot create a temporary directory for the plot");
  const fs::path dir(dir_tmpl);

  // One data block per constraint: Tlo Thi elo ehi color.
  std::ofstream data(dir / "bands.dat");
  Workspace ws(p.dag);
  const Box domain = p.domain();
  for (std::size_t ci = 0; ci < p.constraints.size(); ++ci) {
    const Constraint& c = p.constraints[ci];
    const ConstraintReport& r = report.constraints[ci];
    std::vector<NodeId> roots{c.expr};
    const std::vector<NodeId> nodes = cone(p.dag, roots);
    std::vector<std::uint32_t> vars;
    for (NodeId id : nodes)
      if (p.dag.node(id).op == Op::Var) vars.push_back(static_cast<std::uint32_t>(p.dag.node(id).k));
    for (int s = 0; s < kSlices; ++s) {
      const double lo = time.lo() + time.width() * s / kSlices;
      const double hi = s == kSlices - 1 ? time.hi() : time.lo() + time.width() * (s + 1) / kSlices;
      Box box = domain;
      box[p.time_var] = Interval(lo, hi);
      Interval e = slice_enclosure(p, c, box, ws, nodes, vars);
      if (e.is_empty()) continue;
      // Unbounded enclosures (poles) are clipped to the run's range for drawing.
      const double elo = std::isfinite(e.lo()) ? e.lo() : r.range.lo();
      const double ehi = std::isfinite(e.hi()) ? e.hi() : r.range.hi();
      if (!std::isfinite(elo) || !std::isfinite(ehi)) continue;
      const char* color = overlaps(r.violated, lo, hi) ? "0xd62728" : overlaps(r.unknown, lo, hi) ? "0x9a9a9a" : "0x4c78a8";
      data << fmt::format("{:.17g} {:.17g} {:.17g} {:.17g} {}\n", lo, hi, elo, ehi, color);
    }
    data << "\n\n";
  }
  data.close();

  // Bounds as horizontal lines (their enclosure over the domain).
  forward(p.dag, domain, ws);
  const bool svg = ends_with(path, ".svg");
  const std::size_t n = p.constraints.size();
  const int height = static_cast<int>(std::max<std::size_t>(1, n) * 190 + 40);
  std::string script;
  script += svg ? fmt::format("set terminal svg size 960,{} dynamic font 'Helvetica,10'\n", height)
                : fmt::format("set terminal pngcairo size 960,{} font 'Helvetica,9'\n", height);
  const std::string tmp_out = path + ".tmp." + std::to_string(getpid());
  script += "set output " + quoted(tmp_out) + "\n";
  script += fmt::format("set multiplot layout {},1 title {} noenhanced\n", std::max<std::size_t>(1, n),
                        quoted(p.file + ": enclosures along " + tname + " (blue proven, red violated, grey undecided)"));
  script += "set style fill solid 0.6 noborder\nset key top right font ',8'\nset grid\n";
  for (std::size_t ci = 0; ci < n; ++ci) {
    const Constraint& c = p.constraints[ci];
    const ConstraintReport& r = report.constraints[ci];
    script += fmt::format("set title {} noenhanced\n", quoted(c.name + ": " + c.text + "  [" + verdict_name(r.verdict) + "]"));
    // noenhanced: names and units are shown as written (no '_' subscripts, no '^' superscripts).
    script += "set xlabel " + quoted(tunit.empty() ? tname + " (trajectory parameter)" : tname + " [" + tunit + "]") +
              " noenhanced\n";
    script += "set ylabel " + quoted(c.unit.empty() ? "value of " + c.expr_text : c.name + " [" + c.unit + "]") +
              " noenhanced\n";
    script += fmt::format("set xrange [{:.17g}:{:.17g}]\n", time.lo(), time.hi());
    // Violated and undecided time ranges also as shaded spans over the whole
    // panel: a violation 1e-6 wide is invisible in the band itself.
    script += "unset object\n";
    auto spans = [&](const std::vector<TimeRange>& ranges, const char* color) {
      for (const auto& t : ranges) {
        const double w = std::max(t.hi - t.lo, time.width() / 400);  // at least a visible sliver
        script += fmt::format("set object rect from {:.17g}, graph 0 to {:.17g}, graph 1 behind "
                              "fc rgb '{}' fs transparent solid 0.25 noborder\n",
                              t.lo, t.lo + w, color);
      }
    };
    spans(r.violated, "#d62728");
    spans(r.unknown, "#9a9a9a");
    std::string plot = fmt::format(
        "plot {} index {} using (($1+$2)/2):(($3+$4)/2):1:2:3:4:5 with boxxyerror lc rgb variable title 'enclosure'",
        quoted((dir / "bands.dat").string()), ci);
    if (c.kind == Constraint::Kind::NotZero) plot += ", 0 with lines lw 2 lc rgb 'black' title 'zero (forbidden)'";
    if (c.lo != kNoNode && ws.values[c.lo].is_bounded())
      plot += fmt::format(", {:.17g} with lines lw 2 dt 2 lc rgb 'black' title 'lower bound'", ws.values[c.lo].lo());
    if (c.hi != kNoNode && ws.values[c.hi].is_bounded())
      plot += fmt::format(", {:.17g} with lines lw 2 lc rgb 'black' title 'upper bound'", ws.values[c.hi].hi());
    script += plot + "\n";
  }
  script += "unset multiplot\nset output\n";
  {
    std::ofstream s(dir / "plot.gp");
    s << script;
  }
  const std::string cmd = "gnuplot " + quoted((dir / "plot.gp").string()) + " >" + (dir / "gnuplot.log").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  if (rc != 0 || !fs::exists(tmp_out)) {
    std::ifstream log(dir / "gnuplot.log");
    std::string msg((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
    fs::remove(tmp_out, ec);
    fs::remove_all(dir, ec);
    throw std::runtime_error("gnuplot failed to draw " + path +
                             (msg.empty() ? std::string(" (is gnuplot installed? apt-get install gnuplot-nox)") : ": " + msg));
  }
  fs::rename(tmp_out, path, ec);
  fs::remove_all(dir, ec);
  if (ec) throw BadOption("cannot write '" + path + "': " + ec.message());
}

}  // namespace ivm::cli
