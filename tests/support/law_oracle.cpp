// The law fuzzer's exact oracle: see law_oracle.hpp.
#include "support/law_oracle.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <initializer_list>
#include <utility>

namespace ivm::test::law {

mpz_class pow10(unsigned long k) {
  mpz_class p;
  mpz_ui_pow_ui(p.get_mpz_t(), 10, k);
  return p;
}

mpq_class parse_decimal(const std::string& s) {
  std::size_t i = 0;
  const bool negative = s[0] == '-';
  if (s[0] == '-' || s[0] == '+') ++i;
  std::string digits;
  long exponent = 0;
  for (; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i) digits += s[i];
  if (i < s.size() && s[i] == '.')
    for (++i; i < s.size() && std::isdigit(static_cast<unsigned char>(s[i])); ++i, --exponent) digits += s[i];
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) exponent += std::stol(s.substr(i + 1));
  mpq_class q{mpz_class(digits, 10)};  // base 10: "075" is not octal
  if (exponent >= 0) q *= pow10(static_cast<unsigned long>(exponent));
  else q /= pow10(static_cast<unsigned long>(-exponent));
  return negative ? mpq_class(-q) : q;
}

std::string positional(const mpz_class& m, long k) {
  if (k < 0) return positional(m * pow10(static_cast<unsigned long>(-k)), 0);
  const std::size_t places = static_cast<std::size_t>(k);
  std::string digits = mpz_class(abs(m)).get_str();
  if (digits.size() <= places) digits.insert(0, places + 1 - digits.size(), '0');
  std::string text = digits.substr(0, digits.size() - places);
  std::string fraction = digits.substr(digits.size() - places);
  while (!fraction.empty() && fraction.back() == '0') fraction.pop_back();
  if (!fraction.empty()) text += "." + fraction;
  return (m < 0 ? "-" : "") + text;
}

std::optional<std::string> exact_decimal(const mpq_class& x, std::size_t max_digits) {
  mpz_class d = x.get_den();
  unsigned long twos = 0, fives = 0;
  for (; mpz_divisible_ui_p(d.get_mpz_t(), 2); ++twos) d /= 2;
  for (; mpz_divisible_ui_p(d.get_mpz_t(), 5); ++fives) d /= 5;
  if (d != 1) return std::nullopt;
  const unsigned long k = std::max(twos, fives);
  const mpq_class scaled = x * pow10(k);
  const mpz_class m = scaled.get_num();  // an integer: the denominator divided 10^k
  if (m.get_str().size() > max_digits) return std::nullopt;
  return positional(m, static_cast<long>(k));
}

std::string rounded_decimal(const mpq_class& x, int digits, int dir) {
  if (x == 0) return "0";
  const long k = digits - 1 - static_cast<long>(std::floor(std::log10(std::fabs(x.get_d()))));
  const mpq_class scaled = k >= 0 ? mpq_class(x * pow10(static_cast<unsigned long>(k)))
                                  : mpq_class(x / pow10(static_cast<unsigned long>(-k)));
  mpz_class m;
  if (dir > 0) mpz_cdiv_q(m.get_mpz_t(), scaled.get_num_mpz_t(), scaled.get_den_mpz_t());
  else mpz_fdiv_q(m.get_mpz_t(), scaled.get_num_mpz_t(), scaled.get_den_mpz_t());
  return positional(m, k);
}

mpq_class abs_q(const mpq_class& x) { return x < 0 ? mpq_class(-x) : x; }

std::vector<Piece> pieces(const Law& law) {
  std::vector<Piece> out;
  for (std::size_t k = 0; k + 1 < law.rows(); ++k) {
    const mpq_class a = std::max(law.t[k], kStart), b = std::min(law.t[k + 1], kEnd);
    if (a < b) out.push_back({k, a, b});
  }
  return out;
}

const char* form_text(Form f) {
  switch (f) {
    case Form::Speed: return "diff(phi, T)";
    case Form::AbsSpeed: return "abs(diff(phi, T))";
    case Form::ProductSpeed: return "diff(phi*T, T)";
    case Form::SquareSpeed: return "diff(sqr(phi), T)";
    case Form::AbsValueSpeed: return "diff(abs(phi), T)";
    case Form::AbsAbsValueSpeed: return "abs(diff(abs(phi), T))";
    case Form::Value: return "phi";
    case Form::ValueMinusT: return "phi - T";
    case Form::Product: return "phi*T";
    case Form::Square: return "sqr(phi)";
    case Form::AbsValue: return "abs(phi)";
    case Form::AbsAccel: return "abs(diff(diff(phi, T), T))";
    case Form::AccelPlusT: return "diff(diff(phi, T), T) + T";
  }
  return "?";
}

