// The words of a block by meaning (Interpreter::classify, add_g), LinuxCNC's
// table of the G codes and their modal groups, and the checks that every
// word has a code to use it (Interpreter::check_words), as LinuxCNC's
// interp_check.cc makes them.
#include "gcode/interpreter.hpp"

#include "gcode/interpreter_common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <string>

namespace ivm::gcode::detail {

namespace {

struct GInfo {
  int code;
  Group group;
  const char* unsupported;  // why it is refused, or nullptr
};

constexpr GInfo kGCodes[] = {
    {0, g_motion, nullptr}, {10, g_motion, nullptr}, {20, g_motion, nullptr}, {30, g_motion, nullptr},
    {40, g_nonmodal, nullptr},
    {50, g_motion, "G5 (cubic spline)"}, {51, g_motion, "G5.1 (quadratic spline)"},
    {52, g_motion, "G5.2 (NURBS)"}, {53, g_motion, "G5.3 (NURBS)"},
    {70, g_lathe, "G7 (lathe diameter mode)"}, {80, g_lathe, "G8 (lathe radius mode)"},
    {100, g_nonmodal, nullptr},
    {170, g_plane, nullptr}, {180, g_plane, nullptr}, {190, g_plane, nullptr},
    {171, g_plane, "G17.1 (U-V plane)"}, {181, g_plane, "G18.1 (W-U plane)"}, {191, g_plane, "G19.1 (V-W plane)"},
    {200, g_units, nullptr}, {210, g_units, nullptr},
    {280, g_nonmodal, nullptr}, {281, g_nonmodal, nullptr}, {300, g_nonmodal, nullptr}, {301, g_nonmodal, nullptr},
    {330, g_motion, "G33 (spindle-synchronised motion)"}, {331, g_motion, "G33.1 (rigid tapping)"},
    {381, g_motion, "G38.x (probing)"}, {382, g_motion, "G38.x (probing)"}, {383, g_motion, "G38.x (probing)"},
    {384, g_motion, "G38.x (probing)"}, {385, g_motion, "G38.x (probing)"},
    {400, g_cutter, nullptr},
    {410, g_cutter, "G41 (cutter compensation: use --interpreter linuxcnc)"},
    {411, g_cutter, "G41.1 (cutter compensation: use --interpreter linuxcnc)"},
    {420, g_cutter, "G42 (cutter compensation: use --interpreter linuxcnc)"},
    {421, g_cutter, "G42.1 (cutter compensation: use --interpreter linuxcnc)"},
    {430, g_tool_length, nullptr}, {431, g_tool_length, "G43.1 (dynamic tool length)"},
    {432, g_tool_length, "G43.2 (added tool length)"}, {490, g_tool_length, nullptr},
    {520, g_nonmodal, nullptr}, {530, g_nonmodal, nullptr},
    {540, g_coord, nullptr}, {550, g_coord, nullptr}, {560, g_coord, nullptr}, {570, g_coord, nullptr},
    {580, g_coord, nullptr}, {590, g_coord, nullptr}, {591, g_coord, nullptr}, {592, g_coord, nullptr},
    {593, g_coord, nullptr},
    {610, g_path, nullptr}, {611, g_path, nullptr}, {640, g_path, nullptr},
    {730, g_motion, nullptr}, {740, g_motion, nullptr},
    {760, g_motion, "G76 (threading cycle: spindle-synchronised motion)"}, {800, g_motion, nullptr},
    {810, g_motion, nullptr}, {820, g_motion, nullptr}, {830, g_motion, nullptr}, {840, g_motion, nullptr},
    {850, g_motion, nullptr}, {860, g_motion, nullptr}, {870, g_motion, nullptr}, {880, g_motion, nullptr},
    {890, g_motion, nullptr},
    {900, g_distance, nullptr}, {910, g_distance, nullptr},
    {901, g_arc_distance, nullptr}, {911, g_arc_distance, nullptr},
    {920, g_nonmodal, nullptr}, {921, g_nonmodal, nullptr}, {922, g_nonmodal, nullptr}, {923, g_nonmodal, nullptr},
    {930, g_feed_mode, nullptr}, {940, g_feed_mode, nullptr},
    {950, g_feed_mode, "G95 (feed per revolution)"},
    {700, g_motion, "G70 (lathe finishing cycle)"}, {710, g_motion, "G71 (lathe roughing cycle)"},
    {711, g_motion, "G71.1 (lathe roughing cycle)"},
    {720, g_motion, "G72 (lathe facing cycle)"}, {721, g_motion, "G72.1 (lathe facing cycle)"},
    {722, g_motion, "G72.2 (lathe facing cycle)"}, {712, g_motion, "G71.2 (lathe roughing cycle)"},
    {960, g_spindle, nullptr}, {970, g_spindle, nullptr},
    {980, g_return, nullptr}, {990, g_return, nullptr},
};

const GInfo* find_g(int code) {
  for (const GInfo& g : kGCodes)
    if (g.code == code) return &g;
  return nullptr;
}

// G codes are handled as ten times their number (G90.1 is 901).
int g_tenths(double v) { return std::fabs(v) < 1e6 ? static_cast<int>(std::lround(v * 10)) : -1; }

}  // namespace

// ---- words -----------------------------------------------------------------------------

// An error is placed at the G word at fault: the unknown one, the second
// of a group.
void Interpreter::add_g(Block& b, const LineWord& w) const {
  const double value = w.value;
  const int code = g_tenths(value);
  const GInfo* info = std::abs(value * 10 - code) < 1e-6 ? find_g(code) : nullptr;
  if (!info) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "G%g", value);
    error_at(w.column, std::string("unknown G code ") + buf);
  }
  if (info->unsupported) error_at(w.column, std::string("unsupported: ") + info->unsupported);
  // G80 may share a block with another motion code, which wins (read_g in
  // interp_read.cc): `G80 G0 Z10` is a G0.
  if (code == 800 && b.g[info->group] >= 0) return;
  if (info->group == g_nonmodal) {
    if (b.g[g_nonmodal] >= 0) error_at(w.column, g_name(b.g[g_nonmodal]) + " and " + g_name(code) + " in one block");
  } else if (b.g[info->group] >= 0 && b.g[info->group] != 800) {
    error_at(w.column, g_name(b.g[info->group]) + " and " + g_name(code) + " in one block (same modal group)");
  }
  b.g[info->group] = code;
  b.g_column[info->group] = w.column;
  if (info->group == g_path || info->group == g_spindle || info->group == g_return)
    b.passed.push_back({'G', code / 10.0});
}

