// `gcode --plot` (cli/plot.hpp): the tool path in two views, each block
// coloured by its verdict, rapids unlike feeds, the violated lines labelled.
#include "cli/plot.hpp"

#include "cli/gnuplot.hpp"
#include "cli/verify.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <numbers>

namespace ivm::cli {

using namespace gnuplot;

namespace {

// Points per full turn of an arc in the tool path plot (a picture, not a proof).
constexpr double kArcPlotPointsPerTurn = 72;

constexpr const char* kVerdictName[3] = {"safe", "violated", "unknown"};
constexpr const char* kVerdictColour[3] = {"#2ca02c", "#d62728", "#7f7f7f"};
constexpr const char* kLabelColour = "#8b0000";

// A spool's index: verdict, then feed (0) or rapid (1).
std::size_t spool_index(Verdict v, bool rapid) { return 2 * static_cast<std::size_t>(v) + (rapid ? 1 : 0); }

// G0, and the rapid moves of canned cycles, G28 / G30 and G88's manual
// retract: the machine's rapid rate, not a cut.
bool is_rapid(const gcode::Piece& p) { return p.kind == gcode::Kind::traverse; }

// The points drawn of a piece: its ends, and 72 per turn along an arc.
std::vector<gcode::Point3> path_points(const gcode::Piece& p) {
  const int n = p.kind == gcode::Kind::arc
                    ? std::clamp(static_cast<int>(std::ceil(p.sweep / (2 * std::numbers::pi) * kArcPlotPointsPerTurn)), 4, 100000)
                    : 1;
  std::vector<gcode::Point3> out;
  for (int k = 0; k <= n; ++k) out.push_back(gcode::position_at(p, static_cast<double>(k) / n));
  return out;
}

std::string label_text(const gcode::Piece& p) {
  if (p.file.empty()) return fmt::format("line {}", p.line);
  return fmt::format("{}:{}", std::filesystem::path(p.file).filename().string(), p.line);
}

// The view's axes: (x, y) or (x, z) of a point.
struct View {
  const char* name;
  const char* ylabel;
  double (*u)(const gcode::Point3&);
  double (*v)(const gcode::Point3&);
};
constexpr View kViews[2] = {
    {"XY", "Y [mm]", [](const gcode::Point3& p) { return p.x; }, [](const gcode::Point3& p) { return p.y; }},
    {"XZ", "Z [mm]", [](const gcode::Point3& p) { return p.x; }, [](const gcode::Point3& p) { return p.z; }},
};

// "line 12", "lines 12-14, 20", "lines 12, 14, sub.ngc:3": the labels of
// one place, program lines first in runs of consecutive numbers.
std::string joined_text(const std::vector<const ToolpathPlot::LineLabel*>& labels) {
  if (labels.size() == 1) return labels[0]->text;
  std::vector<std::size_t> lines;
  std::string others;
  for (const ToolpathPlot::LineLabel* l : labels) {
    if (l->file.empty()) lines.push_back(l->line);
    else others += ", " + l->text;
  }
  std::sort(lines.begin(), lines.end());
  std::string runs;
  for (std::size_t i = 0; i < lines.size();) {
    std::size_t j = i;
    while (j + 1 < lines.size() && lines[j + 1] == lines[j] + 1) ++j;
    runs += fmt::format("{}{}", runs.empty() ? "" : ", ", lines[i]);
    if (j > i) runs += fmt::format("-{}", lines[j]);
    i = j + 1;
  }
  if (runs.empty()) return others.substr(2);
  return (lines.size() > 1 ? "lines " : "line ") + runs + others;
}

// The labels of one view. Labels of lines whose paths are at one place in
// the view (a retract, its dwell and the way back down are at one XY point)
// are joined into one, instead of printed over each other.
std::string label_commands(const std::vector<ToolpathPlot::LineLabel>& labels, const View& view,
                           const gcode::Point3& lo, const gcode::Point3& hi) {
  // About a label's size in the view: a tenth of its width, a twentieth of its height.
  const double near_u = (view.u(hi) - view.u(lo)) / 10, near_v = (view.v(hi) - view.v(lo)) / 20;
  std::vector<std::vector<const ToolpathPlot::LineLabel*>> places;  // labels by place, each at its first one's point
  for (const ToolpathPlot::LineLabel& l : labels) {
    const auto near = [&](const std::vector<const ToolpathPlot::LineLabel*>& place) {
      return std::fabs(view.u(place[0]->at) - view.u(l.at)) <= near_u &&
             std::fabs(view.v(place[0]->at) - view.v(l.at)) <= near_v;
    };
    const auto place = std::find_if(places.begin(), places.end(), near);
    if (place == places.end()) places.push_back({&l});
    else place->push_back(&l);
  }
  std::string script = "unset label\n";
  for (const auto& place : places)
    script += fmt::format(
        "set label {} at {}, {} left offset char 0.8, 0 font ',8' textcolor rgb '{}' point pt 7 ps 0.5 lc rgb '{}' "
        "front noenhanced\n",
        gnuplot::quoted(joined_text(place)), num(view.u(place[0]->at)), num(view.v(place[0]->at)), kLabelColour,
        kLabelColour);
  return script;
}

}  // namespace

ToolpathPlot::ToolpathPlot(std::string plot_path) : path_(std::move(plot_path)) {}
ToolpathPlot::~ToolpathPlot() = default;

void ToolpathPlot::add(const gcode::Piece& piece, Verdict verdict) {
  label(piece, verdict);
  if (piece.kind == gcode::Kind::dwell) return;  // no path to draw (its label is enough)
  std::string rows;  // gnuplot data: the points, then a blank line
  for (const gcode::Point3& q : path_points(piece)) {
    rows += fmt::format("{} {} {}\n", q.x, q.y, q.z);
    lo_ = {std::min(lo_.x, q.x), std::min(lo_.y, q.y), std::min(lo_.z, q.z)};
    hi_ = {std::max(hi_.x, q.x), std::max(hi_.y, q.y), std::max(hi_.z, q.z)};
  }
  auto& spool = spools_[spool_index(verdict, is_rapid(piece))];
  if (!spool) spool = std::make_unique<SpooledOutput>(path_);
  spool->append(rows + "\n");
}

// A violated line is labelled at its first violated piece, once per run of
// the line's pieces; past the cap it is only counted.
void ToolpathPlot::label(const gcode::Piece& piece, Verdict verdict) {
  if (piece.file != current_file_ || piece.line != current_line_) {
    current_file_ = piece.file, current_line_ = piece.line;
    current_counted_ = false;
  }
  if (verdict != Verdict::Violated || current_counted_) return;
  current_counted_ = true;
  for (const LineLabel& l : labels_)
    if (l.file == piece.file && l.line == piece.line) return;  // a loop ran it again: labelled already
  if (labels_.size() >= kMaxLineLabels) {
    ++unlabelled_;
    return;
  }
  labels_.push_back({piece.file, piece.line, label_text(piece), gcode::position_at(piece, 0.5)});
}

void ToolpathPlot::write(const std::string& title) const {
  const bool svg = ends_with(path_, ".svg");
  const HoldSignals hold;
  const PrivateDir dir(path_);
  std::vector<std::string> items[2];  // per view
  for (std::size_t i = 0; i < spools_.size(); ++i) {
    if (!spools_[i] || spools_[i]->empty()) continue;
    const bool rapid = i % 2 == 1;
    const std::string file = (dir.path() / fmt::format("{}_{}.dat", kVerdictName[i / 2], rapid ? "rapid" : "feed")).string();
    try {
      spools_[i]->publish_to(file);
    } catch (const BadOption& e) {
      throw BadOption("cannot write '" + path_ + "': the plot's data: " + e.what());
    }
    // Rapids thin and dashed: a move in the air, not a cut, in the colour of
    // its verdict still; violated moves thicker, the first thing seen.
    const bool violated = i / 2 == static_cast<std::size_t>(Verdict::Violated);
    const std::string style =
        rapid ? fmt::format("with lines lw {} dt (6, 4) lc rgb '{}' title '{} rapids (G0)'", violated ? 2 : 1,
                            kVerdictColour[i / 2], kVerdictName[i / 2])
              : fmt::format("with lines lw {} lc rgb '{}' title '{} feeds (G1 G2 G3)'", violated ? 2.5 : 1.5,
                            kVerdictColour[i / 2], kVerdictName[i / 2]);
    items[0].push_back(gnuplot::quoted(file) + " using 1:2 " + style);
    items[1].push_back(gnuplot::quoted(file) + " using 1:3 " + style);
  }
  std::string heading = title + ": tool path by verdict";
  if (!labels_.empty()) heading += ", violated lines labelled";
  if (unlabelled_ > 0) heading += fmt::format(" (the first {}, and {} more)", labels_.size(), unlabelled_);
  std::string script = terminal(svg, kPanelWidthOneColumn, 2 * kPanelHeight + 120);
  script += fmt::format("set multiplot layout 2,1 title {} noenhanced\n", gnuplot::quoted(heading));
  script += "set grid\nset key outside right top vertical noenhanced\n";
  if (items[0].empty()) {  // a program without motion: empty views
    script += "set xrange [-1:1]\nset yrange [-1:1]\n";
    items[0].push_back("1/0 notitle");
    items[1].push_back("1/0 notitle");
  }
  // XY to scale (a pocket looks like one); XZ fills its panel (Z moves may be much longer).
  for (int v = 0; v < 2; ++v)
    script += fmt::format("set size {}\nset title '{} view (machine frame)'\nset xlabel 'X [mm]'\nset ylabel '{}'\n",
                          v == 0 ? "ratio -1" : "noratio", kViews[v].name, kViews[v].ylabel) +
              label_commands(labels_, kViews[v], lo_, hi_) + plot_command(items[v]);
  render(dir, std::move(script), hold, path_);
}

}  // namespace ivm::cli
