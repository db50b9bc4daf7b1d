#include "cli/plot.hpp"

#include "cli/output.hpp"
#include "cli/verify.hpp"

#include <fmt/core.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <type_traits>

extern char** environ;

namespace ivm::cli {

namespace {

namespace fs = std::filesystem;

constexpr int kSlices = 240;
// Fixed panel size (pixels): a plot of 20 constraints is as legible as one of 1.
constexpr int kPanelHeight = 320;
constexpr int kPanelWidthOneColumn = 960, kPanelWidthTwoColumns = 720;
constexpr std::size_t kTwoColumnsFrom = 6;

// The state of a time slice, and its colour in the band and the shaded spans.
enum Class { kClassProven = 0, kClassViolated = 1, kClassProvenViolated = 2, kClassUndecided = 3, kClassCount = 4 };
constexpr const char* kColor[kClassCount] = {"#4c78a8", "#d62728", "#8b0000", "#9a9a9a"};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool overlaps(const std::vector<TimeRange>& ranges, double lo, double hi) {
  for (const auto& r : ranges)
    if (r.lo <= hi && lo <= r.hi) return true;
  return false;
}

// gnuplot string literal (single quotes: no escapes but '' for ').
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string num(double x) { return fmt::format("{:.17g}", x); }

// The enclosure of the constraint's expression over one time slice and all
// uncertain ranges: natural evaluation intersected with the mean-value form.
Interval slice_enclosure(const Problem& p, const Constraint& c, Box box, Workspace& ws,
                         const std::vector<NodeId>& nodes, const std::vector<std::uint32_t>& vars) {
  forward_gradient(p.dag, box, ws, nodes, vars);
  Interval e = ws.values[c.expr];
  std::vector<Interval> g(vars.size());
  const Interval* row = gradient_row(ws, c.expr, vars.size());
  for (std::size_t j = 0; j < vars.size(); ++j) g[j] = row[j];
  if (!ws.continuous) return e;
  Box m(box.size());
  for (std::size_t i = 0; i < box.size(); ++i) m[i] = Interval(box[i].mid());
  forward(p.dag, m, ws, nodes);
  RoundingUpward up;
  Interval acc = ws.values[c.expr];
  for (std::size_t j = 0; j < vars.size(); ++j) acc += g[j] * (box[vars[j]] - m[vars[j]]);
  const Interval r = intersect(e, acc);
  return r.is_empty() ? e : r;
}

// A private temporary directory (under $TMPDIR), removed with everything in
// it when the object dies.
class PrivateDir {
 public:
  explicit PrivateDir(const std::string& for_path) {
    std::error_code ec;
    fs::path base = fs::temp_directory_path(ec);
    if (ec) base = "/tmp";
    std::string tmpl = (base / "ivmotion_plot_XXXXXX").string();
    if (!::mkdtemp(tmpl.data()))
      throw BadOption("cannot write '" + for_path + "': cannot create a temporary directory in " + base.string() +
                      " (" + std::strerror(errno) + ")");
    dir_ = tmpl;
  }
  ~PrivateDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  PrivateDir(const PrivateDir&) = delete;
  PrivateDir& operator=(const PrivateDir&) = delete;
  const fs::path& path() const { return dir_; }

