// Decimal text in and out, checked against MPFR's exact conversions.
//  * format_lower / format_upper never shrink: the printed decimal, parsed by
//    MPFR rounded towards the unsafe side, is still <= lo (resp. >= hi); and
//    it is not needlessly loose (within one unit of the last printed digit).
//  * enclose_decimal gives exactly the two doubles around the decimal.
#include "core/interval.hpp"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <cstring>
#include <random>
#include <string>

using namespace ivm;

namespace {

constexpr double kInf = Interval::inf();

struct Mp {
  mpfr_t v;
  Mp() { mpfr_init2(v, 256); }
  ~Mp() { mpfr_clear(v); }
};

// The decimal text as a real, rounded in direction `rnd` to 256 bits. The
// text must be a finite decimal number, all of it: something was read, the
// whole string was read, and the result is neither NaN nor an infinity
// (mpfr_strtofr also accepts "nan" and "inf", and reads "" as nothing).
void parse(Mp& m, const std::string& s, mpfr_rnd_t rnd) {
  char* end = nullptr;
  const int ternary = mpfr_strtofr(m.v, s.c_str(), &end, 10, rnd);
  ASSERT_NE(end, s.c_str()) << "not a number: \"" << s << '"';
  ASSERT_EQ(*end, '\0') << "not fully parsed: " << s;
  ASSERT_TRUE(mpfr_number_p(m.v)) << "not a finite number: " << s;
  // MPFR rounded the way it was asked to (the ternary value is the sign of
  // rounded - exact), so the comparisons below are against a true bound.
  if (rnd == MPFR_RNDU) {
    ASSERT_GE(ternary, 0) << s;
  } else if (rnd == MPFR_RNDD) {
    ASSERT_LE(ternary, 0) << s;
  }
}

// Significant digits of a decimal printed by %g: the digits of the mantissa
// without the leading zeros (and without the exponent).
int significant_digits(const std::string& s) {
  int n = 0;
  bool leading = true;
  for (const char c : s) {
    if (c == 'e' || c == 'E') break;
    if (c < '0' || c > '9') continue;
    if (leading && c == '0') continue;
    leading = false;
    ++n;
  }
  return n;
}

std::mt19937_64& rng() {
  static std::mt19937_64 g(4242);
  return g;
}

// Random doubles: random bit patterns (all binades incl. subnormals), plus
// "nice" numbers whose short decimals are exact.
double random_double() {
  for (;;) {
    const std::uint64_t bits = rng()();
    double x;
    std::memcpy(&x, &bits, sizeof x);
    switch (rng()() % 4) {
      case 0: x = static_cast<double>(static_cast<std::int64_t>(rng()() % 2000001) - 1000000) / 1000.0; break;
      case 1: x = std::ldexp(static_cast<double>(rng()() % 100000), static_cast<int>(rng()() % 80) - 40); break;
      default: break;
    }
    if (std::isfinite(x)) return x;
  }
}

}  // namespace

TEST(Format, PrintingNeverShrinks) {
  // How many samples could not be printed exactly in `digits` digits, i.e.
  // where the direction of the rounding really mattered (the printed lower
  // bound lies strictly below x and the upper one strictly above).
  int inexact = 0;
  for (int i = 0; i < 20000; ++i) {
    const double x = random_double();
    const int digits = 1 + static_cast<int>(rng()() % 17);
    const std::string lo = format_lower(x, digits), hi = format_upper(x, digits);
    // `digits` significant digits at most: printing more would make the
    // checks below easy (every double has an exact, long decimal expansion).
    EXPECT_LE(significant_digits(lo), digits) << "format_lower(" << x << ", " << digits << ") = " << lo;
    EXPECT_LE(significant_digits(hi), digits) << "format_upper(" << x << ", " << digits << ") = " << hi;
    Mp m;
    parse(m, lo, MPFR_RNDU);  // an upper bound of the printed value
    const int lo_cmp = mpfr_cmp_d(m.v, x);
    EXPECT_LE(lo_cmp, 0) << "format_lower(" << x << ", " << digits << ") = " << lo;
    parse(m, hi, MPFR_RNDD);
    const int hi_cmp = mpfr_cmp_d(m.v, x);
    EXPECT_GE(hi_cmp, 0) << "format_upper(" << x << ", " << digits << ") = " << hi;
    if (lo_cmp < 0 && hi_cmp > 0) {
      ++inexact;
    } else {
      // One side printed x exactly: then the other side must print it too
      // (the same decimal, when it is representable in `digits` digits).
      EXPECT_EQ(lo, hi) << x << " with " << digits << " digits";
    }
    // Not loose: |printed - x| <= 10^(1-digits) |x| (one unit of the last digit),
    // or an exact zero.
    if (x != 0) {
      Mp d;
      parse(m, lo, MPFR_RNDN);
      mpfr_sub_d(d.v, m.v, x, MPFR_RNDN);
      mpfr_div_d(d.v, d.v, x, MPFR_RNDN);
      mpfr_abs(d.v, d.v, MPFR_RNDN);
      EXPECT_LE(mpfr_get_d(d.v, MPFR_RNDN), std::pow(10.0, 1 - digits) * 1.0000001) << lo << " for " << x;
    }
  }
  // The samples did exercise the directed roundings, in quantity: most random
  // doubles need more than `digits` digits (over 9 in 10 of them here).
  EXPECT_GT(inexact, 10000);
  EXPECT_LT(inexact, 20000);  // and the exactly printable ones were met too
}

