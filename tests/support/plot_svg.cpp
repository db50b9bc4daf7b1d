#include "support/plot_svg.hpp"

#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <regex>
#include <sstream>

namespace ivm::test::plot_svg {

using ivm::test::run_ivmotion;
using ivm::test::write_temp;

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
const Text* find_text(const std::vector<Text>& texts, const std::string& what, double y0, double y1, double x0,
                      double x1) {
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


Plotted plot(const std::string& name, const std::string& spec, const std::string& extra) {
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

}  // namespace ivm::test::plot_svg
