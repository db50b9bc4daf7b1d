// Boxes of free values (optimizer/free_boxes.hpp): halves joined, segments
// inside one box, intersections, lattices.
#include "optimizer/free_boxes.hpp"
#include "optimizer/fixture.hpp"

#include <gtest/gtest.h>

using namespace ivm;
using namespace ivm::opt_fixture;

TEST(FreeBoxes, TouchingHalvesAreJoinedOthersKept) {
  const std::vector<Box> m = opt::merged({box1(0, 0.5), box1(2, 3), box1(0.5, 1)});
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0], box1(0, 1));
  EXPECT_EQ(m[1], box1(2, 3));
  // Two variables: joined along the one where they differ, not when both differ.
  const Box a{Interval(0, 1), Interval(0, 1)}, b{Interval(1, 2), Interval(0, 1)}, c{Interval(2, 3), Interval(1, 2)};
  const std::vector<Box> m2 = opt::merged({a, b, c});
  ASSERT_EQ(m2.size(), 2u);
  EXPECT_EQ(m2[0], (Box{Interval(0, 2), Interval(0, 1)}));
  EXPECT_EQ(m2[1], c);
}

TEST(FreeBoxes, ASegmentMustStayInOneBox) {
  const std::vector<Box> boxes{box1(0, 1), box1(1, 2)};
  EXPECT_TRUE(opt::segment_inside({0.2}, {0.9}, boxes));
  EXPECT_TRUE(opt::segment_inside({1}, {2}, boxes));  // ends included
  EXPECT_FALSE(opt::segment_inside({0.5}, {1.5}, boxes));  // across two boxes
  EXPECT_FALSE(opt::segment_inside({0.5}, {2.5}, boxes));
  EXPECT_TRUE(opt::inside({0.5, 3}, Box{Interval(0, 1), Interval(3, 4)}));
  EXPECT_FALSE(opt::inside({0.5, 2.9}, Box{Interval(0, 1), Interval(3, 4)}));
}

TEST(FreeBoxes, IntersectionsKeepTheNonEmptyOnes) {
  const std::vector<Box> x = opt::intersections({box1(0, 1), box1(2, 3)}, {box1(0.5, 2.5), box1(5, 6)});
  ASSERT_EQ(x.size(), 2u);
  EXPECT_EQ(x[0], box1(0.5, 1));
  EXPECT_EQ(x[1], box1(2, 2.5));
  EXPECT_TRUE(opt::intersections({box1(0, 1)}, {box1(2, 3)}).empty());
}

TEST(FreeBoxes, ALatticeAtTheCentresOfEqualCellsWidestBoxFirst) {
  const std::vector<opt::FreeValues> l = opt::lattice({box1(4, 5), box1(0, 2)}, 4, 32);
  ASSERT_EQ(l.size(), 8u);
  const double want[] = {0.25, 0.75, 1.25, 1.75, 4.125, 4.375, 4.625, 4.875};
  for (std::size_t i = 0; i < 8; ++i) EXPECT_DOUBLE_EQ(l[i][0], want[i]) << i;
  EXPECT_EQ(opt::lattice({box1(0, 2)}, 4, 3).size(), 3u);  // the cap
  const std::vector<opt::FreeValues> point = opt::lattice({Box{Interval(0.3)}}, 4, 32);
  ASSERT_FALSE(point.empty());
  for (const auto& x : point) EXPECT_EQ(x[0], 0.3);
  // Two variables: 3 x 3.
  const std::vector<opt::FreeValues> two = opt::lattice({Box{Interval(0, 3), Interval(0, 6)}}, 8, 32);
  ASSERT_EQ(two.size(), 9u);
  EXPECT_DOUBLE_EQ(two[0][0], 0.5);
  EXPECT_DOUBLE_EQ(two[0][1], 1);
  EXPECT_DOUBLE_EQ(two[1][0], 1.5);  // the first variable varies first
  EXPECT_DOUBLE_EQ(two[1][1], 1);
  EXPECT_DOUBLE_EQ(two[8][0], 2.5);
  EXPECT_DOUBLE_EQ(two[8][1], 5);
}
