// End-to-end tests of `ivmotion verify --plot`, `ivmotion optimize --plot`
// and `ivmotion gcode --plot`:
// the SVG gnuplot draws is read back (pixels to values through the axis
// ticks, its lines, fills and texts) and compared with values computed here,
// independently of the tool.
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

namespace {

constexpr long double kPi = 3.141592653589793238462643383279503L;
constexpr int kSlices = 240;  // the plot's time slices (cli/plot_verify.cpp)
// The SVG gives pixels to 2 decimals.
constexpr double kPixelSlack = 0.05;

using XY = std::pair<double, double>;

// One panel of a gnuplot (5.4) SVG multiplot, in pixels (y grows downwards).
struct Panel {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // the border: the view
  std::string title;
  std::vector<XY> xticks, yticks;  // (pixel, value)
  struct Polygon {
    std::string fill;
    std::vector<XY> points;
  };
  struct Path {
    std::string stroke;
    bool dashed = false;
    std::vector<std::vector<XY>> lines;  // polylines, one per M(ove)
  };
  struct Group {
    std::string title;  // "gnuplot_plot_..." for an element without a legend entry
    std::vector<Polygon> polygons;
    std::vector<XY> marks;  // point symbols
    std::vector<Path> paths;
  };
  std::vector<Group> groups;

  bool inside(const XY& p) const {
    return x0 - kPixelSlack <= p.first && p.first <= x1 + kPixelSlack && y0 - kPixelSlack <= p.second &&
           p.second <= y1 + kPixelSlack;
  }
  static double map(const std::vector<XY>& ticks, double pixel) {  // through the first and last tick
    const auto& [p0, v0] = ticks.front();
    const auto& [p1, v1] = ticks.back();
    return v0 + (pixel - p0) * (v1 - v0) / (p1 - p0);
  }
  static double unmap(const std::vector<XY>& ticks, double value) {
    const auto& [p0, v0] = ticks.front();
    const auto& [p1, v1] = ticks.back();
    return p0 + (value - v0) * (p1 - p0) / (v1 - v0);
  }
  double t_of(double px) const { return map(xticks, px); }
  double v_of(double py) const { return map(yticks, py); }
  double px_of(double t) const { return unmap(xticks, t); }
  double py_of(double v) const { return unmap(yticks, v); }
  // Value per pixel.
  double dv() const { return std::fabs(v_of(1) - v_of(0)); }

  // The band's polygons: the elements without a legend entry of their own.
  std::vector<const Polygon*> band() const {
    std::vector<const Polygon*> out;
    for (const auto& g : groups)
      if (g.title.rfind("gnuplot_plot_", 0) == 0)
        for (const auto& p : g.polygons) out.push_back(&p);
    return out;
  }
  // The band's vertical extent (pixels: top, bottom) at the pixel column x,
  // and the fills there.
  std::optional<XY> band_at(double x, std::vector<std::string>* fills = nullptr) const {
    double top = 1e300, bottom = -1e300;
    for (const Polygon* p : band()) {
      bool hit = false;
      for (std::size_t i = 0; i < p->points.size(); ++i) {
        const XY& a = p->points[i];
        const XY& b = p->points[(i + 1) % p->points.size()];
        if (std::min(a.first, b.first) < x && x < std::max(a.first, b.first)) {
          const double y = a.second + (x - a.first) * (b.second - a.second) / (b.first - a.first);
          top = std::min(top, y), bottom = std::max(bottom, y);
          hit = true;
        }
      }
      if (hit && fills) fills->push_back(p->fill);
    }
    if (top > bottom) return std::nullopt;
    return XY{top, bottom};
  }
  const Group* group(const std::string& title) const {
    for (const auto& g : groups)
      if (g.title == title) return &g;
    return nullptr;
  }
  // The lines of the elements without a legend entry of their own (the
  // band's edges) that cross the pixel column x, with their stroke: the y of
  // each crossing.
  std::vector<std::pair<double, std::string>> unlabelled_lines_at(double x) const {
    std::vector<std::pair<double, std::string>> out;
    for (const auto& g : groups) {
      if (g.title.rfind("gnuplot_plot_", 0) != 0) continue;
      for (const Path& path : g.paths)
        for (const auto& line : path.lines)
          for (std::size_t i = 0; i + 1 < line.size(); ++i) {
            const XY &a = line[i], &b = line[i + 1];
            if (std::min(a.first, b.first) < x && x < std::max(a.first, b.first))
              out.emplace_back(a.second + (x - a.first) * (b.second - a.second) / (b.first - a.first), path.stroke);
          }
    }
    return out;
  }
};

// A text of the picture: where it is anchored, how, and what it says.
struct Text {
  double x = 0, y = 0;
  std::string anchor;  // start, middle, end
  std::string text;
};

std::vector<XY> parse_points(const std::string& text) {
  std::vector<XY> out;
  std::istringstream in(text);
  double x = 0, y = 0;
  char comma = 0;
  while (in >> x >> comma >> y) out.emplace_back(x, y);
  return out;
}

// An SVG path's d: "M x,y L x,y ... M ..." as polylines.
std::vector<std::vector<XY>> parse_path(std::string d) {
  std::vector<std::vector<XY>> out;
  for (char& c : d)
    if (c == 'L' || c == 'Z' || c == '\n' || c == '\t') c = ' ';
  std::size_t at = 0;
  while ((at = d.find('M', at)) != std::string::npos) {
    const std::size_t next = d.find('M', at + 1);
    out.push_back(parse_points(d.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1)));
    at = at + 1;
  }
  return out;
}

