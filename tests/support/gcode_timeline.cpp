// A G-code program as a function of time: see gcode_timeline.hpp.
#include "support/gcode_timeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace ivm::test::timeline {

using namespace ivm::gcode;

Timeline::Timeline(std::vector<Piece> p) : pieces(std::move(p)) {
  for (const Piece& q : pieces) {
    start.push_back(total);
    total += q.duration;
  }
}

Point3 Timeline::position(double t) const {
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const double d = pieces[i].duration;
    if (d > 0 && t <= start[i] + d) return position_at(pieces[i], std::clamp((t - start[i]) / d, 0.0, 1.0));
  }
  return pieces.back().end;
}

Rotary Timeline::rotary(double t) const {
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const double d = pieces[i].duration;
    if (d > 0 && t <= start[i] + d) return rotary_at(pieces[i], std::clamp((t - start[i]) / d, 0.0, 1.0));
  }
  return pieces.back().rotary_end;
}

double distance(const Point3& a, const Point3& b) { return std::hypot(a.x - b.x, a.y - b.y, a.z - b.z); }

void expect_same_path(const Timeline& in, const Timeline& out) {
  EXPECT_NEAR(out.total, in.total, 1e-9 * in.total);
  for (int k = 0; k <= 20000; ++k) {
    const double t = in.total * k / 20000;
    const double gap = distance(in.position(t), out.position(t));
    ASSERT_LE(gap, 1e-5) << "at t = " << t;
  }
  // Every block of the input ends where a block of the output ends.
  for (std::size_t i = 0; i < in.pieces.size(); ++i) {
    const double end = in.start[i] + in.pieces[i].duration;
    double best = 1e300;
    for (std::size_t j = 0; j < out.pieces.size(); ++j)
      best = std::min(best, std::fabs(out.start[j] + out.pieces[j].duration - end));
    EXPECT_LE(best, 1e-9 * in.total) << "line " << in.pieces[i].line;
  }
}

}  // namespace ivm::test::timeline