bool second_derivative(Form f) { return f == Form::AbsAccel || f == Form::AccelPlusT; }

mpq_class form_value(Form f, const Law& law, std::size_t k, const mpq_class& T, int side) {
  const mpq_class s = law.slope(k), phi = law.value(k, T);
  switch (f) {
    case Form::Speed: return s;
    case Form::AbsSpeed: return abs_q(s);
    case Form::ProductSpeed: return phi + s * T;
    case Form::SquareSpeed: return 2 * phi * s;
    case Form::AbsValueSpeed:
    case Form::AbsAbsValueSpeed: {
      // Beside a zero of phi, phi has the sign of side * s.
      const int sign = phi != 0 ? sgn(phi) : side * sgn(s);
      const mpq_class d = sign * s;
      return f == Form::AbsValueSpeed ? d : abs_q(d);
    }
    case Form::Value: return phi;
    case Form::ValueMinusT: return phi - T;
    case Form::Product: return phi * T;
    case Form::Square: return phi * phi;
    case Form::AbsValue: return abs_q(phi);
    case Form::AbsAccel: return 0;
    case Form::AccelPlusT: return T;
  }
  return 0;
}

std::vector<mpq_class> piece_values(Form f, const Law& law, const Piece& p) {
  std::vector<mpq_class> out{form_value(f, law, p.k, p.a, +1), form_value(f, law, p.k, p.b, -1)};
  const mpq_class s = law.slope(p.k);
  if (s == 0) return out;
  const mpq_class c = law.v[p.k] - s * law.t[p.k];  // phi = c + s T
  for (const mpq_class& at : {mpq_class(-c / s), mpq_class(-c / (2 * s))})
    if (p.a < at && at < p.b)
      for (int side : {-1, +1}) out.push_back(form_value(f, law, p.k, at, side));
  return out;
}

std::vector<std::size_t> bending_rows(const Law& law) {
  std::vector<std::size_t> out;
  for (std::size_t j = 1; j + 1 < law.rows(); ++j)
    if (law.bends(j) && kStart < law.t[j] && law.t[j] < kEnd) out.push_back(j);
  return out;
}

Extremes extremes(Form f, const Law& law) {
  std::vector<mpq_class> all;
  for (const Piece& p : pieces(law))
    for (mpq_class& x : piece_values(f, law, p)) all.push_back(std::move(x));
  return {*std::min_element(all.begin(), all.end()), *std::max_element(all.begin(), all.end())};
}

bool truly_violated(const Constraint& c, const Law& law) {
  if (second_derivative(c.form) && !bending_rows(law).empty()) return true;
  const Extremes e = extremes(c.form, law);
  return c.broken_by(c.upper ? e.hi : e.lo);
}

std::vector<mpq_class> values_at(Form f, const Law& law, const mpq_class& T) {
  std::vector<mpq_class> out;
  for (const Piece& p : pieces(law)) {
    if (p.a < T && T <= p.b) out.push_back(form_value(f, law, p.k, T, -1));
    if (p.a <= T && T < p.b) out.push_back(form_value(f, law, p.k, T, +1));
  }
  return out;
}

bool is_bending_row(const Law& law, const mpq_class& T) {
  for (std::size_t j : bending_rows(law))
    if (law.t[j] == T) return true;
  return false;
}

bool broken_at(const Constraint& c, const Law& law, const mpq_class& T) {
  if (second_derivative(c.form) && is_bending_row(law, T)) return true;
  for (const mpq_class& x : values_at(c.form, law, T))
    if (c.broken_by(x)) return true;
  return false;
}

mpq_class law_at(const Law& law, const mpq_class& T) {
  for (const Piece& p : pieces(law))
    if (p.a <= T && T <= p.b) return law.value(p.k, T);
  return 0;
}

bool in_range(const mpq_class& T) { return kStart <= T && T <= kEnd; }

}  // namespace ivm::test::law
