// A compiled spec: the certified question, with no syntax left in it.
// Produced by the parser's compiler, consumed by `check`, the verifier and
// the optimiser.
#pragma once

#include "core/dag.hpp"

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ivm {

struct SourceLoc {
  int line = 0;    // 1-based
  int column = 0;  // 1-based, in bytes
};

enum class VarKind { Time, Uncertain, Free };

struct Variable {
  std::string name;
  VarKind kind = VarKind::Uncertain;
  // `outer` encloses the real domain the user wrote (what a proof must cover);
  // `inner` is enclosed by it (where a witness may be placed). They differ
  // when a bound is a decimal or an expression that is not a double.
  Interval outer;
  Interval inner;
  // The two bounds of the real domain: their enclosures (outer = [lo_bound.lo,
  // hi_bound.hi], inner = [lo_bound.hi, hi_bound.lo]) and, when the bound is
  // known exactly (a decimal literal, a constant defined by one, a double, or
  // their sum / difference for `= v +- tol`), its exact decimal spelling;
  // "" when it is not (an expression such as pi/4). fix_variable compares a
  // fixed value with these.
  // (Empty when not filled in: then outer and inner stand for them.)
  Interval lo_bound = Interval::empty(), hi_bound = Interval::empty();
  std::string lo_exact, hi_exact;
  SourceLoc where;
  // Informative unit from `unit "..."` (docs/language.md), "" when none.
  std::string unit;
  // Time derivatives of free variables (docs/language.md, "Derivatives"): a
  // free variable v may follow a law of the time (verify --law, the
  // optimiser), so diff() gives it a derivative, the hidden variable
  // vars[v.rate] (and that one's, vars[vars[v.rate].rate], the second
  // derivative). They are [0, 0] (a constant value) until a law replaces
  // them by the law's derivatives (core/law.hpp). `derivative_of` is the
  // variable a hidden one differentiates; such variables are never shown.
  std::size_t rate = kNoVariable;
  std::size_t derivative_of = kNoVariable;
  bool hidden() const noexcept { return derivative_of != kNoVariable; }
  static constexpr std::size_t kNoVariable = static_cast<std::size_t>(-1);
};

struct Constraint {
  enum class Kind { Bounds, NotZero };
  std::string name;     // "leg1", or "legs[2]" / "M[1,2]" for a component
  Kind kind = Kind::Bounds;
  NodeId expr = kNoNode;  // the expression that is bounded (SPEC.md section 3)
  // Bounds: lo <= expr <= hi. Either may be kNoNode (one-sided). They are
  // usually Const nodes, but may depend on variables.
  NodeId lo = kNoNode;
  NodeId hi = kNoNode;
  bool lo_strict = false;  // lo < expr
  bool hi_strict = false;  // expr < hi
  std::string text;        // the constraint as written, for reports
  SourceLoc where;
  // Informative unit: its own `unit "..."`, else that of its expression when
  // the expression is a single name with a unit, else "".
  std::string unit;
  // The constrained expression as written (`expr` above), for reports:
  // "rho1", "rho[2]", "a - (b)".
  std::string expr_text;
};

// ---- the meaning of a constraint, in one place ------------------------------
// Every decision step of the verifier asks these; none re-encodes a side or a
// strictness. `e`, `L`, `H` enclose the expression and its two bounds over a
// box (L, H are ignored when the constraint has no such bound).

enum class Judgement {
  Satisfied,  // holds at every point of the box
  Violated,   // fails at every point of the box
  Undecided,
};

// The side of a bound: +1 the upper one (expr <= hi), -1 the lower one.
enum class Side { Lower = -1, Upper = +1 };

// The bound of `side`: its node in the constraint (kNoNode when it has none),
// and its enclosure among the two (L, H). Every step that picks a side's
// bound asks these.
inline NodeId bound_node(const Constraint& c, Side side) noexcept { return side == Side::Upper ? c.hi : c.lo; }
inline const Interval& bound_of(Side side, const Interval& L, const Interval& H) noexcept {
  return side == Side::Upper ? H : L;
}
// The direction in which the expression moves towards the bound of `side`:
// +1 for the upper one, -1 for the lower one (gradient steps, worst corners).
inline double direction(Side side) noexcept { return side == Side::Upper ? 1.0 : -1.0; }

// Does the upper (lower) side certainly hold / certainly fail over the box?
// A missing bound always holds and never fails. Empty enclosures decide
// nothing (the caller deals with undefined expressions).
bool side_holds(const Constraint& c, Side side, const Interval& e, const Interval& bound) noexcept;
bool side_fails(const Constraint& c, Side side, const Interval& e, const Interval& bound) noexcept;
bool has_side(const Constraint& c, Side side) noexcept;

// The side that certainly fails over the box (the upper one first, as a
// report names one bound); none when neither does, and for `!= 0`.
std::optional<Side> failing_side(const Constraint& c, const Interval& e, const Interval& L, const Interval& H) noexcept;

// Satisfied / violated / undecided for the whole constraint (both sides, or
// `!= 0`).
Judgement judge(const Constraint& c, const Interval& e, const Interval& L, const Interval& H) noexcept;

// The values of the expression where the constraint may fail, as one
// interval, given the sides that are not yet proven; Interval::entire() when
// that set is not an interval (both sides open) or not worth contracting on.
// HC4 on this target removes only points where the constraint holds.
Interval negated_target(const Constraint& c, const Interval& e, const Interval& L, const Interval& H) noexcept;

// How far the values `e` lie beyond the bound of `side`, over every value of
// `e` and of `bound`: x - b for the upper side, b - x for the lower one
// (positive beyond the bound, negative inside it). `least` is rounded
// downward, `most` upward, so both are certified. NaN where an end is
// undefined (inf - inf). Guarded. The excess of a violation and the margin
// of a safe constraint are its two ends; neither is written out elsewhere.
struct Distance {
  double least, most;
};
Distance distance_beyond(Side side, const Interval& e, const Interval& bound) noexcept;

// A certified lower bound of how far `e` lies beyond the bound of `side` it
// fails (distance_beyond's least end: e - H for the upper side, L - e for the
// lower). Guarded.
inline double certified_excess(Side side, const Interval& e, const Interval& bound) noexcept {
  return distance_beyond(side, e, bound).least;
}
// A certified lower bound of how far `e` stays inside the bound of `side`
// (minus distance_beyond's most end: H - e for the upper side, e - L for the
// lower), rounded downward. Guarded.
inline double certified_margin(Side side, const Interval& e, const Interval& bound) noexcept {
  return -distance_beyond(side, e, bound).most;
}

struct Objective {
  NodeId expr = kNoNode;  // scalar to minimise
  std::string text;
  std::string unit;  // informative: that of its names when they agree (max(abs(tau)) with tau in N: N)
  SourceLoc where;
};

struct Problem {
  std::string file;                 // as given on the command line
  // The files it was read from: `file` and every file it includes (no output
  // may be written onto one of them).
  std::vector<std::string> sources;
  Dag dag;
  std::vector<Variable> vars;       // index = Box index = Dag variable index
  std::size_t time_var = 0;         // index of the time parameter in vars
  // When vars[time_var] is a part of the question's time range (a segment of
  // a law, core/law.hpp): the whole range's outer and inner enclosures, whose
  // ends are where only the inside counts (docs/language.md, "Kinks").
  // Empty: the time variable's own domain is the whole range.
  Interval whole_time_outer = Interval::empty(), whole_time_inner = Interval::empty();
  std::vector<Constraint> constraints;
  std::optional<Objective> objective;
  // Encloses a constant expression of the spec language written in the
  // context of this spec (numbers, pi, deg, its constants, operators and
  // functions), for --fix NAME=EXPR. Set by the parser's compile_spec; the
  // enclosure is finite and the expression certainly defined, else it throws
  // std::invalid_argument with the reason. Empty when not set: then
  // fix_variable takes decimal numbers only.
  std::function<Interval(const std::string&)> enclose_constant;

  // The box over the whole domain (outer enclosures).
  Box domain() const {
    Box b;
    b.reserve(vars.size());
    for (const auto& v : vars) b.push_back(v.outer);
    return b;
  }
  // Index of a variable by name, or -1.
  int find_var(const std::string& name) const {
    for (std::size_t i = 0; i < vars.size(); ++i)
      if (vars[i].name == name) return static_cast<int>(i);
    return -1;
  }
};

// Replaces the domain of variable `name` by the single real given by `value`
// (SPEC: --fix NAME=VALUE): a decimal number, or a constant expression
// enclosed by problem.enclose_constant when set ("pi/4", "30*deg", "2*tol").
// Throws std::invalid_argument with a user-facing message when the name is
// unknown, is the time, the value is neither a finite decimal nor a valid
// constant expression, or its real number lies outside the variable's real
// domain. A decimal value is compared exactly with a bound known exactly;
// otherwise (an expression value, or a bound not known exactly) the value is
// accepted only if its enclosure lies inside the bound's side of the inner
// enclosure of the domain (else: "cannot be shown to lie inside", or "lies
// outside" when its enclosure is wholly beyond the bound).
void fix_variable(Problem& problem, const std::string& name, const std::string& value);

// Exact arithmetic on decimal numbers written as the spec language's literals,
// with an optional sign ("0.1", "-1e-4", "+.5", "3."): no rounding, no
// external library. Numbers with an exponent beyond +-10^15 are not handled
// (nullopt / false).
namespace decimal {
// Is `text` such a number (and its exponent in range)?
bool valid(std::string_view text);
// -1, 0 or 1 as a < b, a = b, a > b; nullopt if either is not valid.
std::optional<int> compare(std::string_view a, std::string_view b);
// a + b and a - b, exactly, as a valid decimal ("-123e-5"); nullopt if either
// is not valid or the exact result would need more than 100000 digits.
std::optional<std::string> add(std::string_view a, std::string_view b);
std::optional<std::string> sub(std::string_view a, std::string_view b);
// a * b, exactly; nullopt if either is not valid or the product would need
// more than 100000 digits.
std::optional<std::string> mul(std::string_view a, std::string_view b);
// The exact decimal value of a finite double (every double is a decimal with
// at most 767 significant digits); nullopt for inf / NaN. Guarded.
std::optional<std::string> of_double(double x);
}  // namespace decimal

}  // namespace ivm
