// End-to-end tests of `ivmotion verify` on `!= 0` constraints whose zero is a
// sign change exactly at a bisection point or a time-slice boundary (T = 0.5
// of [0, 1]), or at the end of the time range, on the planar 3-RPR robot
// (robots/planar_3rpr.ivm) and on tiny synthetic expressions.
//
// The truth is computed here, independently of the tool: the determinant of
// the 3-RPR inverse Jacobian is rebuilt in long double from the documented
// geometry (joint centres from their polar coordinates, a general 3x3
// determinant, not the file's formulas), and checked against its closed form
// (3 sqrt 3 / 2) ra rb sin(phi) / rho(phi) for the nominal robot.
#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

using ivm::test::run_ivmotion;
using ivm::test::source_path;
using ivm::test::write_temp;
using nlohmann::json;

namespace {

constexpr long double kPi = 3.141592653589793238462643383279503L;
constexpr long double kPhiEnd = kPi / 6;  // the files' phi_end

json verify_json(const std::string& spec_path, const std::string& extra = "") {
  const auto r = run_ivmotion("verify '" + spec_path + "' --json - " + extra);
  EXPECT_TRUE(r.exit_code >= 0 && r.exit_code <= 2) << r.err;
  json j = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.out << r.err;
  if (j.is_discarded()) j = json::object();
  j["exit_code"] = r.exit_code;
  return j;
}

std::string fmt(long double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.21Lg", x);
  return buf;
}

// The planar 3-RPR robot of robots/planar_3rpr.ivm, from its documented
// geometry: base joints on a circle of radius 0.6 at 90, 210, 330 deg,
// platform joints on a circle of radius 0.2 at the same angles (platform
// frame); errors e = [ea1x, ea1y, ea2x, .., ea3y, eb1x, .., eb3y].
struct Rpr3 {
  static constexpr long double ra = 0.6L, rb = 0.2L;
  using Errors = std::array<long double, 12>;
  static const char* error_name(int k) {
    static const char* names[12] = {"ea1x", "ea1y", "ea2x", "ea2y", "ea3x", "ea3y",
                                    "eb1x", "eb1y", "eb2x", "eb2y", "eb3x", "eb3y"};
    return names[k];
  }

