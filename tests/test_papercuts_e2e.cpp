// End-to-end checks, through the ivmotion binary, of small fixes: x^(-2),
// `unit` as a name, deg, --fix NAME=EXPR and --fix given twice, the include
// chain of an error, the `ivmotion: error:` prefix of command-line errors, and
// docs/cli.md covering every option.
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <regex>
#include <set>
#include <string>

using ivm::test::read_file;
using ivm::test::run_ivmotion;
using ivm::test::source_path;
using ivm::test::temp_dir;
using ivm::test::write_temp;
using nlohmann::json;

namespace {

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

json verify_json(const std::string& path, const std::string& extra = "") {
  const auto r = run_ivmotion("verify '" + path + "' --json - " + extra);
  EXPECT_TRUE(r.exit_code >= 0 && r.exit_code <= 2) << r.err;
  json j = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out << r.err;
  j["exit_code"] = r.exit_code;
  return j;
}

const json& by_name(const json& report, const std::string& name) {
  for (const json& c : report["constraints"])
    if (c["name"] == name) return c;
  ADD_FAILURE() << "no constraint " << name;
  static const json none;
  return none;
}

}  // namespace

// 1.
TEST(PapercutsE2E, ParenthesisedIntegerExponent) {
  // 1/T^2 on [1, 2]: in [0.25, 1]. T^0 = 1.
  const std::string path = write_temp("pe_pow.ivm",
                                      "time T in [1, 2];\n"
                                      "constraints\n"
                                      "  a: 0.25 <= T^(-2) <= 1;\n"
                                      "  b: T^((0)) <= 1;\n"
                                      "  c: T^(-2) < 0.9;\n");
  const json j = verify_json(path);
  EXPECT_EQ(by_name(j, "a")["verdict"], "safe");
  EXPECT_EQ(by_name(j, "b")["verdict"], "safe");
  EXPECT_EQ(by_name(j, "c")["verdict"], "violated");
  EXPECT_EQ(j["exit_code"], 1);

  const auto r = run_ivmotion("check '" + write_temp("pe_pow_bad.ivm", "constraints c: T^(0.5) <= 1;\n") + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(has(r.err, ":1:18: error: expected an integer exponent after '^' (for a real exponent, write pow(x, y))"))
      << r.err;
}

// 2.
TEST(PapercutsE2E, UnitIsANameUnlessAStringFollows) {
  const std::string path = write_temp("pe_unit.ivm",
                                      "constants unit = 0.5 unit \"m\";\n"
                                      "uncertain x in [0, 1] unit \"m\";\n"
                                      "constraints\n"
                                      "  unit: x*unit <= 0.5 unit \"m\";\n");
  const auto r = run_ivmotion("verify '" + path + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex(R"(\n  unit +safe +range \[0, 0\.5\d*\] m; limit <= 0\.5 m\n)"))) << r.out;
}

