#include "cli/plot.hpp"

#include "cli/output.hpp"
#include "cli/verify.hpp"
#include "verifier/bounders.hpp"

#include <fmt/core.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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

// The terminal lines of a picture of `width` x `height` pixels, on stdout.
std::string terminal(bool svg, int width, int height) {
  return (svg ? fmt::format("set terminal svg size {},{} dynamic font 'Helvetica,10'\n", width, height)
              : fmt::format("set terminal pngcairo size {},{} font 'Helvetica,9'\n", width, height)) +
         "set output\n";  // stdout, read back by run_gnuplot
}

// One `plot` command of the items, a line each.
std::string plot_command(const std::vector<std::string>& items) {
  std::string plot = "plot ";
  for (std::size_t i = 0; i < items.size(); ++i) plot += (i ? ", \\\n     " : "") + items[i];
  return plot + "\n";
}

// Ends the multiplot, runs gnuplot on the script and writes the picture to
// `path` whole.
void render(const PrivateDir& dir, std::string script, const HoldSignals& hold, const std::string& path) {
  script += "unset multiplot\n";
  const fs::path script_file = dir.path() / "plot.gp";
  write_private(script_file, script, path);
  const std::string picture = run_gnuplot(dir.path(), script_file, hold, path);
  write_output(path, picture);
}

}  // namespace

