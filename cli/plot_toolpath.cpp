// `gcode --plot` (cli/plot.hpp): the tool path in two views, each block
// coloured by its verdict.
#include "cli/plot.hpp"

#include "cli/gnuplot.hpp"
#include "cli/verify.hpp"

#include <fmt/core.h>

namespace ivm::cli {

using namespace gnuplot;

void write_toolpath_plot(const std::string& title, const std::array<SpooledOutput*, 3>& paths, const std::string& path) {
  const bool svg = ends_with(path, ".svg");
  const HoldSignals hold;
  const PrivateDir dir(path);
  const char* names[3] = {"safe", "violated", "unknown"};
  const char* colours[3] = {"#2ca02c", "#d62728", "#7f7f7f"};
  std::vector<std::string> xy, xz;
  for (std::size_t v = 0; v < 3; ++v) {
    if (!paths[v] || paths[v]->empty()) continue;
    const std::string file = (dir.path() / (std::string(names[v]) + ".dat")).string();
    try {
      paths[v]->publish_to(file);
    } catch (const BadOption& e) {
      throw BadOption("cannot write '" + path + "': the plot's data: " + e.what());
    }
    const std::string style = fmt::format("with lines lw 1.5 lc rgb '{}' title '{} blocks'", colours[v], names[v]);
    xy.push_back(quoted(file) + " using 1:2 " + style);
    xz.push_back(quoted(file) + " using 1:3 " + style);
  }
  std::string script = terminal(svg, kPanelWidthOneColumn, 2 * kPanelHeight + 120);
  script += fmt::format("set multiplot layout 2,1 title {} noenhanced\n", quoted(title + ": tool path by verdict"));
  script += "set grid\nset key outside right top vertical noenhanced\n";
  if (xy.empty()) {  // a program without motion: empty views
    script += "set xrange [-1:1]\nset yrange [-1:1]\n";
    xy.push_back("1/0 notitle");
    xz.push_back("1/0 notitle");
  }
  // XY to scale (a pocket looks like one); XZ fills its panel (Z moves may be much longer).
  script += "set size ratio -1\nset title 'XY view (machine frame)'\nset xlabel 'X [mm]'\nset ylabel 'Y [mm]'\n" +
            plot_command(xy);
  script += "set size noratio\nset title 'XZ view (machine frame)'\nset xlabel 'X [mm]'\nset ylabel 'Z [mm]'\n" +
            plot_command(xz);
  render(dir, std::move(script), hold, path);
}

}  // namespace ivm::cli