Block Interpreter::classify(const Line& line) const {
  Block b;
  b.g.fill(-1);
  std::size_t fanuc_call = 0;  // the column of an M98 or M99
  for (const LineWord& w : line.words) {
    switch (w.letter) {
      case 'G': add_g(b, w); continue;
      case 'M':
        if (!(std::fabs(w.value) < 1e6)) error_at(w.column, "M code out of range");
        if (!fanuc_call && (std::lround(w.value) == 98 || std::lround(w.value) == 99)) fanuc_call = w.column;
        b.m.push_back(static_cast<int>(std::lround(w.value)));
        b.passed.push_back({'M', w.value});
        b.m_column.push_back(w.column);
        continue;
      case '@':
        if (b.polar_radius) error_at(w.column, "two @ words in one block");
        b.polar_radius = w.value;
        b.polar_radius_column = w.column;
        continue;
      case '^':
        if (b.polar_angle) error_at(w.column, "two ^ words in one block");
        b.polar_angle = w.value;
        b.polar_angle_column = w.column;
        continue;
      case 'U': case 'V': case 'W': error_at(w.column, std::string("unsupported: ") + w.letter + " axis");
      case 'E': error_at(w.column, "unknown word 'E'");
      default: break;
    }
    if (b.has(w.letter)) error_at(w.column, std::string("two ") + w.letter + " words in one block");
    b.value[static_cast<std::size_t>(w.letter - 'A')] = w.value;
    b.column[static_cast<std::size_t>(w.letter - 'A')] = w.column;
    if (w.letter == 'S' || w.letter == 'T' || w.letter == 'D' || w.letter == 'H' || w.letter == 'Q')
      b.passed.push_back({w.letter, w.value});
  }
  if (fanuc_call) error_at(fanuc_call, "unsupported: M98 / M99 (Fanuc-style subprograms): use O-word subroutines");
  return b;
}