namespace {

// Is `program` an executable file in a directory of PATH (as posix_spawnp
// looks for it)?
bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::string dirs = path && *path ? path : "/usr/local/bin:/usr/bin:/bin";
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = end > start ? dirs.substr(start, end - start) : ".";
    const std::string file = dir + "/" + program;
    struct stat st {};
    if (::stat(file.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(file.c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

}  // namespace

void check_plot_path(const std::string& path) {
  if (!ends_with(path, ".svg") && !ends_with(path, ".png"))
    throw BadOption("cannot write '" + path + "': a plot file name must end in .svg or .png");
  check_output_path(path);
  // Before the run, not after it: a plot needs gnuplot.
  if (!on_path("gnuplot"))
    throw BadOption("cannot draw '" + path + "': gnuplot is not installed (apt-get install gnuplot-nox)");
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
  script += terminal(svg, width, height);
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
    script += plot_command(items);
  }
  render(dir, std::move(script), hold, path);
}

}  // namespace ivm::cli

// ---- optimize --plot --------------------------------------------------------------

namespace ivm::cli {

namespace {

// The law's values at `when`, one per column.
std::vector<double> law_at(const Law& law, double when) {
  std::vector<double> out(law.names.size());
  for (std::size_t j = 0; j < out.size(); ++j) out[j] = law.at(j, when);
  return out;
}

// The objective at one point (double evaluation, uncertain values at their
// midpoints): what the figure draws between the certified bounds.
double objective_at(const Problem& p, const std::vector<std::size_t>& free_vars, double t, const std::vector<double>& x,
                    std::vector<double>& point, Workspace& ws) {
  point[p.time_var] = t;
  for (std::size_t j = 0; j < free_vars.size(); ++j) point[free_vars[j]] = x[j];
  forward_point(p.dag, point, ws);
  return ws.point[p.objective->expr];
}

// Is x in an admissible box of the step that holds instant t?
bool admissible_at(const opt::OptimizeReport& r, double t, const std::vector<double>& x) {
  for (const opt::StepResult& s : r.steps) {
    if (t < s.time.lo() || t > s.time.hi()) continue;
    for (const Box& b : s.admissible) {
      bool in = true;
      for (std::size_t j = 0; j < x.size(); ++j) in &= b[j].lo() <= x[j] && x[j] <= b[j].hi();
      if (in) return true;
    }
  }
  return false;
}

std::string axis_label(const std::string& name, const std::string& unit) {
  return unit.empty() ? name : name + " [" + unit + "]";
}

}  // namespace

void write_optimize_plot(const Problem& p, const opt::OptimizeReport& r, const std::string& path) {
  if (r.outcome != opt::OptimizeReport::Outcome::Law || r.law.rows() < 2) return;
  const std::vector<std::size_t>& free_vars = r.free_vars;
  const Law& law = r.law;
  const Interval time = p.vars[p.time_var].outer;
  const Variable& tv = p.vars[p.time_var];
  const bool svg = ends_with(path, ".svg");
  const std::size_t panels = (p.objective ? 1 : 0) + free_vars.size();
  const int width = kPanelWidthOneColumn, height = static_cast<int>(panels) * kPanelHeight + 40;
  constexpr int kSamples = 600;

  const HoldSignals hold;
  const PrivateDir dir(path);
  std::string script;
  script += terminal(svg, width, height);
  script += fmt::format("set multiplot layout {},1 title {} noenhanced\n", panels,
                        cli::quoted(p.file + ": the optimised law of " + p.vars[free_vars[0]].name +
                               (free_vars.size() > 1 ? " (and the other free variables)" : "")));
  script += "set grid\nset key outside right top vertical font ',8' samplen 2 noenhanced\n";
  script += fmt::format("set xrange [{}:{}]\n", num(time.lo()), num(time.hi()));
  script += "set xlabel " + cli::quoted(tv.unit.empty() ? tv.name + " (trajectory parameter)" : axis_label(tv.name, tv.unit)) +
            " noenhanced\n";
  const auto file = [&](const std::string& what) { return (dir.path() / (what + ".dat")).string(); };

  if (p.objective) {
    // The seed's Figure 3: the objective along T for the law and for
    // several fixed values (drawn where that value is admissible).
    Workspace ws(p.dag);
    std::vector<double> point = steps::midpoint(p.domain());
    std::vector<std::string> items;
    double top = -INFINITY, bottom = INFINITY;
    std::string law_curve;
    for (int s = 0; s <= kSamples; ++s) {
      const double t = time.lo() + time.width() * s / kSamples;
      const double v = objective_at(p, free_vars, t, law_at(law, t), point, ws);
      if (std::isfinite(v)) top = std::max(top, v), bottom = std::min(bottom, v);
      law_curve += fmt::format("{} {}\n", num(t), std::isfinite(v) ? num(v) : "NaN");
    }
    std::string bound;
    for (const opt::StepResult& s : r.steps) {
      if (std::isfinite(s.objective_upper)) top = std::max(top, s.objective_upper);
      bound += fmt::format("{} {}\n{} {}\n", num(s.time.lo()), num(s.objective_upper), num(s.time.hi()),
                           num(s.objective_upper));
    }
    // Fixed values: the best one (when there is one) and a spread over the
    // first free variable's range, the others following the law.
    std::vector<std::vector<double>> fixed;
    if (r.best_fixed) fixed.push_back(*r.best_fixed);
    const Interval dom = p.vars[free_vars[0]].outer;
    if (free_vars.size() == 1 && dom.is_bounded())
      for (int i = 0; i < 6; ++i) fixed.push_back({dom.lo() + dom.width() * (i + 0.5) / 6});
    write_private(file("law"), law_curve, path);
    write_private(file("bound"), bound, path);
    const char* palette[] = {"#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"};
    for (std::size_t f = 0; f < fixed.size(); ++f) {
      std::string curve;
      bool any = false;
      for (int s = 0; s <= kSamples; ++s) {
        const double t = time.lo() + time.width() * s / kSamples;
        const double v = admissible_at(r, t, fixed[f]) ? objective_at(p, free_vars, t, fixed[f], point, ws) : NAN;
        any |= std::isfinite(v);
        curve += std::isfinite(v) ? fmt::format("{} {}\n", num(t), num(v)) : std::string("\n");
      }
      if (!any) continue;
      const std::string name = fmt::format("fixed{}", f);
      write_private(file(name), curve, path);
      std::string label = p.vars[free_vars[0]].name + " = " + fmt::format("{:.3g}", fixed[f][0]);
      if (!p.vars[free_vars[0]].unit.empty()) label += " " + p.vars[free_vars[0]].unit;
      label += r.best_fixed && f == 0 ? " (best fixed)" : " (fixed)";
      items.push_back(fmt::format("{} using 1:2 with lines lw 1.2 lc rgb '{}' title {}", cli::quoted(file(name)),
                                  palette[f % 7], cli::quoted(label)));
    }
    items.push_back(fmt::format("{} using 1:2 with lines lw 2.5 lc rgb '#1f3b73' title 'optimised law'",
                                cli::quoted(file("law"))));
    items.push_back(fmt::format("{} using 1:2 with lines lw 1.5 dt 2 lc rgb 'black' title 'certified bound (law)'",
                                cli::quoted(file("bound"))));
    if (!std::isfinite(top)) top = 1, bottom = 0;
    const double lo = std::min(0.0, bottom), hi = top + 0.25 * (top - lo);
    script += fmt::format("set title {} noenhanced\n",
                          cli::quoted("objective " + p.objective->text + " along " + tv.name +
                                 " (uncertain values at their midpoints; fixed values where admissible)"));
    script += "set ylabel " + cli::quoted(axis_label(p.objective->text, p.objective->unit)) + " noenhanced\n";
    script += fmt::format("set yrange [{}:{}]\n", num(lo), num(hi > lo ? hi : lo + 1));
    script += plot_command(items);
  }

  // Per free variable: the law inside the admissible band.
  for (std::size_t j = 0; j < free_vars.size(); ++j) {
    const Variable& fv = p.vars[free_vars[j]];
    std::string boxes, curve;
    double lo = INFINITY, hi = -INFINITY;
    for (const opt::StepResult& s : r.steps)
      for (const Box& b : s.admissible) {
        boxes += fmt::format("{} {} {} {} {} {}\n", num(s.time.mid()), num(b[j].mid()), num(s.time.lo()),
                             num(s.time.hi()), num(b[j].lo()), num(b[j].hi()));
        lo = std::min(lo, b[j].lo()), hi = std::max(hi, b[j].hi());
      }
    for (std::size_t k = 0; k < law.rows(); ++k)
      curve += fmt::format("{} {}\n", num(law.times[k].nearest), num(law.values[k][j].nearest));
    const std::string bname = fmt::format("band{}", j), lname = fmt::format("rows{}", j);
    write_private(file(bname), boxes.empty() ? std::string("NaN NaN NaN NaN NaN NaN\n") : boxes, path);
    write_private(file(lname), curve, path);
    if (!(lo < hi)) lo = fv.outer.lo(), hi = fv.outer.hi();
    const double pad = 0.04 * (hi - lo);
    script += fmt::format("set title {} noenhanced\n",
                          cli::quoted("the law of " + fv.name + " (linear between the table's rows) in its admissible set"));
    script += "set ylabel " + cli::quoted(axis_label(fv.name, fv.unit)) + " noenhanced\n";
    script += fmt::format("set yrange [{}:{}]\n", num(lo - pad), num(hi + pad));
    script += fmt::format(
        "plot {} using 1:2:3:4:5:6 with boxxyerror fs solid 0.35 noborder lc rgb '#4c78a8' "
        "title 'admissible (certified per step)', \\\n     {} using 1:2 with linespoints lw 2 pt 7 ps 0.4 "
        "lc rgb '#d62728' title 'law (table rows)'\n",
        cli::quoted(file(bname)), cli::quoted(file(lname)));
  }
  render(dir, std::move(script), hold, path);
}

}  // namespace ivm::cli

// ---- gcode --plot -------------------------------------------------------------------

namespace ivm::cli {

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
