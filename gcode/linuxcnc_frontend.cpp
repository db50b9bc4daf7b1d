// The LinuxCNC front end (gcode/linuxcnc_frontend.hpp, docs/gcode.md).
#include "gcode/linuxcnc_frontend.hpp"

#include "gcode/plane.hpp"
#include "gcode/timing.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

extern char** environ;

namespace ivm::gcode {

namespace {

namespace fs = std::filesystem;

constexpr double kMmPerInch = 25.4;
// LinuxCNC's interpreter reports the line of an error, not its column: the
// column is then the line's first (GcodeError's contract).
constexpr std::size_t kNoColumn = 1;
constexpr const char* kInstall =
    "--interpreter linuxcnc needs LinuxCNC's Python module gcode: install the package linuxcnc-uspace "
    "(apt install linuxcnc-uspace)";

// A private folder, removed with its files.
struct PrivateDir {
  std::string path;
  PrivateDir() {
    std::string t = (fs::temp_directory_path() / "ivmotion_linuxcnc_XXXXXX").string();
    if (!::mkdtemp(t.data())) throw GcodeError("", 0, 0, "cannot create a temporary folder for LinuxCNC");
    path = t;
  }
  ~PrivateDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  PrivateDir(const PrivateDir&) = delete;
  PrivateDir& operator=(const PrivateDir&) = delete;
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = path + "/" + name;
    std::ofstream out(p, std::ios::binary);
    out << text;
    if (!out) throw GcodeError(p, 0, 0, "cannot write a file for LinuxCNC");
    return p;
  }
};

std::string g17(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// The tool table in inches, LinuxCNC's format: its machine (the module's)
// works in inches.
std::string tool_table_text(const Options& o) {
  std::set<int> tools;
  for (const auto& [t, _] : o.tool_lengths) tools.insert(t);
  for (const auto& [t, _] : o.tool_diameters) tools.insert(t);
  std::string s;
  for (const int t : tools) {
    if (t <= 0) continue;
    const auto len = o.tool_lengths.find(t);
    const auto dia = o.tool_diameters.find(t);
    s += "T" + std::to_string(t) + " P" + std::to_string(t) + " Z" +
         g17(len == o.tool_lengths.end() ? 0.0 : len->second / kMmPerInch) + " D" +
         g17(dia == o.tool_diameters.end() ? 0.0 : dia->second / kMmPerInch) + "\n";
  }
  return s;
}

// Of the nine axes of a position parameter block (X Y Z A B C U V W), the
// lengths: the first three and the last three.
bool is_length_axis(int k) { return k < 3 || k >= 6; }

// The parameter file in inches: the machine's work offsets and G28 / G30
// positions, then the user's parameters (which override them), sorted (LinuxCNC
// refuses a file out of order).
std::string parameter_file_text(const Options& o) {
  std::map<int, double> p;
  auto put = [&](int base, const WorkOffset& w) {
    const double v[6] = {w.linear.x, w.linear.y, w.linear.z, w.rotary.a, w.rotary.b, w.rotary.c};
    for (int k = 0; k < 6; ++k) p[base + k] = k < 3 ? v[k] / kMmPerInch : v[k];
  };
  put(5161, o.g28_home);
  put(5181, o.g30_home);
  for (int k = 0; k < 9; ++k) put(5221 + 20 * k, o.work_offsets[static_cast<std::size_t>(k)]);
  p[5220] = 1;  // G54
  // The user's file, lengths in units of parameter_unit mm.
  const std::set<int> position_blocks = {5161, 5181, 5211, 5221, 5241, 5261, 5281, 5301, 5321, 5341, 5361, 5381};
  for (const auto& [n, value] : o.parameters) {
    double v = value;
    for (const int base : position_blocks)
      if (n >= base && n < base + 9 && is_length_axis(n - base)) v = value * o.parameter_unit / kMmPerInch;
    p[n] = v;
  }
  std::string s;
  for (const auto& [n, v] : p) s += std::to_string(n) + "\t" + g17(v) + "\n";
  return s;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Does the program call a subroutine it does not define (one from a file)?
// LinuxCNC's module tells each motion's line in the file being run, not the
// file: then a line number cannot be told apart.
bool calls_subroutine_files(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::set<std::string> defined, called;
  std::string line;
  while (std::getline(in, line)) {
    std::string s;  // outside comments, no blanks, lower case
    int depth = 0;
    for (const char c : line) {
      if (depth == 0 && c == ';') break;
      if (c == '(') ++depth;
      else if (c == ')' && depth > 0) --depth;
      else if (depth == 0 && !std::isspace(static_cast<unsigned char>(c))) s += c;
    }
    s = lower(s);
    const std::size_t open = s.find("o<"), close = s.find('>');
    if (open == std::string::npos || close == std::string::npos || close < open) continue;
    const std::string name = s.substr(open + 2, close - open - 2);
    const std::string rest = s.substr(close + 1);
    if (rest.rfind("sub", 0) == 0) defined.insert(name);
    if (rest.rfind("call", 0) == 0) called.insert(name);
  }
  for (const std::string& c : called)
    if (!defined.count(c)) return true;
  return false;
}

// The text of a program's lines by number, read forward; a line before the
// last one asked for (a loop) is found again from a checkpoint kept every
// kEvery lines, so that memory stays flat.
class ProgramLines {
 public:
  explicit ProgramLines(const std::string& path) : in_(path, std::ios::binary) { checkpoints_.push_back(0); }
  std::string at(std::size_t line) {
    if (line == 0) return "";
    if (line <= current_) {
      const std::size_t k = std::min((line - 1) / kEvery, checkpoints_.size() - 1);
      in_.clear();
      in_.seekg(checkpoints_[k]);
      current_ = k * kEvery;
    }
    std::string text;
    while (current_ < line) {
      if (current_ % kEvery == 0 && current_ / kEvery == checkpoints_.size()) checkpoints_.push_back(in_.tellg());
      if (!std::getline(in_, text)) return "";
      ++current_;
    }
    if (!text.empty() && text.back() == '\r') text.pop_back();
    return text;
  }

 private:
  static constexpr std::size_t kEvery = 1024;
  std::ifstream in_;
  std::vector<std::streampos> checkpoints_;  // the start of line k * kEvery + 1
  std::size_t current_ = 0;                  // lines read so far since the last seek
};

// The N number at a block's start, if any.
std::optional<long> n_number(const std::string& text) {
  std::size_t i = 0;
  while (i < text.size() && (std::isspace(static_cast<unsigned char>(text[i])) || text[i] == '/')) ++i;
  if (i >= text.size() || (text[i] != 'N' && text[i] != 'n')) return std::nullopt;
  ++i;
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  const std::size_t start = i;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) ++i;
  if (i == start || i - start > 9) return std::nullopt;
  return std::stol(text.substr(start, i - start));
}

double axis(const Point3& p, int k) { return k == 0 ? p.x : k == 1 ? p.y : p.z; }

}  // namespace

struct LinuxcncReader::State {
  std::string program;  // absolute
  Options options;
  PrivateDir dir;
  pid_t child = -1;
  FILE* out = nullptr;  // the child's stdout
  std::string stderr_path;
  ProgramLines lines;
  bool file_lines_ambiguous = false;
  bool finished = false;
  Point3 at;       // the machine's position (mm)
  Rotary rotary;   // degrees