// 3.
TEST(PapercutsE2E, DegIsPredefined) {
  const std::string path = write_temp("pe_deg.ivm",
                                      "free a in [0, 90*deg];\n"
                                      "constraints\n"
                                      "  half: 0.4999999999 <= sin(30*deg) <= 0.5000000001;\n"
                                      "  quarter: cos(a) >= 0;\n"
                                      "  strictly: cos(a) > 0;\n");
  const json j = verify_json(path);
  EXPECT_EQ(by_name(j, "half")["verdict"], "safe");
  EXPECT_EQ(by_name(j, "quarter")["verdict"], "unknown");  // cos(pi/2) = 0, pi/2 not a double
  const auto r = run_ivmotion("check '" + write_temp("pe_deg_bad.ivm", "constants deg = 1;\nconstraints c: T <= deg;\n") + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(has(r.err, "pe_deg_bad.ivm:1:11: error: 'deg' is predefined\n")) << r.err;
}

// 4.
TEST(PapercutsE2E, FixTakesAConstantExpression) {
  // c: |cos(phi) - sqrt(2)/2| tiny only near pi/4.
  const std::string path = write_temp("pe_fix.ivm",
                                      "constants quarter = pi/4;\n"
                                      "free phi in [-pi, pi] unit \"rad\";\n"
                                      "constraints\n"
                                      "  c: -1e-12 <= cos(phi) - sqrt(2)/2 <= 1e-12;\n");
  for (const char* value : {"pi/4", "45*deg", "quarter", "'atan2(1, 1)'", "'pi / (2^2)'", "'pi/(2)^(+2)'"}) {
    const auto r = run_ivmotion("verify '" + path + "' --fix phi=" + value);
    EXPECT_EQ(r.exit_code, 0) << value << "\n" << r.out << r.err;
  }
  EXPECT_EQ(run_ivmotion("verify '" + path + "' --fix phi=0.7853981").exit_code, 1);
  EXPECT_EQ(run_ivmotion("verify '" + path + "'").exit_code, 1);

  auto r = run_ivmotion("verify '" + path + "' --fix phi=pi");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err.substr(0, 17), "ivmotion: error: ");
  EXPECT_TRUE(has(r.err, "--fix phi=pi: the value cannot be shown to lie inside the domain of 'phi'")) << r.err;
  r = run_ivmotion("verify '" + path + "' --fix phi=2*pi");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(has(r.err, "the value lies outside the domain of 'phi'")) << r.err;
  r = run_ivmotion("verify '" + path + "' --fix 'phi=sqrt(-1)'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(has(r.err, "'sqrt(-1)' is not a finite decimal number or constant expression: the value is undefined"))
      << r.err;
  r = run_ivmotion("verify '" + path + "' --fix phi=phi");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(has(r.err, "'phi' is not a constant")) << r.err;
  r = run_ivmotion("verify '" + path + "' --fix phi=1e400");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(has(r.err, "'1e400' is not a finite decimal number")) << r.err;
}

// 5.
TEST(PapercutsE2E, FixingANameTwiceIsBadInput) {
  const std::string path = write_temp("pe_twice.ivm", "free x in [0, 3];\nfree y in [0, 3];\nconstraints c: x + y <= 6;\n");
  for (const char* args : {"--fix x=1 --fix x=2", "--fix x=1 --fix x=1", "--fix x=1 --fix y=1 --fix x=pi/4"}) {
    const auto r = run_ivmotion("verify '" + path + "' " + args);
    EXPECT_EQ(r.exit_code, 3) << args;
    EXPECT_EQ(r.err, "ivmotion: error: --fix x given twice\n") << args;
    EXPECT_EQ(r.out, "");
  }
  EXPECT_EQ(run_ivmotion("verify '" + path + "' --fix x=1 --fix y=2").exit_code, 0);
  const auto r = run_ivmotion("verify '" + path + "' --fix x --fix x");  // malformed, not a repeat
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, "ivmotion: error: --fix x: expected NAME=VALUE\n");
}

// 6.
TEST(PapercutsE2E, IncludedFileErrorsNameTheIncludes) {
  write_temp("pe_inc_inner.ivm", "let\n  r = 1 +* 2;\n");
  write_temp("pe_inc_mid.ivm", "# middle\ninclude \"pe_inc_inner.ivm\";\n");
  const std::string top = write_temp("pe_inc_top.ivm", "constants a = 1;\n  include \"pe_inc_mid.ivm\";\nconstraints c: T <= a;\n");
  const std::string dir = top.substr(0, top.rfind('/') + 1);
  const auto r = run_ivmotion("check '" + top + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, dir + "pe_inc_inner.ivm:2:10: error: expected valid syntax\n  r = 1 +* 2;\n         ^\n"
                         "  included from " + dir + "pe_inc_mid.ivm:2:1\n"
                         "  included from " + top + ":2:3\n");
}

