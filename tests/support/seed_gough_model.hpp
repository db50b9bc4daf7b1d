// An independent long double model of the seed Gough platform
// (robots/seed_gough_geometry.ivm, gough_kinematics.ivm, gough_jacobian.ivm):
// the spec files are not read, only their documented geometry. A witness of
// `ivmotion verify` (its JSON point: the 36 joint errors by name) is re-checked
// on it: the leg lengths and det(Jinv). Used by tests/test_verify_e2e.cpp.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <string>

namespace ivm::test::gough {

class SeedGough {
 public:
  using V3 = std::array<long double, 3>;
  static constexpr long double kPi = 3.141592653589793238462643383279503L;

  // Platform centre and z-x-z Euler angles, and the 36 joint errors (by name).
  SeedGough(const V3& centre, long double psi, long double theta, long double phi,
            const nlohmann::json& point);

  // Leg i (0-based): L = C + R B - A, its length.
  V3 leg(int i) const;
  long double length(int i) const;
  // det of the inverse Jacobian, rows [u, (R B) x u], u = L / |L|
  // (Gaussian elimination with partial pivoting).
  long double det_jinv() const;

 private:
  static long double err(const nlohmann::json& point, const std::string& name);
  static std::array<V3, 3> mul(const std::array<V3, 3>& x, const std::array<V3, 3>& y);
  V3 apply(const V3& v) const;
  V3 c_;
  std::array<V3, 3> rot_{};
  std::array<V3, 6> a_{}, b_{};
};

}  // namespace ivm::test::gough