  State(const std::string& path, const Options& o)
      : program(fs::absolute(path).lexically_normal().string()), options(o), lines(program) {}

  ~State() {
    if (out) std::fclose(out);
    if (child > 0) {
      ::kill(child, SIGKILL);
      int status = 0;
      ::waitpid(child, &status, 0);
    }
  }

  void start(const FrontendOptions& f) {
    {
      std::ifstream probe(program, std::ios::binary);
      if (!probe) throw GcodeError(program, 0, 0, "cannot open the program");
    }
    file_lines_ambiguous = calls_subroutine_files(program);
    const std::string tools = dir.write("tools.tbl", tool_table_text(options));
    const std::string params = dir.write("parameters.var", parameter_file_text(options));
    stderr_path = dir.path + "/stderr.txt";
    std::string ini = f.ini.empty() ? std::string() : fs::absolute(f.ini).string();
    if (ini.empty() && !options.subroutine_path.empty()) {
      std::string paths;
      for (const std::string& d : options.subroutine_path) paths += (paths.empty() ? "" : ":") + fs::absolute(d).string();
      ini = dir.write("ivmotion.ini", "[RS274NGC]\nSUBROUTINE_PATH = " + paths + "\n");
    }
    // The child's environment: ours, with a private HOME (LinuxCNC's tool
    // table file) and the ini.
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e) {
      const std::string v(*e);
      if (v.rfind("HOME=", 0) == 0 || v.rfind("INI_FILE_NAME=", 0) == 0) continue;
      env.push_back(v);
    }
    env.push_back("HOME=" + dir.path);
    if (!ini.empty()) env.push_back("INI_FILE_NAME=" + ini);
    std::vector<char*> envp;
    for (std::string& v : env) envp.push_back(v.data());
    envp.push_back(nullptr);
    std::vector<std::string> args = {f.python, "-I", "-c", kLinuxcncFrontendScript, program, tools, params};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);