// 7.
TEST(PapercutsE2E, CommandLineErrorsHaveThePrefixAndAHint) {
  const std::string spec = source_path("trajectories/seed_circle.ivm");
  struct Case {
    std::string args, message, hint;
  };
  const std::string verify_hint = "run 'ivmotion verify --help' for the options\n";
  const Case cases[] = {
      {"verify '" + spec + "' --bogus", "--bogus", verify_hint},
      {"verify", "SPEC", verify_hint},
      {"verify '" + spec + "' --resolution abc", "--resolution", verify_hint},
      {"verify '" + spec + "' --threads 0", "--threads", verify_hint},
      {"verify '" + spec + "' --max-boxes 1.5", "--max-boxes", verify_hint},
      {"verify '" + spec + "' --json", "--json", verify_hint},
      {"check", "SPEC", "run 'ivmotion check --help' for the options\n"},
      {"check '" + spec + "' --plot x.svg", "--plot", "run 'ivmotion check --help' for the options\n"},
      {"", "subcommand", "run 'ivmotion --help' for the subcommands\n"},
      {"frobnicate", "subcommand", "run 'ivmotion --help' for the subcommands\n"},
  };
  for (const Case& c : cases) {
    const auto r = run_ivmotion(c.args);
    EXPECT_EQ(r.exit_code, 3) << c.args;
    EXPECT_EQ(r.out, "") << c.args;
    const std::size_t nl = r.err.find('\n');
    ASSERT_NE(nl, std::string::npos) << c.args;
    const std::string first = r.err.substr(0, nl);
    EXPECT_EQ(first.substr(0, 17), "ivmotion: error: ") << c.args << "\n" << r.err;
    EXPECT_TRUE(has(first, c.message)) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.substr(nl + 1), c.hint) << c.args << "\n" << r.err;
  }
  // Help and version are not errors.
  for (const char* args : {"--help", "verify --help", "check --help"}) {
    const auto r = run_ivmotion(args);
    EXPECT_EQ(r.exit_code, 0) << args;
    EXPECT_TRUE(has(r.out, "Usage:")) << args;
    EXPECT_EQ(r.err, "") << args;
  }
  EXPECT_TRUE(has(run_ivmotion("verify --help").out, "--fix"));
  const auto v = run_ivmotion("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_TRUE(std::regex_match(v.out, std::regex("ivmotion [0-9]+\\.[0-9]+\\.[0-9]+\n"))) << v.out;
}

// 8.
TEST(PapercutsE2E, DocsCliCoversEveryOption) {
  const std::string doc = read_file(source_path("docs/cli.md"));
  ASSERT_FALSE(doc.empty());
  for (const char* sub : {"check", "verify"}) {
    const auto r = run_ivmotion(std::string(sub) + " --help");
    const std::regex option(R"((--[a-z][a-z-]*))");
    std::set<std::string> options;
    for (auto it = std::sregex_iterator(r.out.begin(), r.out.end(), option); it != std::sregex_iterator(); ++it)
      options.insert((*it)[1]);
    EXPECT_TRUE(options.count("--json")) << r.out;
    for (const std::string& o : options) {
      if (o == "--help") continue;
      EXPECT_TRUE(has(doc, "`" + o)) << sub << " " << o << " is not in docs/cli.md";
    }
    EXPECT_TRUE(has(doc, std::string("ivmotion ") + sub)) << sub;
  }
  for (const char* word : {"exit code", "ivmotion: error:", "included from", "--fix NAME=VALUE"})
    EXPECT_TRUE(has(doc, word)) << word;
}

TEST(PapercutsE2E, ReadmeLinksStayInTheRepository) {
  const std::string readme = read_file(source_path("README.md"));
  EXPECT_TRUE(has(readme, "](docs/cli.md)"));
  const std::regex link(R"(\]\(([^)]*)\))");
  int links = 0;
  for (auto it = std::sregex_iterator(readme.begin(), readme.end(), link); it != std::sregex_iterator(); ++it) {
    const std::string target = (*it)[1];
    ++links;
    EXPECT_EQ(target.find("://"), std::string::npos) << target;
    EXPECT_NE(target.substr(0, 1), "/") << target;
    const std::string file = target.substr(0, target.find('#'));
    EXPECT_TRUE(std::filesystem::exists(source_path(file))) << target;
  }
  EXPECT_GE(links, 3);
}

// ---- command-line papercuts of round 4 ------------------------------------------

TEST(PapercutsE2E, AMisspeltSubcommandIsNamedWithTheNearestOne) {
  auto r = run_ivmotion("verfy x.ivm");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err.rfind("ivmotion: error: unknown subcommand 'verfy'; did you mean 'verify'?", 0), 0u) << r.err;
  r = run_ivmotion("gcod p.ngc --machine m.ivm");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(has(r.err, "did you mean 'gcode'?")) << r.err;
  r = run_ivmotion("frobnicate");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(has(r.err, "unknown subcommand 'frobnicate'; the subcommands are check, verify, optimize and gcode"))
      << r.err;
  // A known subcommand still runs.
  EXPECT_EQ(run_ivmotion("check '" + source_path("trajectories/seed_circle.ivm") + "'").exit_code, 0);
}