TEST(Format, SeventeenDigitsAreTightAndSpecialValues) {
  // Directed last digit; %g drops trailing zeros.
  EXPECT_EQ(format_lower(0.1), "0.1");  // 0.1 < the double 0.1000000000000000055...
  EXPECT_EQ(format_upper(0.1), "0.10000000000000001");
  EXPECT_EQ(format_lower(1.0, 3), "1");
  EXPECT_EQ(format_upper(-2.0, 5), "-2");
  EXPECT_EQ(format_lower(2.0 / 3.0, 3), "0.666");
  EXPECT_EQ(format_upper(2.0 / 3.0, 3), "0.667");
  EXPECT_EQ(format_lower(-2.0 / 3.0, 3), "-0.667");
  EXPECT_EQ(format_lower(kInf), "inf");
  EXPECT_EQ(format_lower(-kInf), "-inf");
  EXPECT_EQ(format_interval(Interval::empty()), "[empty]");
  EXPECT_EQ(format_interval(Interval(1.0, 2.0), 3), "[1, 2]");
  // Printing also works (and is still directed) inside an upward guard.
  RoundingUpward up;
  EXPECT_EQ(format_lower(2.0 / 3.0, 3), "0.666");
}

TEST(Format, EncloseDecimalGivesTheTwoDoublesAround) {
  auto check = [](const std::string& s) {
    const Interval e = enclose_decimal(s);
    ASSERT_FALSE(e.is_empty()) << s;
    Mp m;
    mpfr_set_str(m.v, s.c_str(), 10, MPFR_RNDD);
    const double lo = mpfr_get_d(m.v, MPFR_RNDD);
    mpfr_set_str(m.v, s.c_str(), 10, MPFR_RNDU);
    const double hi = mpfr_get_d(m.v, MPFR_RNDU);
    EXPECT_EQ(e.lo(), lo) << s;
    EXPECT_EQ(e.hi(), hi) << s;
  };
  for (const char* s : {"0.1", "1e-4", ".5", "3.", "0", "-0.1", "+2.5", "1E10", "123456789012345678901234567890",
                        "1e308", "1.8e308", "1e400", "-1e400", "1e-320", "1e-400", "4.9406564584124654e-324",
                        "0.30000000000000004", "9007199254740993", "2.2250738585072011e-308"})
    check(s);
  // Exact decimals give a point.
  EXPECT_TRUE(enclose_decimal("0.5").is_degenerate());
  EXPECT_TRUE(enclose_decimal("3.").is_degenerate());
  EXPECT_FALSE(enclose_decimal("0.1").is_degenerate());
  // Random decimals: digits, optional point, optional exponent.
  for (int i = 0; i < 20000; ++i) {
    std::string s = (rng()() % 4 == 0) ? "-" : "";
    const int nd = 1 + static_cast<int>(rng()() % 25);
    const int point = static_cast<int>(rng()() % (nd + 2)) - 1;
    for (int k = 0; k < nd; ++k) {
      if (k == point) s += '.';
      s += static_cast<char>('0' + rng()() % 10);
    }
    if (point == nd) s += '.';
    if (rng()() % 2) {
      s += 'e';
      s += std::to_string(static_cast<int>(rng()() % 700) - 350);
    }
    check(s);
  }
}

TEST(Format, EncloseDecimalRejectsNonNumbers) {
  for (const char* s : {"", "abc", ".", "1e", "--1", "1.5.3", "1e+", "e5", "0x10", " 1", "1 ", "inf", "nan"})
    EXPECT_TRUE(enclose_decimal(s).is_empty()) << '"' << s << '"';
}
