// Robot models (robots/*.ivm) and trajectories (trajectories/*.ivm) written in the spec
// language: they compile, and their inverse kinematics and inverse Jacobian agree with
// public reference numbers (ROBOTS.md) and with independent double computations.
#include "core/dag.hpp"
#include "core/problem.hpp"
#include "parser/spec.hpp"
#include "support/mpfr_real.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace {

using ivm::Interval;
using ivm::Problem;
using Vec3 = std::array<double, 3>;

struct Geometry {
  std::array<Vec3, 6> a, b;
};

// Independent copies of the numbers (ROBOTS.md); the .ivm files must agree with them.
Geometry nategh() {
  return {{{{305.4001, 111.1565, 0}, {-56.4357, 320.0625, 0}, {-248.9644, 208.9060, 0},
            {-248.9644, -208.9060, 0}, {-56.4357, -320.0625, 0}, {305.4001, -111.1565, 0}}},
          {{{92.1597, 84.4488, 0}, {27.055, 122.037, 0}, {-119.2146, 37.58822, 0},
            {-119.2146, -37.5882, 0}, {27.055, -122.037, 0}, {92.1597, -84.4488, 0}}}};
}
Geometry seed() {
  const double pi = std::acos(-1.0);
  const std::array<double, 6> ta{-15, 15, 105, 135, 225, 255}, tb{-10, 10, 110, 130, 230, 250};
  Geometry g;
  for (int i = 0; i < 6; ++i) {
    g.a[i] = {0.5 * std::cos(ta[i] * pi / 180), 0.5 * std::sin(ta[i] * pi / 180), 0};
    g.b[i] = {0.3 * std::cos(tb[i] * pi / 180), 0.3 * std::sin(tb[i] * pi / 180), 0};
  }
  return g;
}

// The same geometries as reals at 256 bits, from the decimals the robot
// files write (the seed's from 0.5 cos(k pi/180), as its file computes them):
// the references an enclosure must contain.
using ivm::test::Real;
template <class R>
using Vec3Of = std::array<R, 3>;
template <class R>
struct GeometryOf {
  std::array<Vec3Of<R>, 6> a, b;
};
using RealGeometry = GeometryOf<Real>;

RealGeometry real_geometry(const std::array<std::array<const char*, 3>, 6>& a,
                           const std::array<std::array<const char*, 3>, 6>& b) {
  RealGeometry g;
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 3; ++k) {
      g.a[i][k] = Real(std::string(a[i][k]));
      g.b[i][k] = Real(std::string(b[i][k]));
    }
  return g;
}
RealGeometry linuxcnc_real() {
  return real_geometry({{{"-22.95", "13.25", "0"}, {"22.95", "13.25", "0"}, {"22.95", "13.25", "0"},
                         {"0", "-26.5", "0"}, {"0", "-26.5", "0"}, {"-22.95", "13.25", "0"}}},
                       {{{"-1", "11.5", "0"}, {"1", "11.5", "0"}, {"10.459", "-4.884", "0"},
                         {"9.459", "-6.616", "0"}, {"-9.459", "-6.616", "0"}, {"-10.459", "-4.884", "0"}}});
}
RealGeometry nategh_real() {
  return real_geometry(
      {{{"305.4001", "111.1565", "0"}, {"-56.4357", "320.0625", "0"}, {"-248.9644", "208.9060", "0"},
        {"-248.9644", "-208.9060", "0"}, {"-56.4357", "-320.0625", "0"}, {"305.4001", "-111.1565", "0"}}},
      {{{"92.1597", "84.4488", "0"}, {"27.055", "122.037", "0"}, {"-119.2146", "37.58822", "0"},
        {"-119.2146", "-37.5882", "0"}, {"27.055", "-122.037", "0"}, {"92.1597", "-84.4488", "0"}}});
}
RealGeometry seed_real() {
  const std::array<int, 6> ta{-15, 15, 105, 135, 225, 255}, tb{-10, 10, 110, 130, 230, 250};
  const Real deg = Real::pi() / Real(180.0);
  RealGeometry g;
  for (int i = 0; i < 6; ++i) {
    g.a[i] = {Real(0.5) * cos(Real(ta[i]) * deg), Real(0.5) * sin(Real(ta[i]) * deg), Real(0.0)};
    g.b[i] = {Real("0.3") * cos(Real(tb[i]) * deg), Real("0.3") * sin(Real(tb[i]) * deg), Real(0.0)};
  }
  return g;
}

