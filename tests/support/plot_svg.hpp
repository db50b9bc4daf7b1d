// Reading back the SVG gnuplot draws for `--plot` (verify, optimize, gcode):
// its panels (border, ticks, the elements of each legend entry: polygons,
// point marks, paths), its texts, colours; running `verify --plot` on a spec;
// a gnuplot wrapper that keeps the script and data it is given. Pixels map
// to values through the axis ticks. Used by tests/test_plot_e2e.cpp,
// tests/test_plot_optimize_e2e.cpp and tests/test_plot_gcode_e2e.cpp.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ivm::test::plot_svg {

using json = nlohmann::json;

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

// verify --plot, and the same run's JSON.
struct Plotted {
  std::vector<Panel> panels;
  json report;
  std::string svg;
};
// A gnuplot wrapper put first on the PATH: it keeps a copy of the directory
// of the script it is given (the script, plot.gp, and the plot's data
// files), then runs the real gnuplot. Returns the environment setting that
// puts it first, and the directory of the copy ("" when there is no gnuplot).
struct KeptGnuplot {
  std::string environment;  // PATH=...
  std::string kept;         // where the copy goes
};

std::vector<XY> parse_points(const std::string& text);

// An SVG path's d: "M x,y L x,y ... M ..." as polylines.
std::vector<std::vector<XY>> parse_path(std::string d);

std::string unescape(std::string s);

// Each panel's border is drawn twice, before and after its curves; a panel
// is what lies between the end of the previous panel and its second border.
std::vector<Panel> read_panels(const std::string& svg);

// Every text of the picture (titles, labels, legend entries, ticks).
std::vector<Text> read_texts(const std::string& svg);

// The text `what` anchored in [x0, x1] x [y0, y1], or null.
const Text* find_text(const std::vector<Text>& texts, const std::string& what, double y0, double y1, double x0 = 0,
                      double x1 = 1e9);

// "rgb(242, 142,  43)" as its three channels.
std::array<int, 3> rgb(const std::string& colour);

double colour_distance(const std::array<int, 3>& a, const std::array<int, 3>& b);

std::string fmt17(long double x);

Plotted plot(const std::string& name, const std::string& spec, const std::string& extra = "");

KeptGnuplot keeping_gnuplot(const std::string& name);

// The gnuplot script verify --plot writes, kept by the wrapper.
std::string plot_script(const std::string& name, const std::string& spec);

const Panel* find_panel(const Plotted& p, const std::string& name);

}  // namespace ivm::test::plot_svg