TEST(PapercutsE2E, ASpecGivenAsTheMachineIsSaidSo) {
  const std::string program = write_temp("pc_prog.ngc", "G21 G90\nG0 X0 Y0 Z0\nM2\n");
  const auto r = run_ivmotion("gcode '" + program + "' --machine '" + source_path("trajectories/seed_circle.ivm") + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(has(r.err, "seed_circle.ivm:18:1: error: this is a trajectory spec (it declares the time), not a machine file"))
      << r.err;
}

TEST(PapercutsE2E, AnEmptyProgramIsBadInput) {
  const std::string machine = source_path("robots/linuxcnc_hexapod_machine.ivm");
  for (const std::string& text : {std::string(), std::string("\n  \n\t\r\n")}) {
    const std::string program = write_temp("pc_empty.ngc", text);
    auto r = run_ivmotion("gcode '" + program + "' --machine '" + machine + "'");
    EXPECT_EQ(r.exit_code, 3) << r.out;
    EXPECT_TRUE(has(r.err, "ivmotion: error: " + program + " is empty: no G-code to verify")) << r.err;
    r = run_ivmotion("gcode '" + program + "' --machine '" + machine + "' --optimize --table '" + temp_dir() +
                     "/pc_e.csv' --emit '" + temp_dir() + "/pc_e.ngc'");
    EXPECT_EQ(r.exit_code, 3) << r.out;
    EXPECT_FALSE(std::filesystem::exists(temp_dir() + "/pc_e.csv"));
  }
  // A program of comments only is a program: nothing moves, safe.
  const std::string comments = write_temp("pc_comments.ngc", "(nothing to do)\nM2\n");
  EXPECT_EQ(run_ivmotion("gcode '" + comments + "' --machine '" + machine + "'").exit_code, 0);
}

TEST(PapercutsE2E, OutputsThatCannotBeWrittenAreRefusedBeforeTheRun) {
  const std::string spec = source_path("trajectories/tilted_5axis_free.ivm");
  // /proc passes stat and access() for root but takes no new file.
  auto r = run_ivmotion("optimize '" + spec + "' --table /proc/ivm_law.csv");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(has(r.err, "/proc/ivm_law.csv")) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;  // refused before the run: no report
  r = run_ivmotion("verify '" + source_path("trajectories/seed_circle.ivm") + "' --json /proc/ivm.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(PapercutsE2E, AMissingGnuplotIsFoundBeforeTheRun) {
  const std::string empty_dir = temp_dir() + "/no_gnuplot_here";
  std::filesystem::create_directories(empty_dir);
  const std::string plot = temp_dir() + "/pc_plot.svg";
  auto r = run_ivmotion("verify '" + source_path("trajectories/seed_circle.ivm") + "' --plot '" + plot + "'",
                        "PATH='" + empty_dir + "'");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_TRUE(has(r.err, "ivmotion: error: cannot draw '" + plot + "': gnuplot is not installed")) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(std::filesystem::exists(plot));
}

// A safe constraint's range is what the expression takes, not its limit:
// 0.35 + (T - 0.5)^2 + T (1 - T) is 0.6 for every T.
TEST(PapercutsE2E, ASafeRangeIsNotClippedToTheLimit) {
  const std::string spec = write_temp("pc_range.ivm", "time T in [0, 1];\nconstraints\n"
                                                      "  c: 0.3 <= 0.35 + sqr(T - 0.5) + T*(1 - T) <= 0.9;\n");
  const auto r = run_ivmotion("verify '" + spec + "' --json -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  const json& c = by_name(j, "c");
  const double lo = c["range"][0].get<double>(), hi = c["range"][1].get<double>();
  EXPECT_LE(lo, 0.6);
  EXPECT_GE(hi, 0.6);
  EXPECT_LT(hi, 0.7) << c.dump();
  EXPECT_GT(lo, 0.5) << c.dump();
  const auto text = run_ivmotion("verify '" + spec + "'");
  EXPECT_TRUE(has(text.out, "; margin ")) << text.out;
}
