// What the search knows about one constraint (its model, computed once per
// run, and its box budgets), and the unit of the search: a cell.
#pragma once

#include "core/problem.hpp"
#include "verifier/policy.hpp"

#include <cstdint>
#include <vector>

namespace ivm::steps {

// What one constraint needs, computed once per run.
struct ConstraintModel {
  const Constraint* c = nullptr;
  std::vector<NodeId> cone;         // expr, lo and hi
  std::vector<NodeId> expr_cone;    // expr only (HC4 root)
  std::vector<std::uint32_t> vars;  // variables the constraint depends on, sorted
  // When the expression is det(K), abs(det(K)) or -det(K): the det node and
  // the operation around it (Op::Const for none), for the centred bounders.
  NodeId det = kNoNode;
  Op det_wrap = Op::Const;
  // Some constant sub-expression was left unfolded because it may be
  // undefined: no box can ever be proven, and splitting cannot change that.
  bool maybe_undefined_constant = false;
  // The cone holds a jump (a second derivative through a kink): undefined
  // where the speed jumps, which it does not at an end of the time range
  // (only the range's inside counts there).
  bool jumps = false;
};

ConstraintModel make_model(const Problem& p, const Constraint& c);

// A constraint's model and the box budgets of its searches.
struct ConstraintPlan {
  ConstraintModel model;
  std::size_t max_boxes = 0;       // boxes the constraint may process, over all its slices
  std::size_t mapping_budget = 0;  // further boxes once a slice holds a witness
  int shave_tests = 0;             // slabs the first cell's time shaving may try
  // The share of max_boxes of slice `s` of `n`: every box goes to some slice,
  // none is added.
  std::size_t slice_budget(std::size_t s, std::size_t n) const {
    return max_boxes / n + (s < max_boxes % n ? 1 : 0);
  }
};

// The plan of constraint `c`. `max_boxes` > 0 is the budget as given
// (--max-boxes, never raised); 0 gives the policy's default scaled by the
// cost of a box.
ConstraintPlan make_plan(const Problem& p, const Constraint& c, std::size_t max_boxes, const SearchPolicy& policy);

// A box of the search, with what its path from the root left.
struct Cell {
  Box box;
  int uncertain_splits = 0;  // splits of non-time ranges on the path
  double weight = 1;         // share of the run's (constraint x box) volume, for progress
};

}  // namespace ivm::steps
