// The admissible set of one time step (seed paper, section 6.2): the free
// values for which every constraint holds at every instant of the step and
// for every uncertain value, as a union of boxes, by branch and bound over
// the free variables. Each box of free values is decided by the verifier's
// search (verifier/search.hpp) on the problem restricted to the step and to
// the box; a box is excluded when some constraint fails for every free value
// in it at one certified instant and uncertain value.
#pragma once

#include "core/problem.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace ivm::opt {

struct AdmissibleOptions {
  // A box of free values narrower than this share of each free domain (in
  // every free variable) is not split: it stays undecided.
  double resolution_share = 1.0 / 256;
  // Boxes each constraint's search may process on one box of free values
  // (fewer on wide ones). Few: a box the search cannot prove quickly is
  // usually one that straddles the set's border, and splitting it does
  // better (16 rather than 64 halves the work on the tilted 5-axis path).
  std::size_t max_boxes = 16;
  // Searches run only on boxes of free values at most this share of each
  // free domain (wider ones are decided by enclosures, or split).
  double search_share = 1.0 / 32;
  // The border of the set is then contracted: an undecided box that touches
  // an admissible one along a free variable is cut by bisection from that
  // side, each admissible slice joining the set, down to this share of the
  // domain. A law that runs along a leg's stroke limit would otherwise stay
  // up to a resolution (1/256 of the domain: 0.025 rad of a spin) away from
  // it, and peak higher for it. With one free variable only (with more, the
  // border is a surface of boxes at the resolution, too many to cut); 0:
  // not contracted.
  double border_share = 1.0 / 4096;
};

struct StepSet {
  Interval time;                    // the step
  std::vector<Box> admissible;      // boxes of free values (free variables only, in `free_vars` order)
  std::vector<Box> excluded;        // proven inadmissible
  std::vector<std::string> excluded_by;  // per excluded box: the constraint that excludes it
  std::vector<double> excluded_at;       // per excluded box: the instant where it is excluded
  std::vector<Box> undecided;
  std::size_t boxes = 0;            // boxes of the verifier's searches
  // Every free value is proven inadmissible (no undecided box, none
  // admissible). Each box at its own instant: this proves no law only when
  // the step is an instant (see optimize, which checks instants).
  bool infeasible() const { return admissible.empty() && undecided.empty(); }
};

// The indices of the free variables of `p`, in order.
std::vector<std::size_t> free_variables(const Problem& p);

StepSet admissible_set(const Problem& p, const Interval& step, const AdmissibleOptions& options);

}  // namespace ivm::opt
