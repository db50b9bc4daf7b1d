// fix_variable and the exact decimal arithmetic it relies on.
#include "core/problem.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace ivm {
namespace decimal {
namespace {

constexpr std::int64_t kMaxExponent = 1000000000000000;  // 10^15
constexpr std::size_t kMaxDigits = 100000;               // of an add / sub result

// value = (neg ? -1 : 1) * digits * 10^exp; digits has no leading or trailing
// zeros, and is empty for zero (then neg is false and exp 0).
struct Dec {
  bool neg = false;
  std::string digits;
  std::int64_t exp = 0;
};

bool is_digit(char c) { return c >= '0' && c <= '9'; }

void normalize(Dec& d) {
  const std::size_t first = d.digits.find_first_not_of('0');
  if (first == std::string::npos) {
    d = Dec{};
    return;
  }
  d.digits.erase(0, first);
  const std::size_t last = d.digits.find_last_not_of('0');
  d.exp += static_cast<std::int64_t>(d.digits.size() - 1 - last);
  d.digits.erase(last + 1);
}

std::optional<Dec> parse(std::string_view s) {
  Dec d;
  std::size_t i = 0;
  const std::size_t n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-')) d.neg = s[i++] == '-';
  std::size_t count = 0;
  std::int64_t frac = 0;
  while (i < n && is_digit(s[i])) { d.digits += s[i++]; ++count; }
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && is_digit(s[i])) { d.digits += s[i++]; ++count; ++frac; }
  }
  if (count == 0) return std::nullopt;
  std::int64_t e = 0;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    bool eneg = false;
    if (i < n && (s[i] == '+' || s[i] == '-')) eneg = s[i++] == '-';
    std::size_t ed = 0;
    while (i < n && is_digit(s[i])) {
      e = e * 10 + (s[i++] - '0');
      if (e > kMaxExponent) return std::nullopt;
      ++ed;
    }
    if (ed == 0) return std::nullopt;
    if (eneg) e = -e;
  }
  if (i != n) return std::nullopt;
  d.exp = e - frac;
  normalize(d);
  return d;
}

std::string text(const Dec& d) {
  if (d.digits.empty()) return "0";
  std::string t = d.neg ? "-" : "";
  t += d.digits;
  if (d.exp != 0) t += "e" + std::to_string(d.exp);
  return t;
}

// Compares |a| and |b|.
int compare_magnitude(const Dec& a, const Dec& b) {
  if (a.digits.empty() || b.digits.empty()) return a.digits.empty() ? (b.digits.empty() ? 0 : -1) : 1;
  // Position of the leading digit: |x| is in [10^(top-1), 10^top).
  const std::int64_t ta = a.exp + static_cast<std::int64_t>(a.digits.size());
  const std::int64_t tb = b.exp + static_cast<std::int64_t>(b.digits.size());
  if (ta != tb) return ta < tb ? -1 : 1;
  const std::size_t len = std::max(a.digits.size(), b.digits.size());
  for (std::size_t k = 0; k < len; ++k) {
    const char ca = k < a.digits.size() ? a.digits[k] : '0';
    const char cb = k < b.digits.size() ? b.digits[k] : '0';
    if (ca != cb) return ca < cb ? -1 : 1;
  }
  return 0;
}

int compare_dec(const Dec& a, const Dec& b) {
  const int sa = a.digits.empty() ? 0 : (a.neg ? -1 : 1);
  const int sb = b.digits.empty() ? 0 : (b.neg ? -1 : 1);
  if (sa != sb) return sa < sb ? -1 : 1;
  if (sa == 0) return 0;
  const int m = compare_magnitude(a, b);
  return sa > 0 ? m : -m;
}

