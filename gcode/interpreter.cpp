// The interpreter (gcode/interpreter.hpp): its start from the options, the
// parameters it reads (the machine's offsets and homes, LinuxCNC's
// read-only named ones), and the execution of one block in LinuxCNC's order:
// the modes, a dwell, the motion mode, then offsets or the motion. The
// block's other parts are in files of their own: its words
// (interpreter_words.cpp), modes and tools (interpreter_modes.cpp), frames
// (interpreter_frames.cpp), offsets, G10, G28, G30 (interpreter_offsets.cpp),
// motions (interpreter_motion.cpp).
#include "gcode/interpreter.hpp"

#include "gcode/interpreter_common.hpp"
#include "gcode/plane.hpp"

#include <cctype>
#include <cmath>
#include <initializer_list>
#include <string>

namespace ivm::gcode::detail {

// ---- the interpreter ------------------------------------------------------------------

Interpreter::Interpreter(std::istream& in, std::string file, Options options)
    : options_(std::move(options)), params_(kParameterCount, 0.0) {
  if (!(options_.rapid_feed > 0) || !(options_.rapid_rotary_feed > 0))
    throw GcodeError(file, 0, 0, "rapid rates must be > 0");
  Source main;
  main.file = std::move(file);
  main.in = &in;
  main.pos = in.tellg();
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
  if (name == "_plane") return plane_axes(plane_).g_tenths;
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
      if (motion_ == Motion::none) {
        const std::size_t axis_at = b.first_at({'X', 'Y', 'Z', 'A', 'B', 'C'});
        error_at(axis_at ? axis_at : b.polar_at(), "axis words with no motion code (G0, G1, G2, G3) in effect");
      }
      motion(b, machine_coordinates);
    } else if (machine_coordinates) {
      error_at(b.g_column[g_nonmodal], "G53 with no motion");
    }
  }
  for (int m : b.m)
    if (m == 2 || m == 30) finished_ = true;
}

void Interpreter::motion(const Block& b, bool machine_coordinates) {
  if (machine_coordinates && motion_ != Motion::traverse && motion_ != Motion::feed)
    error_at(b.g_column[g_nonmodal], "G53 with an arc: G53 needs G0 or G1");
  if (machine_coordinates && incremental_) error_at(b.g_column[g_nonmodal], "G53 in incremental distance mode (G91)");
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

}  // namespace ivm::gcode::detail
