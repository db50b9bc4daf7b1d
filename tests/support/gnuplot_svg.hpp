// Reading back what gnuplot (5.4) draws for one `--plot` panel in SVG: the
// axis ticks (pixel, value), the enclosure boxes with their fill and the
// bound line, and the map from pixels to the axes' units. Used by
// tests/test_verify_e2e.cpp.
#pragma once

#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace ivm::test::svg {

// What a gnuplot (5.4) SVG of one `--plot` panel holds: the axis ticks
// (pixel, value), the enclosure boxes and the bound line.
struct SvgPanel {
  std::vector<std::pair<double, double>> xticks, yticks;
  struct Band {
    std::string fill;
    double x0, x1, y0, y1;  // pixels; y grows downwards
  };
  std::vector<Band> bands;      // the legend's sample box excluded
  std::set<double> step_x;      // the distinct pixel columns of the bands' corners
  double bound_y = std::nan("");  // pixel row of the "upper bound" line
  bool ok = false;
};

// The panel of an SVG (`ok` when its ticks, boxes and bound line were found).
// std::regex recurses per character: run it on a large stack for big files
// (ivm::test::with_large_stack).
SvgPanel read_svg_panel(const std::string& svg);

// Linear map through the first and last tick.
double through_ticks(const std::vector<std::pair<double, double>>& ticks, double pixel);

}  // namespace ivm::test::svg