  // det(Jinv), rows [u_x, u_y, (R B x u)_z], u = L / |L|, L = P + R B - A.
  static long double det(long double phi, long double x, long double y, const Errors& e) {
    const long double c = std::cos(phi), s = std::sin(phi);
    long double m[3][3];
    for (int i = 0; i < 3; ++i) {
      const long double th = (90 + 120 * i) * kPi / 180;
      const long double ax = ra * std::cos(th) + e[2 * i], ay = ra * std::sin(th) + e[2 * i + 1];
      const long double bx = rb * std::cos(th) + e[6 + 2 * i], by = rb * std::sin(th) + e[6 + 2 * i + 1];
      const long double rbx = c * bx - s * by, rby = s * bx + c * by;
      const long double lx = x + rbx - ax, ly = y + rby - ay;
      const long double n = std::sqrt(lx * lx + ly * ly);
      const long double ux = lx / n, uy = ly / n;
      m[i][0] = ux;
      m[i][1] = uy;
      m[i][2] = rbx * uy - rby * ux;
    }
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  }
  static long double det(long double phi) { return det(phi, 0, 0, Errors{}); }
  // The closed form for the nominal robot centred at the origin.
  static long double closed_form(long double phi) {
    return 1.5L * std::sqrt(3.0L) * ra * rb * std::sin(phi) / std::sqrt(ra * ra + rb * rb - 2 * ra * rb * std::cos(phi));
  }
};

// How a spec maps a witness point to the robot's pose.
struct Pose {
  std::function<long double(long double)> phi;  // phi(T)
  long double tol_joint = 0, tol_centre = 0;     // the error bounds of the spec
  bool centre_errors = false;                    // x = dx, y = dy
};

// det(Jinv) at a witness point, after checking that the point lies in the
// domain: T in [t_lo, t_hi], every error within its tolerance.
long double det_at(const json& w, const Pose& pose, long double t_lo, long double t_hi) {
  EXPECT_TRUE(w.is_object() && w.contains("T")) << w.dump();
  if (!w.is_object() || !w.contains("T")) return std::nanl("");
  const long double T = w["T"].get<double>();
  EXPECT_TRUE(t_lo <= T && T <= t_hi) << "T = " << fmt(T) << " outside [" << fmt(t_lo) << ", " << fmt(t_hi) << "]";
  Rpr3::Errors e{};
  for (int k = 0; k < 12; ++k) {
    const char* name = Rpr3::error_name(k);
    if (pose.tol_joint > 0) {
      EXPECT_TRUE(w.contains(name)) << name << " missing in " << w.dump();
    }
    if (!w.contains(name)) continue;
    e[k] = w[name].get<double>();
    EXPECT_LE(std::fabs(e[k]), pose.tol_joint) << name << " = " << fmt(e[k]);
  }
  long double x = 0, y = 0;
  if (pose.centre_errors) {
    EXPECT_TRUE(w.contains("dx") && w.contains("dy")) << w.dump();
    x = w.value("dx", 0.0);
    y = w.value("dy", 0.0);
    EXPECT_LE(std::fabs(x), pose.tol_centre);
    EXPECT_LE(std::fabs(y), pose.tol_centre);
  }
  return Rpr3::det(pose.phi(T), x, y, e);
}

// Does the enclosure the tool reports at a witness hold our value?
bool encloses(const json& range, long double v) {
  if (!range.is_array() || range.size() != 2 || !range[0].is_number() || !range[1].is_number()) return false;
  const long double lo = range[0].get<double>(), hi = range[1].get<double>();
  const long double slack = 1e-15L * (1 + std::fabs(v));
  return lo - slack <= v && v <= hi + slack;
}

// A violated `regular` by a certified sign change: two witness points in the
// domain whose determinants, recomputed here, have opposite signs; when the
// true zero t0 is known (nominal robot), their times bracket it.
void expect_sign_change(const json& j, const Pose& pose, long double t_lo, long double t_hi, long double t0 = std::nanl("")) {
  ASSERT_EQ(j["verdict"], "violated") << j.dump(1);
  EXPECT_EQ(j["exit_code"], 1);
  ASSERT_EQ(j["constraints"].size(), 1u);
  const json& c = j["constraints"][0];
  EXPECT_EQ(c["name"], "regular");
  ASSERT_EQ(c["verdict"], "violated") << c.dump(1);
  ASSERT_TRUE(c.contains("witness")) << c.dump(1);
  ASSERT_TRUE(c.contains("witness_other")) << "a sign change needs two points: " << c.dump(1);
  const long double d1 = det_at(c["witness"], pose, t_lo, t_hi);
  const long double d2 = det_at(c["witness_other"], pose, t_lo, t_hi);
  EXPECT_TRUE((d1 < 0 && d2 > 0) || (d1 > 0 && d2 < 0))
      << "det(Jinv) = " << fmt(d1) << " and " << fmt(d2) << " have the same sign\n" << c.dump(1);
  // Far beyond the error of the long double evaluation (about 1e-19 here).
  EXPECT_GT(std::fabs(d1), 1e-17L) << fmt(d1);
  EXPECT_GT(std::fabs(d2), 1e-17L) << fmt(d2);
  EXPECT_TRUE(encloses(c["witness_value"], d1)) << fmt(d1) << " vs " << c["witness_value"].dump();
  EXPECT_TRUE(encloses(c["witness_other_value"], d2)) << fmt(d2) << " vs " << c["witness_other_value"].dump();
  if (!std::isnan(t0)) {
    const long double t1 = c["witness"]["T"].get<double>(), t2 = c["witness_other"]["T"].get<double>();
    EXPECT_LE(std::min(t1, t2), t0) << fmt(t1) << ", " << fmt(t2);
    EXPECT_GE(std::max(t1, t2), t0) << fmt(t1) << ", " << fmt(t2);
  }
}

// A spec on the nominal robot centred at the origin: the given time line and
// phi(T); `regular: detJ != 0`.
std::string nominal_spec(const std::string& time_line, const std::string& phi) {
  return "constants\n  phi_end = pi/6;\n  x = 0;  y = 0;\n  tol_joint = 0;\n" + time_line +
         "\nlet\n  phi = " + phi + ";\ninclude \"" + source_path("robots/planar_3rpr.ivm") +
         "\";\nconstraints\n  regular: detJ != 0;\nend\n";
}

const Pose kLinear{[](long double T) { return kPhiEnd * (2 * T - 1); }};

}  // namespace