std::string unescape(std::string s) {
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&apos;", "'"}, {"&amp;", "&"}}) {
    for (std::size_t at; (at = s.find(from)) != std::string::npos;) s.replace(at, from.size(), to);
  }
  return s;
}

// Each panel's border is drawn twice, before and after its curves; a panel
// is what lies between the end of the previous panel and its second border.
std::vector<Panel> read_panels(const std::string& svg) {
  std::vector<Panel> panels;
  static const std::regex border(
      R"re(d='M([0-9.]+),([0-9.]+) L\1,([0-9.]+) L([0-9.]+),\3 L\4,\2 L\1,\2 Z)re");
  static const std::regex tick(
      R"re(d='M([0-9.]+),([0-9.]+) L([0-9.]+),([0-9.]+) [^']*'/>\s*<g transform="translate\([0-9.]+,[0-9.]+\)"[^>]*text-anchor="(end|middle)">\s*<text><tspan[^>]*>\s*([-0-9.e+]+)</tspan>)re");
  static const std::regex group(R"re(<g id="gnuplot_plot_[^"]*" ><title>([^<]*)</title>)re");
  static const std::regex polygon(R"re(<polygon fill = '([^']*)' fill-opacity = '[^']*' points = '([^']*)')re");
  static const std::regex mark(R"re(<use xlink:href='#gpPt[0-9]+' transform='translate\(([0-9.]+),([0-9.]+)\))re");
  static const std::regex path(R"re(<path stroke='([^']*)'( stroke-dasharray='[^']*')?\s+d='([^']*)')re");
  static const std::regex text(R"re(<g transform="translate\(([0-9.]+),([0-9.]+)\)"[^>]*>\s*<text[^>]*>([^<]*)</text>)re");
  std::size_t start = 0;
  std::string pending;  // the first border of a pair
  for (std::sregex_iterator it(svg.begin(), svg.end(), border), end; it != end; ++it) {
    if (pending != (*it)[0]) {
      pending = (*it)[0];
      continue;
    }
    pending.clear();
    const std::size_t stop = static_cast<std::size_t>(it->position() + it->length());
    const std::string seg = svg.substr(start, stop - start);
    start = stop;
    Panel p;
    p.x0 = std::stod((*it)[1]), p.y0 = std::stod((*it)[2]), p.y1 = std::stod((*it)[3]), p.x1 = std::stod((*it)[4]);
    if (p.y0 > p.y1) std::swap(p.y0, p.y1);
    for (std::sregex_iterator t(seg.begin(), seg.end(), tick), e; t != e; ++t) {
      const std::smatch& m = *t;
      if (m[5] == "end" && m[2] == m[4]) p.yticks.emplace_back(std::stod(m[2]), std::stod(m[6]));
      if (m[5] == "middle" && m[1] == m[3]) p.xticks.emplace_back(std::stod(m[1]), std::stod(m[6]));
    }
    std::vector<std::pair<std::size_t, std::string>> starts;
    for (std::sregex_iterator g(seg.begin(), seg.end(), group), e; g != e; ++g)
      starts.emplace_back(static_cast<std::size_t>(g->position()), (*g)[1]);
    for (std::size_t i = 0; i < starts.size(); ++i) {
      const std::size_t a = starts[i].first, b = i + 1 < starts.size() ? starts[i + 1].first : seg.size();
      const std::string body = seg.substr(a, b - a);
      Panel::Group g{starts[i].second, {}, {}, {}};
      for (std::sregex_iterator q(body.begin(), body.end(), polygon), e; q != e; ++q)
        g.polygons.push_back({(*q)[1], parse_points((*q)[2])});
      for (std::sregex_iterator q(body.begin(), body.end(), mark), e; q != e; ++q)
        g.marks.emplace_back(std::stod((*q)[1]), std::stod((*q)[2]));
      for (std::sregex_iterator q(body.begin(), body.end(), path), e; q != e; ++q)
        g.paths.push_back({(*q)[1], (*q)[2].matched, parse_path((*q)[3])});
      p.groups.push_back(std::move(g));
    }
    panels.push_back(std::move(p));
  }
  // A panel's title: the text centred just above its border.
  for (std::sregex_iterator t(svg.begin(), svg.end(), text), e; t != e; ++t) {
    const double x = std::stod((*t)[1]), y = std::stod((*t)[2]);
    for (Panel& p : panels)
      if (p.x0 < x && x < p.x1 && p.y0 - 30 < y && y < p.y0 && p.title.empty()) p.title = unescape((*t)[3]);
  }
  return panels;
}

// Every text of the picture (titles, labels, legend entries, ticks).
std::vector<Text> read_texts(const std::string& svg) {
  static const std::regex text(
      R"re(<g transform="translate\(([0-9.]+),([0-9.]+)\)[^"]*"[^>]*text-anchor="([a-z]+)">\s*<text>(?:<tspan[^>]*>)?([^<]*)<)re");
  std::vector<Text> out;
  for (std::sregex_iterator t(svg.begin(), svg.end(), text), e; t != e; ++t)
    out.push_back({std::stod((*t)[1]), std::stod((*t)[2]), (*t)[3], unescape((*t)[4])});
  return out;
}

// The text `what` anchored in [x0, x1] x [y0, y1], or null.
const Text* find_text(const std::vector<Text>& texts, const std::string& what, double y0, double y1, double x0 = 0,
                      double x1 = 1e9) {
  for (const Text& t : texts)
    if (t.text == what && y0 <= t.y && t.y <= y1 && x0 <= t.x && t.x <= x1) return &t;
  return nullptr;
}

// "rgb(242, 142,  43)" as its three channels.
std::array<int, 3> rgb(const std::string& colour) {
  std::array<int, 3> c{-1, -1, -1};
  std::sscanf(colour.c_str(), "rgb(%d,%d,%d)", &c[0], &c[1], &c[2]);
  return c;
}

double colour_distance(const std::array<int, 3>& a, const std::array<int, 3>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

std::string fmt17(long double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17Lg", x);
  return buf;
}

// verify --plot, and the same run's JSON.
struct Plotted {
  std::vector<Panel> panels;
  json report;
  std::string svg;
};

Plotted plot(const std::string& name, const std::string& spec, const std::string& extra = "") {
  const std::string path = write_temp(name + ".ivm", spec);
  const std::string svg = ivm::test::temp_dir() + "/" + name + ".svg";
  const auto r = run_ivmotion("verify '" + path + "' --plot '" + svg + "' --json - " + extra);
  EXPECT_TRUE(r.exit_code >= 0 && r.exit_code <= 2) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  Plotted p;
  p.report = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(p.report.is_discarded()) << r.out;
  p.svg = ivm::test::read_file(svg);
  EXPECT_NE(p.svg.find("</svg>"), std::string::npos) << name;
  ivm::test::with_large_stack([&] { p.panels = read_panels(p.svg); });
  for (const Panel& panel : p.panels) {
    EXPECT_GE(panel.xticks.size(), 2u) << panel.title;
    EXPECT_GE(panel.yticks.size(), 2u) << panel.title;
  }
  return p;
}

// A gnuplot wrapper put first on the PATH: it keeps a copy of the directory
// of the script it is given (the script, plot.gp, and the plot's data
// files), then runs the real gnuplot. Returns the environment setting that
// puts it first, and the directory of the copy ("" when there is no gnuplot).
struct KeptGnuplot {
  std::string environment;  // PATH=...
  std::string kept;         // where the copy goes
};
KeptGnuplot keeping_gnuplot(const std::string& name) {
  std::FILE* which = ::popen("command -v gnuplot", "r");
  char buf[4096] = {};
  const bool found = which && std::fgets(buf, sizeof buf, which);
  if (which) ::pclose(which);
  std::string gnuplot = found ? buf : "";
  while (!gnuplot.empty() && (gnuplot.back() == '\n' || gnuplot.back() == '\r')) gnuplot.pop_back();
  if (gnuplot.empty()) {
    ADD_FAILURE() << "no gnuplot on the PATH";
    return {};
  }
  const std::string dir = ivm::test::temp_dir() + "/wrap_" + name;
  const std::string kept = dir + "/kept";
  std::filesystem::create_directories(dir);
  const std::string wrapper =
      write_temp("wrap_" + name + "/gnuplot", "#!/bin/sh\nrm -rf '" + kept + "'\ncp -r \"$(dirname \"$1\")\" '" + kept +
                                                  "'\nexec '" + gnuplot + "' \"$@\"\n");
  std::filesystem::permissions(wrapper, std::filesystem::perms::owner_all);
  return {"PATH='" + dir + "':\"$PATH\"", kept};
}

// The gnuplot script verify --plot writes, kept by the wrapper.
std::string plot_script(const std::string& name, const std::string& spec) {
  const KeptGnuplot wrap = keeping_gnuplot(name);
  if (wrap.kept.empty()) return "";
  const std::string path = write_temp(name + ".ivm", spec);
  const std::string svg = ivm::test::temp_dir() + "/" + name + ".svg";
  const auto r = run_ivmotion("verify '" + path + "' --plot '" + svg + "'", wrap.environment);
  EXPECT_TRUE(r.exit_code >= 0 && r.exit_code <= 2) << r.err;
  return ivm::test::read_file(wrap.kept + "/plot.gp");
}

const Panel* find_panel(const Plotted& p, const std::string& name) {
  for (const Panel& panel : p.panels)
    if (panel.title.rfind(name + ":", 0) == 0) return &panel;
  ADD_FAILURE() << "no panel " << name;
  return nullptr;
}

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
