// The interpreter's frames: program coordinates are the machine's minus the
// origin (the work offset, G92 / G52, the tool length on Z), over the unit
// on X Y Z; the position as LinuxCNC holds it (the commanded numbers); a
// block's end point, polar coordinates included.
#include "gcode/interpreter.hpp"

#include "gcode/interpreter_common.hpp"

#include <cmath>
#include <initializer_list>
#include <numbers>

namespace ivm::gcode::detail {

// The work offset of the active system (from its parameters, as LinuxCNC
// reads them), plus the G92 / G52 offset, plus the tool length on Z.
Axes Interpreter::origin() const {
  const int at = kWorkOffsets + 20 * (coord_system_ + 1);
  const double u = options_.parameter_unit;
  Axes o;
  for (int k = 0; k < 6; ++k) o.v[k] = params_[static_cast<std::size_t>(at + k)] * (k < 3 ? u : 1.0) + g92_.v[k];
  o.v[2] += tool_length_;
  return o;
}

// Program coordinates: linear axes in program units, rotary in degrees.
Axes Interpreter::to_program(const Axes& m) const {
  const Axes o = origin();
  Axes p;
  for (int i = 0; i < 6; ++i) p.v[i] = (m.v[i] - o.v[i]) / (i < 3 ? scale() : 1.0);
  return p;
}

Axes Interpreter::current_program() const {
  const Axes o = origin();
  for (const std::optional<ExactPosition>* e : {&exact_, &pending_target_}) {
    if (!*e || (*e)->scale != scale()) continue;
    bool same = true;
    for (int i = 0; i < 6; ++i) same &= (*e)->machine.v[i] == machine_.v[i] && (*e)->origin.v[i] == o.v[i];
    if (same) return (*e)->program;
  }
  return to_program(machine_);
}

void Interpreter::note_program(const Axes& machine, const Axes& program) const {
  exact_ = ExactPosition{machine, program, origin(), scale()};
}

Axes Interpreter::to_machine(const Axes& p) const {
  const Axes o = origin();
  Axes m;
  for (int i = 0; i < 6; ++i) m.v[i] = p.v[i] * (i < 3 ? scale() : 1.0) + o.v[i];
  return m;
}

// Polar coordinates (LinuxCNC's find_ends): @ the radius, ^ the angle in
// degrees, in X and Y whatever the plane, about the program origin; in G91
// both add to the current point's own radius and angle.
void Interpreter::polar(const Block& b, Axes& p) const {
  if (!b.polar_radius && !b.polar_angle) return;
  const double k = std::numbers::pi / 180;
  const double x = p.v[0], y = p.v[1];
  double radius = std::hypot(y, x), theta = std::atan2(y, x);
  if (incremental_) {
    if (x == 0 && y == 0) error_at(b.polar_at(), "incremental motion with polar coordinates is indeterminate at the origin");
    if (b.polar_radius) radius += *b.polar_radius;
    if (b.polar_angle) theta += *b.polar_angle * k;
  } else {
    if (b.polar_radius) radius = *b.polar_radius;
    if (b.polar_angle) theta = *b.polar_angle * k;
    else if (x == 0 && y == 0) error_at(b.polar_radius_column, "an angle (^) is needed for polar coordinates at the origin");
  }
  p.v[0] = radius * std::cos(theta);
  p.v[1] = radius * std::sin(theta);
}

// The block's end point in the machine frame. G53: the words are machine
// coordinates (in program units); otherwise absolute or incremental program
// coordinates. An axis without a word stays where it is, its machine value
// exactly (machine -> program -> machine is not exact, (0.1 - 100) + 100 !=
// 0.1, and would make a rotary-only move after a frame change move X, Y or Z
// by a rounding, timed along that).
Axes Interpreter::block_end(const Block& b, bool machine_coordinates) const {
  static constexpr char kLetters[6] = {'X', 'Y', 'Z', 'A', 'B', 'C'};
  Axes end = machine_;
  if (machine_coordinates) {
    if (b.polar_radius || b.polar_angle) error_at(b.polar_at(), "cannot use polar coordinates with G53");
    for (int i = 0; i < 6; ++i)
      if (b.has(kLetters[i])) end.v[i] = b.get(kLetters[i]) * (i < 3 ? scale() : 1.0);
    return end;
  }
  const Axes p = current_program();
  Axes target = p;
  for (int i = 0; i < 6; ++i)
    if (b.has(kLetters[i])) target.v[i] = incremental_ ? p.v[i] + b.get(kLetters[i]) : b.get(kLetters[i]);
  polar(b, target);
  const bool polar_xy = b.polar_radius || b.polar_angle;
  const Axes moved = to_machine(target);
  for (int i = 0; i < 6; ++i)
    if (b.has(kLetters[i]) || (polar_xy && i < 2)) end.v[i] = moved.v[i];
  // The commanded numbers, exact, hold once the machine is at `end`.
  pending_target_ = ExactPosition{end, target, origin(), scale()};
  return end;
}

}  // namespace ivm::gcode::detail
