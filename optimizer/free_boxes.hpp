// Boxes of free values (one interval per free variable, in the order of the
// free variables) and rows of free values (one double per free variable):
// what the phases of optimize share about them. Unit tests:
// tests/optimizer/test_free_boxes.cpp.
#pragma once

#include "core/dag.hpp"

#include <cstddef>
#include <vector>

namespace ivm::opt {

// One value per free variable: a candidate row of the law, a fixed value.
using FreeValues = std::vector<double>;

// Joins boxes that touch along one variable and agree in the others (the
// halves a bisection left), so that a law may cross from one to the other.
std::vector<Box> merged(std::vector<Box> boxes);

// Is x in b (ends included)?
bool inside(const FreeValues& x, const Box& b);

// Does the segment from a to b stay in one box of `boxes`?
bool segment_inside(const FreeValues& a, const FreeValues& b, const std::vector<Box>& boxes);

// The non-empty intersections of a box of `a` with a box of `b`, in the
// order of a, then b.
std::vector<Box> intersections(const std::vector<Box>& a, const std::vector<Box>& b);

// Values inside boxes: a lattice of `per` points per variable (all the
// points for one variable; 3 per variable beyond) at the centres of equal
// cells, the widest boxes first (by the first variable), at most `cap` in
// all. A degenerate interval gives its value.
std::vector<FreeValues> lattice(std::vector<Box> boxes, int per, std::size_t cap);

}  // namespace ivm::opt