 private:
  fs::path dir_;
};

// A file of the private directory. A failure is a failure to write the plot
// (the disk is full, the file size limit is reached): bad output.
void write_private(const fs::path& file, const std::string& content, const std::string& for_path) {
  std::FILE* f = std::fopen(file.c_str(), "wb");
  bool ok = f != nullptr && std::fwrite(content.data(), 1, content.size(), f) == content.size();
  int err = errno;
  if (f && std::fclose(f) != 0 && ok) ok = false, err = errno;
  if (!ok)
    throw BadOption("cannot write '" + for_path + "': cannot write the plot's data in " + file.parent_path().string() +
                    " (" + std::strerror(err) + ")");
}

// The last lines of gnuplot's log, on one line.
std::string log_tail(const fs::path& log) {
  std::FILE* f = std::fopen(log.c_str(), "rb");
  if (!f) return {};
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  std::fclose(f);
  std::vector<std::string> lines;
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(at, end - at);
    line.erase(std::remove(line.begin(), line.end(), '\r'), line.end());
    if (line.find_first_not_of(" \t^") != std::string::npos) lines.push_back(line);
    at = end + 1;
  }
  std::string out;
  for (std::size_t i = lines.size() > 4 ? lines.size() - 4 : 0; i < lines.size(); ++i)
    out += (out.empty() ? "" : " | ") + lines[i];
  return out;
}

// Runs gnuplot on `script` with its picture on stdout, its messages in
// gnuplot.log and TMPDIR pointing into `dir`; returns the picture. The child
// gets the signal mask from before `hold`, so Ctrl-C still stops it.
std::string run_gnuplot(const fs::path& dir, const fs::path& script, const HoldSignals& hold, const std::string& path) {
  const std::string fail = "gnuplot failed to draw " + path;
  int out[2];
  if (::pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error(fail + ": pipe: " + std::strerror(errno));
  const std::string log = (dir / "gnuplot.log").string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out[1], 1);
  posix_spawn_file_actions_addopen(&actions, 2, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults;
  sigemptyset(&defaults);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE}) sigaddset(&defaults, s);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setsigmask(&attr, &hold.previous());
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  // The environment, with TMPDIR in the private directory.
  std::vector<std::string> env_text;
  for (char** e = environ; e && *e; ++e)
    if (std::strncmp(*e, "TMPDIR=", 7) != 0) env_text.emplace_back(*e);
  env_text.push_back("TMPDIR=" + dir.string());
  std::vector<char*> env;
  for (auto& s : env_text) env.push_back(s.data());
  env.push_back(nullptr);
  std::string program = "gnuplot", script_arg = script.string();
  char* argv[] = {program.data(), script_arg.data(), nullptr};
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, &attr, argv, env.data());
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  ::close(out[1]);
  if (rc != 0) {
    ::close(out[0]);
    throw std::runtime_error(fail + ": cannot run gnuplot (" + std::strerror(rc) +
                             "; is gnuplot installed? apt-get install gnuplot-nox)");
  }
  std::string picture;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(out[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    picture.append(buf, static_cast<std::size_t>(n));
  }
  ::close(out[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const bool svg = ends_with(path, ".svg");
  const bool whole = svg ? picture.rfind("</svg>") != std::string::npos
                         : picture.size() > 20 && picture.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 &&
                               picture.find("IEND", picture.size() - 12) != std::string::npos;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !whole) {
    const std::string why = !WIFEXITED(status) ? fmt::format("killed by signal {}", WTERMSIG(status))
                            : WEXITSTATUS(status) != 0 ? fmt::format("exit {}", WEXITSTATUS(status))
                                                       : std::string("incomplete picture");
    const std::string tail = log_tail(log);
    throw std::runtime_error(fail + " (" + why + ")" + (tail.empty() ? std::string() : ": " + tail));
  }
  return picture;
}

struct Slice {
  double t0, t1;
  Interval e;       // the enclosure over the slice (empty: undefined throughout)
  int cls;          // Class
  Interval lo, hi;  // the bounds' enclosures over the slice
};

// What one panel draws, and the view it is drawn in.
struct Panel {
  std::vector<Slice> slices;
  double view_lo = 0, view_hi = 0;
  struct Point {
    double t, v;
  };
  std::vector<Point> witnesses;
  bool witness_undefined = false;
};

// The view: the hull of the finite values drawn (enclosure ends, limits, the
// zero of `!= 0`, witness values), with a margin; unbounded ends are drawn to
// its edges.
void choose_view(Panel& panel, const Constraint& c, const ConstraintReport& r) {
  double lo = INFINITY, hi = -INFINITY;
  const auto take = [&](double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  };
  for (const Slice& s : panel.slices) {
    if (!s.e.is_empty()) take(s.e.lo()), take(s.e.hi());
    if (c.lo != kNoNode && !s.lo.is_empty()) take(s.lo.lo());
    if (c.hi != kNoNode && !s.hi.is_empty()) take(s.hi.hi());
  }
  if (c.kind == Constraint::Kind::NotZero) take(0);
  if (r.witness) {
    if (!r.witness->value.is_empty()) take(r.witness->value.lo()), take(r.witness->value.hi());
    if (r.witness->other && !r.witness->other_value.is_empty())
      take(r.witness->other_value.lo()), take(r.witness->other_value.hi());
  }
  if (lo > hi) lo = -1, hi = 1;  // nothing finite to show
  double pad = (hi - lo) * 0.06;
  if (!(pad > 0)) pad = lo == 0 ? 1 : std::fabs(lo) * 0.1;
  if (std::isfinite(lo - pad) && std::isfinite(hi + pad)) lo -= pad, hi += pad;
  panel.view_lo = lo;
  panel.view_hi = hi;
}

double clip(const Panel& panel, double v) { return std::clamp(v, panel.view_lo, panel.view_hi); }

// A drawable value of an enclosure: its midpoint, or its finite end.
double point_value(const Panel& panel, const Interval& v) {
  if (v.is_bounded()) return clip(panel, v.mid());
  if (std::isfinite(v.lo())) return clip(panel, v.lo());
  if (std::isfinite(v.hi())) return clip(panel, v.hi());
  return clip(panel, 0);
}

Panel compute_panel(const Problem& p, const Constraint& c, const ConstraintReport& r) {
  Panel panel;
  const Interval time = p.vars[p.time_var].outer;
  const Box domain = p.domain();
  Workspace ws(p.dag), wb(p.dag);
  const std::vector<NodeId> nodes = cone(p.dag, std::vector<NodeId>{c.expr});
  std::vector<std::uint32_t> vars;
  for (NodeId id : nodes)
    if (p.dag.node(id).op == Op::Var) vars.push_back(static_cast<std::uint32_t>(p.dag.node(id).k));
  std::vector<NodeId> bound_roots;
  if (c.lo != kNoNode) bound_roots.push_back(c.lo);
  if (c.hi != kNoNode) bound_roots.push_back(c.hi);
  const std::vector<NodeId> bound_nodes = cone(p.dag, bound_roots);
  const std::vector<TimeRange>& proven = r.proven_violated;
  for (int s = 0; s < kSlices; ++s) {
    const double lo = time.lo() + time.width() * s / kSlices;
    const double hi = s == kSlices - 1 ? time.hi() : time.lo() + time.width() * (s + 1) / kSlices;
    Box box = domain;
    box[p.time_var] = Interval(lo, hi);
    Slice slice{lo, hi, slice_enclosure(p, c, box, ws, nodes, vars), kClassProven, Interval::empty(), Interval::empty()};
    slice.cls = overlaps(proven, lo, hi)       ? kClassProvenViolated
                : overlaps(r.violated, lo, hi) ? kClassViolated
                : overlaps(r.unknown, lo, hi)  ? kClassUndecided
                                               : kClassProven;
    if (!bound_nodes.empty()) {
      forward(p.dag, box, wb, bound_nodes);
      if (c.lo != kNoNode) slice.lo = wb.values[c.lo];
      if (c.hi != kNoNode) slice.hi = wb.values[c.hi];
    }
    panel.slices.push_back(slice);
  }
  choose_view(panel, c, r);
  if (r.witness) {
    const Witness& w = *r.witness;
    panel.witness_undefined = w.undefined || w.value.is_empty();
    // An undefined witness sits on the limit it breaks (or the zero line).
    const auto value = [&](const Interval& v) {
      if (!v.is_empty()) return point_value(panel, v);
      const Slice& s = panel.slices[0];
      if (c.hi != kNoNode && !s.hi.is_empty()) return point_value(panel, s.hi);
      if (c.lo != kNoNode && !s.lo.is_empty()) return point_value(panel, s.lo);
      return clip(panel, 0);
    };
    panel.witnesses.push_back({w.point[p.time_var].mid(), value(w.value)});
    if (w.other) panel.witnesses.push_back({w.other->at(p.time_var).mid(), value(w.other_value)});
  }
  return panel;
}

// Band data of one class: for each slice two rows `T lo hi` (a step), runs
// of consecutive slices of the class separated by a blank line (one polygon
// each). Unbounded ends are the view's edges.
std::string band_data(const Panel& panel, int cls) {
  std::string out;
  bool in_run = false;
  for (const Slice& s : panel.slices) {
    if (s.cls != cls || s.e.is_empty()) {
      if (in_run) out += "\n";
      in_run = false;
      continue;
    }
    const double lo = std::isfinite(s.e.lo()) ? clip(panel, s.e.lo()) : panel.view_lo;
    const double hi = std::isfinite(s.e.hi()) ? clip(panel, s.e.hi()) : panel.view_hi;
    out += fmt::format("{} {} {}\n{} {} {}\n", num(s.t0), num(lo), num(hi), num(s.t1), num(lo), num(hi));
    in_run = true;
  }
  return out;
}

// A limit as a step line along T (the upper bound's upper end, the lower
// bound's lower end, per slice); broken where the limit is unbounded.
std::string limit_data(const Panel& panel, bool upper) {
  std::string out;
  bool in_run = false;
  for (const Slice& s : panel.slices) {
    const Interval& b = upper ? s.hi : s.lo;
    const double v = b.is_empty() ? NAN : upper ? b.hi() : b.lo();
    if (!std::isfinite(v)) {
      if (in_run) out += "\n";
      in_run = false;
      continue;
    }
    out += fmt::format("{} {}\n{} {}\n", num(s.t0), num(v), num(s.t1), num(v));
    in_run = true;
  }
  return out;
}

}  // namespace

