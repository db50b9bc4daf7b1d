// Reading back a gnuplot SVG panel: see gnuplot_svg.hpp.
#include "support/gnuplot_svg.hpp"

#include <algorithm>
#include <regex>
#include <sstream>

namespace ivm::test::svg {

SvgPanel read_svg_panel(const std::string& svg) {
  SvgPanel p;
  // A tick mark is a short path followed by its label.
  static const std::regex tick(
      R"re(d='M([0-9.]+),([0-9.]+) L([0-9.]+),([0-9.]+) [^']*'/>\s*<g transform="translate\([0-9.]+,[0-9.]+\)"[^>]*text-anchor="(end|middle)">\s*<text><tspan[^>]*>\s*([-0-9.e+]+)</tspan>)re");
  for (std::sregex_iterator it(svg.begin(), svg.end(), tick), end; it != end; ++it) {
    const std::smatch& m = *it;
    if ((*it)[5] == "end" && m[2] == m[4]) p.yticks.emplace_back(std::stod(m[2]), std::stod(m[6]));
    if ((*it)[5] == "middle" && m[1] == m[3]) p.xticks.emplace_back(std::stod(m[1]), std::stod(m[6]));
  }
  const std::size_t enc = svg.find("<title>enclosure</title>"), upper = svg.find("<title>upper bound</title>");
  if (enc == std::string::npos || upper == std::string::npos || upper < enc) return p;
  const std::string bands = svg.substr(enc, upper - enc);
  static const std::regex polygon(R"re(<polygon fill = '([^']*)' fill-opacity = '[^']*' points = '([^']*)')re");
  bool first = true;
  for (std::sregex_iterator it(bands.begin(), bands.end(), polygon), end; it != end; ++it) {
    if (first) {  // the legend's sample
      first = false;
      continue;
    }
    SvgPanel::Band b{(*it)[1], 1e300, -1e300, 1e300, -1e300};
    std::istringstream pts((*it)[2]);
    double x = 0, y = 0;
    char comma = 0;
    while (pts >> x >> comma >> y) {
      b.x0 = std::min(b.x0, x), b.x1 = std::max(b.x1, x), b.y0 = std::min(b.y0, y), b.y1 = std::max(b.y1, y);
      p.step_x.insert(x);
    }
    p.bands.push_back(b);
  }
  // The bound line: the second subpath of the group's path (the first is the
  // legend's sample), horizontal.
  static const std::regex path(R"re(<path stroke='[^']*'\s+d='([^']*)')re");
  std::smatch m;
  const std::string rest = svg.substr(upper);
  if (!std::regex_search(rest, m, path)) return p;
  const std::string d = m[1];
  static const std::regex move(R"re(M([0-9.]+),([0-9.]+))re");
  std::vector<double> ys;
  for (std::sregex_iterator it(d.begin(), d.end(), move), end; it != end; ++it) ys.push_back(std::stod((*it)[2]));
  if (ys.size() < 2) return p;
  p.bound_y = ys[1];
  p.ok = p.xticks.size() >= 2 && p.yticks.size() >= 2 && !p.bands.empty();
  return p;
}

double through_ticks(const std::vector<std::pair<double, double>>& ticks, double pixel) {
  const auto& [p0, v0] = ticks.front();
  const auto& [p1, v1] = ticks.back();
  return v0 + (pixel - p0) * (v1 - v0) / (p1 - p0);
}

}  // namespace ivm::test::svg