    int fds[2];
    if (::pipe(fds) != 0) throw GcodeError(program, 0, 0, "cannot start LinuxCNC's interpreter: no pipe");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addclose(&actions, fds[1]);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    // In the program's folder: LinuxCNC finds subroutine files beside it.
    const std::string folder = fs::path(program).parent_path().string();
    posix_spawn_file_actions_addchdir_np(&actions, folder.c_str());
    const int rc = ::posix_spawn(&child, f.python.c_str(), &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    if (rc != 0) {
      ::close(fds[0]);
      child = -1;
      throw GcodeError(program, 0, 0,
                       std::string(kInstall) + " (cannot run " + f.python + ": " + std::strerror(rc) + ")");
    }
    out = ::fdopen(fds[0], "r");
    if (!out) throw GcodeError(program, 0, 0, "cannot read LinuxCNC's interpreter");
  }

  // What the child said on stderr, for an error that has no message.
  std::string child_stderr() const {
    std::ifstream in(stderr_path);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string s = ss.str();
    if (s.size() > 2000) s = s.substr(s.size() - 2000);
    for (char& c : s)
      if (c == '\n') c = ' ';
    return s;
  }

  // The next record of the child, or "" at its end.
  std::string record() {
    char* buf = nullptr;
    std::size_t cap = 0;
    const ssize_t n = ::getline(&buf, &cap, out);
    std::string s = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
    std::free(buf);
    if (!s.empty() && s.back() == '\n') s.pop_back();
    return s;
  }

  void base(Piece& p, std::size_t line) {
    p.line = line;
    if (file_lines_ambiguous) {
      // LinuxCNC tells the line in the file it runs, not which file.
      p.file = "?";
    } else {
      p.source = lines.at(line);
      p.n = n_number(p.source);
    }
    p.start = at;
    p.rotary_start = rotary;
  }

  FeedState feed_state(int units, const std::string& rate) const {
    FeedState f;
    f.rapid_feed = options.rapid_feed;
    f.rapid_rotary_feed = options.rapid_rotary_feed;
    f.inches = units == 20;
    const double value = std::strtod(rate.c_str() + 4, nullptr);
    if (rate.rfind("G93:", 0) == 0) {
      f.inverse_time = true;
      f.inverse_rate = value;
    } else {
      f.f_word = value;
    }
    return f;
  }

  static std::vector<double> numbers(std::istringstream& in, int n) {
    std::vector<double> v(static_cast<std::size_t>(n));
    for (double& x : v) {
      std::string t;
      in >> t;
      x = std::strtod(t.c_str(), nullptr);
      if (!std::isfinite(x)) throw std::runtime_error("a number that is no number: " + t);
    }
    if (!in) throw std::runtime_error("a short record");
    return v;
  }

  std::optional<Piece> next() {
    while (!finished) {
      const std::string r = record();
      if (r.empty()) {
        finished = true;
        throw GcodeError(program, 0, 0, "LinuxCNC's interpreter stopped without a word: " + child_stderr());
      }
      std::istringstream in(r);
      std::string kind;
      std::size_t line = 0;
      in >> kind >> line;
      if (kind == "END") {
        finished = true;
        return std::nullopt;
      }
      if (kind == "E") {
        finished = true;
        std::string message;
        std::getline(in, message);
        if (!message.empty() && message.front() == ' ') message.erase(0, 1);
        if (message.find("module gcode is not installed") != std::string::npos)
          throw GcodeError(program, 0, 0, kInstall);
        throw GcodeError(file_lines_ambiguous && line > 0 ? "?" : program, line, kNoColumn, "LinuxCNC: " + message);
      }
      try {
        if (kind == "T" || kind == "F") return straight(kind, line, in);
        if (kind == "A") return arc(line, in);
        if (kind == "D") return dwell(line, in);
      } catch (const std::runtime_error& e) {
        finished = true;
        throw GcodeError(program, line, kNoColumn,
                         std::string("the LinuxCNC front end: ") + e.what() + " in '" + r + "'");
      }
      finished = true;
      throw GcodeError(program, line, kNoColumn, "the LinuxCNC front end: an unknown record '" + r + "'");
    }
    return std::nullopt;
  }