// The independent model agrees with the closed form of the file header, and
// the determinant is odd about T = 0.5, zero there only, increasing in T.
TEST(SingularCrossingE2E, IndependentModelMatchesTheClosedForm) {
  for (int k = -100; k <= 100; ++k) {
    const long double phi = kPhiEnd * k / 100;
    EXPECT_NEAR(static_cast<double>(Rpr3::det(phi)), static_cast<double>(Rpr3::closed_form(phi)), 1e-16) << fmt(phi);
  }
  EXPECT_NEAR(static_cast<double>(Rpr3::det(kPhiEnd)), 0.3556137391369114, 1e-15);
  EXPECT_LE(std::fabs(Rpr3::det(0)), 1e-18L);
  long double prev = -1;
  for (int k = 0; k <= 10000; ++k) {
    const long double T = k / 10000.0L, d = Rpr3::det(kLinear.phi(T));
    EXPECT_GT(d, prev) << "not increasing at T = " << fmt(T);
    prev = d;
    if (k != 5000) {
      EXPECT_GT(std::fabs(d), 1e-6L) << fmt(T);
    }
    EXPECT_NEAR(static_cast<double>(d), static_cast<double>(-Rpr3::det(kLinear.phi(1 - T))), 1e-16);
  }
}

// (a) The bundled crossing file: violated on `regular`, exit 1, a sign change
// whose two points bracket T = 0.5.
TEST(SingularCrossingE2E, CrossingAtTheMiddleIsViolatedWithASignChange) {
  const json j = verify_json(source_path("trajectories/rpr3_singular_rotation.ivm"));
  expect_sign_change(j, kLinear, 0, 1, 0.5L);
}

// (b) A time range tightly around the crossing.
TEST(SingularCrossingE2E, TightRangeAroundTheCrossingIsViolated) {
  const json j = verify_json(write_temp("tight.ivm", nominal_spec("time T in [0.49999999, 0.50000001];", "phi_end*(2*T - 1)")));
  expect_sign_change(j, kLinear, 0.49999999L, 0.50000001L, 0.5L);
}

// (c) The crossing on a slice boundary inside the range (0.5 of [0, 1],
// [0.25, 0.75], [-0.5, 1.5], [0.375, 0.625]) or inside a slice ([0, 0.75]):
// violated with a sign change across it.
TEST(SingularCrossingE2E, CrossingOnASliceBoundaryIsViolated) {
  struct Range {
    const char* lo;
    const char* hi;
    long double l, h;
  };
  for (const Range& r : {Range{"0", "1", 0, 1}, Range{"0.25", "0.75", 0.25L, 0.75L}, Range{"-0.5", "1.5", -0.5L, 1.5L},
                         Range{"0.375", "0.625", 0.375L, 0.625L}, Range{"0", "0.75", 0, 0.75L}}) {
    SCOPED_TRACE(std::string("time T in [") + r.lo + ", " + r.hi + "]");
    const std::string line = std::string("time T in [") + r.lo + ", " + r.hi + "];";
    const json j = verify_json(write_temp("boundary.ivm", nominal_spec(line, "phi_end*(2*T - 1)")));
    expect_sign_change(j, kLinear, r.l, r.h, 0.5L);
  }
}