// Non-negative integers as digit strings of equal length (most significant first).
std::string add_digits(const std::string& x, const std::string& y) {
  std::string r(x.size() + 1, '0');
  int carry = 0;
  for (std::size_t k = x.size(); k-- > 0;) {
    const int v = (x[k] - '0') + (y[k] - '0') + carry;
    r[k + 1] = static_cast<char>('0' + v % 10);
    carry = v / 10;
  }
  r[0] = static_cast<char>('0' + carry);
  return r;
}
std::string sub_digits(const std::string& x, const std::string& y) {  // x >= y
  std::string r(x.size(), '0');
  int borrow = 0;
  for (std::size_t k = x.size(); k-- > 0;) {
    int v = (x[k] - '0') - (y[k] - '0') - borrow;
    borrow = v < 0;
    if (v < 0) v += 10;
    r[k] = static_cast<char>('0' + v);
  }
  return r;
}

std::optional<Dec> add_dec(const Dec& a, const Dec& b) {
  if (a.digits.empty()) return b;
  if (b.digits.empty()) return a;
  const std::int64_t lo = std::min(a.exp, b.exp);
  const std::int64_t top = std::max(a.exp + static_cast<std::int64_t>(a.digits.size()),
                                    b.exp + static_cast<std::int64_t>(b.digits.size()));
  if (top - lo > static_cast<std::int64_t>(kMaxDigits)) return std::nullopt;
  const auto width = static_cast<std::size_t>(top - lo);
  auto aligned = [&](const Dec& d) {
    std::string s = d.digits + std::string(static_cast<std::size_t>(d.exp - lo), '0');
    return std::string(width - s.size(), '0') + s;
  };
  const std::string x = aligned(a), y = aligned(b);
  Dec r;
  r.exp = lo;
  if (a.neg == b.neg) {
    r.neg = a.neg;
    r.digits = add_digits(x, y);
  } else if (x >= y) {  // same length: lexicographic is numeric
    r.neg = a.neg;
    r.digits = sub_digits(x, y);
  } else {
    r.neg = b.neg;
    r.digits = sub_digits(y, x);
  }
  normalize(r);
  return r;
}

// Schoolbook product of the digit strings; exponents add.
std::optional<Dec> mul_dec(const Dec& a, const Dec& b) {
  if (a.digits.empty() || b.digits.empty()) return Dec{};
  if (a.digits.size() + b.digits.size() > kMaxDigits) return std::nullopt;
  std::vector<int> acc(a.digits.size() + b.digits.size(), 0);
  for (std::size_t i = a.digits.size(); i-- > 0;)
    for (std::size_t j = b.digits.size(); j-- > 0;) acc[i + j + 1] += (a.digits[i] - '0') * (b.digits[j] - '0');
  for (std::size_t k = acc.size(); k-- > 1;) {
    acc[k - 1] += acc[k] / 10;
    acc[k] %= 10;
  }
  Dec r;
  r.neg = a.neg != b.neg;
  r.exp = a.exp + b.exp;
  for (const int v : acc) r.digits += static_cast<char>('0' + v);
  normalize(r);
  return r;
}

}  // namespace

bool valid(std::string_view t) { return parse(t).has_value(); }

std::optional<std::string> mul(std::string_view a, std::string_view b) {
  const auto x = parse(a), y = parse(b);
  if (!x || !y) return std::nullopt;
  const auto r = mul_dec(*x, *y);
  if (!r) return std::nullopt;
  return text(*r);
}

std::optional<int> compare(std::string_view a, std::string_view b) {
  const auto x = parse(a), y = parse(b);
  if (!x || !y) return std::nullopt;
  return compare_dec(*x, *y);
}

std::optional<std::string> add(std::string_view a, std::string_view b) {
  const auto x = parse(a), y = parse(b);
  if (!x || !y) return std::nullopt;
  const auto r = add_dec(*x, *y);
  if (!r) return std::nullopt;
  return text(*r);
}

