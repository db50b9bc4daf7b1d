// Time laws of free variables: piecewise linear through rows (t_i, v_i),
// the real numbers a table's decimals spell: the one value type of a law,
// for `verify --law`, `optimize`, `gcode --optimize` and the emitter (its
// CSV codec: parser/law.hpp).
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

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ivm {

// A number of a law table: its decimal text, exactly what the law is made
// of, and an enclosure of that real number (a decimal such as 0.1 is no
// double).
struct Decimal {
  std::string text;
  Interval enclosure;
  // The double nearest the number (a point for the emitter and the plots;
  // never for a proof).
  double nearest = 0;
};

// `text` as a Decimal; nullopt unless it is a finite decimal number
// (decimal::valid).
std::optional<Decimal> decimal_number(std::string_view text);
// The shortest decimal that reads back as `x` (0.24, not 0.2399999...); the
// law is then that decimal. `x` finite.
Decimal shortest_decimal(double x);

// A time law of free variables: piecewise linear through its rows
// (t_i, v_i,1 ... v_i,n), one column per variable. What `verify --law`
// certifies, what `optimize` and `gcode --optimize` write, and what the
// emitter spins the platform by. Rows' times strictly increase and their
// enclosures are disjoint. Notes are columns kept as text beside the law
// (the optimiser's bounds and admissible ranges), one per row, or none.
struct Law {
  std::string time_name;
  std::vector<std::string> names;            // the variables' columns
  std::vector<Decimal> times;                // one per row
  std::vector<std::vector<Decimal>> values;  // [row][column]
  std::vector<std::string> note_names;
  std::vector<std::vector<std::string>> notes;  // [row][note], empty or one per row

  std::size_t rows() const { return times.size(); }
  std::size_t segments() const { return times.size() < 2 ? 0 : times.size() - 1; }
  // The index of the column `name`, or nullopt.
  std::optional<std::size_t> column(std::string_view name) const;
  // Appends a row (its values one per column, notes one per note or none).
  void add_row(Decimal time, std::vector<Decimal> row, std::vector<std::string> row_notes = {});
  // Removes the last row (its notes too).
  void drop_last_row();
  // The value of column `c` at time `t`, from the nearest doubles of the
  // rows; constant before the first row and after the last (for running
  // the law, not for proofs).
  double at(std::size_t c, double t) const;
  // An enclosure of the real law's values of column `c` at the instants `t`
  // that lie in the law's span. Guarded.
  Interval enclose(std::size_t c, const Interval& t) const;
  // An enclosure of the real slope of column `c` on segment k. Guarded.
  Interval slope(std::size_t c, std::size_t k) const;
};

// A law bound to a problem: column c of `law` is the law of the free
// variable vars[c] of the problem. At least two rows.
struct BoundLaw {
  Law law;
  std::vector<std::size_t> vars;  // one Problem::vars index per column
  bool empty() const { return vars.empty(); }
  std::size_t segments() const { return vars.empty() ? 0 : law.segments(); }
};

// `problem` on segment k: each law variable's node replaced by its law on
// the segment, the time range intersected with the segment's enclosure (both
// its outer and its inner domain). Same variables, same constraints (node ids
// remapped), same objective. Empty time range: the segment lies outside the
// problem's time range (then `empty` is set and the problem is not usable).
struct LawSegment {
  Problem problem;
  bool empty = false;
};
LawSegment law_segment(const Problem& problem, const BoundLaw& law, std::size_t k);

// `problem` over its whole time range with each law variable's node replaced
// by its whole law, v_0 + s_0 (T - t_0) + sum over inner rows of
// (s_i - s_i-1) max(0, T - t_i): exact on the table's span, but an
// expression that grows with the table (for plots and reports; the verifier
// runs on segments).
Problem law_problem(const Problem& problem, const BoundLaw& law);

// `problem` with each variable `v` of `constants` replaced by the constant
// `x` (built as law_segment rebuilds: what the builder folds on constants
// is folded), as if the spec had written those numbers: the variables stay
// (the replaced ones occur nowhere), the constraints and the objective are
// the same expressions. For a template whose parameters are one block's
// numbers (gcode --optimize): its evaluations then cost what the block's
// own spec's would.
Problem with_constants(const Problem& problem, const std::vector<std::pair<std::size_t, Interval>>& constants);

}  // namespace ivm