// (c) The crossing at the END of the time range: no sign change inside it;
// det(Jinv) is exactly 0 at T = 0.5, which only a certified zero can show.
// Violated (with a witness at the zero) or unknown; never safe.
TEST(SingularCrossingE2E, CrossingAtTheEndOfTheRangeIsNeverSafe) {
  for (const std::string line : {"time T in [0, 0.5];", "time T in [0.5, 1];"}) {
    SCOPED_TRACE(line);
    const json j = verify_json(write_temp("end.ivm", nominal_spec(line, "phi_end*(2*T - 1)")));
    EXPECT_NE(j["verdict"], "safe") << j.dump(1);
    EXPECT_NE(j["exit_code"], 0);
    ASSERT_EQ(j["constraints"].size(), 1u);
    const json& c = j["constraints"][0];
    if (c["verdict"] == "violated") {
      // Only the end T = 0.5 is a zero: a witness pair would need a sign
      // change, which the range does not hold.
      ASSERT_TRUE(c.contains("witness")) << c.dump(1);
      EXPECT_FALSE(c.contains("witness_other")) << c.dump(1);
      EXPECT_EQ(c["witness"]["T"].get<double>(), 0.5) << c.dump(1);
    } else {
      EXPECT_EQ(c["verdict"], "unknown") << c.dump(1);
      // The undecided range reaches the end at 0.5.
      bool at_half = false;
      for (const auto& u : c["unknown"]) at_half |= u[0].get<double>() <= 0.5 && 0.5 <= u[1].get<double>();
      EXPECT_TRUE(at_half) << c.dump(1);
    }
  }
}

// (d) The near miss: closest approach phi = 0.01 rad at T = 0.5, safe; the
// reported range encloses the true one (checked on a dense grid).
TEST(SingularCrossingE2E, NearMissIsSafe) {
  const json j = verify_json(source_path("trajectories/rpr3_near_singular_rotation.ivm"));
  EXPECT_EQ(j["verdict"], "safe") << j.dump(1);
  EXPECT_EQ(j["exit_code"], 0);
  const auto phi = [](long double T) { return 0.01L + (kPhiEnd - 0.01L) * (2 * T - 1) * (2 * T - 1); };
  long double lo = 1e300L, hi = -1e300L;
  for (int k = 0; k <= 20000; ++k) {
    const long double d = Rpr3::det(phi(k / 20000.0L));
    lo = std::min(lo, d), hi = std::max(hi, d);
  }
  EXPECT_NEAR(static_cast<double>(lo), 7.793806471071512e-3, 1e-15);  // at T = 0.5
  EXPECT_NEAR(static_cast<double>(hi), 0.3556137391369114, 1e-15);     // at T = 0 and 1
  ASSERT_EQ(j["constraints"].size(), 1u);
  const json& range = j["constraints"][0]["range"];
  ASSERT_TRUE(range.is_array() && range.size() == 2) << j.dump(1);
  EXPECT_LE(range[0].get<double>(), lo);
  EXPECT_GE(range[1].get<double>(), hi);
}

// (e) A crossing at an irrational time, T0 = sqrt(1/2), inside a box (not a
// bisection point): violated, the two points bracket T0.
TEST(SingularCrossingE2E, CrossingAtAnIrrationalTimeIsViolated) {
  const Pose pose{[](long double T) { return kPi / 3 * (T - std::sqrt(0.5L)); }};
  const json j = verify_json(write_temp("irrational.ivm", nominal_spec("time T in [0, 1];", "pi/3*(T - sqrt(0.5))")));
  expect_sign_change(j, pose, 0, 1, std::sqrt(0.5L));
}

