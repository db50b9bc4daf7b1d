// The interpreter's blocks (gcode/interpreter.hpp): words by meaning, the
// modes in LinuxCNC's order of execution, tools, work offsets, G92, G52,
// G10, G28, G30, and the motions, each timed and pushed as a piece.
#include "gcode/interpreter.hpp"

#include "gcode/timing.hpp"

#include <algorithm>
#include <initializer_list>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace ivm::gcode::detail {

namespace {

constexpr double kMmPerInch = 25.4;

// LinuxCNC's arc tolerances (src/emc/rs274ngc/interp_internal.hh), in inches;
// the millimetre values are its own, not a conversion, where it has them.
struct ArcTolerances {
  double radius;      // R arcs: half chord beyond |R|; I J K arcs: the smallest radius
  double spiral_abs;  // I J K arcs: start and end radius may differ by this
  double spiral_rel;  // ... or by this fraction of the larger one
};
constexpr ArcTolerances kInchArcs{0.00005, 2 * 0.001 * std::numbers::sqrt2, 0.001};
constexpr ArcTolerances kMmArcs{0.00005 * kMmPerInch, 2 * 0.01 * std::numbers::sqrt2, 0.001};
// interp_arc.cc: an R arc whose half chord is this close to |R| (relative)
// is a semicircle.
constexpr double kSemicircleTiny = 1e-12;

// Parameters (LinuxCNC's numbering): the G28 and G30 positions, the G92
// offsets and whether they apply, the coordinate system, the work offsets
// (system k at kWorkOffsets + 20 k, k from 1), the current position.
constexpr int kG28 = 5161, kG30 = 5181, kG92Applied = 5210, kG92 = 5211, kCoordSystem = 5220, kWorkOffsets = 5201;
constexpr int kPosition = 5420, kToolNumber = 5400, kToolOffsets = 5401, kToolDiameter = 5410;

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

std::string g_name(int tenths) {
  return "G" + std::to_string(tenths / 10) + (tenths % 10 ? "." + std::to_string(tenths % 10) : "");
}

bool is_cycle(int code) { return code == 730 || (code >= 740 && code <= 890 && code != 760 && code != 800); }

Point3 point_of(const Axes& a) { return {a.v[0], a.v[1], a.v[2]}; }
Rotary rotary_of(const Axes& a) { return {a.v[3], a.v[4], a.v[5]}; }

// The plane's first, second and normal axis indices (0 x, 1 y, 2 z).
std::array<int, 3> plane_axes(Plane p) {
  switch (p) {
    case Plane::xy: return {0, 1, 2};
    case Plane::zx: return {2, 0, 1};
    case Plane::yz: return {1, 2, 0};
  }
  return {0, 1, 2};
}

// The centre-offset letters of the plane's first and second axis, and the one
// that is not allowed in it.
std::array<char, 3> plane_offset_letters(Plane p) {
  switch (p) {
    case Plane::xy: return {'I', 'J', 'K'};
    case Plane::zx: return {'K', 'I', 'J'};
    case Plane::yz: return {'J', 'K', 'I'};
  }
  return {'I', 'J', 'K'};
}

const char* plane_code(Plane p) {
  switch (p) {
    case Plane::xy: return "G17";
    case Plane::zx: return "G18";
    case Plane::yz: return "G19";
  }
  return "";
}

// A whole number that fits an int (converting anything else would be undefined).
bool is_tool_number(double v) { return v >= 0 && v <= 1e9 && v == std::floor(v); }

}  // namespace

// ---- the interpreter ------------------------------------------------------------------

Interpreter::Interpreter(std::istream& in, std::string file, Options options)
    : options_(std::move(options)), params_(kParameterCount, 0.0) {
  if (!(options_.rapid_feed > 0) || !(options_.rapid_rotary_feed > 0))
    throw GcodeError(file, 0, "rapid rates must be > 0");
  Source main;
  main.file = std::move(file);
  main.in = &in;
  sources_.push_back(std::move(main));
  load_parameters();
}

Interpreter::~Interpreter() = default;

std::optional<Piece> Interpreter::next() {
  while (pending_.empty() && !finished_)
    if (!step()) finished_ = true;
  if (pending_.empty()) return std::nullopt;
  Piece p = std::move(pending_.front());
  pending_.pop_front();
  return p;
}

