// The reader's arcs against LinuxCNC's motion planner: the sweep and the
// path of every arc against posemath's pmCircleInit and pmCirclePoint (the
// library LinuxCNC's planner runs them with, libposemath.so.0 of package
// linuxcnc-uspace, loaded at run time), above all at the edges of its rules:
// an end within CART_FUZZ of the start (a full turn), a hair behind the
// start (2 pi minus the hair), a hair ahead (a tiny arc, not a full turn),
// spirals; and the duration of inverse-time arcs against the feed rs274
// sets and the planner's length.
#include "gcode/reader.hpp"
#include "support/mpfr_reference.hpp"
#include "support/rs274_oracle.hpp"
#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

using namespace ivm::gcode;

namespace {

// posemath's types, as its header declares them (C layout).
struct PmCartesian {
  double x, y, z;
};
struct PmCircle {
  PmCartesian center, normal, rTan, rPerp, rHelix;
  double radius, angle, spiral;
};
using CircleInit = int (*)(PmCircle*, const PmCartesian*, const PmCartesian*, const PmCartesian*, const PmCartesian*,
                           int);
using CirclePoint = int (*)(const PmCircle*, double, PmCartesian*);

struct Posemath {
  CircleInit init = nullptr;
  CirclePoint point = nullptr;
};

// The library, or nothing (then the test fails saying what to install).
const Posemath* posemath() {
  static const Posemath pm = [] {
    Posemath p;
    void* lib = ::dlopen("libposemath.so.0", RTLD_NOW);
    if (!lib) lib = ::dlopen("/usr/lib/libposemath.so.0", RTLD_NOW);
    if (!lib) return p;
    p.init = reinterpret_cast<CircleInit>(::dlsym(lib, "pmCircleInit"));
    p.point = reinterpret_cast<CirclePoint>(::dlsym(lib, "pmCirclePoint"));
    return p;
  }();
  return pm.init && pm.point ? &pm : nullptr;
}

#define REQUIRE_POSEMATH()                                                                      \
  do {                                                                                          \
    if (!posemath())                                                                            \
      FAIL() << "libposemath.so.0 (LinuxCNC's posemath, package linuxcnc-uspace) is not found: " \
                "run scripts/test.sh, which installs it";                                       \
  } while (0)

PmCartesian cart(const Point3& p) { return {p.x, p.y, p.z}; }

// The plane's normal, seen from which G3 turns counterclockwise.
PmCartesian normal_of(Plane p) {
  switch (p) {
    case Plane::xy: return {0, 0, 1};
    case Plane::zx: return {0, 1, 0};
    case Plane::yz: return {1, 0, 0};
  }
  return {0, 0, 1};
}

// The circle LinuxCNC's canon layer hands the planner for the arc: its turn
// is P - 1 counterclockwise; clockwise, -P (the normal reversed).
PmCircle planner_circle(const Piece& p) {
  PmCircle c{};
  const PmCartesian s = cart(p.start), e = cart(p.end), ctr = cart(p.centre), n = normal_of(p.plane);
  const int turn = p.direction == Direction::ccw ? p.turns - 1 : -p.turns;
  posemath()->init(&c, &s, &e, &ctr, &n, turn);
  return c;
}

std::string fixed(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.15f", v);
  return b;
}

const char* plane_code(Plane p) { return p == Plane::xy ? "G17" : p == Plane::zx ? "G18" : "G19"; }

// An arc of radius r about the origin's (u, v) = (0, 0) in `plane`, from
// angle a0 to a0 + sign * (2 pi k + delta) (a hair around a full turn when
// delta is tiny), its end radius r (1 + spiral), P turns, Z or the normal
// axis moving by `rise`.
struct ArcCase {
  Plane plane;
  Direction dir;
  double r, a0, delta, spiral, rise;
  int turns;
};

std::string program_of(const ArcCase& c, bool inverse_time) {
  const double sign = c.dir == Direction::ccw ? 1 : -1;
  const double a1 = c.a0 + sign * c.delta;
  const double re = c.r * (1 + c.spiral);
  const double su = c.r * std::cos(c.a0), sv = c.r * std::sin(c.a0);
  const double eu = re * std::cos(a1), ev = re * std::sin(a1);
  // The plane's (first, second, normal) letters and their centre words.
  const char* letters = c.plane == Plane::xy ? "XYZ" : c.plane == Plane::zx ? "ZXY" : "YZX";
  const char* centre = c.plane == Plane::xy ? "IJ" : c.plane == Plane::zx ? "KI" : "JK";
  auto word = [](char l, double v) { return std::string(1, l) + fixed(v); };
  std::string s = std::string("G21 G90 G94 ") + plane_code(c.plane) + "\nG0 " + word(letters[0], 10 + su) + " " +
                  word(letters[1], 20 + sv) + " " + word(letters[2], 30) + "\n";
  s += inverse_time ? "G93 " : "F200 ";
  s += std::string(c.dir == Direction::ccw ? "G3 " : "G2 ") + word(letters[0], 10 + eu) + " " +
       word(letters[1], 20 + ev) + " " + word(letters[2], 30 + c.rise) + " " + word(centre[0], -su) + " " +
       word(centre[1], -sv);
  if (c.turns > 1) s += " P" + std::to_string(c.turns);
  if (inverse_time) s += " F2";
  return s + "\nM2\n";
}

// The arcs asked about: every plane and direction, small and large radii,
// ends a hair behind, at and ahead of the start, and ordinary arcs.
std::vector<ArcCase> arc_cases() {
  std::vector<ArcCase> out;
  ivm::test::Random rnd(20261222);
  const double hairs[] = {0, 1e-14, 1e-12, 1e-10, 2e-10, 1e-9, 3e-9, 1e-8, 2e-8, 5e-8, 1e-7, 5e-7, 1e-6, 3e-6, 1e-5};
  for (const Plane plane : {Plane::xy, Plane::zx, Plane::yz})
    for (const Direction dir : {Direction::ccw, Direction::cw})
      for (const double r : {0.5, 3.0, 40.0, 250.0}) {
        for (const double hair : hairs)
          for (const double side : {-1.0, 1.0}) {
            const double delta = side > 0 ? hair : 2 * std::numbers::pi - hair;
            out.push_back({plane, dir, r, rnd.uniform(-3, 3), side > 0 ? hair : delta, 0, 0, 1});
          }
        for (int k = 0; k < 6; ++k)
          out.push_back({plane, dir, r, rnd.uniform(-3, 3), rnd.uniform(0.01, 6.2), k % 3 == 0 ? 2e-5 : 0.0,
                         k % 2 ? 1.5 : 0.0, 1 + k % 3});
      }
  return out;
}

const Piece& the_arc(const std::vector<Piece>& pieces) {
  for (const Piece& p : pieces)
    if (p.kind == Kind::arc) return p;
  throw std::runtime_error("no arc");
}

std::vector<Piece> read_program(const std::string& text) {
  std::istringstream in(text);
  return read_all(in, "arc.ngc");
}

}  // namespace

