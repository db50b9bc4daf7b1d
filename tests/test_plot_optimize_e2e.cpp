// End-to-end tests of `ivmotion optimize --plot` (the seed paper's Figure 3):
// the SVG and the data gnuplot was given, read back
// (tests/support/plot_svg.hpp) and compared with the worst case computed
// here.
#include "support/plot_svg.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

using ivm::test::run_ivmotion;
using ivm::test::write_temp;
using nlohmann::json;
using namespace ivm::test::plot_svg;

namespace {
constexpr long double kPi = 3.141592653589793238462643383279503L;
}  // namespace

// ---- optimize --plot ----------------------------------------------------------------

namespace {

// p free in [-1, 1], the objective f = (p - 0.5 sin(2 pi T))^2 + 2 + u with u
// in [-0.1, 0.1]: its worst case over u at (T, p) is that square + 2.1, 0.1
// above its value at u's midpoint (12 pixels or so). `reach` leaves the
// highest fixed values inadmissible on part of the range. Units on T, p and f.
const std::string kFigureSpec =
    "time T in [0, 1] unit \"s\";\nuncertain u = 0 +- 0.1 unit \"N\";\nfree p in [-1, 1] unit \"rad\";\n"
    "let\n  f = sqr(p - 0.5*sin(2*pi*T)) + 2 + u unit \"N\";\n"
    "constraints\n  reach: p - 0.5*sin(2*pi*T) <= 0.9;\nobjective\n  minimize f;\nend\n";

long double figure_worst_case(long double t, long double p) {
  const long double d = p - 0.5L * std::sin(2 * kPi * t);
  return d * d + 2.1L;
}

// optimize --plot on a spec: the SVG, the script and data files gnuplot was
// given (through the wrapper), the JSON report and the law's table rows.
struct OptimizePlot {
  std::string spec_path, svg, script;
  std::vector<Panel> panels;
  std::vector<Text> texts;
  std::map<std::string, std::string> data;  // the data files, by name
  json report;
  std::vector<XY> law;  // (T, p), the table's rows
};

OptimizePlot optimize_plot(const std::string& name, const std::string& spec) {
  OptimizePlot o;
  const KeptGnuplot wrap = keeping_gnuplot(name);
  if (wrap.kept.empty()) return o;
  o.spec_path = write_temp(name + ".ivm", spec);
  const std::string table = ivm::test::temp_dir() + "/" + name + ".csv";
  const std::string svg = ivm::test::temp_dir() + "/" + name + ".svg";
  const auto r = run_ivmotion("optimize '" + o.spec_path + "' --table '" + table + "' --plot '" + svg + "' --json -",
                              wrap.environment);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  o.report = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(o.report.is_discarded()) << r.out;
  o.svg = ivm::test::read_file(svg);
  o.script = ivm::test::read_file(wrap.kept + "/plot.gp");
  for (const auto& entry : std::filesystem::directory_iterator(wrap.kept))
    if (entry.path().extension() == ".dat")
      o.data[entry.path().filename().string()] = ivm::test::read_file(entry.path().string());
  std::istringstream rows(ivm::test::read_file(table));
  std::string line;
  std::getline(rows, line);  // the header
  while (std::getline(rows, line)) {
    double t = 0, v = 0;
    if (std::sscanf(line.c_str(), "%lf,%lf", &t, &v) == 2) o.law.emplace_back(t, v);
  }
  ivm::test::with_large_stack([&] {
    o.panels = read_panels(o.svg);
    o.texts = read_texts(o.svg);
  });
  EXPECT_EQ(o.panels.size(), 2u) << name;
  for (const Panel& panel : o.panels) {
    EXPECT_GE(panel.xticks.size(), 2u) << panel.title;
    EXPECT_GE(panel.yticks.size(), 2u) << panel.title;
  }
  return o;
}

// The figure of kFigureSpec, drawn once for the tests that read it.
const OptimizePlot& figure() {
  static const OptimizePlot o = optimize_plot("figure3", kFigureSpec);
  return o;
}

// The law of the table at t (linear between its rows).
double law_at(const std::vector<XY>& law, double t) {
  for (std::size_t k = 0; k + 1 < law.size(); ++k)
    if (t <= law[k + 1].first)
      return law[k].second +
             (t - law[k].first) * (law[k + 1].second - law[k].second) / (law[k + 1].first - law[k].first);
  return law.empty() ? 0 : law.back().second;
}

// The values a legend entry's lines take at the pixel column x: one per
// segment across it (none where the curve is not drawn; the legend's sample
// is right of the view).
std::vector<double> curve_at(const Panel& panel, const Panel::Group& g, double x) {
  std::vector<double> out;
  for (const Panel::Path& path : g.paths)
    for (const auto& line : path.lines)
      for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        const XY &a = line[i], &b = line[i + 1];
        if (std::min(a.first, b.first) <= x && x < std::max(a.first, b.first))  // a column at a step: the next one
          out.push_back(panel.v_of(a.second + (x - a.first) * (b.second - a.second) / (b.first - a.first)));
      }
  return out;
}

