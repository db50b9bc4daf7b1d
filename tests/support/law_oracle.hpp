// The law fuzzer's exact oracle: decimals read and written as the exact
// rationals they spell (GMP's mpq_class), a law table's rows, segments and
// bends, the constrained expressions (the law's value, its speed and
// acceleration, through abs, products and squares) with their one-sided
// values at the rows, and what a constraint's truth is over the time range
// or at one instant (docs/language.md, "Derivatives"). Every expression is
// piecewise linear or quadratic in T on each segment, so the oracle is
// complete. Used by tests/test_fuzz_law.cpp.
#pragma once

#include <gmpxx.h>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace ivm::test::law {

// ---------------------------------------------------------------------------
// Exact decimals: the table's and the spec's numbers as the reals they spell.

mpz_class pow10(unsigned long k);

// [sign] digits [. digits] [e [sign] digits], as written by the fuzzer.
mpq_class parse_decimal(const std::string& s);

// m * 10^-k, positional ("-0.035", "120").
std::string positional(const mpz_class& m, long k);

// The decimal that is exactly x, when x has one (a denominator 2^a 5^b) of at
// most `max_digits` digits.
std::optional<std::string> exact_decimal(const mpq_class& x, std::size_t max_digits = 60);

// x rounded to about `digits` significant digits, up (dir > 0) or down.
std::string rounded_decimal(const mpq_class& x, int digits, int dir);

mpq_class abs_q(const mpq_class& x);

// ---------------------------------------------------------------------------
// The law: rows (t_i, v_i) as written and as exact rationals.

struct Law {
  std::vector<std::string> t_text, v_text;
  std::vector<mpq_class> t, v;

  std::size_t rows() const { return t.size(); }
  mpq_class slope(std::size_t k) const { return (v[k + 1] - v[k]) / (t[k + 1] - t[k]); }
  // Row j (0 < j < last) where the law changes slope; decided exactly.
  bool bends(std::size_t j) const { return slope(j - 1) != slope(j); }
  void set(std::size_t i, const std::string& time, const std::string& value) {
    t_text[i] = time, v_text[i] = value;
    t[i] = parse_decimal(time), v[i] = parse_decimal(value);
  }
  void push(const std::string& time, const std::string& value) {
    t_text.push_back(time), v_text.push_back(value);
    t.push_back(parse_decimal(time)), v.push_back(parse_decimal(value));
  }
  // The law's value at T on segment k (exact also beyond it, as a line).
  mpq_class value(std::size_t k, const mpq_class& T) const { return v[k] + slope(k) * (T - t[k]); }
  std::string csv() const {
    std::string s = "T,phi\n";
    for (std::size_t i = 0; i < rows(); ++i) s += t_text[i] + "," + v_text[i] + "\n";
    return s;
  }
};

// The spec's time range: `time T in [0, 1]` by default.
inline const mpq_class kStart = 0, kEnd = 1;

// Segment k clipped to the time range: [a, b], empty when a >= b.
struct Piece {
  std::size_t k;
  mpq_class a, b;
};
std::vector<Piece> pieces(const Law& law);

// ---------------------------------------------------------------------------
// The constrained expressions.

enum class Form {
  Speed,          // diff(phi, T) = s
  AbsSpeed,       // |s|
  ProductSpeed,   // diff(phi*T, T) = phi + s T
  SquareSpeed,    // diff(sqr(phi), T) = 2 phi s
  AbsValueSpeed,  // diff(abs(phi), T) = sign(phi) s, both signs where phi crosses 0
  AbsAbsValueSpeed,  // |s| beside a zero of phi too: needs both one-sided values
  Value,
  ValueMinusT,
  Product,        // phi T: quadratic on a segment
  Square,         // phi^2: quadratic on a segment
  AbsValue,       // |phi|: smallest at the zero of phi
  AbsAccel,       // |phi''|: 0 inside a segment, undefined at a bend
  AccelPlusT,     // phi'' + T
};
constexpr int kForms = 13;

const char* form_text(Form f);

bool second_derivative(Form f);

// The expression at T on segment k, seen from `side` (-1: the limit from the
// left, +1 from the right; it matters only for d|phi|/dT where phi = 0).
mpq_class form_value(Form f, const Law& law, std::size_t k, const mpq_class& T, int side);

// The one-sided values of a piece at the instants where its extremes can be.
// Every form is monotone between them: the piece's ends (seen from inside),
// the zero of phi (|phi|, phi^2, d|phi|/dT) and the vertex of phi T, the
// last two from both sides.
std::vector<mpq_class> piece_values(Form f, const Law& law, const Piece& p);

// The rows where the law bends strictly inside the time range: at its ends
// only the inside counts (docs/language.md, "Kinks"), so a row at exactly 0
// or 1 with rows beyond it is no bend of the law on the range.
std::vector<std::size_t> bending_rows(const Law& law);

// ---------------------------------------------------------------------------
// A constraint `FORM OP BOUND` and what the oracle knows of it.

struct Constraint {
  Form form;
  bool upper;   // FORM <= B (or <); else FORM >= B (or >)
  bool strict;
  std::string bound_text;
  mpq_class bound;

  std::string text() const {
    return std::string(form_text(form)) + (upper ? (strict ? " < " : " <= ") : (strict ? " > " : " >= ")) + bound_text;
  }
  bool broken_by(const mpq_class& x) const {
    if (upper) return strict ? x >= bound : x > bound;
    return strict ? x <= bound : x < bound;
  }
  // How far x lies beyond the bound (negative inside).
  mpq_class excess(const mpq_class& x) const { return upper ? mpq_class(x - bound) : mpq_class(bound - x); }
};

// The smallest and the largest value the expression takes over the time
// range, one-sided values included (where it has a value).
struct Extremes {
  mpq_class lo, hi;
};
Extremes extremes(Form f, const Law& law);

// Is the constraint broken somewhere: by a value, or by a second derivative
// that does not exist at a bending row?
bool truly_violated(const Constraint& c, const Law& law);

// The one-sided values at instant T (inside the time range).
std::vector<mpq_class> values_at(Form f, const Law& law, const mpq_class& T);

bool is_bending_row(const Law& law, const mpq_class& T);

// Does the constraint fail at instant T, by some one-sided value or by an
// undefined second derivative?
bool broken_at(const Constraint& c, const Law& law, const mpq_class& T);

// The law's value at T (inside the time range).
mpq_class law_at(const Law& law, const mpq_class& T);

bool in_range(const mpq_class& T);

}  // namespace ivm::test::law