template <class R>
Vec3Of<R> cross(const Vec3Of<R>& u, const Vec3Of<R>& v) {
  return {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
}

// Leg lengths and Jinv rows [u_i, b_i x u_i] at C = (0, 0, z), identity orientation.
template <class R>
void nominal_legs(const GeometryOf<R>& g, const R& z, std::array<R, 6>& rho, std::array<std::array<R, 6>, 6>& jinv) {
  using std::sqrt;
  for (int i = 0; i < 6; ++i) {
    Vec3Of<R> L{g.b[i][0] - g.a[i][0], g.b[i][1] - g.a[i][1], z + g.b[i][2] - g.a[i][2]};
    rho[i] = sqrt(L[0] * L[0] + L[1] * L[1] + L[2] * L[2]);
    Vec3Of<R> u{L[0] / rho[i], L[1] / rho[i], L[2] / rho[i]};
    Vec3Of<R> m = cross(g.b[i], u);
    jinv[i] = {u[0], u[1], u[2], m[0], m[1], m[2]};
  }
}

template <class R>
R det6(std::array<std::array<R, 6>, 6> m) {
  using std::fabs;
  R d = R(1.0);
  for (int k = 0; k < 6; ++k) {
    int p = k;
    for (int i = k + 1; i < 6; ++i)
      if (fabs(m[i][k]) > fabs(m[p][k])) p = i;
    if (p != k) { std::swap(m[p], m[k]); d = -d; }
    d = d * m[k][k];
    for (int i = k + 1; i < 6; ++i) {
      R f = m[i][k] / m[k][k];
      for (int j = k; j < 6; ++j) m[i][j] = m[i][j] - f * m[k][j];
    }
  }
  return d;
}

// Compiles `text` as if it were the file robots/NAME (includes resolve in robots/).
Problem compile_in_robots(const std::string& text, const std::string& name) {
  const std::string path = ivm::test::source_path("robots/" + name);
  try {
    return ivm::compile_spec(text, path);
  } catch (const ivm::SpecError& e) {
    ADD_FAILURE() << e.format();
    throw;
  }
}

// Enclosures of the constraint expressions over `box`.
std::map<std::string, Interval> evaluate(const Problem& p, const ivm::Box& box) {
  ivm::Workspace ws(p.dag);
  ivm::forward(p.dag, box, ws);
  std::map<std::string, Interval> out;
  for (const auto& c : p.constraints) out[c.name] = ws.values[c.expr];
  return out;
}

// A spec at C = (0, 0, pz), zero orientation, tolerance tol, with Jinv entries and
// det(Jinv) exposed as constraints J<i><j> and detJ_nz.
std::string home_spec(const std::string& robot, const std::string& pz, const std::string& tol) {
  std::string s = "constants\n  px = 0;  py = 0;  psi = 0;  theta = 0;  phi = 0;\n";
  s += "include \"" + robot + "_geometry.ivm\";\n";
  s += "constants\n  pz = " + pz + ";\n  tol_joint = " + tol +
       ";\n  rho_min = 0;\n  rho_max = 1e9;\n";
  s += "include \"gough_kinematics.ivm\";\ninclude \"gough_legs.ivm\";\n"
       "include \"gough_jacobian.ivm\";\nconstraints\n";
  for (int i = 1; i <= 6; ++i)
    for (int j = 1; j <= 6; ++j)
      s += "  J" + std::to_string(i) + std::to_string(j) + ": Jinv[" + std::to_string(i) + ", " +
           std::to_string(j) + "] in [-1e9, 1e9];\n";
  s += "  detJ_nz: detJ != 0;\nend\n";
  return s;
}

// The enclosures of the legs, of every entry of Jinv and of det(Jinv) at the
// home pose contain the 256-bit reference, and are narrow.
void check_jacobian_at_home(const Problem& p, const RealGeometry& g, const Real& z) {
  std::array<Real, 6> rho;
  std::array<std::array<Real, 6>, 6> jinv;
  nominal_legs(g, z, rho, jinv);
  auto v = evaluate(p, p.domain());
  for (int i = 0; i < 6; ++i) {
    const Interval leg = v["leg" + std::to_string(i + 1)];
    EXPECT_TRUE(ivm::test::contained(leg, rho[i])) << "leg" << i + 1 << " " << ivm::format_interval(leg);
    EXPECT_LE(leg.hi() - leg.lo(), 1e-9 * rho[i].nearest()) << "leg" << i + 1;
    for (int j = 0; j < 6; ++j) {
      const Interval e = v["J" + std::to_string(i + 1) + std::to_string(j + 1)];
      const double scale = std::max(1.0, std::fabs(jinv[i][j].nearest()));
      EXPECT_TRUE(ivm::test::contained(e, jinv[i][j]))
          << "Jinv[" << i + 1 << "," << j + 1 << "] " << ivm::format_interval(e) << " misses " << jinv[i][j].nearest();
      EXPECT_LE(e.hi() - e.lo(), 1e-9 * scale) << "Jinv[" << i + 1 << "," << j + 1 << "]";
    }
  }
  const Real d = det6(jinv);
  const Interval dj = v["detJ_nz"];
  ASSERT_FALSE(dj.is_empty());
  EXPECT_TRUE(std::isfinite(dj.lo()) && std::isfinite(dj.hi())) << "det(Jinv) not enclosed";
  EXPECT_FALSE(dj.lo() <= 0 && dj.hi() >= 0) << "det(Jinv) enclosure contains 0";
  EXPECT_TRUE(ivm::test::contained(dj, d)) << ivm::format_interval(dj) << " misses " << d.nearest();
  EXPECT_LE(dj.hi() - dj.lo(), 1e-6 * std::fabs(d.nearest()));
}

TEST(Robots, LinuxcncHomeLegLengths) {
  Problem p = compile_in_robots(home_spec("linuxcnc_hexapod", "20", "0"), "home_linuxcnc.ivm");
  auto v = evaluate(p, p.domain());
  for (int i = 1; i <= 6; ++i) {
    const Interval leg = v["leg" + std::to_string(i)];
    // ROBOTS.md: every leg is 29.7466 at home; the lengths lie within 29.7464..29.7467,
    // as 4-decimal roundings (the exact lengths are 29.7463634 .. 29.7467147).
    EXPECT_GE(leg.lo(), 29.74635) << "leg" << i;
    EXPECT_LE(leg.hi(), 29.74675) << "leg" << i;
    EXPECT_LT(leg.hi() - leg.lo(), 1e-9) << "leg" << i;
  }
}

TEST(Robots, LinuxcncHomeJacobian) {
  Problem p = compile_in_robots(home_spec("linuxcnc_hexapod", "20", "0"), "home_linuxcnc.ivm");
  check_jacobian_at_home(p, linuxcnc_real(), Real(20.0));
}

TEST(Robots, SeedHomeJacobian) {
  Problem p = compile_in_robots(home_spec("seed_gough", "0.7", "0"), "home_seed.ivm");
  check_jacobian_at_home(p, seed_real(), Real("0.7"));
}

TEST(Robots, NateghNominalLegLength) {
  // The nominal pose: zero orientation, z such that leg 1 is 604.8652 (ROBOTS.md).
  const Geometry g = nategh();
  const double dx = g.b[0][0] - g.a[0][0], dy = g.b[0][1] - g.a[0][1];
  const double z = std::sqrt(604.8652 * 604.8652 - dx * dx - dy * dy);
  EXPECT_NEAR(z, 565.4, 0.01);
  Problem p = compile_in_robots(home_spec("nategh_agheli", "home_z", "0"), "home_nategh.ivm");
  auto v = evaluate(p, p.domain());
  for (int i = 1; i <= 6; ++i) {
    const Interval leg = v["leg" + std::to_string(i)];
    EXPECT_NEAR(leg.lo(), 604.8652, 1e-4) << "leg" << i;  // table rounding: 2.5e-5
    EXPECT_NEAR(leg.hi(), 604.8652, 1e-4) << "leg" << i;
  }
  EXPECT_LE(v["leg1"].lo(), 604.8652);
  EXPECT_GE(v["leg1"].hi(), 604.8652);
  // home_z as the geometry file defines it, from leg 1's nominal length.
  const RealGeometry r = nategh_real();
  const Real rx = r.b[0][0] - r.a[0][0], ry = r.b[0][1] - r.a[0][1], nominal("604.8652");
  check_jacobian_at_home(p, r, sqrt(nominal * nominal - rx * rx - ry * ry));
}

TEST(Robots, NateghTolerancesCoverMeasuredMachine) {
  // The robot file's own tolerance (+-5 mm): the measured machine's leg lengths at the
  // nominal pose (ROBOTS.md) must lie in the model's enclosure there.
  Problem p = compile_in_robots(
      "constants\n  px = 0;  py = 0;  pz = 565.3999829674;  psi = 0;  theta = 0;  phi = 0;\n"
      "include \"nategh_agheli.ivm\";\nend\n",
      "measured_nategh.ivm");
  EXPECT_EQ(p.vars.size(), 37u);  // T and 36 joint-centre errors
  auto v = evaluate(p, p.domain());
  const std::array<double, 6> measured{604.4299, 607.2473, 600.4441, 605.9031, 604.5251, 600.0616};
  for (int i = 0; i < 6; ++i) {
    const Interval leg = v["leg" + std::to_string(i + 1)];
    EXPECT_LE(leg.lo(), measured[i]) << "leg" << i + 1;
    EXPECT_GE(leg.hi(), measured[i]) << "leg" << i + 1;
    EXPECT_LT(leg.hi() - leg.lo(), 40.0) << "leg" << i + 1;
  }
}

// Pose heights at which to compile each robot entry file.
const std::map<std::string, std::string>& robot_heights() {
  static const std::map<std::string, std::string> m{
      {"seed_gough", "0.7"}, {"linuxcnc_hexapod", "20"}, {"nategh_agheli", "565.4"},
      {"nategh_agheli_calibrated", "565.4"}};
  return m;
}

// The geometry file of an entry file (a calibrated model shares its machine's).
std::string geometry_of(const std::string& robot) {
  const std::string machine = robot == "nategh_agheli_calibrated" ? "nategh_agheli" : robot;
  return machine + "_geometry";
}

TEST(Robots, EveryRobotFileCompiles) {
  namespace fs = std::filesystem;
  std::set<std::string> seen;
  for (const auto& entry : fs::directory_iterator(ivm::test::source_path("robots"))) {
    if (entry.path().extension() != ".ivm") continue;
    const std::string stem = entry.path().stem().string();
    seen.insert(stem);
    if (stem.rfind("gough_", 0) == 0) continue;  // generic parts, used below
    if (stem == "planar_3rpr") continue;         // not a Gough platform: tests/test_singular_crossing_e2e.cpp
    if (stem.size() > 7 && stem.substr(stem.size() - 7) == "_common") continue;  // shared by entry files
    if (stem.size() > 8 && stem.substr(stem.size() - 8) == "_machine") continue;  // tests/test_gcode_machine.cpp
    const std::string robot =
        stem.size() > 9 && stem.substr(stem.size() - 9) == "_geometry" ? stem.substr(0, stem.size() - 9)
                                                                        : stem;
    ASSERT_TRUE(robot_heights().count(robot)) << "unknown robot file " << stem;
  }
  for (const auto& [robot, pz] : robot_heights()) {
    SCOPED_TRACE(robot);
    EXPECT_TRUE(seen.count(robot) && seen.count(geometry_of(robot))) << robot;
    const std::string pose = "constants\n  px = 0;  py = 0;  pz = " + pz +
                             ";  psi = 0;  theta = 0;  phi = 0;\n";
    // The entry file alone: 6 leg constraints, 36 uncertain errors and T.
    Problem legs = compile_in_robots(pose + "include \"" + robot + ".ivm\";\nend\n", "w.ivm");
    EXPECT_EQ(legs.constraints.size(), 6u);
    EXPECT_EQ(legs.vars.size(), 37u);
    // With every optional part.
    Problem full = compile_in_robots(pose + "include \"" + robot + ".ivm\";\n"
                                     "include \"gough_joints.ivm\";\n"
                                     "include \"gough_jacobian.ivm\";\n"
                                     "include \"gough_singularity.ivm\";\nend\n",
                                     "w.ivm");
    EXPECT_EQ(full.constraints.size(), 6u + 12u + 2u);
    // At the home pose every constraint holds with this robot's own tolerances.
    auto v = evaluate(full, full.domain());
    // Nategh-Agheli's +-5 mm on 36 coordinates is too wide for one box to enclose
    // det(Jinv) away from 0 (a verifier must split); the other robots' tolerances are not.
    const bool wide = robot == "nategh_agheli";
    for (const auto& c : full.constraints) {
      const Interval e = v[c.name];
      EXPECT_FALSE(e.is_empty()) << c.name;
      if (!wide || c.name.rfind("leg", 0) == 0 || c.name.rfind("joint", 0) == 0) {
        EXPECT_TRUE(std::isfinite(e.lo()) && std::isfinite(e.hi())) << c.name;
      }
    }
    if (!wide) {
      EXPECT_FALSE(v["regular"].lo() <= 0 && v["regular"].hi() >= 0) << "det(Jinv) at home";
    }
    for (int i = 1; i <= 6; ++i) {
      // cos of the joint angles at home: 1 up to the tolerances
      EXPECT_GT(v["joint_base" + std::to_string(i)].lo(), wide ? 0.9 : 0.999);
      EXPECT_GT(v["joint_platform" + std::to_string(i)].lo(), wide ? 0.9 : 0.999);
      EXPECT_GE(v["joint_base" + std::to_string(i)].hi(), 1.0);  // exactly 1 is possible
    }
  }
}

TEST(Trajectories, EveryTrajectoryFileCompiles) {
  namespace fs = std::filesystem;
  int count = 0;
  for (const auto& entry : fs::directory_iterator(ivm::test::source_path("trajectories"))) {
    if (entry.path().extension() != ".ivm") continue;
    // The planar 3-RPR files (3 legs, one `regular` constraint) are checked by
    // tests/test_singular_crossing_e2e.cpp.
    if (entry.path().stem().string().rfind("rpr3_", 0) == 0) continue;
    SCOPED_TRACE(entry.path().string());
    ++count;
    Problem p;
    try {
      p = ivm::compile_spec_file(entry.path().string());
    } catch (const ivm::SpecError& e) {
      ADD_FAILURE() << e.format();
      continue;
    }
    EXPECT_GE(p.constraints.size(), 6u);
    // 3 control errors + 36 joint tolerances (+ a free phi and its two
    // hidden time derivatives) + T
    const std::size_t free = p.find_var("phi") >= 0 ? 3 : 0;
    EXPECT_EQ(p.vars.size(), 40u + free);
    auto v = evaluate(p, p.domain());
    for (int i = 1; i <= 6; ++i) EXPECT_FALSE(v["leg" + std::to_string(i)].is_empty());
  }
  EXPECT_GE(count, 10);
}

// The numbers quoted in trajectories/seed_circle*.ivm, at the points where they occur.
TEST(Trajectories, SeedCircleExtremesAtTheirWitnesses) {
  Problem p = ivm::compile_spec_file(ivm::test::source_path("trajectories/seed_circle.ivm"));
  ASSERT_EQ(p.vars.size(), 40u);  // 39 uncertain ranges and T
  const Geometry g = seed();
  const double pi = std::acos(-1.0), Rc = 0.1, zc = 0.7, tol_d = 1e-5, tol_j = 1e-4;
  for (int leg = 0; leg < 6; ++leg) {
    SCOPED_TRACE(leg + 1);
    const double wx = g.b[leg][0] - g.a[leg][0], wy = g.b[leg][1] - g.a[leg][1];
    const double sx = wx > 0 ? 1 : -1, sy = wy > 0 ? 1 : -1;
    for (int worst = 0; worst < 2; ++worst) {
      // Errors 0 (nominal), or at the corner pushing leg `leg` outwards.
      ivm::Box box(p.vars.size(), Interval(0.0));
      const double s = tol_d + 2 * tol_j;
      const double ex = worst ? sx * s : 0, ey = worst ? sy * s : 0;
      const double T = std::atan2(wy + ey, wx + ex) / (2 * pi);
      auto set = [&](const std::string& name, double value) {
        const int k = p.find_var(name);
        ASSERT_GE(k, 0) << name;
        box[k] = Interval(value);
      };
      set("T", T < 0 ? T + 1 : T);
      if (worst) {
        const std::string n = std::to_string(leg + 1);
        set("dx", sx * tol_d); set("dy", sy * tol_d); set("dz", tol_d);
        set("ea" + n + "x", -sx * tol_j); set("ea" + n + "y", -sy * tol_j); set("ea" + n + "z", -tol_j);
        set("eb" + n + "x", sx * tol_j); set("eb" + n + "y", sy * tol_j); set("eb" + n + "z", tol_j);
      }
      const double zz = zc + (worst ? s : 0);
      const double expected = std::sqrt(std::pow(Rc + std::hypot(wx + ex, wy + ey), 2) + zz * zz);
      const Interval r = evaluate(p, box)["leg" + std::to_string(leg + 1)];
      EXPECT_NEAR(r.mid(), expected, 1e-12);
      EXPECT_LT(r.hi() - r.lo(), 1e-12);
      if (worst && (leg == 3 || leg == 4)) {
        // the largest leg length over the circle and the tolerances (10 digits)
        EXPECT_NEAR(expected, 0.7630077829, 1e-10);
        EXPECT_GT(r.lo(), 0.763006783);  // rho_max of seed_circle_tight_violated.ivm
        EXPECT_LT(r.hi(), 0.763008783);  // rho_max of seed_circle_tight.ivm
      }
      if (!worst) {
        EXPECT_NEAR(expected, 0.7626980860, 1e-10);
      }
      if (worst) {
        EXPECT_GT(r.lo(), 0.76285);  // seed_circle_tolerance.ivm: violated at the corner
      } else {
        EXPECT_LT(r.hi(), 0.76285);  // ... but not by the nominal robot
      }
    }
  }
}

}  // namespace
