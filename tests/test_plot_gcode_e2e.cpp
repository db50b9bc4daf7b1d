// End-to-end tests of `ivmotion gcode --plot`: rapids unlike feeds, the
// violated program lines labelled, the labels capped (the SVG read back by
// tests/support/plot_svg.hpp).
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

// ---- gcode --plot --------------------------------------------------------------------

namespace {

struct ToolPath {
  std::vector<Panel> panels;  // XY, XZ
  std::vector<Text> texts;
  std::string svg;
};

ToolPath gcode_plot(const std::string& name, const std::string& program_path) {
  const std::string svg = ivm::test::temp_dir() + "/" + name + ".svg";
  const auto r = run_ivmotion("gcode '" + program_path + "' --machine '" +
                              ivm::test::source_path("robots/seed_gough_machine.ivm") + "' --plot '" + svg + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  ToolPath t;
  t.svg = ivm::test::read_file(svg);
  ivm::test::with_large_stack([&] {
    t.panels = read_panels(t.svg);
    t.texts = read_texts(t.svg);
  });
  EXPECT_EQ(t.panels.size(), 2u) << name;
  return t;
}

// The program lines a label names: "line 12", "lines 12-14, 20".
std::set<long> label_lines(const std::string& text) {
  std::set<long> out;
  std::string rest;
  if (text.rfind("lines ", 0) == 0) rest = text.substr(6);
  else if (text.rfind("line ", 0) == 0) rest = text.substr(5);
  else return out;
  std::istringstream in(rest);
  for (std::string item; std::getline(in, item, ',');) {
    long a = 0, b = 0;
    if (std::sscanf(item.c_str(), " %ld-%ld", &a, &b) == 2)
      for (long k = a; k <= b; ++k) out.insert(k);
    else if (std::sscanf(item.c_str(), " %ld", &a) == 1)
      out.insert(a);
  }
  return out;
}

// The lines named by the labels drawn in a panel's view (a label may start
// at the view's right edge or reach a little above or below it).
std::set<long> labelled_lines(const ToolPath& t, const Panel& panel) {
  std::set<long> out;
  for (const Text& text : t.texts)
    if (panel.x0 < text.x && text.x < panel.x1 + 80 && panel.y0 - 10 < text.y && text.y < panel.y1 + 10)
      for (long k : label_lines(text.text)) out.insert(k);
  return out;
}

}  // namespace

// Rapids (G0) are drawn dashed, feeds (G1 G2 G3) solid, each in its
// verdict's colour; the pocket's violated retract (a G0) among the rapids.
TEST(PlotE2E, GcodeRapidsAreDashedAndFeedsSolid) {
  const ToolPath t = gcode_plot("pocket_plot", ivm::test::source_path("trajectories/gcode/pocket.ngc"));
  ASSERT_EQ(t.panels.size(), 2u);
  for (const Panel& panel : t.panels) {
    const Panel::Group* feeds = panel.group("safe feeds (G1 G2 G3)");
    const Panel::Group* rapids = panel.group("safe rapids (G0)");
    const Panel::Group* violated = panel.group("violated rapids (G0)");
    ASSERT_TRUE(feeds && rapids && violated) << panel.title;
    for (const Panel::Group* g : {feeds, rapids, violated}) {
      ASSERT_FALSE(g->paths.empty()) << g->title;
      for (const Panel::Path& path : g->paths) EXPECT_EQ(path.dashed, g != feeds) << panel.title << ": " << g->title;
    }
    EXPECT_NE(rapids->paths[0].stroke, violated->paths[0].stroke) << "a violated rapid in its verdict's colour";
  }
  // The retract at line 138 goes up to Z 240 at X 35: drawn in the XZ view.
  const Panel& xz = t.panels[1];
  EXPECT_NE(find_text(t.texts, "XZ view (machine frame)", xz.y0 - 30, xz.y0), nullptr);
  double top = 1e300;
  for (const Panel::Path& path : xz.group("violated rapids (G0)")->paths)
    for (const auto& line : path.lines)
      for (const XY& q : line)
        if (xz.inside(q)) top = std::min(top, q.second);
  EXPECT_NEAR(top, xz.py_of(240), 1.0);
}

// Each violated line is labelled with its number beside its path (a retract,
// its dwell and the way back down at one point in one label); nothing else is.
TEST(PlotE2E, GcodeViolatedLinesAreLabelledBesideTheirPath) {
  const ToolPath t = gcode_plot("pocket_labels", ivm::test::source_path("trajectories/gcode/pocket.ngc"));
  ASSERT_EQ(t.panels.size(), 2u);
  const Panel &xy = t.panels[0], &xz = t.panels[1];
  const std::set<long> violated{138, 139, 140};
  EXPECT_EQ(labelled_lines(t, xy), violated);
  EXPECT_EQ(labelled_lines(t, xz), violated);
  // Beside the point: right of it by a few pixels, on its level.
  const auto beside = [](const Panel& panel, const Text* text, double x, double y) {
    ASSERT_NE(text, nullptr) << panel.title;
    EXPECT_GT(text->x, panel.px_of(x)) << panel.title << ": " << text->text;
    EXPECT_LT(text->x, panel.px_of(x) + 20) << panel.title << ": " << text->text;
    EXPECT_NEAR(text->y, panel.py_of(y), 8) << panel.title << ": " << text->text;
  };
  beside(xy, find_text(t.texts, "lines 138-140", xy.y0, xy.y1), 35, -22.5);
  beside(xz, find_text(t.texts, "line 139", xz.y0 - 20, xz.y1), 35, 240);
  EXPECT_EQ(t.svg.find("more)"), std::string::npos) << "three labels: none left out";
}

// A program with 30 violated lines: the first 20 are labelled, the title
// says how many more there are.
TEST(PlotE2E, GcodeLineLabelsAreCapped) {
  std::string program = "G21 G90 G17\nG0 X0 Y0 Z0\nG1 X10 F600\n";
  std::set<long> first;
  long line = 3;
  for (int k = 0; k < 15; ++k) {  // lines 4 + 3k (safe), then the retract and the way down (violated)
    program += "G0 X" + std::to_string(5 * k) + " Y" + std::to_string(3 * (k % 4)) + " Z0\nG0 Z240\nG0 Z0\n";
    for (const long l : {line + 2, line + 3})
      if (first.size() < 20) first.insert(l);
    line += 3;
  }
  program += "G1 X0\nM2\n";
  const ToolPath t = gcode_plot("capped", write_temp("capped.ngc", program));
  ASSERT_EQ(t.panels.size(), 2u);
  ASSERT_EQ(first.size(), 20u);
  EXPECT_EQ(labelled_lines(t, t.panels[0]), first);
  EXPECT_EQ(labelled_lines(t, t.panels[1]), first);
  EXPECT_NE(t.svg.find("violated lines labelled (the first 20, and 10 more)"), std::string::npos);
}
