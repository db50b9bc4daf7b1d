// The one box search of ivmotion, in the manner of Ibex's Solver and
// Optimizer, which share a loop and differ in what they do with a cell: a
// buffer of open cells (depth-first stack or best-first heap), a budget of
// cells, the run's control (time limit, Ctrl-C, a stop any part requests),
// and a decider that says what each cell is. The verifier's search of a
// constraint, the optimiser's admissible sets, the objective's maximum and
// the lower bound of the best law are four deciders on it (and the design
// paving and the cluster's tasks plug in the same way).
//
// A decider is any object with
//   Step<C> decide(C cell);             // what the cell is: settled, split, or the end
// and, optionally,
//   bool goal_reached(const C& next);   // the search is done before taking `next`
// It records what it learns itself: the search only keeps the cells open.
// Unit tests: tests/search/test_box_search.cpp.
#pragma once

#include "search/run_control.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace ivm::search {

// What a decision makes of a cell.
template <class C>
struct Step {
  enum class Kind {
    Settled,  // nothing more to search in it (what it is, the decider recorded)
    Split,    // search `first` and `second` instead (`first` first, depth-first)
    Finish,   // the decider's goal is reached: the search ends here
  };
  Kind kind = Kind::Settled;
  C first{}, second{};

  static Step settled() { return {}; }
  static Step split(C a, C b) { return {Kind::Split, std::move(a), std::move(b)}; }
  static Step finish() { return {Kind::Finish, {}, {}}; }
};

// Depth-first: a split's first half is searched next.
template <class C>
class DepthFirst {
 public:
  bool empty() const { return cells_.empty(); }
  std::size_t size() const { return cells_.size(); }
  const C& next() const { return cells_.back(); }
  void push(C c) { cells_.push_back(std::move(c)); }
  void push_split(C first, C second) {
    cells_.push_back(std::move(second));
    cells_.push_back(std::move(first));
  }
  C pop() {
    C c = std::move(cells_.back());
    cells_.pop_back();
    return c;
  }
  // Hands every open cell to f (in the order they would be searched) and
  // empties the buffer.
  template <class F>
  void drain(F&& f) {
    for (; !cells_.empty(); cells_.pop_back()) f(std::move(cells_.back()));
  }

 private:
  std::vector<C> cells_;
};

// Best-first: the open cell that `Before` ranks first (Before(a, b): a is
// searched before b) is searched next.
template <class C, class Before>
class BestFirst {
 public:
  explicit BestFirst(Before before = {}) : before_(std::move(before)) {}
  bool empty() const { return cells_.empty(); }
  std::size_t size() const { return cells_.size(); }
  const C& next() const { return cells_.front(); }
  void push(C c) {
    cells_.push_back(std::move(c));
    std::push_heap(cells_.begin(), cells_.end(), later());
  }
  void push_split(C first, C second) {
    push(std::move(first));
    push(std::move(second));
  }
  C pop() {
    std::pop_heap(cells_.begin(), cells_.end(), later());
    C c = std::move(cells_.back());
    cells_.pop_back();
    return c;
  }
  template <class F>
  void drain(F&& f) {
    while (!cells_.empty()) f(pop());
  }
  // The open cells, in no particular order.
  const std::vector<C>& cells() const { return cells_; }

 private:
  // std::*_heap keep the largest first under their comparator.
  auto later() const {
    return [this](const C& a, const C& b) { return before_(b, a); };
  }
  std::vector<C> cells_;
  Before before_;
};

// What bounds a search. A decider may lower max_cells while it runs (the
// verifier does, once a witness is found, to bound the mapping that follows).
struct Limits {
  std::size_t max_cells = std::numeric_limits<std::size_t>::max();
  RunControl* control = nullptr;  // null: no time limit, no interrupt, no progress
  // The cells decided so far: explore counts them here (from 0 for a fresh
  // Limits), so that a decider lowering max_cells can read how far it is.
  std::size_t cells = 0;
};

enum class End {
  Exhausted,   // every cell settled
  Finished,    // the decider's goal reached
  OverBudget,  // max_cells decided; the rest stays open
  Stopped,     // the run control said stop; the rest stays open
};

struct Outcome {
  End end = End::Exhausted;
  std::size_t cells = 0;  // cells decided
};

// Searches `open` (holding the root cells) until it is empty, the decider's
// goal is reached, the budget is spent or the run is stopped. The cells left
// open stay in `open` for the caller.
template <class Buffer, class Decider>
Outcome explore(Buffer& open, Decider& decider, Limits& limits) {
  auto ended = [&](End end) { return Outcome{end, limits.cells}; };
  while (!open.empty()) {
    if constexpr (requires { decider.goal_reached(open.next()); }) {
      if (decider.goal_reached(open.next())) return ended(End::Finished);
    }
    if (limits.cells >= limits.max_cells) return ended(End::OverBudget);
    if (limits.control && limits.control->should_stop()) return ended(End::Stopped);
    ++limits.cells;
    if (limits.control) limits.control->count_cell();
    auto step = decider.decide(open.pop());
    using Kind = typename decltype(step)::Kind;
    if (step.kind == Kind::Split) {
      open.push_split(std::move(step.first), std::move(step.second));
    } else if (step.kind == Kind::Finish) {
      return ended(End::Finished);
    }
  }
  return ended(End::Exhausted);
}

}  // namespace ivm::search