std::optional<std::string> sub(std::string_view a, std::string_view b) {
  const auto x = parse(a);
  auto y = parse(b);
  if (!x || !y) return std::nullopt;
  if (!y->digits.empty()) y->neg = !y->neg;
  const auto r = add_dec(*x, *y);
  if (!r) return std::nullopt;
  return text(*r);
}

std::optional<std::string> of_double(double x) {
  if (!std::isfinite(x)) return std::nullopt;
  // glibc's printf prints the exact binary value when asked for enough digits
  // (a double has at most 767 significant decimal digits), so no rounding
  // happens; round-to-nearest anyway.
  char buf[1100];
  {
    RoundingNearest n;
    std::snprintf(buf, sizeof buf, "%.800e", x);
  }
  const auto d = parse(buf);
  if (!d) return std::nullopt;
  return text(*d);
}

}  // namespace decimal

void fix_variable(Problem& problem, const std::string& name, const std::string& value) {
  const std::string what = "--fix " + name + "=" + value + ": ";
  const int i = problem.find_var(name);
  if (i < 0 || problem.vars[static_cast<std::size_t>(i)].hidden())
    throw std::invalid_argument(what + "no variable named '" + name + "'");
  Variable& v = problem.vars[static_cast<std::size_t>(i)];
  if (v.kind == VarKind::Time) throw std::invalid_argument(what + "'" + name + "' is the time parameter");
  // A decimal is known exactly; an expression only by its enclosure.
  const bool exact = decimal::valid(value);
  Interval x;
  if (exact || !problem.enclose_constant) {
    x = enclose_decimal(value);
    if (x.is_empty() || !x.is_bounded() || !exact)
      throw std::invalid_argument(what + "'" + value + "' is not a finite decimal number");
  } else {
    try {
      x = problem.enclose_constant(value);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(what + "'" + value + "' is not a finite decimal number or constant expression: " +
                                  e.what());
    }
  }
  const std::string outside = what + "the value lies outside the domain of '" + name + "'";
  const std::string unsure =
      what + "the value cannot be shown to lie inside the domain of '" + name +
      (exact ? "' (a bound of the domain is not known exactly; give a value further inside)"
             : "' (the value is an expression, known only by its enclosure; give a value further inside, or a "
               "decimal number)");
  // Enclosures of the bounds (from outer / inner when not filled in).
  const Interval lb = !v.lo_bound.is_empty()
                          ? v.lo_bound
                          : Interval(v.outer.lo(), v.inner.is_empty() ? v.outer.hi() : v.inner.lo());
  const Interval ub = !v.hi_bound.is_empty()
                          ? v.hi_bound
                          : Interval(v.inner.is_empty() ? v.outer.lo() : v.inner.hi(), v.outer.hi());
  // Lower bound: value >= lo.
  if (const auto c = !exact || v.lo_exact.empty() ? std::nullopt : decimal::compare(value, v.lo_exact)) {
    if (*c < 0) throw std::invalid_argument(outside);
  } else if (!(x.lo() >= lb.hi())) {
    throw std::invalid_argument(x.hi() < lb.lo() ? outside : unsure);
  }
  // Upper bound: value <= hi.
  if (const auto c = !exact || v.hi_exact.empty() ? std::nullopt : decimal::compare(value, v.hi_exact)) {
    if (*c > 0) throw std::invalid_argument(outside);
  } else if (!(x.hi() <= ub.lo())) {
    throw std::invalid_argument(x.lo() > ub.hi() ? outside : unsure);
  }
  v.outer = x;
  v.inner = x.is_degenerate() ? x : Interval::empty();
  v.lo_bound = v.hi_bound = x;
  // The fixed value's exact spelling: the decimal, or the double an
  // expression's degenerate enclosure is (else unknown).
  std::string spelled = value;
  if (!exact) spelled = x.is_degenerate() ? decimal::of_double(x.lo()).value_or(std::string()) : std::string();
  v.lo_exact = v.hi_exact = spelled;
}

}  // namespace ivm
