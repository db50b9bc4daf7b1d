// Time laws of free variables: piecewise linear through knots (t_i, v_i),
// the real numbers a table's decimals spell. What `verify --law` certifies,
// and what the optimiser will write.
//
// A law is verified one segment [t_k, t_k+1] at a time, on a copy of the
// problem in which the variable's node is replaced by the expression
//   v_k + s_k (T - t_k) + (s_k-1 - s_k) min(0, T - t_k) + (s_k+1 - s_k) max(0, T - t_k+1)
// (s_j the slope of segment j; a term is left out where its neighbour does
// not exist). On [t_k-1, t_k+2] it is the law itself, so the segment's time
// range may be the outer enclosure of [t_k, t_k+1]: the instants within a
// rounding of a knot, on its other side, still see the law's true value.
#pragma once

#include "core/problem.hpp"

#include <vector>

namespace ivm {

struct LawKnot {
  Interval t, value;  // enclosures of the real knot
  // Their exact decimal spellings (the table's text), or "" when not known:
  // with them, a row through which the law runs straight (collinear with
  // its neighbours, checked exactly) is no kink.
  std::string t_text, value_text;
};

// The law of one free variable. Knots' times strictly increase and their
// enclosures are disjoint; at least two knots. Every law of one question has
// the same knot times.
struct VariableLaw {
  std::size_t var = 0;  // its index in Problem::vars
  std::vector<LawKnot> knots;
};

// The number of segments of `laws` (knots - 1; 0 without laws).
std::size_t law_segments(const std::vector<VariableLaw>& laws);

// `problem` on segment k: each law variable's node replaced by its law on
// the segment, the time range intersected with the segment's enclosure (both
// its outer and its inner domain). Same variables, same constraints (node ids
// remapped), same objective. Empty time range: the segment lies outside the
// problem's time range (then `empty` is set and the problem is not usable).
struct LawSegment {
  Problem problem;
  bool empty = false;
};
LawSegment law_segment(const Problem& problem, const std::vector<VariableLaw>& laws, std::size_t k);

// `problem` over its whole time range with each law variable's node replaced
// by its whole law, v_0 + s_0 (T - t_0) + sum over inner knots of
// (s_i - s_i-1) max(0, T - t_i): exact on the table's span, but an
// expression that grows with the table (for plots and reports; the verifier
// runs on segments).
Problem law_problem(const Problem& problem, const std::vector<VariableLaw>& laws);

// An enclosure of the law's value at the instants `t` (inside its span;
// guarded).
Interval law_value(const VariableLaw& law, const Interval& t);

}  // namespace ivm