  Piece straight(const std::string& kind, std::size_t line, std::istringstream& in) {
    Piece p;
    p.kind = kind == "T" ? Kind::traverse : Kind::feed_line;
    base(p, line);
    FeedState f = feed_state(21, "G94:0");
    if (p.kind == Kind::feed_line) {
      int units = 21;
      std::string rate;
      in >> units >> rate;
      f = feed_state(units, rate);
    }
    const std::vector<double> v = numbers(in, 6);
    p.end = {v[0], v[1], v[2]};
    p.rotary_end = {v[3], v[4], v[5]};
    const double dx = p.end.x - p.start.x, dy = p.end.y - p.start.y, dz = p.end.z - p.start.z;
    p.path_length = std::sqrt(dx * dx + dy * dy + dz * dz);
    time_piece(p, p.path_length > 0, f);
    at = p.end;
    rotary = p.rotary_end;
    return p;
  }

  Piece arc(std::size_t line, std::istringstream& in) {
    Piece p;
    p.kind = Kind::arc;
    base(p, line);
    int units = 21, turn = 1;
    std::string rate, plane;
    in >> units >> rate >> plane >> turn;
    if (turn == 0) throw std::runtime_error("an arc of no turn");
    p.plane = plane_named(plane).value_or(Plane::xy);
    p.direction = turn > 0 ? Direction::ccw : Direction::cw;
    p.turns = std::abs(turn);
    const std::vector<double> v = numbers(in, 9);
    p.end = {v[0], v[1], v[2]};
    p.centre = {v[3], v[4], v[5]};
    p.rotary_end = {v[6], v[7], v[8]};
    const auto [iu, iv, iw] = plane_axes(p.plane).axes;
    const double su = axis(p.start, iu), sv = axis(p.start, iv), eu = axis(p.end, iu), ev = axis(p.end, iv);
    const double cu = axis(p.centre, iu), cv = axis(p.centre, iv);
    p.radius = std::hypot(su - cu, sv - cv);
    p.end_radius = std::hypot(eu - cu, ev - cv);
    p.sweep = planner_sweep(su, sv, eu, ev, cu, cv, p.direction, p.turns, kFullTurnFuzz);
    const double dw = axis(p.end, iw) - axis(p.start, iw);
    p.path_length = std::hypot(planner_planar_length(p.radius, p.end_radius, p.sweep), dw);
    time_piece(p, true, feed_state(units, rate));
    at = p.end;
    rotary = p.rotary_end;
    return p;
  }

  Piece dwell(std::size_t line, std::istringstream& in) {
    Piece p;
    p.kind = Kind::dwell;
    base(p, line);
    p.end = at;
    p.rotary_end = rotary;
    p.dwell = p.duration = numbers(in, 1)[0];
    if (!(p.dwell >= 0)) throw std::runtime_error("a negative dwell");
    return p;
  }
};

LinuxcncReader::LinuxcncReader(const std::string& program, const Options& options, const FrontendOptions& frontend)
    : state_(std::make_unique<State>(program, options)) {
  state_->start(frontend);
}

LinuxcncReader::~LinuxcncReader() = default;

std::optional<Piece> LinuxcncReader::next() { return state_->next(); }

namespace {

class BuiltinSource final : public PieceSource {
 public:
  BuiltinSource(const std::string& path, const Options& options)
      : in_(path, std::ios::binary), reader_(in_, path, options) {
    if (!in_) throw GcodeError(path, 0, 0, "cannot open the program");
  }
  std::optional<Piece> next() override { return reader_.next(); }

 private:
  std::ifstream in_;
  Reader reader_;
};

class LinuxcncSource final : public PieceSource {
 public:
  LinuxcncSource(const std::string& path, const Options& options, const FrontendOptions& f) : reader_(path, options, f) {}
  std::optional<Piece> next() override { return reader_.next(); }

 private:
  LinuxcncReader reader_;
};

}  // namespace

std::unique_ptr<PieceSource> open_program(const std::string& path, const Options& options,
                                          const std::optional<FrontendOptions>& frontend) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw GcodeError(path, 0, 0, "cannot read the program: it is a directory");
  if (frontend) return std::make_unique<LinuxcncSource>(path, options, *frontend);
  return std::make_unique<BuiltinSource>(path, options);
}

}  // namespace ivm::gcode