// The tolerance variant: 12 joint errors of 1e-4 m and 2 control errors of
// 1e-5 m. For every admissible geometry det(Jinv) < 0 at T = 0 and > 0 at
// T = 1 (checked here on every corner of the error box, with the margin of the
// file header), so the crossing cannot be avoided: violated.
TEST(SingularCrossingE2E, CrossingWithTolerancesIsViolatedForEveryGeometry) {
  long double worst = 0;
  for (int bits = 0; bits < (1 << 14); ++bits) {
    Rpr3::Errors e{};
    for (int k = 0; k < 12; ++k) e[k] = (bits >> k & 1) ? 1e-4L : -1e-4L;
    const long double dx = (bits >> 12 & 1) ? 1e-5L : -1e-5L, dy = (bits >> 13 & 1) ? 1e-5L : -1e-5L;
    const long double d0 = Rpr3::det(-kPhiEnd, dx, dy, e), d1 = Rpr3::det(kPhiEnd, dx, dy, e);
    ASSERT_LT(d0, 0);
    ASSERT_GT(d1, 0);
    worst = std::max({worst, std::fabs(d0 - Rpr3::det(-kPhiEnd)), std::fabs(d1 - Rpr3::det(kPhiEnd))});
  }
  EXPECT_LT(worst, 5.6e-4L) << fmt(worst);  // the header's 5.570e-4 m
  const Pose pose{kLinear.phi, 1e-4L, 1e-5L, true};
  const json j = verify_json(source_path("trajectories/rpr3_singular_rotation_tolerance.ivm"));
  expect_sign_change(j, pose, 0, 1);
  // Both points near the singular pose: the zero of every geometry lies in
  // [0.49920, 0.50080] and a sign change is certified between close points.
  const json& c = j["constraints"][0];
  if (c.contains("witness_other")) {
    for (const json* w : {&c["witness"], &c["witness_other"]}) {
      const double T = (*w)["T"].get<double>();
      EXPECT_TRUE(0.49 < T && T < 0.51) << T;
    }
  }
}

// (f) The same verdicts and witnesses for every thread count.
TEST(SingularCrossingE2E, SameJsonForOneAndTwoThreads) {
  for (const std::string file : {"trajectories/rpr3_singular_rotation.ivm", "trajectories/rpr3_near_singular_rotation.ivm",
                                 "trajectories/rpr3_singular_rotation_tolerance.ivm"}) {
    SCOPED_TRACE(file);
    json a = verify_json(source_path(file), "--threads 1");
    json b = verify_json(source_path(file), "--threads 2");
    for (json* x : {&a, &b}) (*x)["stats"].erase("seconds");
    EXPECT_EQ(a, b) << a.dump(1) << "\n---\n" << b.dump(1);
  }
  const std::string path = write_temp("threads_irrational.ivm", nominal_spec("time T in [0, 1];", "pi/3*(T - sqrt(0.5))"));
  json a = verify_json(path, "--threads 1"), b = verify_json(path, "--threads 2");
  for (json* x : {&a, &b}) (*x)["stats"].erase("seconds");
  EXPECT_EQ(a, b) << a.dump(1) << "\n---\n" << b.dump(1);
}

// Synthetic cases without a robot: T - 0.5 is exactly 0 at T = 0.5 (a
// double), so a certified zero or a sign change must be found.
TEST(SingularCrossingE2E, SyntheticZeroAtTheMiddleIsViolated) {
  for (const std::string expr : {"det([[T - 0.5, 1], [0, 1]])", "(T - 0.5)*(1 + T)"}) {
    SCOPED_TRACE(expr);
    const json j = verify_json(write_temp("synthetic.ivm", "time T in [0, 1];\nconstraints\n  c: " + expr + " != 0;\n"));
    ASSERT_EQ(j["verdict"], "violated") << j.dump(1);
    EXPECT_EQ(j["exit_code"], 1);
    const json& c = j["constraints"][0];
    ASSERT_TRUE(c.contains("witness")) << c.dump(1);
    // Both expressions have the sign of T - 0.5 on [0, 1].
    const long double t1 = c["witness"]["T"].get<double>();
    EXPECT_TRUE(0 <= t1 && t1 <= 1) << fmt(t1);
    if (c.contains("witness_other")) {
      const long double t2 = c["witness_other"]["T"].get<double>();
      EXPECT_TRUE(0 <= t2 && t2 <= 1) << fmt(t2);
      EXPECT_LT(std::min(t1, t2), 0.5L);
      EXPECT_GT(std::max(t1, t2), 0.5L);
      EXPECT_TRUE(encloses(c["witness_value"], (t1 - 0.5L) * (expr[0] == '(' ? 1 + t1 : 1)));
      EXPECT_TRUE(encloses(c["witness_other_value"], (t2 - 0.5L) * (expr[0] == '(' ? 1 + t2 : 1)));
    } else {
      EXPECT_EQ(t1, 0.5L) << "a certified zero of T - 0.5 is at T = 0.5: " << c.dump(1);
    }
  }
}