// The curves of the objective's panel: every legend entry but the law's
// certified bound per step.
std::vector<const Panel::Group*> worst_case_curves(const Panel& panel) {
  std::vector<const Panel::Group*> out;
  for (const Panel::Group& g : panel.groups)
    if (g.title.rfind("gnuplot_plot_", 0) != 0 && g.title != "certified bound (law)") out.push_back(&g);
  return out;
}

// The numbers of the second column of gnuplot data ("t v" lines).
std::vector<double> data_values(const std::string& data) {
  std::vector<double> out;
  std::istringstream in(data);
  for (std::string line; std::getline(in, line);) {
    double t = 0, v = 0;
    if (std::sscanf(line.c_str(), "%lf %lf", &t, &v) == 2 && std::isfinite(v)) out.push_back(v);
  }
  return out;
}

}  // namespace

// Figure 3, items 1 and 2: the objective's y range is fitted to the curves
// drawn, every one of them whole: a small margin above the highest value of
// any curve (the fixed values', far above the law's) and below the lowest,
// not from 0. Read in the data gnuplot was given and in the picture.
TEST(PlotE2E, OptimizeFitsTheObjectiveAxisToEveryCurveWhole) {
  const OptimizePlot& o = figure();
  ASSERT_EQ(o.panels.size(), 2u);
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& [name, content] : o.data)
    if (name.rfind("fixed", 0) == 0 || name == "law.dat" || name == "bound.dat")
      for (double v : data_values(content)) lo = std::min(lo, v), hi = std::max(hi, v);
  ASSERT_LT(lo, hi);
  EXPECT_NEAR(lo, 2.1, 0.01) << "the law's worst case is the lowest curve";
  EXPECT_GT(hi, 3.8) << "the highest fixed value's peak, (0.833 + 0.5)^2 + 2.1";
  double y_lo = NAN, y_hi = NAN;
  ASSERT_EQ(std::sscanf(o.script.c_str() + o.script.find("set yrange ["), "set yrange [%lf:%lf]", &y_lo, &y_hi), 2)
      << o.script;
  const double span = hi - lo;
  EXPECT_LT(y_lo, lo);
  EXPECT_GT(y_hi, hi);
  EXPECT_LE(lo - y_lo, 0.1 * span) << "more than a small margin below the curves";
  EXPECT_LE(y_hi - hi, 0.1 * span) << "more than a small margin above the curves";
  // The picture: the view from y_lo to y_hi, every curve inside it, none
  // cut at its border.
  const Panel& panel = o.panels[0];
  EXPECT_NEAR(panel.v_of(panel.y1), y_lo, 2 * panel.dv());
  EXPECT_NEAR(panel.v_of(panel.y0), y_hi, 2 * panel.dv());
  const std::vector<const Panel::Group*> curves = worst_case_curves(panel);
  EXPECT_GE(curves.size(), 4u);
  for (const Panel::Group* g : curves)
    for (const Panel::Path& path : g->paths)
      for (const auto& line : path.lines)
        for (const XY& q : line) {
          if (q.first > panel.x1 + kPixelSlack) continue;  // the legend's sample
          EXPECT_GT(q.second, panel.y0 + 1) << g->title << ": at the top of the view";
          EXPECT_LT(q.second, panel.y1 - 1) << g->title << ": at the bottom of the view";
        }
}

