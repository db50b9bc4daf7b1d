// End-to-end tests of the `unit "..."` annotations: the `verify` summary, the
// JSON reports of `verify` and `check`, and the axis labels of `--plot`.
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <map>
#include <regex>
#include <string>

using ivm::test::run_ivmotion;
using ivm::test::write_temp;
using nlohmann::json;

namespace {

// rho3 peaks at 0.96 + e3x - dz (T = 0, 1): over rho_max = 0.95 near T = 0
// and T = 1 for every error. detJ changes sign at T = 0.3; h touches 0 at
// T = 0.3, which is not a double (unknown).
const char* const kWithUnits = R"(constants
  rho_max = 0.95 unit "m";
uncertain
  e3x = 0 +- 1e-4 unit "m";
  dz in [-1e-5, 1e-5] unit "m";
time T in [0, 1] unit "s";
let
  rho3 = 0.86 + 0.1*cos(2*pi*T) + e3x - dz unit "m";
  detJ = T - 0.3;
constraints
  leg3: 0.55 <= rho3 <= rho_max;
  regular: detJ != 0 unit "m^3";
  h: (T - 0.3)*(0.3 - T) <= 0 unit "m";
  ok: rho3 >= 0.5;
end
)";

// The same question without any unit.
const char* const kWithoutUnits = R"(uncertain
  e3x = 0 +- 1e-4;
time T in [0, 1];
let
  rho3 = 0.86 + 0.1*cos(2*pi*T) + e3x;
constraints
  leg3: 0.55 <= rho3 <= 0.95;
  ok: rho3 - e3x >= 0.5;
end
)";

// The summary lines of one constraint: its own line and the continuation
// lines under it (indented past the name and verdict columns).
std::string lines_of(const std::string& out, const std::string& name) {
  const std::size_t b = out.find("\n  " + name + " ");
  if (b == std::string::npos) return {};
  std::size_t e = out.find('\n', b + 1);
  const std::string indent(20, ' ');
  while (e != std::string::npos && out.compare(e + 1, indent.size(), indent) == 0) e = out.find('\n', e + 1);
  return out.substr(b + 1, e == std::string::npos ? std::string::npos : e - b - 1);
}

bool matches(const std::string& text, const std::string& pattern) {
  return std::regex_search(text, std::regex(pattern));
}

const std::string kNum = R"([-+]?[0-9.]+(e[-+]?[0-9]+)?)";
const std::string kRange = R"(\[[-+0-9.e]+, [-+0-9.e]+\])";

}  // namespace

TEST(UnitsE2E, SummaryShowsUnitsAfterEveryNumber) {
  const std::string path = write_temp("units.ivm", kWithUnits);
  const auto r = run_ivmotion("verify '" + path + "'");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(matches(r.out, R"(4 constraints over T in \[0, 1\] s\n)")) << r.out;

  const std::string leg = lines_of(r.out, "leg3");
  EXPECT_TRUE(matches(leg, "VIOLATED +over its upper bound 0\\.95 m by at least " + kNum + " m at T = " + kNum + " s\n"))
      << leg;
  EXPECT_TRUE(matches(leg, "violated somewhere in T in " + kRange + "(, " + kRange + ")* s\n")) << leg;
  EXPECT_TRUE(matches(leg, "violated at every instant of T in " + kRange + "(, " + kRange + ")* s\n")) << leg;
  EXPECT_TRUE(matches(leg, "witness: e3x = " + kNum + " m( \\((upper|lower) end\\))?, dz = " + kNum +
                               " m( \\((upper|lower) end\\))?$"))
      << leg;

  const std::string reg = lines_of(r.out, "regular");
  EXPECT_TRUE(matches(reg, "crosses zero: " + kRange + " m\\^3 at T = " + kNum + " s, " + kRange + " m\\^3 at T = " +
                               kNum + " s\n") ||
              matches(reg, "is zero at T = " + kNum + " s\n"))
      << reg;

  const std::string h = lines_of(r.out, "h");
  EXPECT_TRUE(matches(h, "unknown +undecided for T in " + kRange + ".* s; range " + kRange + " m$")) << h;

  const std::string ok = lines_of(r.out, "ok");
  // The unit (inherited from rho3) after the range, the limit and the margin.
  EXPECT_TRUE(matches(ok, "safe +range " + kRange + " m; limit >= " + kNum + " m; margin " + kNum + " m$")) << ok;
}

TEST(UnitsE2E, SummaryWithoutUnitsIsUnchanged) {
  const std::string path = write_temp("nounits.ivm", kWithoutUnits);
  const auto r = run_ivmotion("verify '" + path + "'");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(matches(r.out, R"(2 constraints over T in \[0, 1\]\n)")) << r.out;
  const std::string leg = lines_of(r.out, "leg3");
  EXPECT_TRUE(matches(leg, "over its upper bound 0\\.95 by at least " + kNum + " at T = " + kNum + "\n")) << leg;
  EXPECT_TRUE(matches(leg, "witness: e3x = " + kNum + "( \\((upper|lower) end\\))?$")) << leg;
  EXPECT_TRUE(matches(lines_of(r.out, "ok"), "safe +range " + kRange + "; limit >= " + kNum + "; margin " + kNum + "$"))
      << r.out;
}