// The machine's offsets and home positions as parameters, in the
// parameter file's units; then the file's own values; then the state they
// give at the start (LinuxCNC reads 5220 for the coordinate system, and
// 5211.. when 5210 says G92 applies).
void Interpreter::load_parameters() {
  const double u = options_.parameter_unit;
  auto put = [&](int at, const WorkOffset& w) {
    params_[at] = w.linear.x / u, params_[at + 1] = w.linear.y / u, params_[at + 2] = w.linear.z / u;
    params_[at + 3] = w.rotary.a, params_[at + 4] = w.rotary.b, params_[at + 5] = w.rotary.c;
  };
  for (int k = 0; k < 9; ++k) put(kWorkOffsets + 20 * (k + 1), options_.work_offsets[static_cast<std::size_t>(k)]);
  put(kG28, options_.g28_home);
  put(kG30, options_.g30_home);
  params_[kCoordSystem] = 1;
  for (const auto& [index, value] : options_.parameters) {
    if (index < 1 || index >= kParameterCount) error("parameter " + std::to_string(index) + " out of range");
    params_[static_cast<std::size_t>(index)] = value;
  }
  const int system = static_cast<int>(std::lround(params_[kCoordSystem]));
  if (system < 1 || system > 9) error("parameter 5220 (the coordinate system) must be 1 to 9");
  coord_system_ = system - 1;
  if (params_[kG92Applied] != 0) {
    g92_on_ = true;
    for (int k = 0; k < 6; ++k) g92_.v[k] = params_[static_cast<std::size_t>(kG92 + k)] * (k < 3 ? u : 1.0);
  }
}

double Interpreter::numbered(int index) const {
  const Axes p = current_program();
  if (index >= kPosition && index < kPosition + 6) return p.v[index - kPosition];
  if (index >= kPosition + 6 && index < kPosition + 9) return 0;  // U V W
  if (index == kToolNumber) return loaded_tool_;
  if (index == kToolOffsets + 2) return tool_length_ / scale();
  if (index == kToolDiameter) {
    const auto it = options_.tool_diameters.find(loaded_tool_);
    return it == options_.tool_diameters.end() ? 0 : it->second / scale();
  }
  return params_[static_cast<std::size_t>(index)];
}

// The motion mode in effect as a G code in tenths (G80: 800).
int Interpreter::current_motion_code() const {
  switch (motion_) {
    case Motion::traverse: return 0;
    case Motion::feed: return 10;
    case Motion::cw: return 20;
    case Motion::ccw: return 30;
    case Motion::cycle: return cycle_code_;
    case Motion::none: return 800;
  }
  return 800;
}

// LinuxCNC's read-only named parameters (interp_namedparams.cc) that a
// program may read.
std::optional<double> Interpreter::predefined(const std::string& name) const {
  static const char* kAxes[6] = {"_x", "_y", "_z", "_a", "_b", "_c"};
  const Axes p = current_program();
  for (int k = 0; k < 6; ++k) {
    if (name == kAxes[k]) return p.v[k];
    if (name == std::string("_abs") + kAxes[k]) return machine_.v[k] / (k < 3 ? scale() : 1.0);
  }
  if (name == "_vmajor") return 2;
  if (name == "_vminor") return 9;
  if (name == "_line") return static_cast<double>(line_);
  if (name == "_motion_mode") return current_motion_code();
  if (name == "_plane") return plane_ == Plane::xy ? 170 : plane_ == Plane::zx ? 180 : 190;
  if (name == "_ccomp") return 400;
  if (name == "_metric") return inches_ ? 0 : 1;
  if (name == "_imperial") return inches_ ? 1 : 0;
  if (name == "_absolute") return incremental_ ? 0 : 1;
  if (name == "_incremental") return incremental_ ? 1 : 0;
  if (name == "_inverse_time") return inverse_time_ ? 1 : 0;
  if (name == "_units_per_minute") return inverse_time_ ? 0 : 1;
  if (name == "_units_per_rev") return 0;
  if (name == "_coord_system") return coord_system_ < 6 ? 540 + 10 * coord_system_ : 591 + (coord_system_ - 6);
  if (name == "_tool_offset") return tool_length_ != 0 ? 1 : 0;
  if (name == "_retract_r_plane") return retract_to_r_ ? 1 : 0;
  if (name == "_retract_old_z") return retract_to_r_ ? 0 : 1;
  if (name == "_ijk_absolute_mode") return arc_centre_absolute_ ? 1 : 0;
  if (name == "_spindle_on") return spindle_ != 0 ? 1 : 0;
  if (name == "_spindle_cw") return spindle_ > 0 ? 1 : 0;
  if (name == "_feed") return f_word_;
  if (name == "_rpm") return s_word_;
  if (name == "_current_tool") return loaded_tool_;
  if (name == "_selected_tool") return selected_tool_;
  if (name == "_current_pocket" || name == "_selected_pocket") return 0;
  if (name == "_value") return return_value_.value_or(0);
  if (name == "_value_returned") return return_value_ ? 1 : 0;
  if (name == "_task") return 0;
  if (name == "_call_level") return static_cast<double>(frames_.size());
  if (name == "_remap_level") return 0;
  for (const char* zero : {"_spindle_rpm_mode", "_spindle_css_mode", "_lathe_diameter_mode", "_lathe_radius_mode",
                           "_mist", "_flood", "_adaptive_feed", "_feed_hold", "_metric_machine"})
    if (name == zero) return name == "_spindle_rpm_mode" ? 1.0 : 0.0;
  if (name == "_speed_override" || name == "_feed_override") return 1;
  return std::nullopt;
}

