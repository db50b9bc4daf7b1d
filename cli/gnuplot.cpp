// gnuplot for every plot (cli/gnuplot.hpp): the private directory, the
// script's pieces, gnuplot run as a child process, and the check of a plot
// path before a run (cli/plot.hpp).
#include "cli/gnuplot.hpp"

#include "cli/plot.hpp"
#include "cli/verify.hpp"

#include <fmt/core.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

extern char** environ;

namespace ivm::cli {

namespace gnuplot {

namespace fs = std::filesystem;

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string num(double x) { return fmt::format("{:.17g}", x); }

PrivateDir::PrivateDir(const std::string& for_path) {
  std::error_code ec;
  fs::path base = fs::temp_directory_path(ec);
  if (ec) base = "/tmp";
  std::string tmpl = (base / "ivmotion_plot_XXXXXX").string();
  if (!::mkdtemp(tmpl.data()))
    throw BadOption("cannot write '" + for_path + "': cannot create a temporary directory in " + base.string() +
                    " (" + std::strerror(errno) + ")");
  dir_ = tmpl;
}

PrivateDir::~PrivateDir() {
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

void write_private(const fs::path& file, const std::string& content, const std::string& for_path) {
  std::FILE* f = std::fopen(file.c_str(), "wb");
  bool ok = f != nullptr && std::fwrite(content.data(), 1, content.size(), f) == content.size();
  int err = errno;
  if (f && std::fclose(f) != 0 && ok) ok = false, err = errno;
  if (!ok)
    throw BadOption("cannot write '" + for_path + "': cannot write the plot's data in " + file.parent_path().string() +
                    " (" + std::strerror(err) + ")");
}

namespace {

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

}  // namespace

std::string terminal(bool svg, int width, int height) {
  return (svg ? fmt::format("set terminal svg size {},{} dynamic font 'Helvetica,10'\n", width, height)
              : fmt::format("set terminal pngcairo size {},{} font 'Helvetica,9'\n", width, height)) +
         "set output\n";  // stdout, read back by run_gnuplot
}

std::string plot_command(const std::vector<std::string>& items) {
  std::string plot = "plot ";
  for (std::size_t i = 0; i < items.size(); ++i) plot += (i ? ", \\\n     " : "") + items[i];
  return plot + "\n";
}

void render(const PrivateDir& dir, std::string script, const HoldSignals& hold, const std::string& path) {
  script += "unset multiplot\n";
  const fs::path script_file = dir.path() / "plot.gp";
  write_private(script_file, script, path);
  const std::string picture = run_gnuplot(dir.path(), script_file, hold, path);
  write_output(path, picture);
}

}  // namespace gnuplot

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
  if (!gnuplot::ends_with(path, ".svg") && !gnuplot::ends_with(path, ".png"))
    throw BadOption("cannot write '" + path + "': a plot file name must end in .svg or .png");
  check_output_path(path);
  // Before the run, not after it: a plot needs gnuplot.
  if (!on_path("gnuplot"))
    throw BadOption("cannot draw '" + path + "': gnuplot is not installed (apt-get install gnuplot-nox)");
}

}  // namespace ivm::cli
