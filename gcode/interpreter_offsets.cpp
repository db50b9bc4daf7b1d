// The blocks that set offsets or go home: G10 (work offsets and the tool
// table), G92, G92.1, G92.2, G92.3, G52, G28, G30, G28.1, G30.1, each kept
// in LinuxCNC's parameters as LinuxCNC keeps it.
#include "gcode/interpreter.hpp"

#include "gcode/interpreter_common.hpp"

#include <cmath>

namespace ivm::gcode::detail {

void Interpreter::offsets(const Block& b) {
  switch (b.g[g_nonmodal]) {
    case 100: g10(b); break;
    case 280: case 300: home(b); break;
    case 281: case 301: {
      // G28.1 / G30.1: store the current position (machine frame).
      const int at = b.g[g_nonmodal] == 281 ? kG28 : kG30;
      for (int k = 0; k < 6; ++k)
        params_[static_cast<std::size_t>(at + k)] = machine_.v[k] / (k < 3 ? options_.parameter_unit : 1.0);
      break;
    }
    case 520: case 920: case 921: case 922: case 923: g92(b); break;
    default: break;
  }
}

void Interpreter::g10(const Block& b) {
  const std::size_t g10_at = b.g_column[g_nonmodal];
  if (!b.has('L')) error_at(g10_at, "G10 with no L word");
  if (!b.has('P')) error_at(g10_at, "G10 with no P word");
  const int l = static_cast<int>(std::lround(b.get('L')));
  const int p = static_cast<int>(b.get('P') + 0.0001);
  static constexpr char kLetters[6] = {'X', 'Y', 'Z', 'A', 'B', 'C'};
  const double u = options_.parameter_unit;
  if (l == 2 || l == 20) {
    if (b.has('I') || b.has('J')) error_at(b.first_at({'I', 'J'}), "I J words not allowed with G10 L2");
    if (p < 0 || p > 9) error_at(b.at('P'), "G10 L" + std::to_string(l) + ": P must be 0 (the active system) to 9");
    if (b.has('R') && b.get('R') != 0) error_at(b.at('R'), "unsupported: G10 L2 R (a rotated coordinate system)");
    const int system = p == 0 ? coord_system_ : p - 1;
    const int at = kWorkOffsets + 20 * (system + 1);
    for (int k = 0; k < 6; ++k) {
      if (!b.has(kLetters[k])) continue;
      const double unit = k < 3 ? scale() : 1.0;
      double offset_mm = b.get(kLetters[k]) * unit;
      if (l == 20) {
        // The offset that makes the current point the given value in it:
        // machine - G92 - tool length - value.
        offset_mm = machine_.v[k] - g92_.v[k] - (k == 2 ? tool_length_ : 0) - b.get(kLetters[k]) * unit;
      }
      params_[static_cast<std::size_t>(at + k)] = offset_mm / (k < 3 ? u : 1.0);
    }
    return;
  }
  if (l == 1 || l == 10 || l == 11) {
    if (!options_.tool_lengths.count(p)) error_at(b.at('P'), "G10 L" + std::to_string(l) + ": tool " + std::to_string(p) + " not in the tool table");
    if (b.has('R')) options_.tool_diameters[p] = 2 * b.get('R') * scale();
    if (b.has('Z')) {
      double length = b.get('Z') * scale();
      if (l == 10) length = machine_.v[2] - origin().v[2] + tool_length_ - b.get('Z') * scale();
      if (l == 11) {
        const int at = kWorkOffsets + 20 * 9;  // G59.3
        length = machine_.v[2] - params_[static_cast<std::size_t>(at + 2)] * u - b.get('Z') * scale();
      }
      options_.tool_lengths[p] = length;
    }
    return;
  }
  error_at(b.at('L'), "unsupported: G10 L" + std::to_string(l));
}

// G92 makes the current point the given values by the G92 offset; G52 sets
// that offset to the values; G92.1 and G92.2 clear it (G92.1 its
// parameters too); G92.3 brings back the parameters' offset.
void Interpreter::g92(const Block& b) {
  static constexpr char kLetters[6] = {'X', 'Y', 'Z', 'A', 'B', 'C'};
  const double u = options_.parameter_unit;
  const int code = b.g[g_nonmodal];
  if (code == 920 || code == 520) {
    if (!b.axis_words()) error_at(b.g_column[g_nonmodal], g_name(code) + " with no axis words");
    if (b.polar_radius || b.polar_angle) error_at(b.polar_at(), "polar coordinates with " + g_name(code));
    const Axes p = current_program();
    for (int k = 0; k < 6; ++k) {
      if (!b.has(kLetters[k])) continue;
      const double unit = k < 3 ? scale() : 1.0;
      // G92: offset + (current - value), in program units.
      g92_.v[k] = code == 520 ? b.get(kLetters[k]) * unit : g92_.v[k] + (p.v[k] - b.get(kLetters[k])) * unit;
    }
    g92_on_ = true;
    params_[kG92Applied] = 1;
    for (int k = 0; k < 6; ++k) params_[static_cast<std::size_t>(kG92 + k)] = g92_.v[k] / (k < 3 ? u : 1.0);
    return;
  }
  if (code == 921 || code == 922) {
    g92_ = Axes{};
    g92_on_ = false;
    params_[kG92Applied] = 0;
    if (code == 921)
      for (int k = 0; k < 9; ++k) params_[static_cast<std::size_t>(kG92 + k)] = 0;
    return;
  }
  // G92.3
  g92_on_ = true;
  params_[kG92Applied] = 1;
  for (int k = 0; k < 6; ++k) g92_.v[k] = params_[static_cast<std::size_t>(kG92 + k)] * (k < 3 ? u : 1.0);
}

// G28 / G30: a rapid move to the point the axis words give (the current
// frame), then a rapid move of those axes to the stored position (all of
// them without axis words), the machine frame.
void Interpreter::home(const Block& b) {
  if (b.polar_radius || b.polar_angle) error_at(b.polar_at(), "polar coordinates with G28 or G30");
  const int at = b.g[g_nonmodal] == 280 ? kG28 : kG30;
  const Generating generating(generating_);
  const Axes waypoint = block_end(b, false);
  traverse_to(waypoint);
  static constexpr char kLetters[6] = {'X', 'Y', 'Z', 'A', 'B', 'C'};
  Axes end = waypoint;
  const bool all = !b.axis_words();
  for (int k = 0; k < 6; ++k)
    if (all || b.has(kLetters[k]))
      end.v[k] = params_[static_cast<std::size_t>(at + k)] * (k < 3 ? options_.parameter_unit : 1.0);
  traverse_to(end);
}

}  // namespace ivm::gcode::detail
