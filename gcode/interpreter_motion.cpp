// The interpreter's motions, each timed and pushed as a piece: straight
// moves, dwells, and arcs with LinuxCNC's checks and tolerances
// (interp_arc.cc), their centre from R or from I J K.
#include "gcode/interpreter.hpp"

#include "gcode/interpreter_common.hpp"
#include "gcode/plane.hpp"
#include "gcode/timing.hpp"

#include <algorithm>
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

}  // namespace

// ---- motions ------------------------------------------------------------------------------

// Errors at the block's motion code when it has one, else at its first word.
void Interpreter::check_feed(const Block& b, const char* code) const {
  if (inverse_time_) {
    if (!b.has('F')) error_at(b.g_column[g_motion], std::string(code) + " in inverse time (G93) with no F word");
    if (b.get('F') <= 0) error_at(b.at('F'), std::string(code) + " in inverse time (G93) with F 0");
  } else if (f_word_ <= 0) {
    error_at(b.g_column[g_motion], std::string(code) + " with no feed rate (F missing before the first feed move)");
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

// An arc's P word: its turns (1 without it), a whole number from 1.
int Interpreter::arc_turns(const Block& b, const char* code) const {
  if (!b.has('P')) return 1;
  const double pv = b.get('P');
  // A bound that keeps the count an int; no program turns a million times.
  if (pv > 1e6) error_at(b.at('P'), std::string("P word of ") + code + " asks for more than a million turns");
  const int turns = static_cast<int>(std::lround(pv));
  if (std::fabs(pv - turns) > 0.001) error_at(b.at('P'), std::string("P word of ") + code + " is not an integer");
  if (turns < 1) error_at(b.at('P'), std::string("P word of ") + code + " must be 1 or more");
  return turns;
}

// interp_arc.cc arc_data_r: the centre on the chord's bisector, on the
// side that makes the short arc for R > 0, the long one for R < 0.
std::array<double, 2> Interpreter::r_arc_centre(const Block& b, Direction dir, const char* code,
                                                const ArcEnds& ends) const {
  const ArcTolerances& tol = inches_ ? kInchArcs : kMmArcs;
  const auto [su, sv, eu, ev] = ends;
  const double radius = b.get('R');
  if (eu == su && ev == sv) error_at(b.at('R'), std::string(code) + " R arc whose end is its start (a full circle needs I, J, K)");
  const double abs_r = std::fabs(radius);
  const double mu = (su + eu) / 2, mv = (sv + ev) / 2;
  double half = std::hypot(mu - eu, mv - ev);
  if (half - abs_r > tol.radius)
    error_at(b.at('R'), std::string(code) + " R arc too small to reach its end: half chord " + std::to_string(half) + " > |R| " +
          std::to_string(abs_r) + " beyond the tolerance");
  if (half / abs_r > 1 - kSemicircleTiny) half = abs_r;
  const bool right = (dir == Direction::cw) == (radius > 0);
  const double theta = std::atan2(ev - sv, eu - su) + (right ? -std::numbers::pi / 2 : std::numbers::pi / 2);
  const double offset = abs_r * std::cos(std::asin(half / abs_r));
  return {mu + offset * std::cos(theta), mv + offset * std::sin(theta)};
}

// The centre from the words l1, l2 (offsets from the start, or the centre
// itself in G90.1), checked as interp_arc.cc arc_data_ijk does: a radius
// of at least the tolerance at both ends, and a spiral only within it.
std::array<double, 2> Interpreter::ijk_arc_centre(const Block& b, const char* code, char l1, char l2,
                                                  const ArcEnds& ends) const {
  const ArcTolerances& tol = inches_ ? kInchArcs : kMmArcs;
  const auto [su, sv, eu, ev] = ends;
  const double ou = b.has(l1) ? b.get(l1) : 0, ov = b.has(l2) ? b.get(l2) : 0;
  if (arc_centre_absolute_ && (!b.has(l1) || !b.has(l2)))
    error_at(b.g_column[g_motion], std::string(1, b.has(l1) ? l2 : l1) + " word missing in an absolute-centre arc (G90.1)");
  const double cu = arc_centre_absolute_ ? ou : su + ou;
  const double cv = arc_centre_absolute_ ? ov : sv + ov;
  const double r1 = std::hypot(cu - su, cv - sv), r2 = std::hypot(cu - eu, cv - ev);
  if (r1 < tol.radius || r2 < tol.radius) error_at(b.g_column[g_motion], std::string(code) + " arc of zero radius");
  // Far off in absolute terms, or off both absolutely and relatively.
  const double abs_err = std::fabs(r1 - r2), rel_err = abs_err / std::max(r1, r2);
  if (abs_err > 100 * tol.spiral_abs || (rel_err > tol.spiral_rel && abs_err > tol.spiral_abs)) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "radius to the end of the arc (%.4f) differs from the radius to its start (%.4f)",
                  r2, r1);
    error_at(b.g_column[g_motion], std::string(code) + " " + buf);
  }
  return {cu, cv};
}

void Interpreter::arc(const Block& b, Direction dir) {
  const char* code = dir == Direction::cw ? "G2" : "G3";
  check_feed(b, code);
  const bool r_form = b.has('R');
  const auto [iu, iv, iw] = plane_axes(plane_).axes;
  // The centre offsets along the plane's first and second axis; the normal's is refused.
  const char l1 = centre_letter(iu), l2 = centre_letter(iv), lnot = centre_letter(iw);
  if (!r_form && !b.has(l1) && !b.has(l2) && !b.has(lnot))
    error_at(b.g_column[g_motion], std::string(code) + " with no R, I, J or K word");
  if (r_form && (b.has('I') || b.has('J') || b.has('K')))
    error_at(b.first_at({'I', 'J', 'K'}), std::string(code) + " with both R and I, J, K words");
  if (b.has(lnot)) error_at(b.at(lnot), std::string(1, lnot) + " word in an arc in the " + plane_code(plane_) + " plane");
  const int turns = arc_turns(b, code);
  const Axes start_p = current_program();
  const Axes end_m = block_end(b, false);
  const Axes end_p = pending_target_ ? pending_target_->program : to_program(end_m);
  const ArcEnds ends{start_p.v[iu], start_p.v[iv], end_p.v[iu], end_p.v[iv]};
  const auto [su, sv, eu, ev] = ends;
  const auto [cu, cv] = r_form ? r_arc_centre(b, dir, code, ends) : ijk_arc_centre(b, code, l1, l2, ends);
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