void check_plot_path(const std::string& path) {
  if (!ends_with(path, ".svg") && !ends_with(path, ".png"))
    throw BadOption("cannot write '" + path + "': a plot file name must end in .svg or .png");
  check_output_path(path);
}

void write_plot(const Problem& p, const VerifyReport& report, const std::string& path) {
  const Interval time = p.vars[p.time_var].outer;
  const std::string& tname = p.vars[p.time_var].name;
  const std::string& tunit = p.vars[p.time_var].unit;
  const bool svg = ends_with(path, ".svg");
  const std::size_t n = p.constraints.size();
  const std::size_t cols = n >= kTwoColumnsFrom ? 2 : 1, rows = std::max<std::size_t>(1, (n + cols - 1) / cols);
  const int width = static_cast<int>(cols) * (cols == 1 ? kPanelWidthOneColumn : kPanelWidthTwoColumns);
  const int height = static_cast<int>(rows) * kPanelHeight + 40;

  const HoldSignals hold;  // no interrupt between here and the removal of `dir`
  const PrivateDir dir(path);
  std::string script;
  script += svg ? fmt::format("set terminal svg size {},{} dynamic font 'Helvetica,10'\n", width, height)
                : fmt::format("set terminal pngcairo size {},{} font 'Helvetica,9'\n", width, height);
  script += "set output\n";  // stdout, read back by run_gnuplot
  script += fmt::format("set multiplot layout {},{} rowsfirst title {} noenhanced\n", rows, cols,
                        quoted(p.file + ": enclosures along " + tname));
  script += "set style fill solid 0.6 noborder\nset grid\n";
  script += "set key outside below center horizontal font ',8' samplen 2\n";
  if (n == 0) script += "unset border\nunset tics\nset key off\nset label 'no constraints' at graph 0.5, 0.5 center\nplot [0:1] [0:1] NaN notitle\n";
  for (std::size_t ci = 0; ci < n; ++ci) {
    const Constraint& c = p.constraints[ci];
    const ConstraintReport& r = report.constraints[ci];
    const Panel panel = compute_panel(p, c, r);
    const auto file = [&](const std::string& what) { return dir.path() / fmt::format("c{}_{}.dat", ci, what); };

    script += fmt::format("set title {} noenhanced\n", quoted(c.name + ": " + c.text + "  [" + verdict_name(r.verdict) + "]"));
    // noenhanced: names and units are shown as written (no '_' subscripts, no '^' superscripts).
    script += "set xlabel " + quoted(tunit.empty() ? tname + " (trajectory parameter)" : tname + " [" + tunit + "]") +
              " noenhanced\n";
    script += "set ylabel " + quoted(c.unit.empty() ? "value of " + c.expr_text : c.name + " [" + c.unit + "]") +
              " noenhanced\n";
    script += fmt::format("set xrange [{}:{}]\nset yrange [{}:{}]\n", num(time.lo()), num(time.hi()), num(panel.view_lo),
                          num(panel.view_hi));
    // Violated and undecided time ranges also as shaded spans over the whole
    // panel: a violation 1e-6 wide is invisible in the band itself.
    script += "unset object\n";
    const std::vector<TimeRange>& proven = r.proven_violated;
    const auto spans = [&](const std::vector<TimeRange>& ranges, const char* color) {
      for (const auto& t : ranges) {
        const double w = std::max(t.hi - t.lo, time.width() / 400);  // at least a visible sliver
        script += fmt::format("set object rect from {}, graph 0 to {}, graph 1 behind "
                              "fc rgb '{}' fs transparent solid 0.25 noborder\n",
                              num(t.lo), num(std::min(t.lo + w, time.hi())), color);
      }
    };
    spans(r.unknown, kColor[kClassUndecided]);
    spans(r.violated, kColor[kClassViolated]);
    spans(proven, kColor[kClassProvenViolated]);

    // The legend's first entry, then the band (one element per class, no
    // legend entry of their own), the limits, the witnesses, then the legend
    // entries of the classes present.
    std::vector<std::string> items;
    items.push_back(fmt::format("keyentry with filledcurves lc rgb '{}' title 'enclosure'", kColor[kClassProven]));
    bool present[kClassCount] = {};
    for (int k = 0; k < kClassCount; ++k) {
      const std::string data = band_data(panel, k);
      if (data.empty()) continue;
      present[k] = true;
      write_private(file(fmt::format("band{}", k)), data, path);
      items.push_back(fmt::format("{} using 1:2:3 with filledcurves lc rgb '{}' notitle",
                                  quoted(file(fmt::format("band{}", k)).string()), kColor[k]));
    }
    if (c.kind == Constraint::Kind::NotZero) items.push_back("0 with lines lw 2 lc rgb 'black' title 'zero (forbidden)'");
    for (const bool upper : {false, true}) {
      if ((upper ? c.hi : c.lo) == kNoNode) continue;
      const std::string data = limit_data(panel, upper);
      if (data.empty()) continue;
      const std::string name = upper ? "upper" : "lower";
      write_private(file(name), data, path);
      items.push_back(fmt::format("{} using 1:2 with lines lw 2 {}lc rgb 'black' title '{} bound'",
                                  quoted(file(name).string()), upper ? "" : "dt 2 ", name));
    }
    if (!panel.witnesses.empty()) {
      std::string data;
      for (const auto& w : panel.witnesses) data += fmt::format("{} {}\n", num(w.t), num(w.v));
      write_private(file("witness"), data, path);
      const char* title = panel.witness_undefined   ? "witness (undefined there)"
                          : panel.witnesses.size() > 1 ? "witness (sign change)"
                                                       : "witness";
      items.push_back(fmt::format("{} using 1:2 with points pt 7 ps 1.3 lc rgb 'black' title '{}'",
                                  quoted(file("witness").string()), title));
    }
    if (present[kClassViolated] || !r.violated.empty())
      items.push_back(fmt::format("keyentry with filledcurves lc rgb '{}' title 'certified violation'", kColor[kClassViolated]));
    if (present[kClassProvenViolated] || !proven.empty())
      items.push_back(fmt::format("keyentry with filledcurves lc rgb '{}' title 'proven violated'", kColor[kClassProvenViolated]));
    if (present[kClassUndecided] || !r.unknown.empty())
      items.push_back(fmt::format("keyentry with filledcurves lc rgb '{}' title 'undecided'", kColor[kClassUndecided]));
    std::string plot = "plot ";
    for (std::size_t i = 0; i < items.size(); ++i) plot += (i ? ", \\\n     " : "") + items[i];
    script += plot + "\n";
  }
  script += "unset multiplot\n";
  const fs::path script_file = dir.path() / "plot.gp";
  write_private(script_file, script, path);
  const std::string picture = run_gnuplot(dir.path(), script_file, hold, path);
  write_output(path, picture);
}

}  // namespace ivm::cli
