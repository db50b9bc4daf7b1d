// How LinuxCNC runs and times a motion, shared by the built-in reader and
// the LinuxCNC front end (gcode/linuxcnc_frontend.hpp): the angle and the
// length its motion planner gives an arc (posemath's pmCircleInit, the fit of
// blendmath.c), the angle its interpreter measures (find_turn), and a
// piece's feed and duration from the feed state it was programmed in.
#pragma once

#include "gcode/reader.hpp"

namespace ivm::gcode {

// LinuxCNC's planner (posemath CART_FUZZ, mm on a metric machine): an arc
// whose end is this close to its start in the plane is a full turn.
inline constexpr double kFullTurnFuzz = 1e-8;
// The slowest feed of an inverse-time move, program units (or degrees) per
// minute (interp_inverse.cc).
inline constexpr double kInverseTimeFloor = 0.1;

// The angle the interpreter turns from start (su, sv) to end (eu, ev) about
// the centre (cu, cv), > 0, in the arc's direction, plus (turns - 1) full
// turns (interp_find.cc's find_turn): an end exactly at the start is a full
// turn. It sets the feed of an inverse-time arc.
double interpreter_sweep(double su, double sv, double eu, double ev, double cu, double cv, Direction dir, int turns);

// The angle LinuxCNC's motion planner turns (posemath's pmCircleInit, which
// the machine runs; rs274 prints only the end): the angle between the
// radius to the start and the direction of the end, from the cosine, the
// other way round (2 pi minus it) unless the end lies certainly ahead in
// the arc's direction; a full turn when the end is within `fuzz` of the
// start in the plane; plus the extra turns; an angle of 0 becomes half of
// CIRCLE_FUZZ. So an end a hair behind the start is a turn of 2 pi minus
// the hair, ending where the program says; an end a hair ahead (over
// CART_FUZZ away) is a tiny arc, not a full turn.
double planner_sweep(double su, double sv, double eu, double ev, double cu, double cv, Direction dir, int turns,
                     double fuzz);

// The planar length LinuxCNC's planner gives an arc of `sweep` radians from
// radius r0 to r1 (blendmath.c's fit of the spiral's arc length, which it
// times the arc by): the mean of the slopes sqrt(r^2 + k^2) at its ends
// times the sweep, k = (r1 - r0) / sweep; r0 x sweep for a circle.
double planner_planar_length(double r0, double r1, double sweep);

// The feed a motion was programmed with.
struct FeedState {
  bool inverse_time = false;  // G93
  double f_word = 0;          // F as programmed: program units (degrees) per minute, or 1/min in G93
  bool inches = false;        // G20
  double rapid_feed = 0, rapid_rotary_feed = 0;  // the machine's, mm/min and degrees/min
  // G93 as LinuxCNC's canon layer reports it (the LinuxCNC front end): the
  // feed its interpreter set, program units (degrees) per minute, which the
  // planner runs the motion at; < 0 when F is known instead.
  double inverse_rate = -1;
};

// The piece's feed, rate and duration (its kind, ends and path_length set):
// a traverse at the rapid rate, a feed at F, in G93 in 1/F minutes, or at
// LinuxCNC's inverse-time feed max(0.1, length x F) with the interpreter's
// length (`interpreter_length`, mm; < 0: the piece's own) when the planner's
// length differs or the floor applies. A move of the rotary axes alone is
// timed by their travel in degrees.
void time_piece(Piece& p, bool xyz_moves, const FeedState& feed, double interpreter_length = -1);

}  // namespace ivm::gcode