// Words that no code of the block uses are errors, as in LinuxCNC.
void Interpreter::check_words(const Block& b) const {
  const int m = b.g[g_motion];
  const bool motion_now = m >= 0 && m != 800;
  const bool modal_motion = m < 0 && b.axis_words();
  const bool arc_code = m == 20 || m == 30 || (modal_motion && (motion_ == Motion::cw || motion_ == Motion::ccw));
  const bool cycle = is_cycle(m) || (modal_motion && motion_ == Motion::cycle);
  const int nonmodal = b.g[g_nonmodal];
  const bool g10 = nonmodal == 100;
  const bool any_arc_word = b.has('I') || b.has('J') || b.has('K');
  if (any_arc_word && !arc_code && !(cycle && (m == 870 || cycle_code_ == 870)) && !g10)
    error_at(b.first_at({'I', 'J', 'K'}), "I, J, K or R word with no G2 or G3 to use it");
  const bool dwell = nonmodal == 40;
  const bool path_p = b.g[g_path] == 640;
  // The codes that use P, Q and L (interp_check.cc, check_other_codes): by
  // the motion the block makes (its own code, or the modal one when it has
  // axis words), G4, G10, G64 and the M codes of LinuxCNC that take them.
  const int motion = motion_now ? m : modal_motion ? current_motion_code() : -1;
  auto motion_in = [motion](std::initializer_list<int> codes) {
    return std::find(codes.begin(), codes.end(), motion) != codes.end();
  };
  auto m_in = [&b](int lo, int hi) {
    return std::any_of(b.m.begin(), b.m.end(), [&](int code) { return code >= lo && code <= hi; });
  };
  const bool user_m = m_in(100, 199);
  const bool drilling = (motion >= 810 && motion <= 890) || motion == 730;
  if (b.has('P') && !arc_code && !dwell && !path_p && !g10 && !motion_in({820, 860, 880, 890, 740, 840}) &&
      !m_in(50, 53) && !m_in(62, 66) && !m_in(19, 19) && !user_m)
    error_at(b.at('P'), "P word with no G2, G3, G4, G10, G64, G82, G86, G88, G89, G74, G84 or M code to use it");
  if (b.has('Q') && !path_p && !g10 && !motion_in({830, 730}) && !m_in(66, 68) && !m_in(61, 61) && !m_in(19, 19) &&
      !user_m)
    error_at(b.at('Q'), "Q word with no G10, G64, G73, G83 or M code to use it");
  if (b.has('L') && !g10 && !drilling && !m_in(66, 66))
    error_at(b.at('L'), "L word with no G10, canned cycle (G73, G81 .. G89) or M66 to use it");
  if (b.has('R') && !arc_code && !drilling && motion != 740 && !g10 && !m_in(19, 19))
    error_at(b.at('R'), "R word with no G2, G3, G10, canned cycle or M19 to use it");
  if ((b.polar_radius || b.polar_angle) && plane_ != Plane::xy)
    error_at(b.polar_at(), "cannot use polar coordinates except in the G17 plane");
  if (dwell && !b.has('P')) error_at(b.g_column[g_nonmodal], "G4 with no P word (dwell time)");
  if (dwell && b.get('P') < 0) error_at(b.at('P'), "negative dwell time");
  for (char c : {'T', 'H'})
    if (b.has(c) && !is_tool_number(b.get(c))) error_at(b.at(c), std::string(1, c) + " word is not a tool number");
  if (b.has('F') && b.get('F') < 0) error_at(b.at('F'), "negative F word");
  if (b.has('S') && b.get('S') < 0) error_at(b.at('S'), "negative S word");
  if (m == 800 && b.axis_words()) error_at(b.g_column[g_motion], "axis words with G80 (motion cancelled)");
  if ((b.polar_radius || b.polar_angle) && (b.has('X') || b.has('Y')))
    error_at(b.first_at({'X', 'Y'}), "cannot specify X or Y words with polar coordinates");
  const bool uses_axes = nonmodal == 100 || nonmodal == 280 || nonmodal == 300 || nonmodal == 520 || nonmodal == 920;
  if (uses_axes && motion_now) error_at(b.g_column[g_motion], g_name(nonmodal) + " and a motion code in one block use the same axis words");
}

}  // namespace ivm::gcode::detail
