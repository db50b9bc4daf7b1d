#include "cli/output.hpp"

#include "cli/verify.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/core.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <stdexcept>

namespace ivm::cli {

namespace {
std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted.store(true); }
}  // namespace

WatchInterrupts::WatchInterrupts() { std::signal(SIGINT, on_sigint); }
WatchInterrupts::~WatchInterrupts() { std::signal(SIGINT, SIG_DFL); }
const std::atomic<bool>* WatchInterrupts::flag() { return &g_interrupted; }


namespace {

namespace fs = std::filesystem;

[[noreturn]] void cannot_write(const std::string& path, const std::string& reason) {
  throw BadOption("cannot write '" + path + "': " + reason);
}

// The file that is really written: a symbolic link's target (a dangling
// link is replaced itself).
fs::path resolved(const std::string& path) {
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(path, ec))) {
    const fs::path target = fs::canonical(path, ec);
    if (!ec) return target;
  }
  return fs::path(path);
}

fs::path directory_of(const fs::path& p) { return p.has_parent_path() ? p.parent_path() : fs::path("."); }

bool write_all(int fd, const std::string& content) {
  const char* at = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, at, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    at += n;
    left -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

void check_output_path(const std::string& path) {
  if (path.empty() || path == "-") return;
  const fs::path target = resolved(path);
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) cannot_write(path, "it is a directory");
  if (path.back() == '/') cannot_write(path, "not a file name");
  const fs::path dir = directory_of(target);
  if (::stat(dir.c_str(), &st) != 0) {
    const int err = errno;
    cannot_write(path, err == ENOENT ? "no directory '" + dir.string() + "'"
                                     : "directory '" + dir.string() + "': " + std::strerror(err));
  }
  if (!S_ISDIR(st.st_mode)) cannot_write(path, "'" + dir.string() + "' is not a directory");
  // access() also sees a read-only file system, for root too.
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    cannot_write(path, "directory '" + dir.string() + "' is not writable (" + std::strerror(errno) + ")");
  // Some directories pass both tests but take no new file (/proc, /sys):
  // the file is written beside its target and renamed, so try that now
  // rather than after the run.
  std::string probe = (dir / ".ivmotion-probe-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) {
    const int err = errno;
    cannot_write(path, "directory '" + dir.string() + "' takes no new file (" + std::strerror(err) + ")");
  }
  ::close(fd);
  ::unlink(probe.c_str());
}

namespace {

// A path's file as the file system sees it, for comparing two paths (the
// link's target, "a/../b" and "./b" folded; a file that does not exist yet
// compared by its lexical path).
fs::path identity(const std::string& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(resolved(path), ec).lexically_normal();
  const fs::path p = fs::weakly_canonical(absolute, ec);
  return ec ? absolute : p;
}

}  // namespace

void check_distinct_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                            const std::vector<std::pair<std::string, std::string>>& inputs) {
  const auto used = [](const std::string& path) { return !path.empty() && path != "-"; };
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (!used(outputs[i].second)) continue;
    const fs::path a = identity(outputs[i].second);
    for (std::size_t j = i + 1; j < outputs.size(); ++j)
      if (used(outputs[j].second) && identity(outputs[j].second) == a)
        throw BadOption(outputs[i].first + " and " + outputs[j].first + " name the same file '" + outputs[i].second + "'");
    for (const auto& [what, path] : inputs)
      if (used(path) && identity(path) == a)
        throw BadOption(outputs[i].first + " '" + outputs[i].second + "' is " + what +
                        (what.rfind("a file", 0) == 0 ? "" : " itself"));
  }
}

std::vector<std::pair<std::string, std::string>> source_inputs(const std::vector<std::string>& sources,
                                                               const std::string& what) {
  std::vector<std::pair<std::string, std::string>> inputs;
  for (std::size_t k = 0; k < sources.size(); ++k)
    inputs.emplace_back(k == 0 ? what : "a file that " + what + " includes", sources[k]);
  return inputs;
}