// ---- words -----------------------------------------------------------------------------

void Interpreter::add_g(Block& b, double value) const {
  const int code = g_tenths(value);
  const GInfo* info = std::abs(value * 10 - code) < 1e-6 ? find_g(code) : nullptr;
  if (!info) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "G%g", value);
    error(std::string("unknown G code ") + buf);
  }
  if (info->unsupported) error(std::string("unsupported: ") + info->unsupported);
  // G80 may share a block with another motion code, which wins (read_g in
  // interp_read.cc): `G80 G0 Z10` is a G0.
  if (code == 800 && b.g[info->group] >= 0) return;
  if (info->group == g_nonmodal) {
    if (b.g[g_nonmodal] >= 0) error(g_name(b.g[g_nonmodal]) + " and " + g_name(code) + " in one block");
  } else if (b.g[info->group] >= 0 && b.g[info->group] != 800) {
    error(g_name(b.g[info->group]) + " and " + g_name(code) + " in one block (same modal group)");
  }
  b.g[info->group] = code;
  if (info->group == g_path || info->group == g_spindle || info->group == g_return)
    b.passed.push_back({'G', code / 10.0});
}

Block Interpreter::classify(const Line& line) const {
  Block b;
  b.g.fill(-1);
  for (const LineWord& w : line.words) {
    switch (w.letter) {
      case 'G': add_g(b, w.value); continue;
      case 'M':
        if (!(std::fabs(w.value) < 1e6)) error("M code out of range");
        b.m.push_back(static_cast<int>(std::lround(w.value)));
        b.passed.push_back({'M', w.value});
        continue;
      case '@':
        if (b.polar_radius) error("two @ words in one block");
        b.polar_radius = w.value;
        continue;
      case '^':
        if (b.polar_angle) error("two ^ words in one block");
        b.polar_angle = w.value;
        continue;
      case 'U': case 'V': case 'W': error(std::string("unsupported: ") + w.letter + " axis");
      case 'E': error("unknown word 'E'");
      default: break;
    }
    if (b.has(w.letter)) error(std::string("two ") + w.letter + " words in one block");
    b.value[static_cast<std::size_t>(w.letter - 'A')] = w.value;
    if (w.letter == 'S' || w.letter == 'T' || w.letter == 'D' || w.letter == 'H' || w.letter == 'Q')
      b.passed.push_back({w.letter, w.value});
  }
  for (int m : b.m)
    if (m == 98 || m == 99) error("unsupported: M98 / M99 (Fanuc-style subprograms): use O-word subroutines");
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
    error("I, J, K or R word with no G2 or G3 to use it");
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
    error("P word with no G2, G3, G4, G10, G64, G82, G86, G88, G89, G74, G84 or M code to use it");
  if (b.has('Q') && !path_p && !g10 && !motion_in({830, 730}) && !m_in(66, 68) && !m_in(61, 61) && !m_in(19, 19) &&
      !user_m)
    error("Q word with no G10, G64, G73, G83 or M code to use it");
  if (b.has('L') && !g10 && !drilling && !m_in(66, 66))
    error("L word with no G10, canned cycle (G73, G81 .. G89) or M66 to use it");
  if (b.has('R') && !arc_code && !drilling && motion != 740 && !g10 && !m_in(19, 19))
    error("R word with no G2, G3, G10, canned cycle or M19 to use it");
  if ((b.polar_radius || b.polar_angle) && plane_ != Plane::xy)
    error("cannot use polar coordinates except in the G17 plane");
  if (dwell && !b.has('P')) error("G4 with no P word (dwell time)");
  if (dwell && b.get('P') < 0) error("negative dwell time");
  for (char c : {'T', 'H'})
    if (b.has(c) && !is_tool_number(b.get(c))) error(std::string(1, c) + " word is not a tool number");
  if (b.has('F') && b.get('F') < 0) error("negative F word");
  if (b.has('S') && b.get('S') < 0) error("negative S word");
  if (m == 800 && b.axis_words()) error("axis words with G80 (motion cancelled)");
  if ((b.polar_radius || b.polar_angle) && (b.has('X') || b.has('Y')))
    error("cannot specify X or Y words with polar coordinates");
  const bool uses_axes = nonmodal == 100 || nonmodal == 280 || nonmodal == 300 || nonmodal == 520 || nonmodal == 920;
  if (uses_axes && motion_now) error(g_name(nonmodal) + " and a motion code in one block use the same axis words");
}