TEST(UnitsE2E, VerifyJsonCarriesTheUnits) {
  const auto r = run_ivmotion("verify '" + write_temp("units_json.ivm", kWithUnits) + "' --json -");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const json j = json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  ASSERT_EQ(j["constraints"].size(), 4u);
  EXPECT_EQ(j["constraints"][0]["unit"], "m");
  EXPECT_EQ(j["constraints"][1]["unit"], "m^3");
  EXPECT_EQ(j["constraints"][2]["unit"], "m");
  EXPECT_EQ(j["constraints"][3]["unit"], "m");
  EXPECT_EQ(j["constraints"][0]["expression"], "rho3");
  EXPECT_EQ(j["units"], json({{"T", "s"}, {"e3x", "m"}, {"dz", "m"}}));
  // The fields that were there before are still there.
  EXPECT_EQ(j["verdict"], "violated");
  EXPECT_TRUE(j["constraints"][0]["witness"].contains("e3x"));

  const auto n = run_ivmotion("verify '" + write_temp("nounits_json.ivm", kWithoutUnits) + "' --json -");
  const json k = json::parse(n.out, nullptr, false);
  ASSERT_FALSE(k.is_discarded()) << n.out;
  EXPECT_TRUE(k["constraints"][0]["unit"].is_null());
  EXPECT_FALSE(k.contains("units"));
}

TEST(UnitsE2E, CheckShowsUnits) {
  const std::string path = write_temp("units_check.ivm", kWithUnits);
  const auto r = run_ivmotion("check '" + path + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(matches(r.out, R"(time +T in \[0, 1\] s\n)")) << r.out;
  EXPECT_TRUE(matches(r.out, "uncertain e3x in " + kRange + " m\n")) << r.out;
  EXPECT_TRUE(matches(r.out, "regular: range " + kRange + " m\\^3   \\(detJ != 0\\)\n")) << r.out;
  const auto rj = run_ivmotion("check '" + path + "' --json -");
  const json j = json::parse(rj.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << rj.out;
  EXPECT_EQ(j["variables"][0]["name"], "T");
  EXPECT_EQ(j["variables"][0]["unit"], "s");
  EXPECT_EQ(j["constraints"][1]["unit"], "m^3");
  EXPECT_EQ(j["constraints"][1]["text"], "detJ != 0");
  const auto n = run_ivmotion("check '" + write_temp("nounits_check.ivm", kWithoutUnits) + "' --json -");
  const json k = json::parse(n.out, nullptr, false);
  ASSERT_FALSE(k.is_discarded()) << n.out;
  EXPECT_TRUE(k["variables"][0]["unit"].is_null());
  EXPECT_TRUE(k["constraints"][0]["unit"].is_null());
}

TEST(UnitsE2E, PlotAxesAreLabelledWithUnits) {
  const std::string svg = ivm::test::temp_dir() + "/units.svg";
  const auto r = run_ivmotion("verify '" + write_temp("units_plot.ivm", kWithUnits) + "' --plot '" + svg + "'");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const std::string text = ivm::test::read_file(svg);
  ASSERT_NE(text.find("</svg>"), std::string::npos);
  EXPECT_NE(text.find(">T [s]<"), std::string::npos);
  EXPECT_NE(text.find(">leg3 [m]<"), std::string::npos);
  EXPECT_NE(text.find(">regular [m^3]<"), std::string::npos);  // as written, not a superscript
  EXPECT_EQ(text.find("trajectory parameter"), std::string::npos);

  const std::string svg2 = ivm::test::temp_dir() + "/nounits.svg";
  const auto n = run_ivmotion("verify '" + write_temp("nounits_plot.ivm", kWithoutUnits) + "' --plot '" + svg2 + "'");
  EXPECT_EQ(n.exit_code, 1) << n.err;
  const std::string t2 = ivm::test::read_file(svg2);
  EXPECT_NE(t2.find(">T (trajectory parameter)<"), std::string::npos);
  EXPECT_NE(t2.find(">value of rho3<"), std::string::npos);
  EXPECT_NE(t2.find(">value of rho3 - e3x<"), std::string::npos);
}

TEST(UnitsE2E, RobotsAndTrajectoriesReportTheirUnits) {
  const std::pair<const char*, const char*> files[] = {{"trajectories/seed_circle.ivm", "m"},
                                                       {"trajectories/linuxcnc_circle.ivm", "in"},
                                                       {"trajectories/nategh_circle_tilt.ivm", "mm"}};
  for (const auto& [file, length] : files) {
    SCOPED_TRACE(file);
    const auto r = run_ivmotion("check '" + ivm::test::source_path(file) + "' --json -");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(r.out, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << r.out;
    std::map<std::string, json> vars, cons;
    for (const auto& v : j["variables"]) vars[v["name"]] = v["unit"];
    for (const auto& c : j["constraints"]) cons[c["name"]] = c["unit"];
    EXPECT_TRUE(vars.at("T").is_null());  // the normalised trajectory parameter
    EXPECT_EQ(vars.at("dx"), length);
    EXPECT_EQ(vars.at("ea3x"), length);  // from tol_joint, through robots/gough_kinematics.ivm
    EXPECT_EQ(vars.at("eb6z"), length);
    EXPECT_EQ(cons.at("leg3"), length);  // from rho_min / rho_max, through robots/gough_legs.ivm
    if (cons.count("det_margin")) {
      EXPECT_EQ(cons.at("det_margin"), std::string(length) + "^3");
    }
    if (cons.count("joint_base1")) {
      EXPECT_TRUE(cons.at("joint_base1").is_null());  // a cosine
    }
  }
}
