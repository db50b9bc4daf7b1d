// Running LinuxCNC's standalone interpreter, `rs274 -g`, in the tests: the
// oracle of the G-code reader (test_gcode_reader) and the judge of programs
// the emitter writes (test_gcode_emit). Package linuxcnc-uspace, installed by
// scripts/test.sh through scripts/deps.sh --tests.
#pragma once

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ivm::test {

inline std::optional<std::string> find_rs274() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':'))
    if (!dir.empty() && ::access((dir + "/rs274").c_str(), X_OK) == 0) return dir + "/rs274";
  return std::nullopt;
}

#define REQUIRE_RS274()                                                                             \
  do {                                                                                              \
    if (!::ivm::test::find_rs274())                                                                 \
      FAIL() << "rs274 (LinuxCNC's G-code interpreter, package linuxcnc-uspace) is not installed: " \
                "run scripts/test.sh, which installs it";                                           \
  } while (0)

struct TempDir {
  std::string path;
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "ivm_gcode_XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = path + "/" + name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
};

// rs274's complaint about a program that ends without M2, M30 or %: LinuxCNC
// itself runs such programs, and so does the reader (docs/gcode.md).
inline const std::string kNoProgramEnd = "File ended with no percent sign or program end";

struct Rs274Output {
  std::string output;  // the canonical calls, stdout
  bool ok = false;     // ran to the end without an error
  std::string error;   // rs274's message when it stopped on an error
};

// Two rs274 processes at once can crash each other ("Bus error": LinuxCNC's
// interpreter shares state between processes), as when ctest runs the
// reader's and the emitter's tests in parallel: one run at a time, across
// processes, under an advisory lock.
class Rs274Lock {
 public:
  Rs274Lock() : fd_(::open("/tmp/ivmotion_tests_rs274.lock", O_CREAT | O_RDWR | O_CLOEXEC, 0666)) {
    if (fd_ >= 0) ::flock(fd_, LOCK_EX);
  }
  ~Rs274Lock() {
    if (fd_ >= 0) ::close(fd_);  // releases the lock
  }
  Rs274Lock(const Rs274Lock&) = delete;
  Rs274Lock& operator=(const Rs274Lock&) = delete;

 private:
  int fd_;
};

// `rs274 -g -t TOOLS -v PARAMETERS PROGRAM` in a temporary folder, with the
// tool table and parameter file texts given.
inline Rs274Output run_rs274_program(const std::string& program, const std::string& tool_table,
                                     const std::string& parameters) {
  const Rs274Lock one_at_a_time;
  TempDir dir;
  const std::string tbl = dir.write("tool.tbl", tool_table);
  const std::string var = dir.write("params.var", parameters);
  // In the program's own folder, where it may find the subroutine files it
  // calls (as the reader does), the other files by absolute path.
  const std::string where = std::filesystem::absolute(program).parent_path().string();
  const std::string cmd = "cd '" + where + "' && '" + *find_rs274() + "' -g -t '" + tbl + "' -v '" + var + "' '" +
                          std::filesystem::absolute(program).string() + "' </dev/null 2>'" + dir.path + "/stderr'";
  Rs274Output run;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) throw std::runtime_error("popen failed");
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) run.output.append(buf, n);
  const int status = ::pclose(pipe);
  run.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  // rs274's error is on stderr: "executing", the message, the block.
  std::ifstream err(dir.path + "/stderr");
  std::string line;
  while (std::getline(err, line))
    if (line != "executing" && !line.empty()) {
      run.error = line;
      break;
    }
  if (!run.ok && run.error == kNoProgramEnd) run.ok = true;
  return run;
}

}  // namespace ivm::test
