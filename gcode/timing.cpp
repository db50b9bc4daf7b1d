// How LinuxCNC runs and times a motion (gcode/timing.hpp).
#include "gcode/timing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ivm::gcode {

namespace {

constexpr double kMmPerInch = 25.4;
// posemath's DOUBLE_FUZZ (the direction test of an arc) and CIRCLE_FUZZ (an
// arc of angle 0 gets half of it).
constexpr double kDoubleFuzz = 2.2204460492503131e-16;
constexpr double kCircleFuzz = 1e-6;

}  // namespace

double interpreter_sweep(double su, double sv, double eu, double ev, double cu, double cv, Direction dir, int turns) {
  const double two_pi = 2 * std::numbers::pi;
  double alpha = std::atan2(sv - cv, su - cu);
  double beta = std::atan2(ev - cv, eu - cu);
  double theta;
  if (dir == Direction::ccw) {
    if (beta <= alpha) beta += two_pi;
    theta = beta - alpha;
  } else {
    if (alpha <= beta) alpha += two_pi;
    theta = alpha - beta;
  }
  return theta + (turns - 1) * two_pi;
}

double planner_sweep(double su, double sv, double eu, double ev, double cu, double cv, Direction dir, int turns,
                     double fuzz) {
  const double two_pi = 2 * std::numbers::pi;
  // Square roots of sums, as posemath's magnitudes: at the thresholds the
  // last bit decides.
  const double tu = su - cu, tv = sv - cv, r = std::sqrt(tu * tu + tv * tv);
  const double ru = eu - cu, rv = ev - cv, re = std::sqrt(ru * ru + rv * rv);
  const double xu = re > 0 ? ru / re * r : 0, xv = re > 0 ? rv / re * r : 0;  // the end's direction, radius r
  const double cosine = (tu * xu + tv * xv) / (r * r);
  double angle = cosine > 1 ? 0.0 : cosine < -1 ? std::numbers::pi : std::acos(cosine);
  const double ahead = (tu * xv - tv * xu) * (dir == Direction::ccw ? 1.0 : -1.0);
  if (ahead < kDoubleFuzz) angle = two_pi - angle;
  if (std::sqrt((eu - su) * (eu - su) + (ev - sv) * (ev - sv)) < fuzz) angle = two_pi;
  angle += (turns - 1) * two_pi;
  if (angle == 0) angle += kCircleFuzz / 2;
  return angle;
}

double planner_planar_length(double r0, double r1, double sweep) {
  if (r0 == r1) return r0 * sweep;
  const double k = (r1 - r0) / sweep;
  return sweep * (std::hypot(r0, k) + std::hypot(r1, k)) / 2;
}

void time_piece(Piece& p, bool xyz_moves, const FeedState& feed, double interpreter_length) {
  const double scale = feed.inches ? kMmPerInch : 1.0;
  const double da = p.rotary_end.a - p.rotary_start.a, db = p.rotary_end.b - p.rotary_start.b,
               dc = p.rotary_end.c - p.rotary_start.c;
  const double rotary = std::sqrt(da * da + db * db + dc * dc);
  p.path_in_degrees = !xyz_moves && rotary > 0;
  if (p.path_in_degrees) p.path_length = rotary;
  p.f_word = p.kind == Kind::traverse ? 0 : feed.f_word;
  if (p.kind == Kind::traverse) {
    p.feed_mode = FeedMode::rapid;
    p.feed = feed.rapid_feed;
    p.rate = p.path_in_degrees ? feed.rapid_rotary_feed : feed.rapid_feed;
    p.duration = p.path_length > 0 ? 60 * p.path_length / p.rate : 0;
  } else if (feed.inverse_time) {
    p.feed_mode = FeedMode::inverse_time;
    p.feed = p.rate = feed.f_word;
    p.duration = p.path_length > 0 ? 60 / feed.f_word : 0;
    // LinuxCNC (2.9, interp_inverse.cc) feeds an inverse-time move at
    // max(0.1, length x F) program units (degrees) per minute, the length the
    // interpreter's; the planner runs its own length at that feed. A move so
    // short that length x F < 0.1 runs at the floor, and lasts longer than
    // 1/F; an arc the planner runs longer or shorter than the interpreter
    // measures it (a spiral, an end within its fuzz of the start) lasts its
    // length over that feed.
    const double planned = p.path_in_degrees ? p.path_length : p.path_length / scale;
    const double measured = interpreter_length >= 0 && !p.path_in_degrees ? interpreter_length / scale : planned;
    if (feed.inverse_rate >= 0 && planned > 0) {
      // The feed LinuxCNC's interpreter set, as its canon layer reports it.
      p.inverse_time_by_rate = true;
      p.rate = feed.inverse_rate;
      p.rate_inches = feed.inches && !p.path_in_degrees;
      p.duration = 60 * planned / p.rate;
    } else if (planned > 0 && (measured * feed.f_word < kInverseTimeFloor || measured != planned)) {
      p.inverse_time_by_rate = true;
      p.rate = std::max(kInverseTimeFloor, measured * feed.f_word);
      p.rate_inches = feed.inches && !p.path_in_degrees;
      p.duration = 60 * planned / p.rate;
    }
  } else {
    p.feed_mode = FeedMode::units_per_minute;
    p.feed = feed.f_word * scale;
    p.rate = feed.f_word;
    p.rate_inches = feed.inches && !p.path_in_degrees;
    const double rate = p.path_in_degrees ? feed.f_word : p.feed;
    p.duration = p.path_length > 0 ? 60 * p.path_length / rate : 0;
  }
}

}  // namespace ivm::gcode
