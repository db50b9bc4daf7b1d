// End-to-end tests of the output files of `ivmotion verify` (--json,
// --plot): a path that cannot be written is bad input found before the run;
// a write that fails after it loses nothing else (the summary, the other
// output, the previous file) and leaves no temporary file behind.
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <sys/wait.h>

using ivm::test::write_temp;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

struct ShRun {
  int exit_code = -1;
  std::string out, err;
};

std::string ivm_binary() { return "'" + std::string(IVM_BINARY) + "'"; }

// Runs `sh -c SCRIPT` (in double quotes) with TMPDIR set to `tmpdir`. Its
// stdout and stderr go through pipes (cat writes the files), so that a file
// size limit set in SCRIPT does not apply to them; the exit code comes back
// as a last line "exit=N" on stderr, which is removed.
ShRun run_sh(const std::string& script, const fs::path& tmpdir) {
  static int counter = 0;
  const std::string base = ivm::test::temp_dir() + "/sh" + std::to_string(counter++);
  const std::string cmd = "{ { TMPDIR='" + tmpdir.string() + "' sh -c \"" + script +
                          "; echo exit=\\$? >&2\" </dev/null | cat >'" + base + ".out'; } 2>&1 | cat >'" + base +
                          ".err'; }";
  std::system(cmd.c_str());
  ShRun r;
  r.out = ivm::test::read_file(base + ".out");
  r.err = ivm::test::read_file(base + ".err");
  const std::size_t at = r.err.rfind("exit=");
  if (at != std::string::npos) {
    r.exit_code = std::atoi(r.err.c_str() + at + 5);
    r.err.resize(at);
  }
  return r;
}

// A fresh empty directory.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(ivm::test::temp_dir()) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

void write_text(const fs::path& p, const std::string& text) {
  std::FILE* f = std::fopen(p.c_str(), "wb");
  ASSERT_NE(f, nullptr) << p;
  std::fputs(text.c_str(), f);
  std::fclose(f);
}

// A question that never ends at this resolution (see test_verify_e2e's time
// limit test): if any solving happened before the paths were checked, the
// run would last until the time limit and print a summary.
const char* kEndless =
    "time T in [0, 1];\nuncertain a in [0, 1];\nconstraints\n  easy: T <= 2;\n  touch: (T - a)*(a - T) <= 0;\n";
const char* kEndlessOptions = " --resolution 1e-300 --max-boxes 1000000000000 --time-limit 5";

}  // namespace

TEST(OutputsE2E, UnwritablePathsAreBadInputBeforeTheRun) {
  const std::string spec = write_temp("endless.ivm", kEndless);
  const fs::path dir = fresh_dir("unwritable");
  const fs::path tmp = fresh_dir("unwritable_tmp");
  write_text(dir / "file.txt", "a file, not a directory\n");
  fs::create_directories(dir / "adir");
  fs::create_directories(dir / "dir.svg");
  fs::create_directories(dir / "dir.json");
  const std::vector<std::string> before = listing(dir);
  struct Case {
    std::string option, path, reason;
  };
  const std::string d = dir.string();
  const std::vector<Case> cases = {
      {"--json", d + "/missing/r.json", "no directory '" + d + "/missing'"},
      {"--json", d + "/adir", "it is a directory"},
      {"--json", d + "/dir.json", "it is a directory"},
      {"--json", d + "/file.txt/r.json", "'" + d + "/file.txt' is not a directory"},
      {"--plot", d + "/missing/p.svg", "no directory '" + d + "/missing'"},
      {"--plot", d + "/dir.svg", "it is a directory"},
      {"--plot", d + "/file.txt/p.png", "'" + d + "/file.txt' is not a directory"},
      {"--plot", d + "/p.pdf", "a plot file name must end in .svg or .png"},
  };
  for (const Case& c : cases) {
    // Also with a good other output: it must not be written either.
    const std::string other = c.option == "--json" ? " --plot '" + d + "/good.svg'" : " --json '" + d + "/good.json'";
    const ShRun r = run_sh(ivm_binary() + " verify '" + spec + "' " + c.option + " '" + c.path + "'" + other +
                             kEndlessOptions,
                         tmp);
    EXPECT_EQ(r.exit_code, 3) << c.option << " " << c.path << "\n" << r.err;
    EXPECT_EQ(r.err, "ivmotion: error: cannot write '" + c.path + "': " + c.reason + "\n") << c.option;
    EXPECT_EQ(r.out, "") << "no summary: nothing was solved";
    EXPECT_EQ(listing(dir), before) << c.option << " " << c.path << ": nothing written";
    EXPECT_TRUE(fs::is_empty(dir / "adir"));
    EXPECT_TRUE(fs::is_empty(dir / "dir.svg"));
    EXPECT_TRUE(listing(tmp).empty()) << "a temporary directory left in TMPDIR";
  }
}

