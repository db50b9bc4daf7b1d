// End-to-end tests of `ivmotion verify --plot`: the SVG gnuplot draws is
// read back (tests/support/plot_svg.hpp: pixels to values through the axis
// ticks, its lines, fills and texts) and compared with values computed here,
// independently of the tool. optimize --plot: tests/test_plot_optimize_e2e.cpp;
// gcode --plot: tests/test_plot_gcode_e2e.cpp.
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
constexpr int kSlices = 240;  // the plot's time slices (cli/plot_verify.cpp)

// The pixel column of the middle of plot slice k of T in [t0, t1].
double slice_mid(double t0, double t1, int k) { return t0 + (t1 - t0) * (k + 0.5) / kSlices; }

}  // namespace

// det([[T - 0.3, 1], [1, 1/(T - 0.5)]]) = 0.2 / (T - 0.5): the two slices
// that end at the pole are unbounded on one side, the others finite (up to
// about 48 in magnitude). det([[1/u, 1], [1, T]]) = T/u - 1 with u in
// [-1, 1] is unbounded on both sides in every slice. Every slice must be
// drawn, the unbounded ends to the view's edge.
TEST(PlotE2E, DeterminantPanelHoldsEverySliceWithClippedEnds) {
  const Plotted p = plot("dets",
                         "uncertain u in [-1, 1];\ntime T in [0, 1];\nconstraints\n"
                         "  pole: det([[T - 0.3, 1], [1, 1/(T - 0.5)]]) != 0;\n"
                         "  wild: det([[1/u, 1], [1, T]]) != 0;\n");
  ASSERT_EQ(p.panels.size(), 2u);
  const Panel* pole = find_panel(p, "pole");
  const Panel* wild = find_panel(p, "wild");
  ASSERT_TRUE(pole && wild);

  // pole: every slice there; the true values inside the band; the slices
  // against the pole down to the bottom edge (T < 0.5) and up to the top.
  int checked = 0;
  for (int k = 0; k < kSlices; ++k) {
    const double t = slice_mid(0, 1, k);
    const auto at = pole->band_at(pole->px_of(t));
    ASSERT_TRUE(at) << "pole: no band at slice " << k << " (T = " << t << ")";
    const auto [top, bottom] = *at;
    const long double a = k / static_cast<long double>(kSlices), b = (k + 1) / static_cast<long double>(kSlices);
    if (k == kSlices / 2 - 1) {
      EXPECT_NEAR(bottom, pole->y1, kPixelSlack) << "the slice left of the pole goes down to the view's edge";
      continue;
    }
    if (k == kSlices / 2) {
      EXPECT_NEAR(top, pole->y0, kPixelSlack) << "the slice right of the pole goes up to the view's edge";
      continue;
    }
    // The band is drawn per slice: it covers the true values over the whole
    // slice, ends included.
    for (const long double T : {a, (a + b) / 2, b}) {
      const double v = static_cast<double>(0.2L / (T - 0.5L));
      const double y = std::clamp(pole->py_of(v), pole->y0, pole->y1);
      EXPECT_LE(top, y + kPixelSlack) << "pole: slice " << k << ", true value " << v << " above the band";
      EXPECT_GE(bottom, y - kPixelSlack) << "pole: slice " << k << ", true value " << v << " below the band";
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3 * (kSlices - 2));
  // The view holds the finite data: about +-48, not the infinities.
  EXPECT_LT(pole->v_of(pole->y1), -40);
  EXPECT_GT(pole->v_of(pole->y0), 40);
  EXPECT_GT(pole->v_of(pole->y1), -1e3);
  EXPECT_LT(pole->v_of(pole->y0), 1e3);

  // wild: nothing finite to draw, yet every slice is there, edge to edge.
  for (int k = 0; k < kSlices; ++k) {
    const auto at = wild->band_at(wild->px_of(slice_mid(0, 1, k)));
    ASSERT_TRUE(at) << "wild: no band at slice " << k;
    EXPECT_NEAR(at->first, wild->y0, kPixelSlack) << k;
    EXPECT_NEAR(at->second, wild->y1, kPixelSlack) << k;
  }
}

// (cos(2 pi T) + d)^2 with d in [-0.05, 0.05]: at each T the true range is
// [(|c| - e)^2 or 0, (|c| + e)^2], c = cos(2 pi T). The band covers it, and it
// is not much wider (the plot's enclosures are tight here).
TEST(PlotE2E, BandCoversTheTrueRange) {
  const long double e = 0.05L;
  const Plotted p = plot("band", "uncertain d = 0 +- 0.05;\ntime T in [0, 1];\nconstraints\n"
                                 "  f: sqr(cos(2*pi*T) + d) <= 0.9;\n");
  ASSERT_EQ(p.panels.size(), 1u);
  const Panel& panel = p.panels[0];
  double widest = 0;
  for (int i = 0; i <= 2000; ++i) {
    const long double T = i / 2000.0L;
    const double px = panel.px_of(static_cast<double>(T));
    if (px <= panel.x0 + kPixelSlack || px >= panel.x1 - kPixelSlack) continue;
    const auto at = panel.band_at(px);
    ASSERT_TRUE(at) << "no band at T = " << fmt17(T);
    const long double c = std::fabs(std::cos(2 * kPi * T));
    const double lo = static_cast<double>(c <= e ? 0 : (c - e) * (c - e)), hi = static_cast<double>((c + e) * (c + e));
    // The slices are 1/240 wide: the band over a slice holds the range over
    // the whole slice, so at a point it may be wider, never narrower.
    EXPECT_LE(panel.v_of(at->second), lo + kPixelSlack * panel.dv()) << "T = " << fmt17(T);
    EXPECT_GE(panel.v_of(at->first), hi - kPixelSlack * panel.dv()) << "T = " << fmt17(T);
    widest = std::max(widest, panel.v_of(at->first) - panel.v_of(at->second) - (hi - lo));
  }
  // Over a slice (cos + d)^2 moves by at most 2 (1 + e) * 2 pi / 240 ~ 0.055.
  EXPECT_LT(widest, 0.15);
  // The limit is drawn as a line at 0.9.
  const Panel::Group* upper = panel.group("upper bound");
  ASSERT_NE(upper, nullptr);
}

// A witness is a point at its time and value, and a sign change of != 0 is
// shown by both points.
TEST(PlotE2E, WitnessesAreMarkedWhereReported) {
  const Plotted p = plot("witness", "time T in [0, 1];\nconstraints\n"
                                    "  over: sqr(cos(2*pi*T)) + 0.1*T <= 0.9;\n"
                                    "  cross: det([[T - 0.3, 1], [0, 2]]) != 0;\n");
  ASSERT_EQ(p.panels.size(), 2u);
  ASSERT_EQ(p.report["verdict"], "violated") << p.report.dump(1);
  for (const json& c : p.report["constraints"]) {
    const std::string name = c["name"];
    ASSERT_EQ(c["verdict"], "violated") << name;
    const Panel* panel = find_panel(p, name);
    ASSERT_NE(panel, nullptr);
    const Panel::Group* g = nullptr;
    for (const auto& group : panel->groups)
      if (group.title.rfind("witness", 0) == 0) g = &group;
    ASSERT_NE(g, nullptr) << name << ": no witness in the legend";
    std::vector<XY> marks;  // the legend's sample is outside the view
    for (const XY& m : g->marks)
      if (panel->inside(m)) marks.push_back(m);
    std::vector<XY> expected;
    const auto at = [](const json& point, const json& value) {
      return XY{point["T"].get<double>(), (value[0].get<double>() + value[1].get<double>()) / 2};
    };
    expected.push_back(at(c["witness"], c["witness_value"]));
    if (c.contains("witness_other")) expected.push_back(at(c["witness_other"], c["witness_other_value"]));
    if (name == "cross") {
      EXPECT_EQ(expected.size(), 2u) << "a sign change: " << c.dump(1);
      EXPECT_EQ(g->title, "witness (sign change)");
    }
    ASSERT_EQ(marks.size(), expected.size()) << name;
    for (const XY& want : expected) {
      bool found = false;
      for (const XY& m : marks)
        found |= std::fabs(m.first - panel->px_of(want.first)) <= kPixelSlack &&
                 std::fabs(m.second - panel->py_of(want.second)) <= kPixelSlack;
      EXPECT_TRUE(found) << name << ": no mark at T = " << want.first << ", value " << want.second;
    }
  }
}

// The legend: an entry for the band, the limit, the witness and the two
// kinds of violation, in an area of its own right of the view: its samples
// and its texts are neither over the curves nor over the axis labels and
// ticks (below and left of the view).
TEST(PlotE2E, LegendIsOutsideTheCurvesAndTheAxisLabels) {
  const Plotted p = plot("legend", "time T in [0, 1];\nconstraints\n  over: sqr(cos(2*pi*T)) + 0.1*T <= 0.9;\n");
  ASSERT_EQ(p.panels.size(), 1u);
  const Panel& panel = p.panels[0];
  const std::vector<Text> texts = read_texts(p.svg);
  for (const std::string title :
       {"enclosure", "upper bound", "witness", "certified violation", "violated at every instant"}) {
    const Panel::Group* g = panel.group(title);
    ASSERT_NE(g, nullptr) << title;
    const Text* t = find_text(texts, title, panel.y0 - 5, panel.y1);
    ASSERT_NE(t, nullptr) << title << ": no legend text beside the view";
    EXPECT_GT(t->x, panel.x1 + 10) << title << ": legend text not right of the view";
  }
  for (const std::string title : {"enclosure", "certified violation", "violated at every instant"}) {
    const Panel::Group* g = panel.group(title);
    ASSERT_EQ(g->polygons.size(), 1u) << title << ": the legend's sample only";
    for (const XY& pt : g->polygons[0].points) {
      EXPECT_GT(pt.first, panel.x1) << title << ": sample inside the view";
      EXPECT_GE(pt.second, panel.y0 - kPixelSlack) << title << ": sample above the panel";
      EXPECT_LE(pt.second, panel.y1 + kPixelSlack) << title << ": sample below the view, by the axis label";
    }
  }
  const Panel::Group* w = panel.group("witness");
  int outside = 0;
  for (const XY& m : w->marks) outside += m.first > panel.x1;
  EXPECT_EQ(outside, 1) << "the witness's legend sample";
  // The axis labels are below and left of the view, the legend right of it.
  const Text* xlabel = find_text(texts, "T (trajectory parameter)", panel.y1, panel.y1 + 60);
  ASSERT_NE(xlabel, nullptr);
  EXPECT_LT(xlabel->x, panel.x1);
  for (const Text& t : texts)
    if (t.y > panel.y1 && t.x > panel.x1 + 10) ADD_FAILURE() << "a text right of and below the view: " << t.text;
  // And the band's part at the witness is in a violation's colour: dark red
  // where the violation is proven at every instant, orange where a
  // violation is certified somewhere in the slice.
  std::vector<std::string> fills;
  const double t = p.report["constraints"][0]["witness"]["T"].get<double>();
  ASSERT_TRUE(panel.band_at(panel.px_of(t), &fills));
  EXPECT_TRUE(std::find(fills.begin(), fills.end(), panel.group("certified violation")->polygons[0].fill) != fills.end() ||
              std::find(fills.begin(), fills.end(), panel.group("violated at every instant")->polygons[0].fill) !=
                  fills.end());
}

// The script says where the legend goes: outside the view, on the right,
// in a margin of fixed width (the same for every panel of a column). The
// script is read through a gnuplot on the PATH that keeps a copy of it.
TEST(PlotE2E, ScriptPutsTheLegendInAMarginOfItsOwn) {
  const std::string script = plot_script("script", "time T in [0, 1];\nconstraints\n  a: T <= 2;\n  b: T*T >= -1;\n");
  ASSERT_FALSE(script.empty());
  EXPECT_NE(script.find("set key outside right top vertical"), std::string::npos) << script;
  EXPECT_NE(script.find("set rmargin "), std::string::npos) << script;
  EXPECT_EQ(script.find(" below"), std::string::npos) << "a legend under the view meets the x axis label";
}

// The two colours of a violation (found somewhere in a range; at every
// instant) are far apart, and far from the black of the limits and the
// blue of the proven band: each named in the legend.
TEST(PlotE2E, ViolationColoursAreDistinctAndNamed) {
  const Plotted p = plot("colours", "time T in [0, 1];\nconstraints\n  over: sqr(cos(2*pi*T)) + 0.1*T <= 0.9;\n"
                                    "  cross: det([[T - 0.3, 1], [0, 2]]) != 0;\n");
  ASSERT_EQ(p.panels.size(), 2u);
  const Panel* over = find_panel(p, "over");
  const Panel* cross = find_panel(p, "cross");
  ASSERT_TRUE(over && cross);
  const Panel::Group* somewhere = over->group("certified violation");
  const Panel::Group* everywhere = over->group("violated at every instant");
  const Panel::Group* band = over->group("enclosure");
  ASSERT_TRUE(somewhere && everywhere && band);
  ASSERT_FALSE(somewhere->polygons.empty() || everywhere->polygons.empty() || band->polygons.empty());
  const auto a = rgb(somewhere->polygons[0].fill), b = rgb(everywhere->polygons[0].fill);
  const auto blue = rgb(band->polygons[0].fill);
  const std::array<int, 3> black{0, 0, 0};
  EXPECT_GE(colour_distance(a, b), 120) << somewhere->polygons[0].fill << " vs " << everywhere->polygons[0].fill;
  for (const auto& c : {a, b}) {
    EXPECT_GE(colour_distance(c, black), 120) << "a violation's colour too near the limits' black";
    EXPECT_GE(colour_distance(c, blue), 120) << "a violation's colour too near the proven band's";
  }
  // The band itself is in those colours: over is violated at every instant
  // of its violated ranges, cross (a sign change) only certified violated.
  const auto fills_of = [](const Panel& panel) {
    std::set<std::string> fills;
    for (const Panel::Polygon* q : panel.band()) fills.insert(q->fill);
    return fills;
  };
  EXPECT_TRUE(fills_of(*over).count(everywhere->polygons[0].fill)) << "no slice violated at every instant";
  EXPECT_TRUE(fills_of(*cross).count(somewhere->polygons[0].fill)) << "no slice of a certified violation";
  const Panel::Group* cross_entry = cross->group("certified violation");
  ASSERT_NE(cross_entry, nullptr);
  EXPECT_EQ(cross->group("violated at every instant"), nullptr) << "cross is violated at no instant throughout";
}

// A band may be much thinner than a pixel: a tight enclosure safe by a wide
// margin (the view holds the limit far away), an expression that moves by
// 1e-9. Its edges are drawn as lines in the band's colour, at the
// enclosure's ends: every slice of every panel shows.
TEST(PlotE2E, BandIsVisibleOnEveryPanelHoweverThin) {
  const Plotted p = plot("thin", "time T in [0, 1];\nconstraints\n"
                                 "  far: 0.5 + 1e-6*sin(2*pi*T) <= 100;\n"
                                 "  tight: 1e-9*T + 3 >= -1e3;\n"
                                 "  over: sqr(cos(2*pi*T)) + 0.1*T <= 0.9;\n"
                                 "  cross: det([[T - 0.3, 1], [0, 2]]) != 0;\n");
  ASSERT_EQ(p.panels.size(), 4u);
  for (const Panel& panel : p.panels) {
    std::set<std::string> band_fills;
    for (const Panel::Polygon* q : panel.band()) band_fills.insert(q->fill);
    ASSERT_FALSE(band_fills.empty()) << panel.title;
    for (int k = 0; k < kSlices; ++k) {
      const double x = panel.px_of(slice_mid(0, 1, k));
      bool seen = false;
      for (const auto& [y, stroke] : panel.unlabelled_lines_at(x))
        seen |= band_fills.count(stroke) && panel.y0 - kPixelSlack <= y && y <= panel.y1 + kPixelSlack;
      EXPECT_TRUE(seen) << panel.title << ": no edge of the band drawn at slice " << k;
    }
  }
  // The premise: far's band is less than a pixel tall, and its edges are
  // where its value is.
  const Panel* far = find_panel(p, "far");
  ASSERT_NE(far, nullptr);
  const auto at = far->band_at(far->px_of(0.3));
  ASSERT_TRUE(at);
  EXPECT_LT(at->second - at->first, 1.0) << "the fill alone would show";
  for (const auto& [y, stroke] : far->unlabelled_lines_at(far->px_of(0.3)))
    EXPECT_NEAR(y, far->py_of(0.5), 0.5) << stroke;
}

// 20 constraints: 20 panels, each with its title, its band and axes, of a
// legible size, none overlapping.
TEST(PlotE2E, TwentyConstraintsGiveTwentyLegiblePanels) {
  std::string spec = "time T in [0, 2];\nconstraints\n";
  for (int k = 1; k <= 20; ++k)
    spec += "  c" + std::to_string(k) + ": sin(" + std::to_string(k) + "*T) + " + std::to_string(k) + " <= " +
            std::to_string(k) + " + 0.9;\n";
  const Plotted p = plot("twenty", spec);
  ASSERT_EQ(p.panels.size(), 20u);
  for (int k = 1; k <= 20; ++k) {
    const std::string name = "c" + std::to_string(k);
    const Panel* panel = find_panel(p, name);
    ASSERT_NE(panel, nullptr);
    EXPECT_GE(panel->y1 - panel->y0, 150) << name << ": too flat";
    EXPECT_GE(panel->x1 - panel->x0, 400) << name << ": too narrow";
    EXPECT_FALSE(panel->band().empty()) << name;
    EXPECT_NE(panel->group("upper bound"), nullptr) << name;
    // The band spans the whole time range.
    EXPECT_TRUE(panel->band_at(panel->px_of(slice_mid(0, 2, 0)))) << name;
    EXPECT_TRUE(panel->band_at(panel->px_of(slice_mid(0, 2, kSlices - 1)))) << name;
  }
  // Each panel's legend beside it, inside its own column: a long entry does
  // not run into the next column's axis label (text about 0.6 em wide per
  // character at most, the legend's font 8 px).
  const std::vector<Text> texts = read_texts(p.svg);
  constexpr double kColumnWidth = 720;  // cli/plot_verify.cpp, two columns
  for (const Panel& panel : p.panels) {
    const double column_end = panel.x0 < kColumnWidth ? kColumnWidth : 2 * kColumnWidth;
    int entries = 0;
    for (const Panel::Group& g : panel.groups) {
      const std::string& title = g.title;
      if (title.rfind("gnuplot_plot_", 0) == 0) continue;
      ++entries;
      const Text* t = find_text(texts, title, panel.y0 - 5, panel.y1, panel.x1 + 10, column_end);
      ASSERT_NE(t, nullptr) << panel.title << ": no legend entry '" << title << "' beside the view";
      EXPECT_LT(t->x + 0.6 * 8 * static_cast<double>(title.size()), column_end - 10) << panel.title << ": " << title;
    }
    EXPECT_GE(entries, 2) << panel.title;
  }
  for (std::size_t i = 0; i < p.panels.size(); ++i)
    for (std::size_t j = i + 1; j < p.panels.size(); ++j) {
      const Panel &a = p.panels[i], &b = p.panels[j];
      EXPECT_TRUE(a.x1 <= b.x0 || b.x1 <= a.x0 || a.y1 <= b.y0 || b.y1 <= a.y0)
          << a.title << " overlaps " << b.title;
    }
}

// --only NAME,...: the plot shows those constraints only, in the spec's order.
TEST(PlotE2E, OnlyPlotsTheConstraintsNamed) {
  const std::string spec = "time T in [0, 1];\nconstraints\n  a: T <= 2;\n  b: T*T <= 3;\n  c: T - 1 <= 4;\n";
  const Plotted p = plot("only", spec, "--only c,b");
  ASSERT_EQ(p.panels.size(), 2u);
  EXPECT_EQ(p.panels[0].title.substr(0, 2), "b:");
  EXPECT_EQ(p.panels[1].title.substr(0, 2), "c:");
  EXPECT_EQ(p.svg.find(">a: T &lt;= 2"), std::string::npos);
  ASSERT_EQ(p.report["constraints"].size(), 2u);
}

// The same drawing as PNG.
TEST(PlotE2E, PngIsWritten) {
  const std::string path = write_temp("png.ivm", "time T in [0, 1];\nconstraints\n  a: T <= 2;\n  b: T*T >= -1;\n");
  const std::string png = ivm::test::temp_dir() + "/png.png";
  const auto r = run_ivmotion("verify '" + path + "' --plot '" + png + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::string bytes = ivm::test::read_file(png);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(bytes.substr(bytes.size() - 8, 4), "IEND");
}