TEST(GcodePlanner, SweepsAndPathsAreThePlannersAtTheEdgesOfItsRules) {
  REQUIRE_POSEMATH();
  std::size_t full_turns_from_a_hair = 0, tiny_arcs = 0, checked = 0;
  for (const ArcCase& c : arc_cases()) {
    const std::string text = program_of(c, false);
    SCOPED_TRACE(text);
    std::vector<Piece> pieces;
    try {
      pieces = read_program(text);
    } catch (const GcodeError& e) {
      continue;  // an arc LinuxCNC's interpreter refuses too (the radius rule)
    }
    const Piece& p = the_arc(pieces);
    const PmCircle circle = planner_circle(p);
    ++checked;
    EXPECT_NEAR(p.sweep, circle.angle, 1e-12 * std::max(1.0, circle.angle));
    if (c.delta != 0 && c.delta < 1e-6 && circle.angle > 6) ++full_turns_from_a_hair;
    if (c.delta > 0 && c.delta < 1e-6 && circle.angle < 1e-5) ++tiny_arcs;
    // The path, point by point, as the planner runs it (its end included:
    // where a full turn within CART_FUZZ ends, or an arc of angle 0 given
    // half of CIRCLE_FUZZ).
    for (int k = 0; k <= 64; ++k) {
      const double s = k / 64.0;
      PmCartesian q{};
      posemath()->point(&circle, s * circle.angle, &q);
      const Point3 mine = position_at(p, s == 1 ? std::nextafter(1.0, 0.0) : s);
      EXPECT_LE(std::hypot(mine.x - q.x, mine.y - q.y, mine.z - q.z), 1e-9 * std::max(1.0, c.r))
          << "at s = " << s;
    }
  }
  EXPECT_GT(checked, 700u);
  // Both edges occur: an end a hair behind the start, or within CART_FUZZ,
  // makes a full turn; a hair ahead of it a tiny arc.
  EXPECT_GT(full_turns_from_a_hair, 50u);
  EXPECT_GT(tiny_arcs, 50u);
}

