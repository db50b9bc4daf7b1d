// The machine files of robots/*_machine.ivm in closed form, independently of
// the spec language: geometry (the numbers of ROBOTS.md), the pose of program
// coordinates (genhexkins: R = Rz(C) Ry(B) Rx(A), the platform centre
// machine_tool_length above the controlled point along R z) and the leg
// lengths. Double arithmetic: a reference for point checks and dense samples.
#pragma once

#include <array>
#include <cmath>
#include <string>

namespace ivm::test {

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<Vec3, 3>;

struct MachineModel {
  std::string file;             // robots/NAME_machine.ivm
  std::array<Vec3, 6> a, b;     // joint centres (robot unit)
  double unit_per_mm = 1;       // robot length unit per mm
  double tool_length_mm = 0;    // machine_tool_length
  Vec3 origin{};                // machine_origin (robot unit)
  double rho_min = 0, rho_max = 0;
  double rapid_feed = 0, rapid_rotary_feed = 0;  // mm/min, deg/min
  double tool_1 = 0, g55_z = 0;  // machine_tool_table_1, machine_g55_z (mm), when given
  // The widest a leg's length can move off its nominal value under the
  // machine's tolerances (36 joint errors and 3 control errors, robot unit):
  // a nominal sample farther than this beyond a bound is a certain violation.
  double tolerance_reach = 0;
};

inline double deg(double d) { return d * std::acos(-1.0) / 180; }

inline MachineModel seed_machine() {
  MachineModel m;
  m.file = "robots/seed_gough_machine.ivm";
  const std::array<double, 6> ta{-15, 15, 105, 135, 225, 255}, tb{-10, 10, 110, 130, 230, 250};
  for (int i = 0; i < 6; ++i) {
    m.a[i] = {0.5 * std::cos(deg(ta[i])), 0.5 * std::sin(deg(ta[i])), 0};
    m.b[i] = {0.3 * std::cos(deg(tb[i])), 0.3 * std::sin(deg(tb[i])), 0};
  }
  m.unit_per_mm = 1e-3;
  m.tool_length_mm = 100;
  m.origin = {0, 0, 0.6};
  m.rho_min = 0.55, m.rho_max = 0.95;
  m.rapid_feed = 3000, m.rapid_rotary_feed = 1800;
  m.tool_1 = 50, m.g55_z = 100;
  m.tolerance_reach = 2 * std::sqrt(3.0) * 1e-4 + std::sqrt(3.0) * 1e-5;
  return m;
}

inline MachineModel linuxcnc_machine() {
  MachineModel m;
  m.file = "robots/linuxcnc_hexapod_machine.ivm";
  m.a = {{{-22.95, 13.25, 0}, {22.95, 13.25, 0}, {22.95, 13.25, 0}, {0, -26.5, 0}, {0, -26.5, 0}, {-22.95, 13.25, 0}}};
  m.b = {{{-1, 11.5, 0}, {1, 11.5, 0}, {10.459, -4.884, 0}, {9.459, -6.616, 0}, {-9.459, -6.616, 0}, {-10.459, -4.884, 0}}};
  m.unit_per_mm = 1 / 25.4;
  m.tool_length_mm = 101.6;
  m.origin = {0, 0, 20 - 101.6 / 25.4};
  m.rho_min = 25, m.rho_max = 35;
  m.rapid_feed = 2540, m.rapid_rotary_feed = 1800;
  m.tool_1 = 25.4;
  m.tolerance_reach = 2 * std::sqrt(3.0) * 1e-3 + std::sqrt(3.0) * 4e-4;
  return m;
}

inline MachineModel nategh_machine(bool calibrated) {
  MachineModel m;
  m.file = calibrated ? "robots/nategh_agheli_calibrated_machine.ivm" : "robots/nategh_agheli_machine.ivm";
  m.a = {{{305.4001, 111.1565, 0}, {-56.4357, 320.0625, 0}, {-248.9644, 208.9060, 0},
          {-248.9644, -208.9060, 0}, {-56.4357, -320.0625, 0}, {305.4001, -111.1565, 0}}};
  m.b = {{{92.1597, 84.4488, 0}, {27.055, 122.037, 0}, {-119.2146, 37.58822, 0},
          {-119.2146, -37.5882, 0}, {27.055, -122.037, 0}, {92.1597, -84.4488, 0}}};
  m.unit_per_mm = 1;
  m.tool_length_mm = 150;
  m.origin = {0, 0, 565.4 - 150};
  m.rho_min = 500, m.rho_max = 700;
  m.rapid_feed = 5000, m.rapid_rotary_feed = 1800;
  const double tol = calibrated ? 0.05 : 5;
  m.tolerance_reach = 2 * std::sqrt(3.0) * tol + std::sqrt(3.0) * 0.01;
  return m;
}

inline Mat3 mul(const Mat3& p, const Mat3& q) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += p[i][k] * q[k][j];
  return r;
}

// R = Rz(c) Ry(b) Rx(a), angles in degrees.
inline Mat3 genhex_rotation(double a_deg, double b_deg, double c_deg) {
  const double a = deg(a_deg), b = deg(b_deg), c = deg(c_deg);
  const Mat3 rx{{{1, 0, 0}, {0, std::cos(a), -std::sin(a)}, {0, std::sin(a), std::cos(a)}}};
  const Mat3 ry{{{std::cos(b), 0, std::sin(b)}, {0, 1, 0}, {-std::sin(b), 0, std::cos(b)}}};
  const Mat3 rz{{{std::cos(c), -std::sin(c), 0}, {std::sin(c), std::cos(c), 0}, {0, 0, 1}}};
  return mul(rz, mul(ry, rx));
}

// Nominal leg lengths (no tolerance, no control error) for program
// coordinates g (mm, machine frame) and A B C (degrees).
inline std::array<double, 6> machine_legs(const MachineModel& m, const Vec3& g, const Vec3& abc) {
  const Mat3 r = genhex_rotation(abc[0], abc[1], abc[2]);
  Vec3 c{};
  for (int k = 0; k < 3; ++k) c[k] = m.origin[k] + g[k] * m.unit_per_mm + r[k][2] * m.tool_length_mm * m.unit_per_mm;
  std::array<double, 6> rho{};
  for (int i = 0; i < 6; ++i) {
    double s = 0;
    for (int k = 0; k < 3; ++k) {
      const double l = c[k] + r[k][0] * m.b[i][0] + r[k][1] * m.b[i][1] + r[k][2] * m.b[i][2] - m.a[i][k];
      s += l * l;
    }
    rho[i] = std::sqrt(s);
  }
  return rho;
}

}  // namespace ivm::test