// Figure 3, item 3: every curve, the law's and each fixed value's, is the
// worst case over the uncertain values along T (a certified upper bound per
// slice: at or above (p - 0.5 sin(2 pi T))^2 + 2.1 at every instant, and
// close to it), and the title and legend say so; the law's certified bound
// per step is its dashed step line.
TEST(PlotE2E, OptimizeDrawsEveryCurveAsTheWorstCase) {
  const OptimizePlot& o = figure();
  ASSERT_EQ(o.panels.size(), 2u);
  const Panel& panel = o.panels[0];
  ASSERT_GE(o.law.size(), 2u);
  EXPECT_NE(panel.title.find("worst case"), std::string::npos) << panel.title;
  const double best = o.report["best_fixed"]["p"].get<double>();
  const double px_t = std::fabs(panel.t_of(1) - panel.t_of(0));  // T per pixel
  const std::vector<const Panel::Group*> curves = worst_case_curves(panel);
  ASSERT_GE(curves.size(), 4u);
  bool law_seen = false;
  for (const Panel::Group* g : curves) {
    const std::string& title = g->title;
    EXPECT_NE(title.find("worst case)"), std::string::npos) << title << ": the legend does not say worst case";
    const bool law = title == "optimised law (worst case)";
    law_seen |= law;
    // A fixed value: the best one (the report's), or one of the spread of
    // six over [-1, 1] (the legend's 3 digits snapped to it).
    double fixed = NAN;
    if (!law) {
      ASSERT_EQ(std::sscanf(title.c_str(), "p = %lf", &fixed), 1) << title;
      if (title.find("best fixed") != std::string::npos) fixed = best;
      else fixed = -1 + (std::round((fixed + 1) * 3 - 0.5) + 0.5) / 3;
    }
    const auto worst = [&](double t) {
      return static_cast<double>(figure_worst_case(t, law ? law_at(o.law, t) : fixed));
    };
    int drawn = 0, columns = 0;
    for (double x = panel.x0 + 1; x < panel.x1 - 1; x += 1, ++columns) {
      const std::vector<double> at = curve_at(panel, *g, x);
      if (at.empty()) continue;
      ++drawn;
      const double t = panel.t_of(x);
      const double top = *std::max_element(at.begin(), at.end()), bottom = *std::min_element(at.begin(), at.end());
      // At or above the worst case at T (not its value at u = 0, 0.1 lower).
      EXPECT_GE(top, worst(t) - 0.5 * panel.dv()) << title << " at T = " << t;
      // Within a few pixels of the worst case nearby (the slice's width).
      double nearby = -INFINITY;
      for (int i = -4; i <= 4; ++i) nearby = std::max(nearby, worst(std::clamp(t + i * 0.5 * px_t, 0.0, 1.0)));
      EXPECT_LE(bottom, nearby + 0.015) << title << " at T = " << t;
    }
    if (law || fixed == best) {
      EXPECT_GE(drawn, columns - 2) << title << ": not drawn along the whole range";
    } else {
      EXPECT_GT(drawn, 0) << title;
    }
  }
  EXPECT_TRUE(law_seen);
  const Panel::Group* bound = panel.group("certified bound (law)");
  ASSERT_NE(bound, nullptr);
  ASSERT_FALSE(bound->paths.empty());
  EXPECT_TRUE(bound->paths.back().dashed);
}

