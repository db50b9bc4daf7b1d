// The machine files (robots/*_machine.ivm): for given program coordinates gx
// .. gc their leg lengths are those of the closed form of
// tests/support/gcode_machines.hpp (genhexkins' R = Rz(C) Ry(B) Rx(A), the
// tool length along the platform's +z, the workpiece origin, mm to the
// robot's unit), and they give the constants the gcode command reads.
#include "core/dag.hpp"
#include "core/problem.hpp"
#include "gcode/block_spec.hpp"
#include "parser/spec.hpp"
#include "support/gcode_machines.hpp"
#include "support/test_support.hpp"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

using ivm::test::MachineModel;
using ivm::test::Vec3;

std::vector<MachineModel> machines() {
  return {ivm::test::seed_machine(), ivm::test::linuxcnc_machine(), ivm::test::nategh_machine(false),
          ivm::test::nategh_machine(true)};
}

// The machine at one pose: gx .. gc constants, T a dummy time.
ivm::Problem machine_at(const MachineModel& m, const Vec3& g, const Vec3& abc) {
  const std::string text = fmt::format(
      "constants\n  gx = {:.17g};  gy = {:.17g};  gz = {:.17g};\n  ga = {:.17g};  gb = {:.17g};  gc = {:.17g};\n"
      "time T in [0, 1];\ninclude \"{}\";\nend\n",
      g[0], g[1], g[2], abc[0], abc[1], abc[2], ivm::test::source_path(m.file));
  return ivm::compile_spec(text, ivm::test::source_path("tests/machine_at.ivm"));
}

// The enclosure of each leg constraint's expression with every uncertain
// value at its nominal 0 and T at 0.5.
std::vector<ivm::Interval> legs_at_nominal(const ivm::Problem& p) {
  ivm::Box box = p.domain();
  for (std::size_t i = 0; i < p.vars.size(); ++i) box[i] = i == p.time_var ? ivm::Interval(0.5) : ivm::Interval(0.0);
  ivm::Workspace ws(p.dag);
  ivm::forward(p.dag, box, ws);
  std::vector<ivm::Interval> legs;
  for (int i = 1; i <= 6; ++i)
    for (const auto& c : p.constraints)
      if (c.name == "leg" + std::to_string(i)) legs.push_back(ws.values[c.expr]);
  return legs;
}

TEST(GcodeMachine, LegLengthsAreTheClosedFormOfThePose) {
  const std::vector<std::pair<Vec3, Vec3>> poses = {
      {{0, 0, 0}, {0, 0, 0}}, {{12.5, -30, 4}, {0, 0, 0}}, {{-20, 15, -3}, {10, -20, 30}},
      {{5, 5, 10}, {-7.5, 3, -45}}, {{0, 0, 0}, {0, 15, 0}}};
  for (const MachineModel& m : machines()) {
    SCOPED_TRACE(m.file);
    for (const auto& [g, abc] : poses) {
      const ivm::Problem p = machine_at(m, g, abc);
      const std::vector<ivm::Interval> legs = legs_at_nominal(p);
      ASSERT_EQ(legs.size(), 6u);
      const std::array<double, 6> want = ivm::test::machine_legs(m, g, abc);
      for (int i = 0; i < 6; ++i) {
        const double slack = 1e-12 * want[i];  // the closed form's own rounding
        EXPECT_LE(legs[i].lo(), want[i] + slack) << "leg" << i + 1 << " at g " << g[0] << " " << g[1] << " " << g[2];
        EXPECT_GE(legs[i].hi(), want[i] - slack) << "leg" << i + 1;
        EXPECT_LT(legs[i].hi() - legs[i].lo(), 1e-9 * want[i]) << "leg" << i + 1;
      }
    }
  }
}

// The sign conventions one at a time, on the seed machine: +A turns the tool
// axis towards -Y, +B towards +X (right-handed rotations of the platform),
// so the platform centre (above the tool tip along the axis) moves that way.
TEST(GcodeMachine, RotaryWordsTurnThePlatformAsGenhexkins) {
  const MachineModel m = ivm::test::seed_machine();
  const auto r = ivm::test::genhex_rotation(0, 30, 0);
  EXPECT_NEAR(r[0][2], 0.5, 1e-15);  // R z has +x for +B
  const auto ra = ivm::test::genhex_rotation(30, 0, 0);
  EXPECT_NEAR(ra[1][2], -0.5, 1e-15);  // and -y for +A
  // The spec agrees with the closed form at these poses (the test above),
  // and the legs differ between +B and -B (the rotation is not ignored).
  const auto plus = legs_at_nominal(machine_at(m, {0, 0, 0}, {0, 10, 0}));
  const auto minus = legs_at_nominal(machine_at(m, {0, 0, 0}, {0, -10, 0}));
  EXPECT_GT(std::abs(plus[0].mid() - minus[0].mid()), 1e-3);
}

TEST(GcodeMachine, MachinesGiveTheirConstantsAndTheSeedHas39UncertainRanges) {
  for (const MachineModel& m : machines()) {
    SCOPED_TRACE(m.file);
    const ivm::Problem p = machine_at(m, {0, 0, 0}, {0, 0, 0});
    EXPECT_GT(p.enclose_constant("machine_rapid_feed").lo(), 0);
    EXPECT_GT(p.enclose_constant("machine_rapid_rotary_feed").lo(), 0);
    EXPECT_EQ(p.enclose_constant("machine_tool_length").mid(), m.tool_length_mm);
    std::size_t uncertain = 0;
    for (const auto& v : p.vars) uncertain += v.kind == ivm::VarKind::Uncertain;
    EXPECT_EQ(uncertain, 39u);
  }
}

// A block's template and its literal spec compile against every machine.
TEST(GcodeMachine, BlockTemplatesCompileOnEveryMachine) {
  for (const MachineModel& m : machines())
    for (std::size_t s = 0; s < ivm::gcode::kShapes; ++s) {
      SCOPED_TRACE(m.file + " shape " + std::to_string(s));
      const std::string path = ivm::test::source_path(m.file);
      EXPECT_NO_THROW(ivm::compile_spec(ivm::gcode::block_template(static_cast<ivm::gcode::Shape>(s), path), "t.ivm"));
    }
}

}  // namespace
