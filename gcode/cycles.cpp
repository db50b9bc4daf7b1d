// Canned cycles (G73, G74, G81 .. G89) as LinuxCNC 2.9 runs them
// (interp_cycles.cc): each expands to its rapid and feed moves along the
// plane's normal axis, all reported under the cycle's line. In the plane's
// own coordinates a, b and its normal c: the hole's position, the
// retract plane R and the bottom; G98 retracts to the level the sequence of
// cycles started from (or R if higher), G99 to R; L repeats; G91 makes X Y
// (a b) increments from the current point, R an increment from the initial
// level and the bottom an increment from R.
#include "gcode/interpreter.hpp"

#include "gcode/plane.hpp"

#include <cmath>
#include <numbers>

namespace ivm::gcode::detail {

namespace {

// LinuxCNC's G83_RAPID_DELTA: how far above the last depth a peck comes
// back down at traverse rate (inches).
constexpr double kPeckClearanceInch = 0.010;

}  // namespace

void Interpreter::cycle(const Block& b) {
  const int code = cycle_code_;
  const Generating generating(generating_);
  const std::string name = "G" + std::to_string(code / 10);
  // Errors about the cycle itself are placed at its G code when the block
  // has it (else, a block that goes on with it, at the line's first word).
  const std::size_t code_at = b.g_column[g_motion];
  if (inverse_time_) error_at(code_at, "cannot use inverse time feed with canned cycles");
  if (f_word_ <= 0) error_at(code_at, name + " with no feed rate (F missing before the first feed move)");
  const bool continuing = cycle_continues_;
  const PlaneAxes& plane = plane_axes(plane_);
  const auto [iu, iv, iw] = plane.axes;
  const char au = axis_letter(iu), av = axis_letter(iv), aw = axis_letter(iw);
  for (const char rotary : {'A', 'B', 'C'})
    if (b.has(rotary)) error_at(b.at(rotary), std::string("cannot put an ") + rotary + " in a canned cycle");
  if ((code == 740 || code == 840) && plane_ != Plane::xy)
    error_at(code_at, "unsupported: " + name + " outside the XY plane (G17): LinuxCNC 2.9 moves other axes there");

  // R and the bottom, sticky within a sequence of the same cycle.
  double r_word;
  if (b.has('R')) r_word = b.get('R');
  else if (continuing) r_word = cycle_r_;
  else error_at(code_at, "R clearance plane unspecified in canned cycle " + name);
  if (!continuing && !b.has(aw))
    error_at(code_at, std::string(1, aw) + " value unspecified in " + plane.message_name + " plane canned cycle " + name);
  const double bottom_word = b.has(aw) ? b.get(aw) : cycle_z_;
  int repeats = 1;
  if (b.has('L')) {
    repeats = static_cast<int>(std::lround(b.get('L')));
    if (repeats <= 0) error_at(b.at('L'), "cannot do zero (or negative) repeats of a canned cycle (L)");
    if (repeats > 1000000) error_at(b.at('L'), "more than a million repeats of a canned cycle (L)");
  }
  double dwell_s = 0, q = 0;
  if (code == 820 || code == 860 || code == 880 || code == 890 || code == 740 || code == 840) {
    if (!b.has('P') && !continuing && code != 740 && code != 840) error_at(code_at, "dwell time P word missing with " + name);
    dwell_s = b.has('P') ? b.get('P') : cycle_p_;
    if (dwell_s < 0) error_at(b.at('P'), "negative dwell time");
    cycle_p_ = dwell_s;
  }
  if (code == 730 || code == 830) {
    if (!b.has('Q') && !continuing) error_at(code_at, "Q word missing with " + name);
    q = b.has('Q') ? b.get('Q') : cycle_q_;
    if (q <= 0) error_at(b.at('Q'), "negative or zero Q value used with " + name);
    cycle_q_ = q;
  }
  if ((code == 860 || code == 870 || code == 880) && spindle_ == 0) error_at(code_at, "spindle not turning in " + name);
  if (code == 840 && spindle_ <= 0) error_at(code_at, "spindle not turning clockwise in G84");
  if (code == 740 && spindle_ >= 0) error_at(code_at, "spindle not turning counterclockwise in G74");
  if (code == 870 && !continuing && !(b.has('I') && b.has('J') && b.has('K')))
    error_at(code_at, "I, J and K words needed with G87");

  const Axes start = current_program();
  double current_c = start.v[iw];
  double old_c;
  if (cycle_initial_) old_c = *cycle_initial_;
  else cycle_initial_ = old_c = current_c;
  double pa, pb, r, bottom, inc_a = 0, inc_b = 0, inc_radius = 0, inc_theta = 0;
  if (!incremental_) {
    r = r_word;
    bottom = bottom_word;
    Axes at = start;
    if (b.has(au)) at.v[iu] = b.get(au);
    if (b.has(av)) at.v[iv] = b.get(av);
    polar(b, at);
    pa = at.v[iu];
    pb = at.v[iv];
  } else {
    if (b.polar_radius) inc_radius = *b.polar_radius;
    if (b.polar_angle) inc_theta = *b.polar_angle * std::numbers::pi / 180;
    if (b.has(au)) inc_a = b.get(au);
    if (b.has(av)) inc_b = b.get(av);
    r = r_word + old_c;
    bottom = r + bottom_word;
    pa = start.v[iu];
    pb = start.v[iv];
  }
  if (r < bottom)
    error_at(b.at('R'), std::string("R less than ") + aw + " in canned cycle " + name + " in the " + plane.message_name + " plane");

  // A point of the cycle in program coordinates of the plane; coordinates
  // equal to the current ones keep their machine values exactly.
  auto to = [&](double a, double bb, double c, Axes& p) {
    const Axes now = current_program();
    p = now;
    p.v[iu] = a, p.v[iv] = bb, p.v[iw] = c;
    const Axes m = to_machine(p);
    Axes end = machine_;
    for (const int k : {iu, iv, iw})
      if (p.v[k] != now.v[k]) end.v[k] = m.v[k];
    return end;
  };
  // Each motion of the cycle, and the program point it reached, exact.
  auto rapid = [&](double a, double bb, double c) {
    Axes p;
    traverse_to(to(a, bb, c, p));
    note_program(machine_, p);
  };
  auto feed = [&](double a, double bb, double c) {
    Axes p;
    feed_to(to(a, bb, c, p));
    note_program(machine_, p);
  };

  // First, below the R plane: straight up to it.
  if (old_c < r) {
    rapid(start.v[iu], start.v[iv], r);
    old_c = r;
    current_c = old_c;
  }
  const double clear = retract_to_r_ ? r : old_c;
  const double peck_back = kPeckClearanceInch * (inches_ ? 1 : 25.4);
  double i_off = 0, j_off = 0, k_top = 0;
  if (code == 870) {
    i_off = b.has('I') ? b.get('I') : cycle_i_;
    j_off = b.has('J') ? b.get('J') : cycle_j_;
    k_top = b.has('K') ? b.get('K') : cycle_k_;
    cycle_i_ = i_off, cycle_j_ = j_off, cycle_k_ = k_top;
    if (incremental_) k_top += bottom;
  }
  for (int repeat = repeats; repeat > 0; --repeat) {
    pa += inc_a;
    pb += inc_b;
    // G91 polar increments: about the origin, each repeat (LinuxCNC's CYCLE_MACRO).
    if (inc_radius != 0 || inc_theta != 0) {
      if (pa == 0 && pb == 0) error_at(b.polar_at(), "incremental motion with polar coordinates is indeterminate at the origin");
      const double radius = std::hypot(pb, pa) + inc_radius, theta = std::atan2(pb, pa) + inc_theta;
      pa = radius * std::cos(theta);
      pb = radius * std::sin(theta);
    }
    if (repeat == repeats && current_c > r) {
      rapid(pa, pb, current_c);
      rapid(pa, pb, r);
    } else {
      rapid(pa, pb, clear);
      if (clear > r) rapid(pa, pb, r);
    }
    switch (code) {
      case 810:  // drill
        feed(pa, pb, bottom);
        rapid(pa, pb, clear);
        break;
      case 820:  // drill, dwell
        feed(pa, pb, bottom);
        dwell(dwell_s);
        rapid(pa, pb, clear);
        break;
      case 830:  // peck, back to R after each peck
      case 730:  // chip break, back a little
        for (double depth = r - q; depth > bottom; depth -= q) {
          feed(pa, pb, depth);
          if (code == 830) rapid(pa, pb, r);
          rapid(pa, pb, depth + peck_back);
        }
        feed(pa, pb, bottom);
        rapid(pa, pb, clear);
        break;
      case 740:  // tapping: feed in, reverse, dwell, feed out
      case 840:
        feed(pa, pb, bottom);
        dwell(dwell_s);
        feed(pa, pb, clear);
        break;
      case 850:  // bore, feed out
        feed(pa, pb, bottom);
        feed(pa, pb, r);
        rapid(pa, pb, clear);
        break;
      case 860:  // bore, spindle stop, rapid out
        feed(pa, pb, bottom);
        dwell(dwell_s);
        rapid(pa, pb, clear);
        break;
      case 870:  // back bore
        rapid(pa + i_off, pb + j_off, r);
        rapid(pa + i_off, pb + j_off, bottom);
        rapid(pa, pb, bottom);
        feed(pa, pb, k_top);
        feed(pa, pb, bottom);
        rapid(pa + i_off, pb + j_off, bottom);
        rapid(pa + i_off, pb + j_off, clear);
        rapid(pa, pb, clear);
        break;
      case 880: {  // bore, dwell, spindle stop: the operator retracts
        feed(pa, pb, bottom);
        dwell(dwell_s);
        // The operator's retract, by hand: taken as a rapid move along
        // the cycle's axis to where LinuxCNC's interpreter goes on from.
        rapid(pa, pb, clear);
        pending_.back().manual = true;
        break;
      }
      case 890:  // bore, dwell, feed out
        feed(pa, pb, bottom);
        dwell(dwell_s);
        feed(pa, pb, clear);
        break;
      default: error_at(code_at, "unsupported canned cycle " + name);
    }
  }
  cycle_z_ = bottom_word;
  cycle_r_ = r_word;
}

}  // namespace ivm::gcode::detail