// Two outputs onto one file would keep only the last written; an output onto
// the spec (or the law it reads) would destroy it. Refused before the run,
// whatever the spelling of the path, for each command.
TEST(OutputsE2E, OutputsOntoOneFileOrOntoTheInputAreBadInput) {
  const fs::path dir = fresh_dir("same_file");
  const fs::path tmp = fresh_dir("same_file_tmp");
  const std::string d = dir.string();
  write_text(dir / "q.ivm", kEndless);
  write_text(dir / "law.csv", "T,p\n0,0\n1,0\n");
  write_text(dir / "opt.ivm", "time T in [0, 1];\nfree p in [-1, 1];\nconstraints\n  c: p <= 0.5;\nobjective\n  minimize abs(p);\nend\n");
  write_text(dir / "law.ivm", "time T in [0, 1];\nfree p in [-1, 1];\nconstraints\n  c: p <= 0.5;\n");
  write_text(dir / "limits.ivm", "constants\n  top = 2;\n");
  write_text(dir / "main.ivm", "include \"limits.ivm\";\ntime T in [0, 1];\nconstraints\n  c: T <= top;\n");
  const std::vector<std::string> before = listing(dir);
  const std::string q = "'" + d + "/q.ivm'";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"verify " + q + " --json '" + d + "/r.svg' --plot '" + d + "/./r.svg'" + kEndlessOptions,
       "--json and --plot name the same file"},
      {"verify " + q + " --json '" + d + "/../" + dir.filename().string() + "/q.ivm'" + kEndlessOptions,
       "is the spec itself"},
      {"verify '" + d + "/law.ivm' --law '" + d + "/law.csv' --json '" + d + "/law.csv'", "is the law table itself"},
      {"check " + q + " --json " + q, "is the spec itself"},
      {"optimize '" + d + "/opt.ivm' --table '" + d + "/t.csv' --json '" + d + "/t.csv'",
       "--table and --json name the same file"},
      {"optimize '" + d + "/opt.ivm' --table '" + d + "/opt.ivm'", "is the spec itself"},
      {"verify '" + d + "/main.ivm' --json '" + d + "/limits.ivm'", "is a file that the spec includes"},
      {"check '" + d + "/main.ivm' --json '" + d + "/limits.ivm'", "is a file that the spec includes"},
  };
  for (const auto& [command, message] : cases) {
    const ShRun r = run_sh(ivm_binary() + " " + command, tmp);
    EXPECT_EQ(r.exit_code, 3) << command << "\n" << r.out << r.err;
    EXPECT_EQ(r.err.rfind("ivmotion: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << command << "\n" << r.err;
    EXPECT_EQ(r.out, "") << "no summary: nothing was solved";
    EXPECT_EQ(listing(dir), before) << command << ": nothing written";
    EXPECT_EQ(ivm::test::read_file((dir / "q.ivm").string()), kEndless);
  }
}

// The old behaviour: the temporary picture was renamed onto the directory,
// which failed silently and left PATH.tmp.PID beside it.
TEST(OutputsE2E, PlotOntoAnExistingDirectoryLeavesNothing) {
  const std::string spec = write_temp("small.ivm", "time T in [0, 1];\nconstraints\n  c: T*T <= 2;\n");
  const fs::path dir = fresh_dir("onto_dir");
  const fs::path tmp = fresh_dir("onto_dir_tmp");
  fs::create_directories(dir / "out.svg");
  const ShRun r = run_sh(ivm_binary() + " verify '" + spec + "' --plot '" + (dir / "out.svg").string() + "'", tmp);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(r.err, "ivmotion: error: cannot write '" + (dir / "out.svg").string() + "': it is a directory\n");
  EXPECT_EQ(listing(dir), std::vector<std::string>{"out.svg"});
  EXPECT_TRUE(fs::is_directory(dir / "out.svg") && fs::is_empty(dir / "out.svg"));
  EXPECT_TRUE(listing(tmp).empty());
}

// Every output fails after the run (a file size limit of 0; SIGXFSZ ignored
// so that write() returns EFBIG): each failure is one line, the summary is
// still printed, the exit code is 3 whatever the verdict, the previous files
// survive and no temporary is left, here or in TMPDIR.
TEST(OutputsE2E, FailedWritesAfterTheRunLoseNothingElse) {
  const std::string spec = write_temp("violated.ivm", "time T in [0, 1];\nconstraints\n  c: T*T <= 0.5;\n");
  const fs::path dir = fresh_dir("failed_after");
  const fs::path tmp = fresh_dir("failed_after_tmp");
  const std::string old_text = "the previous content, which must survive\n";
  for (const std::string ext : {"svg", "png"}) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    write_text(dir / "old.json", old_text);
    write_text(dir / ("old." + ext), old_text);
    const std::string js = (dir / "old.json").string(), pic = (dir / ("old." + ext)).string();
    const ShRun r = run_sh("trap '' XFSZ; ulimit -f 0; " + ivm_binary() + " verify '" + spec + "' --json '" + js +
                             "' --plot '" + pic + "'",
                         tmp);
    EXPECT_EQ(r.exit_code, 3) << "a failed output, not the verdict's 1";
    EXPECT_NE(r.out.find("verdict: violated"), std::string::npos) << r.out << r.err;
    EXPECT_NE(r.err.find("ivmotion: error: cannot write '" + js + "': "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("ivmotion: error: cannot write '" + pic + "': "), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 2) << "one line per failed output:\n" << r.err;
    EXPECT_EQ(r.err.find("gnuplot failed"), std::string::npos) << "a write error, not gnuplot's: " << r.err;
    EXPECT_EQ(ivm::test::read_file(js), old_text);
    EXPECT_EQ(ivm::test::read_file(pic), old_text);
    EXPECT_EQ(listing(dir), (std::vector<std::string>{"old.json", "old." + ext}));
    EXPECT_TRUE(listing(tmp).empty()) << "a temporary directory left in TMPDIR";
  }
}

// One output fails after the run, the other does not: a file size limit that
// the JSON report fits in and the picture does not. The report is written
// whole, the picture keeps its previous content, the summary is printed.
TEST(OutputsE2E, OneFailedOutputDoesNotStopTheOther) {
  std::string text = "time T in [0, 2];\nconstraints\n";
  for (int k = 1; k <= 20; ++k)
    text += "  c" + std::to_string(k) + ": sin(" + std::to_string(k) + "*T) <= 0.9;\n";
  const std::string spec = write_temp("twenty.ivm", text);
  const fs::path dir = fresh_dir("one_fails");
  const fs::path tmp = fresh_dir("one_fails_tmp");
  const std::string old_text = "the previous picture\n";
  write_text(dir / "old.svg", old_text);
  const std::string js = (dir / "new.json").string(), svg = (dir / "old.svg").string();
  // 64 blocks: 32 KiB (dash) or 64 KiB; the report is a few KiB, the
  // picture of 20 panels several hundred.
  const ShRun r = run_sh("trap '' XFSZ; ulimit -f 64; " + ivm_binary() + " verify '" + spec + "' --json '" + js +
                           "' --plot '" + svg + "'",
                       tmp);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const std::string& messages = r.err;
  EXPECT_EQ(messages.rfind("ivmotion: error: cannot write '" + svg + "': ", 0), 0u) << messages;
  EXPECT_EQ(std::count(messages.begin(), messages.end(), '\n'), 1) << messages;
  EXPECT_NE(r.out.find("verdict: violated"), std::string::npos) << r.out;
  const json j = json::parse(ivm::test::read_file(js), nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << ivm::test::read_file(js);
  EXPECT_EQ(j["verdict"], "violated");
  EXPECT_EQ(j["constraints"].size(), 20u);
  EXPECT_EQ(ivm::test::read_file(svg), old_text);
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"new.json", "old.svg"}));
  EXPECT_TRUE(listing(tmp).empty());
}

// Written outputs replace the previous file whole, keep its permissions, and
// leave nothing else behind (here or in TMPDIR).
TEST(OutputsE2E, SuccessfulWritesLeaveOnlyTheOutputs) {
  const std::string spec = write_temp("ok.ivm", "time T in [0, 1];\nconstraints\n  c: T*T <= 2;\n");
  const fs::path dir = fresh_dir("ok_out");
  const fs::path tmp = fresh_dir("ok_out_tmp");
  write_text(dir / "r.json", "old\n");
  fs::permissions(dir / "r.json", fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  const ShRun r = run_sh(ivm_binary() + " verify '" + spec + "' --json '" + (dir / "r.json").string() + "' --plot '" +
                           (dir / "p.svg").string() + "'",
                       tmp);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("verdict: safe"), std::string::npos);
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"p.svg", "r.json"}));
  EXPECT_EQ(fs::status(dir / "r.json").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  EXPECT_FALSE(json::parse(ivm::test::read_file((dir / "r.json").string()), nullptr, false).is_discarded());
  EXPECT_NE(ivm::test::read_file((dir / "p.svg").string()).find("</svg>"), std::string::npos);
  EXPECT_TRUE(listing(tmp).empty());
}
