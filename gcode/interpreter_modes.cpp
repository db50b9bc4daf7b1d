// The modes a block sets, in LinuxCNC's order of execution: feed mode and
// F, S, the tool (T, M6, M61), the spindle, the plane, the units, the tool
// length (G43, G49), the coordinate system, the distance modes, the
// retract mode of canned cycles.
#include "gcode/interpreter.hpp"

#include "gcode/interpreter_common.hpp"
#include "gcode/plane.hpp"

#include <cmath>
#include <optional>

namespace ivm::gcode::detail {

double Interpreter::tool_length(int tool, std::size_t column) const {
  if (tool == 0) return 0;
  const auto it = options_.tool_lengths.find(tool);
  if (it == options_.tool_lengths.end()) error_at(column, "requested tool " + std::to_string(tool) + " not found in the tool table");
  return it->second;
}

// T selects (it must be in the table, as rs274 checks at the T), M6 loads
// the selected tool, M61 Q loads tool Q.
void Interpreter::select_tool(const Block& b) {
  if (b.has('T')) {
    const int t = static_cast<int>(b.get('T'));
    tool_length(t, b.at('T'));
    selected_tool_ = t;
  }
  for (std::size_t i = 0; i < b.m.size(); ++i) {
    const int m = b.m[i];
    if (m == 6) loaded_tool_ = selected_tool_;
    if (m == 61) {
      if (!b.has('Q') || !is_tool_number(b.get('Q'))) error_at(b.m_column[i], "M61 with no tool number (Q word)");
      const int t = static_cast<int>(std::lround(b.get('Q')));
      tool_length(t, b.at('Q'));
      loaded_tool_ = t;
    }
  }
}

void Interpreter::set_tool_length(const Block& b) {
  if (b.g[g_tool_length] == 490) tool_length_ = 0;
  if (b.g[g_tool_length] == 430)
    tool_length_ = b.has('H') ? tool_length(static_cast<int>(b.get('H')), b.at('H'))
                              : tool_length(loaded_tool_, b.g_column[g_tool_length]);
}

void Interpreter::set_modes(const Block& b) {
  // Feed mode, then F: G93 and G94 both forget the feed rate (LinuxCNC sets it
  // to 0 when entering G94; G93 needs F on every block anyway).
  if (b.g[g_feed_mode] == 930) inverse_time_ = true;
  if (b.g[g_feed_mode] == 940) {
    inverse_time_ = false;
    f_word_ = 0;
  }
  if (b.has('F')) f_word_ = b.get('F');
  if (b.has('S')) s_word_ = b.get('S');
  select_tool(b);
  for (int m : b.m) {
    if (m == 3) spindle_ = 1;
    if (m == 4) spindle_ = -1;
    if (m == 5) spindle_ = 0;
  }
  if (const std::optional<Plane> plane = plane_of_code(b.g[g_plane])) plane_ = *plane;
  if (b.g[g_units] == 200) inches_ = true;
  if (b.g[g_units] == 210) inches_ = false;
  set_tool_length(b);
  if (b.g[g_coord] >= 540) {
    const int c = b.g[g_coord];
    coord_system_ = c <= 590 ? (c - 540) / 10 : 6 + (c - 591);
    params_[kCoordSystem] = coord_system_ + 1;
  }
  if (b.g[g_distance] == 900) incremental_ = false;
  if (b.g[g_distance] == 910) incremental_ = true;
  if (b.g[g_arc_distance] == 901) arc_centre_absolute_ = true;
  if (b.g[g_arc_distance] == 911) arc_centre_absolute_ = false;
  if (b.g[g_return] == 980) retract_to_r_ = false;
  if (b.g[g_return] == 990) retract_to_r_ = true;
}

}  // namespace ivm::gcode::detail
