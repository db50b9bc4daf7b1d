// The box search (search/box_search.hpp) on toy deciders whose answers are
// known: the order of cells depth-first and best-first, the budget (which a
// decider may lower), the goal, the end of the run (stop, interrupt, time
// limit), and the cells left open for the caller.
#include "search/box_search.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

using namespace ivm::search;

namespace {

// A cell: an integer interval [lo, hi).
struct Range {
  int lo = 0, hi = 0;
};

// Settles unit ranges, splits the others at their middle; records the order.
struct Halver {
  std::vector<int> settled;
  Step<Range> decide(Range r) {
    if (r.hi - r.lo <= 1) {
      settled.push_back(r.lo);
      return Step<Range>::settled();
    }
    const int mid = (r.lo + r.hi) / 2;
    return Step<Range>::split({r.lo, mid}, {mid, r.hi});
  }
};

struct WiderFirst {
  bool operator()(const Range& a, const Range& b) const { return a.hi - a.lo > b.hi - b.lo; }
};

}  // namespace

TEST(BoxSearch, DepthFirstSettlesEveryCellInOrder) {
  DepthFirst<Range> open;
  open.push({0, 8});
  Halver h;
  Limits limits;
  const Outcome o = explore(open, h, limits);
  EXPECT_EQ(o.end, End::Exhausted);
  EXPECT_EQ(o.cells, 15u);  // 7 splits, 8 leaves
  EXPECT_EQ(h.settled, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_TRUE(open.empty());
}

TEST(BoxSearch, BestFirstTakesTheRankedCellFirst) {
  BestFirst<Range, WiderFirst> open;
  open.push({0, 1});
  open.push({10, 13});
  open.push({20, 22});
  open.push({30, 35});
  struct Settler {
    std::vector<int> order;
    Step<Range> decide(Range r) {
      order.push_back(r.lo);
      return Step<Range>::settled();
    }
  } d;
  Limits limits;
  explore(open, d, limits);
  EXPECT_EQ(d.order, (std::vector<int>{30, 10, 20, 0}));  // widths 5, 3, 2, 1
}

TEST(BoxSearch, TheBudgetLeavesTheRestOpen) {
  DepthFirst<Range> open;
  open.push({0, 8});
  Halver h;
  Limits limits{4, nullptr};
  const Outcome o = explore(open, h, limits);
  EXPECT_EQ(o.end, End::OverBudget);
  EXPECT_EQ(o.cells, 4u);
  // [0,8) -> [0,4) -> [0,2) -> [0,1) settled: open are [1,2), [2,4), [4,8).
  std::vector<int> left;
  open.drain([&](Range&& r) { left.push_back(r.lo); });
  EXPECT_EQ(left, (std::vector<int>{1, 2, 4}));
  EXPECT_TRUE(open.empty());
}

namespace {

// Lowers the budget when it first settles a cell at `at`, to one cell
// more than explore has counted (this one included); counts the cells
// itself too, to check explore's count.
struct Lowering : Halver {
  Limits* limits = nullptr;
  int at = 0;
  std::size_t seen = 0;
  Step<Range> decide(Range r) {
    ++seen;
    EXPECT_EQ(limits->cells, seen);
    if (r.lo == at && r.hi - r.lo == 1) limits->max_cells = limits->cells + 1;
    return Halver::decide(r);
  }
};

// Reaches its goal once `count` cells are settled.
struct Counting : Halver {
  std::size_t count = 0;
  bool goal_reached(const Range&) const { return settled.size() >= count; }
};

// Says the search is over at the first unit range it meets past `from`.
struct Finishing : Halver {
  int from = 0;
  Step<Range> decide(Range r) {
    if (r.hi - r.lo == 1 && r.lo >= from) return Step<Range>::finish();
    return Halver::decide(r);
  }
};

}  // namespace

TEST(BoxSearch, ADeciderMayLowerTheBudget) {
  DepthFirst<Range> open;
  open.push({0, 16});
  Lowering d;
  Limits limits;
  d.limits = &limits;
  d.at = 2;
  const Outcome o = explore(open, d, limits);
  EXPECT_EQ(o.end, End::OverBudget);
  EXPECT_EQ(o.cells, d.seen);
  EXPECT_EQ(d.settled, (std::vector<int>{0, 1, 2, 3}));  // one more cell after the lowering
}

TEST(BoxSearch, TheGoalEndsTheSearchBeforeTheNextCell) {
  DepthFirst<Range> open;
  open.push({0, 8});
  Counting d;
  d.count = 3;
  Limits limits;
  const Outcome o = explore(open, d, limits);
  EXPECT_EQ(o.end, End::Finished);
  EXPECT_EQ(d.settled.size(), 3u);
  EXPECT_FALSE(open.empty());
}

TEST(BoxSearch, ADecisionMayEndTheSearch) {
  DepthFirst<Range> open;
  open.push({0, 8});
  Finishing d;
  d.from = 5;
  Limits limits;
  const Outcome o = explore(open, d, limits);
  EXPECT_EQ(o.end, End::Finished);
  EXPECT_EQ(d.settled, (std::vector<int>{0, 1, 2, 3, 4}));
}

TEST(BoxSearch, AStopRequestEndsTheSearchWithItsReason) {
  RunControl control;
  DepthFirst<Range> open;
  open.push({0, 8});
  struct Stopper : Halver {
    RunControl* c = nullptr;
    Step<Range> decide(Range r) {
      if (r.lo == 3 && r.hi == 4) c->request_stop("first violation found");
      return Halver::decide(r);
    }
  } d;
  d.c = &control;
  Limits limits{1000, &control};
  const Outcome o = explore(open, d, limits);
  EXPECT_EQ(o.end, End::Stopped);
  EXPECT_EQ(d.settled, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(control.stop_reason(), "first violation found");
  control.request_stop("later reason");
  EXPECT_EQ(control.stop_reason(), "first violation found");  // the first reason stands
  EXPECT_EQ(control.cells(), o.cells);
}

TEST(BoxSearch, TheInterruptAndTheTimeLimitStopTheRun) {
  std::atomic<bool> interrupt{true};
  RunControl interrupted(&interrupt);
  DepthFirst<Range> open;
  open.push({0, 8});
  Halver h;
  Limits limits{1000, &interrupted};
  EXPECT_EQ(explore(open, h, limits).end, End::Stopped);
  EXPECT_TRUE(h.settled.empty());
  EXPECT_EQ(interrupted.stop_reason(), "interrupted");

  RunControl timed(nullptr, 1e-3);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_TRUE(timed.should_stop());
  EXPECT_EQ(timed.stop_reason(), "time limit reached");

  RunControl free_run;
  EXPECT_FALSE(free_run.should_stop());
}

TEST(BoxSearch, ProgressIsTheTasksSharesTimesHowFarEachIs) {
  RunControl control;
  EXPECT_EQ(control.fraction_done(), 0.0);
  control.task_progress(0, 0.5);  // before the tasks are planned: ignored
  control.plan_tasks({0.5, 0.25, 0.25});
  control.task_progress(0, 0.5);
  control.task_progress(1, 1.0);
  control.task_progress(0, 0.25);  // never lowered
  control.task_progress(7, 1.0);   // no such task
  EXPECT_DOUBLE_EQ(control.fraction_done(), 0.5 * 0.5 + 0.25);
  control.task_progress(2, 3.0);  // counted as done
  EXPECT_DOUBLE_EQ(control.fraction_done(), 0.75);
}
