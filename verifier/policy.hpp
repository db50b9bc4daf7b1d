// The verifier's tuning constants, named in one place. None of them affects
// soundness: they decide how much effort goes where, and so which questions
// end `unknown`. They never depend on the thread count, so that every
// --threads N gives the same verdicts and witnesses.
#pragma once

#include <cstddef>

namespace ivm::steps {

struct SearchPolicy {
  // The time range is cut into this many slices, searched independently
  // (and in parallel) after the whole-domain probe.
  int time_slices = 16;
  // Per path from the root: beyond this many splits of uncertain and free
  // ranges, only time is split (tolerances are small perturbations).
  int max_uncertain_splits = 24;
  // An uncertain range narrower than this share of its domain is not split.
  double uncertain_min_share = 1.0 / 4096;
  // A box is decided again after a contraction at most this often (the
  // first cell of a run, the probe, up to the second count: HC4 nearly to
  // its fixpoint there).
  int decide_rounds = 4;
  int first_cell_rounds = 16;
  // A contraction counts when some range keeps less than this share of its
  // width (below that, deciding again costs more than it gains).
  double shrink_ratio = 0.9;

  // Shaving of the first cell's time range (decide.hpp, DecideContext::
  // shave_tests): the first slab is this share of the range, the smallest
  // this share of it, and at most this many slabs are tried over both ends
  // (none for a determinant, verifier/model.cpp).
  double shave_first_share = 1.0 / 16;
  double shave_min_share = 1.0 / 65536;
  int shave_tests = 96;

  // Budgets in boxes, set for a reference constraint of `reference_cost`
  // (cone nodes x (variables + 1): a leg, ~100 nodes over ~10 variables) and
  // scaled down in proportion for costlier ones (a 6x6 determinant over 40
  // tolerances costs fifty times more per box).
  double reference_cost = 1000;
  double default_max_boxes = 1e6;         // per constraint, over all its slices
  std::size_t min_boxes_per_slice = 1000;  // floor of the scaled default
  // After a slice's first witness the verdict is known; this many more
  // boxes (scaled, at least `min_mapping_boxes`) go to mapping where the
  // constraint fails.
  double mapping_boxes = 1000;
  std::size_t min_mapping_boxes = 64;
  // Boxes holding a witness are split in time, down to this share of the
  // time range (or the resolution, if coarser), to map the violated ranges.
  double mapping_share = 1.0 / 8192;
  // The default time resolution: this share of the time range.
  double default_resolution_share = 1e-6;

  // NLopt COBYLA point refinement at the leaves: evaluations allowed,
  // `cobyla_evaluations + cobyla_evaluations_per_var * n` for n moving
  // variables (a count, never a time: results must not depend on the load).
  int cobyla_evaluations = 40;
  int cobyla_evaluations_per_var = 8;
  // Whether leaves try the NLopt refinement at all (its cost grows with the
  // cube of the moving variables: a search that only needs some witness, as
  // the optimiser's, may go without).
  bool refine_leaves = true;
};

}  // namespace ivm::steps