namespace {

// write_output for a content that `write_to` writes to a file descriptor
// (false on failure, errno set).
void write_file_with(const std::string& path, const std::function<bool(int)>& write_to) {
  const fs::path target = resolved(path);
  struct stat st {};
  const bool exists = ::stat(target.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) cannot_write(path, "it is a directory");
  const HoldSignals hold;
  if (exists && !S_ISREG(st.st_mode)) {  // a device or a FIFO: no rename over it
    const int fd = ::open(target.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) cannot_write(path, std::strerror(errno));
    const bool ok = write_to(fd);
    const int err = errno;
    ::close(fd);
    if (!ok) cannot_write(path, std::strerror(err));
    return;
  }
  // A fresh name beside the target (rename is atomic within a directory).
  std::string tmp = target.string() + ".tmp.XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) cannot_write(path, std::strerror(errno));
  mode_t mode = 0;
  if (exists) {
    mode = st.st_mode & 07777;  // keep the previous file's permissions
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  bool ok = ::fchmod(fd, mode) == 0 && write_to(fd) && ::fsync(fd) == 0;
  int err = errno;
  if (::close(fd) != 0 && ok) ok = false, err = errno;
  if (ok && ::rename(tmp.c_str(), target.c_str()) != 0) ok = false, err = errno;
  if (!ok) {
    ::unlink(tmp.c_str());
    cannot_write(path, std::strerror(err));
  }
  // The rename itself on disk (best effort).
  const int dfd = ::open(directory_of(target).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace

void write_output(const std::string& path, const std::string& content) {
  if (path == "-") {
    std::fwrite(content.data(), 1, content.size(), stdout);
    std::fflush(stdout);
    return;
  }
  write_file_with(path, [&](int fd) { return write_all(fd, content); });
}

SpooledOutput::SpooledOutput(std::string path) : path_(std::move(path)) {
  if (path_.empty()) return;
  spool_ = std::tmpfile();
  if (!spool_) failed_ = errno;
}

SpooledOutput::~SpooledOutput() {
  if (spool_) std::fclose(spool_);
}

void SpooledOutput::append(const std::string& text) {
  if (!spool_ || failed_) return;
  if (std::fwrite(text.data(), 1, text.size(), spool_) != text.size()) failed_ = errno ? errno : EIO;
  bytes_ += text.size();
}

void SpooledOutput::publish() { publish_to(path_); }

void SpooledOutput::publish_to(const std::string& target) {
  if (target.empty()) return;
  if (failed_ || !spool_ || std::fflush(spool_) != 0)
    cannot_write(target, std::string("cannot spool the output: ") + std::strerror(failed_ ? failed_ : errno));
  // Copies the spool to `put` in chunks; false when a chunk cannot be written.
  auto copy = [&](const std::function<bool(const std::string&)>& put) {
    std::rewind(spool_);
    std::string chunk(1 << 16, '\0');
    for (std::size_t n; (n = std::fread(chunk.data(), 1, chunk.size(), spool_)) > 0;)
      if (!put(chunk.substr(0, n))) return false;
    return !std::ferror(spool_);
  };
  if (target == "-") {
    copy([](const std::string& c) { return std::fwrite(c.data(), 1, c.size(), stdout) == c.size(); });
    std::fflush(stdout);
    return;
  }
  write_file_with(target, [&](int fd) { return copy([fd](const std::string& c) { return write_all(fd, c); }); });
}

HoldSignals::HoldSignals() {
  sigset_t held;
  sigemptyset(&held);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) sigaddset(&held, s);
  pthread_sigmask(SIG_BLOCK, &held, &old_);
}

HoldSignals::~HoldSignals() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }

ProgressLine::ProgressLine(std::string command) : command_(std::move(command)), tty_(isatty(fileno(stderr))) {}

ProgressLine::~ProgressLine() {
  if (printed_ && tty_) std::fputs("\n", stderr);
}

void ProgressLine::show(double fraction_done, double seconds, const std::string& detail) {
  left_.add(seconds, fraction_done);
  if (seconds < 1.0) return;
  if (!tty_ && printed_ && seconds - last_ < 5.0) return;
  last_ = seconds;
  const double f = std::min(1.0, fraction_done);
  std::string left = "time left unknown";
  if (const auto s = left_.estimate()) left = fmt::format("about {:.0f} s left", std::ceil(*s));
  std::fprintf(stderr, "%s%s: %.1f%% done, %s, %.1f s, %s%s", tty_ ? "\r" : "", command_.c_str(), 100.0 * f,
               detail.c_str(), seconds, left.c_str(), tty_ ? "   " : "\n");
  std::fflush(stderr);
  printed_ = true;
}

void OutputFailures::attempt(const std::function<void()>& write) noexcept {
  try {
    write();
  } catch (const BadOption& e) {
    failures_.emplace_back(kBadInput, std::string("ivmotion: error: ") + e.what());
  } catch (const std::bad_alloc&) {
    failures_.emplace_back(kInternal, "ivmotion: internal error: out of memory");
  } catch (const std::exception& e) {
    failures_.emplace_back(kInternal, std::string("ivmotion: internal error: ") + e.what());
  }
}

int OutputFailures::report() const {
  int code = 0;
  for (const auto& [c, message] : failures_) {
    std::fprintf(stderr, "%s\n", message.c_str());
    code = std::max(code, c);
  }
  std::fflush(stderr);
  return code;
}

void write_report(const std::string& json_path, const std::string& json, const std::string& text,
                  OutputFailures& failed) {
  if (json_path == "-") {
    write_output("-", json);
    return;
  }
  if (!json_path.empty()) failed.attempt([&] { write_output(json_path, json); });
  std::fputs(text.c_str(), stdout);
}

}  // namespace ivm::cli
