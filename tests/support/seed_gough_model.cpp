// The long double model of the seed Gough platform: see seed_gough_model.hpp.
#include "support/seed_gough_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>

namespace ivm::test::gough {

using json = nlohmann::json;

SeedGough::SeedGough(const V3& centre, long double psi, long double theta, long double phi, const json& point)
    : c_(centre) {
  const auto rz = [](long double a) {
    return std::array<V3, 3>{V3{std::cos(a), -std::sin(a), 0}, V3{std::sin(a), std::cos(a), 0}, V3{0, 0, 1}};
  };
  const auto rx = [](long double a) {
    return std::array<V3, 3>{V3{1, 0, 0}, V3{0, std::cos(a), -std::sin(a)}, V3{0, std::sin(a), std::cos(a)}};
  };
  rot_ = mul(mul(rz(psi), rx(theta)), rz(phi));
  static const long double base_deg[6] = {-15, 15, 105, 135, 225, 255};
  static const long double plat_deg[6] = {-10, 10, 110, 130, 230, 250};
  for (int i = 0; i < 6; ++i) {
    const std::string k = std::to_string(i + 1);
    const long double ab = base_deg[i] * kPi / 180, pb = plat_deg[i] * kPi / 180;
    a_[i] = {0.5L * std::cos(ab) + err(point, "ea" + k + "x"), 0.5L * std::sin(ab) + err(point, "ea" + k + "y"),
             err(point, "ea" + k + "z")};
    b_[i] = {0.3L * std::cos(pb) + err(point, "eb" + k + "x"), 0.3L * std::sin(pb) + err(point, "eb" + k + "y"),
             err(point, "eb" + k + "z")};
  }
}

SeedGough::V3 SeedGough::leg(int i) const {
  const V3 rb = apply(b_[i]);
  return {c_[0] + rb[0] - a_[i][0], c_[1] + rb[1] - a_[i][1], c_[2] + rb[2] - a_[i][2]};
}
long double SeedGough::length(int i) const {
  const V3 l = leg(i);
  return std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
}

long double SeedGough::det_jinv() const {
  long double m[6][6];
  for (int i = 0; i < 6; ++i) {
    const V3 l = leg(i), rb = apply(b_[i]);
    const long double n = length(i);
    const V3 u{l[0] / n, l[1] / n, l[2] / n};
    const V3 w{rb[1] * u[2] - rb[2] * u[1], rb[2] * u[0] - rb[0] * u[2], rb[0] * u[1] - rb[1] * u[0]};
    for (int j = 0; j < 3; ++j) m[i][j] = u[j], m[i][j + 3] = w[j];
  }
  long double det = 1;
  for (int col = 0; col < 6; ++col) {
    int piv = col;
    for (int r = col + 1; r < 6; ++r)
      if (std::fabs(m[r][col]) > std::fabs(m[piv][col])) piv = r;
    if (m[piv][col] == 0) return 0;
    if (piv != col) {
      for (int j = 0; j < 6; ++j) std::swap(m[piv][j], m[col][j]);
      det = -det;
    }
    det *= m[col][col];
    for (int r = col + 1; r < 6; ++r) {
      const long double f = m[r][col] / m[col][col];
      for (int j = col; j < 6; ++j) m[r][j] -= f * m[col][j];
    }
  }
  return det;
}

long double SeedGough::err(const json& point, const std::string& name) {
  EXPECT_TRUE(point.contains(name)) << name;
  return point.contains(name) ? point[name].get<double>() : 0.0L;
}

std::array<SeedGough::V3, 3> SeedGough::mul(const std::array<V3, 3>& x, const std::array<V3, 3>& y) {
  std::array<V3, 3> r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += x[i][k] * y[k][j];
  return r;
}

SeedGough::V3 SeedGough::apply(const V3& v) const {
  V3 r{};
  for (int i = 0; i < 3; ++i) r[i] = rot_[i][0] * v[0] + rot_[i][1] * v[1] + rot_[i][2] * v[2];
  return r;
}

}  // namespace ivm::test::gough