// An end within 1e-6 rad ahead of the start is a tiny arc, ending where the
// program says (an older reader made it a full turn ending at the start: a
// 5e-7 mm gap to the next block); within CART_FUZZ (1e-8 mm) of the start, a
// full turn.
TEST(GcodePlanner, AnEndAHairAheadOfTheStartIsATinyArc) {
  auto arc = [](double dy) {
    const auto pieces = read_program("G21 G17 F100\nG0 X40 Y0\nG3 X40 Y" + fixed(dy) + " I-40 J0\nG1 X50\nM2\n");
    return std::pair{the_arc(pieces), pieces.back()};
  };
  // The planner takes the angle from its cosine, which near 1 keeps about
  // half the digits: 5.00022e-7 rad for 5e-7, an end 1e-9 mm from the
  // program's at R 40 (the reader follows it: that is where the machine ends).
  const auto [tiny, next] = arc(2e-5);
  EXPECT_NEAR(tiny.sweep, 2e-5 / 40, 1e-10);
  const Point3 near_end = position_at(tiny, std::nextafter(1.0, 0.0));
  EXPECT_LE(std::hypot(near_end.x - next.start.x, near_end.y - next.start.y), 2e-9);
  EXPECT_NEAR(arc(5e-9).first.sweep, 2 * std::numbers::pi, 1e-15);          // within CART_FUZZ
  EXPECT_NEAR(arc(-2e-5).first.sweep, 2 * std::numbers::pi - 5e-7, 1e-10);  // a hair behind
}

// A G93 arc is fed at max(0.1, length x F) with the interpreter's length
// (rs274 prints that feed) and runs the planner's length at it: a spiral
// lasts a little more or less than 1/F, an end within CART_FUZZ of the start
// (the interpreter's turn a hair, the planner's a full turn) much longer.
TEST(GcodePlanner, InverseTimeArcsLastThePlannersLengthAtTheInterpretersFeed) {
  REQUIRE_POSEMATH();
  REQUIRE_RS274();
  ivm::test::TempDir dir;
  std::size_t off_one_over_f = 0;
  for (const ArcCase& c : arc_cases()) {
    if (c.plane != Plane::xy || c.r < 1) continue;
    const std::string text = program_of(c, true);
    SCOPED_TRACE(text);
    std::vector<Piece> pieces;
    try {
      pieces = read_program(text);
    } catch (const GcodeError&) {
      continue;
    }
    const Piece& p = the_arc(pieces);
    const ivm::test::OracleRun run = ivm::test::run_rs274(dir.write("arc.ngc", text), false);
    ASSERT_TRUE(run.ok) << run.error;
    const ivm::test::OracleMotion* m = nullptr;
    for (const auto& motion : run.motions)
      if (motion.call == "ARC_FEED") m = &motion;
    ASSERT_NE(m, nullptr) << run.output;
    // The planner's length: its fit of the spiral's planar length (the mean
    // of sqrt(r^2 + k^2) at the ends times the angle), with the helix.
    const PmCircle circle = planner_circle(p);
    const double r0 = circle.radius, r1 = circle.radius + circle.spiral;
    const double k = circle.spiral / circle.angle;
    const double planar = circle.angle * (std::hypot(r0, k) + std::hypot(r1, k)) / 2;
    const double helix = std::hypot(circle.rHelix.x, circle.rHelix.y, circle.rHelix.z);
    const double length = std::hypot(planar, helix);
    // rs274 prints the feed with 4 decimals.
    const double expected = 60 * length / m->rate;
    const double tolerance = expected * (0.5e-4 + 1e-9) / m->rate + 1e-9 * expected;
    EXPECT_NEAR(p.duration, expected, tolerance) << "rs274's feed " << m->rate;
    if (std::fabs(p.duration - 30) > 1e-6) ++off_one_over_f;  // F2: 1/F is 30 s
  }
  EXPECT_GT(off_one_over_f, 10u);  // spirals and full turns from a hair
}