// Figure 3, item 4: the units the spec declares, on T's axis of both panels,
// the objective's axis (f's `unit "N"`), the free variable's axis and its
// fixed values in the legend; without units, none is made up.
TEST(PlotE2E, OptimizeTakesTheUnitsFromTheSpec) {
  const OptimizePlot& o = figure();
  ASSERT_EQ(o.panels.size(), 2u);
  for (const Panel& panel : o.panels) {
    const Text* t = find_text(o.texts, "T [s]", panel.y1, panel.y1 + 60, panel.x0, panel.x1);
    EXPECT_NE(t, nullptr) << panel.title << ": no T axis label with T's unit";
  }
  const auto left_of = [&](const Panel& panel, const std::string& label) {
    return find_text(o.texts, label, panel.y0, panel.y1, 0, panel.x0);
  };
  EXPECT_NE(left_of(o.panels[0], "f [N]"), nullptr) << "the objective's axis without its unit";
  EXPECT_NE(left_of(o.panels[1], "p [rad]"), nullptr) << "the free variable's axis without its unit";
  int fixed = 0;
  for (const Panel::Group* g : worst_case_curves(o.panels[0]))
    if (g->title.rfind("p = ", 0) == 0) {
      ++fixed;
      EXPECT_NE(g->title.find(" rad ("), std::string::npos) << g->title;
    }
  EXPECT_GE(fixed, 3);

  std::string plain = kFigureSpec;
  for (const std::string unit : {" unit \"s\"", " unit \"N\"", " unit \"N\"", " unit \"rad\""})
    plain.erase(plain.find(unit), unit.size());
  const OptimizePlot n = optimize_plot("figure3_no_units", plain);
  ASSERT_EQ(n.panels.size(), 2u);
  for (const Panel& panel : n.panels)
    EXPECT_NE(find_text(n.texts, "T (trajectory parameter)", panel.y1, panel.y1 + 60, panel.x0, panel.x1), nullptr)
        << panel.title;
  EXPECT_NE(find_text(n.texts, "f", n.panels[0].y0, n.panels[0].y1, 0, n.panels[0].x0), nullptr);
  EXPECT_NE(find_text(n.texts, "p", n.panels[1].y0, n.panels[1].y1, 0, n.panels[1].x0), nullptr);
  EXPECT_EQ(n.svg.find(" rad"), std::string::npos);
  EXPECT_EQ(n.svg.find("[N]"), std::string::npos);
}

// Figure 3, item 5: the title names the spec by its file name, not by the
// path it was given with.
TEST(PlotE2E, OptimizeTitleNamesTheSpecFile) {
  const OptimizePlot& o = figure();
  ASSERT_FALSE(o.svg.empty());
  ASSERT_NE(o.spec_path.find('/'), std::string::npos) << "the premise: a path with directories";
  EXPECT_NE(find_text(o.texts, "figure3.ivm: the optimised law of p", 0, o.panels.empty() ? 1e9 : o.panels[0].y0),
            nullptr);
  const std::string dir = std::filesystem::path(o.spec_path).parent_path().string();
  EXPECT_EQ(o.svg.find(dir), std::string::npos) << "the spec's directory in the picture";
}

// Figure 3, item 6: the two panels' T axes are aligned: the same range and
// the same left and right edges, so that an instant is at the same column in
// both, though their tick labels and legends differ in width (the
// objective's ticks 220000, p's -0.5: left alone, gnuplot gives the first
// panel the wider left margin).
TEST(PlotE2E, OptimizeAlignsThePanelsTimeAxes) {
  std::string spec = kFigureSpec;
  const std::string f = "f = sqr(p - 0.5*sin(2*pi*T)) + 2 + u";
  spec.replace(spec.find(f), f.size(), "f = 1e5*(sqr(p - 0.5*sin(2*pi*T)) + 2 + u)");
  const OptimizePlot o = optimize_plot("figure3_wide_ticks", spec);
  ASSERT_EQ(o.panels.size(), 2u);
  const Panel &a = o.panels[0], &b = o.panels[1];
  ASSERT_GT(a.yticks.back().second, 1e5) << "the premise: ticks of 6 digits";
  EXPECT_NEAR(a.x0, b.x0, kPixelSlack);
  EXPECT_NEAR(a.x1, b.x1, kPixelSlack);
  for (const double t : {0.0, 0.25, 0.5, 1.0}) EXPECT_NEAR(a.px_of(t), b.px_of(t), kPixelSlack) << "T = " << t;
  for (const Panel* p : {&a, &b}) {
    EXPECT_NEAR(p->t_of(p->x0), 0.0, 1e-3) << p->title;
    EXPECT_NEAR(p->t_of(p->x1), 1.0, 1e-3) << p->title;
  }
  // The left margin holds the wide tick labels and the axis label.
  const Text* label = find_text(o.texts, "f [N]", a.y0, a.y1, 0, a.x0);
  ASSERT_NE(label, nullptr);
  EXPECT_GT(label->x, 0);
  // Its tick labels (right-aligned, about 0.6 em a digit) end right of it.
  for (const Text& t : o.texts) {
    const bool tick = t.text.size() >= 6 && t.text.find_first_not_of("0123456789") == std::string::npos;
    if (tick && a.y0 - 5 < t.y && t.y < a.y1 + 5) {
      EXPECT_GT(t.x - 0.6 * 10 * static_cast<double>(t.text.size()), label->x) << t.text << " over the axis label";
    }
  }
}