// ---- modes, in LinuxCNC's order of execution ---------------------------------------------

double Interpreter::tool_length(int tool) const {
  if (tool == 0) return 0;
  const auto it = options_.tool_lengths.find(tool);
  if (it == options_.tool_lengths.end()) error("requested tool " + std::to_string(tool) + " not found in the tool table");
  return it->second;
}

// T selects (it must be in the table, as rs274 checks at the T), M6 loads
// the selected tool, M61 Q loads tool Q.
void Interpreter::select_tool(const Block& b) {
  if (b.has('T')) {
    const int t = static_cast<int>(b.get('T'));
    tool_length(t);
    selected_tool_ = t;
  }
  for (int m : b.m) {
    if (m == 6) loaded_tool_ = selected_tool_;
    if (m == 61) {
      if (!b.has('Q') || !is_tool_number(b.get('Q'))) error("M61 with no tool number (Q word)");
      const int t = static_cast<int>(std::lround(b.get('Q')));
      tool_length(t);
      loaded_tool_ = t;
    }
  }
}

void Interpreter::set_tool_length(const Block& b) {
  if (b.g[g_tool_length] == 490) tool_length_ = 0;
  if (b.g[g_tool_length] == 430)
    tool_length_ = tool_length(b.has('H') ? static_cast<int>(b.get('H')) : loaded_tool_);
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
  switch (b.g[g_plane]) {
    case 170: plane_ = Plane::xy; break;
    case 180: plane_ = Plane::zx; break;
    case 190: plane_ = Plane::yz; break;
    default: break;
  }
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

// ---- frames -------------------------------------------------------------------------------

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
    if (x == 0 && y == 0) error("incremental motion with polar coordinates is indeterminate at the origin");
    if (b.polar_radius) radius += *b.polar_radius;
    if (b.polar_angle) theta += *b.polar_angle * k;
  } else {
    if (b.polar_radius) radius = *b.polar_radius;
    if (b.polar_angle) theta = *b.polar_angle * k;
    else if (x == 0 && y == 0) error("an angle (^) is needed for polar coordinates at the origin");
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
    if (b.polar_radius || b.polar_angle) error("cannot use polar coordinates with G53");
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

// ---- offsets: G10, G92, G52, G28, G30 ---------------------------------------------------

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
  if (!b.has('L')) error("G10 with no L word");
  if (!b.has('P')) error("G10 with no P word");
  const int l = static_cast<int>(std::lround(b.get('L')));
  const int p = static_cast<int>(b.get('P') + 0.0001);
  static constexpr char kLetters[6] = {'X', 'Y', 'Z', 'A', 'B', 'C'};
  const double u = options_.parameter_unit;
  if (l == 2 || l == 20) {
    if (b.has('I') || b.has('J')) error("I J words not allowed with G10 L2");
    if (p < 0 || p > 9) error("G10 L" + std::to_string(l) + ": P must be 0 (the active system) to 9");
    if (b.has('R') && b.get('R') != 0) error("unsupported: G10 L2 R (a rotated coordinate system)");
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
    if (!options_.tool_lengths.count(p)) error("G10 L" + std::to_string(l) + ": tool " + std::to_string(p) + " not in the tool table");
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
  error("unsupported: G10 L" + std::to_string(l));
}

// G92 makes the current point the given values by the G92 offset; G52 sets
// that offset to the values; G92.1 and G92.2 clear it (G92.1 its
// parameters too); G92.3 brings back the parameters' offset.
void Interpreter::g92(const Block& b) {
  static constexpr char kLetters[6] = {'X', 'Y', 'Z', 'A', 'B', 'C'};
  const double u = options_.parameter_unit;
  const int code = b.g[g_nonmodal];
  if (code == 920 || code == 520) {
    if (!b.axis_words()) error(g_name(code) + " with no axis words");
    if (b.polar_radius || b.polar_angle) error("polar coordinates with " + g_name(code));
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
  if (b.polar_radius || b.polar_angle) error("polar coordinates with G28 or G30");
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

// ---- the block ------------------------------------------------------------------------------

// LinuxCNC's (ABORT, message) comment stops the program where it is run.
void Interpreter::magic_comments(const Line& line) const {
  for (const std::string& c : line.comments) {
    const std::size_t a = c.find_first_not_of(" \t");
    if (a == std::string::npos || c.size() < a + 6) continue;
    std::string head = c.substr(a, 6);
    for (char& ch : head) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    if (head == "ABORT,") error("the program aborts here: (" + c + ")");
  }
}

void Interpreter::execute(const std::string& text, const Line& line) {
  (void)text;
  const Block b = classify(line);
  check_words(b);
  set_modes(b);
  // G4 comes before the motion in LinuxCNC's order: a block may dwell, then move.
  if (b.g[g_nonmodal] == 40) {
    dwell(b.get('P'));
    pending_.back().words = b.passed;
  }
  const int code = b.g[g_motion];
  cycle_continues_ = motion_ == Motion::cycle && (code < 0 || code == cycle_code_);
  switch (code) {
    case 0: motion_ = Motion::traverse; break;
    case 10: motion_ = Motion::feed; break;
    case 20: motion_ = Motion::cw; break;
    case 30: motion_ = Motion::ccw; break;
    case 800:
      motion_ = Motion::none;
      cycle_initial_.reset();
      break;
    default:
      if (is_cycle(code)) {
        motion_ = Motion::cycle;
        cycle_code_ = code;
      }
      break;
  }
  // The initial level of a sequence of cycles is forgotten by any other motion.
  if (motion_ != Motion::cycle) cycle_initial_.reset();
  const int nonmodal = b.g[g_nonmodal];
  if (nonmodal == 100 || (nonmodal >= 280 && nonmodal <= 301) || nonmodal == 520 || (nonmodal >= 920 && nonmodal <= 923)) {
    offsets(b);
  } else {
    const bool machine_coordinates = nonmodal == 530;
    // A motion code moves even with no axis word (LinuxCNC emits the move);
    // axis words alone move in the modal motion.
    const bool moves = (code >= 0 && code != 800) || b.axis_words();
    if (moves) {
      if (motion_ == Motion::none) error("axis words with no motion code (G0, G1, G2, G3) in effect");
      motion(b, machine_coordinates);
    } else if (machine_coordinates) {
      error("G53 with no motion");
    }
  }
  for (int m : b.m)
    if (m == 2 || m == 30) finished_ = true;
}

void Interpreter::motion(const Block& b, bool machine_coordinates) {
  if (machine_coordinates && motion_ != Motion::traverse && motion_ != Motion::feed)
    error("G53 with an arc: G53 needs G0 or G1");
  if (machine_coordinates && incremental_) error("G53 in incremental distance mode (G91)");
  switch (motion_) {
    case Motion::traverse: straight(b, Kind::traverse, block_end(b, machine_coordinates)); break;
    case Motion::feed:
      check_feed(b, "G1");
      straight(b, Kind::feed_line, block_end(b, machine_coordinates));
      break;
    case Motion::cw: arc(b, Direction::cw); break;
    case Motion::ccw: arc(b, Direction::ccw); break;
    case Motion::cycle: cycle(b); break;
    case Motion::none: break;
  }
}

// ---- motions ------------------------------------------------------------------------------

void Interpreter::check_feed(const Block& b, const char* code) const {
  if (inverse_time_) {
    if (!b.has('F')) error(std::string(code) + " in inverse time (G93) with no F word");
    if (b.get('F') <= 0) error(std::string(code) + " in inverse time (G93) with F 0");
  } else if (f_word_ <= 0) {
    error(std::string(code) + " with no feed rate (F missing before the first feed move)");
  }
}

// Path length and duration. A move of the rotary axes alone is measured in
// degrees, as LinuxCNC times it (F in degrees per minute); a move that also
// moves X, Y or Z is measured along XYZ, the rotary axes keeping pace.
void Interpreter::fill_timing(Piece& p, bool xyz_moves, double interpreter_length) const {
  FeedState f;
  f.inverse_time = inverse_time_;
  f.f_word = f_word_;
  f.inches = inches_;
  f.rapid_feed = options_.rapid_feed;
  f.rapid_rotary_feed = options_.rapid_rotary_feed;
  time_piece(p, xyz_moves, f, interpreter_length);
}

// Everything a piece carries about where it was written and in which
// frame, then it is queued.
void Interpreter::emit(Piece p) {
  p.line = line_;
  p.source = text_;
  p.n = n_;
  p.file = current_ == 0 ? std::string() : sources_[static_cast<std::size_t>(current_)].file;
  for (auto it = frames_.rbegin(); it != frames_.rend(); ++it) p.called_from.push_back(it->call);
  p.index_in_line = ++block_in_line_;
  p.generated = generating_;
  lines_without_motion_ = 0;
  const Axes o = origin();
  p.frame_offset = point_of(o);
  p.frame_rotary_offset = rotary_of(o);
  p.inches = inches_;
  p.centre_absolute = arc_centre_absolute_;
  pending_.push_back(std::move(p));
}

void Interpreter::dwell(double seconds) {
  Piece d;
  d.kind = Kind::dwell;
  d.start = d.end = point_of(machine_);
  d.rotary_start = d.rotary_end = rotary_of(machine_);
  d.dwell = d.duration = seconds;
  d.feed_mode = inverse_time_ ? FeedMode::inverse_time : FeedMode::units_per_minute;
  d.f_word = f_word_;
  emit(std::move(d));
}

void Interpreter::straight(const Block& b, Kind kind, const Axes& end) {
  Piece p;
  p.kind = kind;
  p.start = point_of(machine_);
  p.rotary_start = rotary_of(machine_);
  p.end = point_of(end);
  p.rotary_end = rotary_of(end);
  const double dx = p.end.x - p.start.x, dy = p.end.y - p.start.y, dz = p.end.z - p.start.z;
  p.path_length = std::sqrt(dx * dx + dy * dy + dz * dz);
  fill_timing(p, p.path_length > 0);
  p.words = b.passed;
  machine_ = end;
  emit(std::move(p));
}

void Interpreter::traverse_to(const Axes& end) {
  const Block none;
  straight(none, Kind::traverse, end);
}

void Interpreter::feed_to(const Axes& end) {
  const Block none;
  straight(none, Kind::feed_line, end);
}

void Interpreter::arc(const Block& b, Direction dir) {
  const char* code = dir == Direction::cw ? "G2" : "G3";
  check_feed(b, code);
  const bool r_form = b.has('R');
  const auto [l1, l2, lnot] = plane_offset_letters(plane_);
  if (!r_form && !b.has(l1) && !b.has(l2) && !b.has(lnot)) error(std::string(code) + " with no R, I, J or K word");
  if (r_form && (b.has('I') || b.has('J') || b.has('K'))) error(std::string(code) + " with both R and I, J, K words");
  if (b.has(lnot)) error(std::string(1, lnot) + " word in an arc in the " + plane_code(plane_) + " plane");
  int turns = 1;
  if (b.has('P')) {
    const double pv = b.get('P');
    // A bound that keeps the count an int; no program turns a million times.
    if (pv > 1e6) error(std::string("P word of ") + code + " asks for more than a million turns");
    turns = static_cast<int>(std::lround(pv));
    if (std::fabs(pv - turns) > 0.001) error(std::string("P word of ") + code + " is not an integer");
    if (turns < 1) error(std::string("P word of ") + code + " must be 1 or more");
  }
  const ArcTolerances& tol = inches_ ? kInchArcs : kMmArcs;
  const auto [iu, iv, iw] = plane_axes(plane_);
  const Axes start_p = current_program();
  const Axes end_m = block_end(b, false);
  const Axes end_p = pending_target_ ? pending_target_->program : to_program(end_m);
  const double su = start_p.v[iu], sv = start_p.v[iv], eu = end_p.v[iu], ev = end_p.v[iv];
  double cu, cv;
  if (r_form) {
    // interp_arc.cc arc_data_r: the centre on the chord's bisector, on the
    // side that makes the short arc for R > 0, the long one for R < 0.
    const double radius = b.get('R');
    if (eu == su && ev == sv) error(std::string(code) + " R arc whose end is its start (a full circle needs I, J, K)");
    const double abs_r = std::fabs(radius);
    const double mu = (su + eu) / 2, mv = (sv + ev) / 2;
    double half = std::hypot(mu - eu, mv - ev);
    if (half - abs_r > tol.radius)
      error(std::string(code) + " R arc too small to reach its end: half chord " + std::to_string(half) + " > |R| " +
            std::to_string(abs_r) + " beyond the tolerance");
    if (half / abs_r > 1 - kSemicircleTiny) half = abs_r;
    const bool right = (dir == Direction::cw) == (radius > 0);
    const double theta = std::atan2(ev - sv, eu - su) + (right ? -std::numbers::pi / 2 : std::numbers::pi / 2);
    const double offset = abs_r * std::cos(std::asin(half / abs_r));
    cu = mu + offset * std::cos(theta);
    cv = mv + offset * std::sin(theta);
  } else {
    const double ou = b.has(l1) ? b.get(l1) : 0, ov = b.has(l2) ? b.get(l2) : 0;
    if (arc_centre_absolute_ && (!b.has(l1) || !b.has(l2)))
      error(std::string(1, b.has(l1) ? l2 : l1) + " word missing in an absolute-centre arc (G90.1)");
    cu = arc_centre_absolute_ ? ou : su + ou;
    cv = arc_centre_absolute_ ? ov : sv + ov;
    const double r1 = std::hypot(cu - su, cv - sv), r2 = std::hypot(cu - eu, cv - ev);
    if (r1 < tol.radius || r2 < tol.radius) error(std::string(code) + " arc of zero radius");
    // interp_arc.cc arc_data_ijk: far off in absolute terms, or off both
    // absolutely and relatively.
    const double abs_err = std::fabs(r1 - r2), rel_err = abs_err / std::max(r1, r2);
    if (abs_err > 100 * tol.spiral_abs || (rel_err > tol.spiral_rel && abs_err > tol.spiral_abs)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "radius to the end of the arc (%.4f) differs from the radius to its start (%.4f)",
                    r2, r1);
      error(std::string(code) + " " + buf);
    }
  }
  Piece p;
  p.kind = Kind::arc;
  p.plane = plane_;
  p.direction = dir;
  p.turns = turns;
  p.start = point_of(machine_);
  p.rotary_start = rotary_of(machine_);
  p.end = point_of(end_m);
  p.rotary_end = rotary_of(end_m);
  Axes centre_p = start_p;
  centre_p.v[iu] = cu;
  centre_p.v[iv] = cv;
  Axes centre_m = to_machine(centre_p);
  centre_m.v[iw] = machine_.v[iw];  // the start's, exactly
  p.centre = point_of(centre_m);
  p.radius = std::hypot(cu - su, cv - sv) * scale();
  p.end_radius = std::hypot(cu - eu, cv - ev) * scale();
  p.sweep = planner_sweep(su, sv, eu, ev, cu, cv, dir, turns, kFullTurnFuzz / scale());
  const double dw = end_m.v[iw] - machine_.v[iw];  // 0 exactly when the normal axis has no word
  p.path_length = std::hypot(planner_planar_length(p.radius, p.end_radius, p.sweep), dw);
  // The interpreter's own length (start radius, its turn) sets an
  // inverse-time arc's feed (interp_inverse.cc).
  const double interpreter_length =
      std::hypot(p.radius * interpreter_sweep(su, sv, eu, ev, cu, cv, dir, turns), dw);
  fill_timing(p, true, interpreter_length);
  p.words = b.passed;
  machine_ = end_m;
  emit(std::move(p));
}

}  // namespace ivm::gcode::detail
