// The ITF1788 test vectors (tests/data/*.itl) against our interval operations.
//
// Exactly rounded operations (add, sub, mul, div, pos, neg, sqr, sqrt, abs,
// min, max, sign, pown with n in {-1, 0, 1, 2}) must give the expected
// interval exactly. The libm-based ones must contain the expected interval and
// be at most kUlpTolerance ulps wider at each finite end (our margin is 4 to 8
// ulps of the libm value, see docs/rounding.md, plus libm's own error).
// Decorations (_com, _def, ...) are stripped: we test the set part only.
#include "core/interval.hpp"

#include <gtest/gtest.h>

#include <cfenv>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace ivm;

namespace {

constexpr int kUlpTolerance = 10;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Removes /* */ and // comments.
std::string strip_comments(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    if (s.compare(i, 2, "/*") == 0) {
      const auto e = s.find("*/", i + 2);
      i = e == std::string::npos ? s.size() : e + 2;
    } else if (s.compare(i, 2, "//") == 0) {
      const auto e = s.find('\n', i);
      i = e == std::string::npos ? s.size() : e;
    } else {
      out += s[i++];
    }
  }
  return out;
}

double parse_bound(std::string t, int mode) {
  auto trim = [](std::string& x) {
    while (!x.empty() && std::isspace(static_cast<unsigned char>(x.front()))) x.erase(0, 1);
    while (!x.empty() && std::isspace(static_cast<unsigned char>(x.back()))) x.pop_back();
  };
  trim(t);
  // strtod rounds decimals in the current mode. The whole environment is
  // saved: the caller's RoundingUpward may have set the SSE mode only.
  std::fenv_t saved;
  std::fegetenv(&saved);
  std::fesetround(mode);
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  std::fesetenv(&saved);
  if (end == t.c_str() || *end != '\0') ADD_FAILURE() << "bad number '" << t << "'";
  return v;
}

// "[a,b]", "[empty]", "[entire]", "[a]" (a point), each optionally decorated.
Interval parse_interval(const std::string& tok) {
  const auto open = tok.find('['), close = tok.find(']');
  const std::string body = tok.substr(open + 1, close - open - 1);
  if (body.find("empty") != std::string::npos) return Interval::empty();
  if (body.find("entire") != std::string::npos) return Interval::entire();
  const auto comma = body.find(',');
  // The vectors' decimal literals name the nearest double (e.g. [13.1,13.1]
  // is a point interval), as the generator of these files reads them.
  if (comma == std::string::npos)
    return Interval(parse_bound(body, FE_TONEAREST), parse_bound(body, FE_TONEAREST));
  return Interval(parse_bound(body.substr(0, comma), FE_TONEAREST),
                  parse_bound(body.substr(comma + 1), FE_TONEAREST));
}

struct Case {
  std::string op;
  std::vector<std::string> args;  // interval or integer tokens
  std::string expected;
  std::string text;
};

std::vector<Case> load(const std::string& path) {
  std::vector<Case> cases;
  const std::string s = strip_comments(slurp(path));
  std::size_t pos = 0;
  while ((pos = s.find('{', pos)) != std::string::npos) {
    const auto end = s.find('}', pos);
    std::stringstream body(s.substr(pos + 1, end - pos - 1));
    std::string stmt;
    while (std::getline(body, stmt, ';')) {
      const auto eq = stmt.find('=');
      if (eq == std::string::npos) continue;
      Case c;
      c.text = stmt;
      std::stringstream lhs(stmt.substr(0, eq));
      lhs >> c.op;
      // Arguments: bracketed tokens (may contain spaces) or plain integers.
      std::string rest;
      std::getline(lhs, rest, '\0');
      for (std::size_t i = 0; i < rest.size();) {
        if (std::isspace(static_cast<unsigned char>(rest[i]))) { ++i; continue; }
        std::size_t j = i;
        if (rest[i] == '[') j = rest.find(']', i) + 1;
        while (j < rest.size() && !std::isspace(static_cast<unsigned char>(rest[j]))) ++j;
        c.args.push_back(rest.substr(i, j - i));
        i = j;
      }
      c.expected = stmt.substr(eq + 1);
      if (c.expected.find('[') == std::string::npos) continue;  // boolean results etc.
      cases.push_back(c);
    }
    pos = end;
  }
  return cases;
}

// Our result for a case; false if the operation is not one of the language's.
bool compute(const Case& c, Interval& out, bool& exact) {
  const std::string& op = c.op;
  auto I = [&](int i) { return parse_interval(c.args[i]); };
  RoundingUpward up;
  exact = true;
  if (op == "pos") out = +I(0);
  else if (op == "neg") out = -I(0);
  else if (op == "add") out = I(0) + I(1);
  else if (op == "sub") out = I(0) - I(1);
  else if (op == "mul") out = I(0) * I(1);
  else if (op == "div") out = I(0) / I(1);
  else if (op == "sqr") out = sqr(I(0));
  else if (op == "sqrt") out = sqrt(I(0));
  else if (op == "abs") out = abs(I(0));
  else if (op == "min") out = min(I(0), I(1));
  else if (op == "max") out = max(I(0), I(1));
  else if (op == "sign") out = sign(I(0));
  else if (op == "pown") {
    const int n = std::atoi(c.args[1].c_str());
    out = pown(I(0), n);
    exact = n >= -1 && n <= 2;
  } else {
    exact = false;
    if (op == "exp") out = exp(I(0));
    else if (op == "log") out = log(I(0));
    else if (op == "sin") out = sin(I(0));
    else if (op == "cos") out = cos(I(0));
    else if (op == "tan") out = tan(I(0));
    else if (op == "asin") out = asin(I(0));
    else if (op == "acos") out = acos(I(0));
    else if (op == "atan") out = atan(I(0));
    else if (op == "atan2") out = atan2(I(0), I(1));
    else if (op == "pow") out = pow(I(0), I(1));
    else if (op == "sinh") out = sinh(I(0));
    else if (op == "asinh") out = asinh(I(0));
    else if (op == "cosh") out = cosh(I(0));
    else if (op == "acosh") out = acosh(I(0));
    else if (op == "tanh") out = tanh(I(0));
    else if (op == "atanh") out = atanh(I(0));
    else return false;
  }
  return true;
}

double step(double x, int n, double dir) {
  for (int i = 0; i < n; ++i) x = std::nextafter(x, dir);
  return x;
}

// Result contains expected, and each end is within kUlpTolerance ulps.
bool close_enough(const Interval& got, const Interval& want) {
  if (want.is_empty()) return got.is_empty();
  if (!subset(want, got)) return false;
  const double inf = Interval::inf();
  const bool lo_ok = step(got.lo(), kUlpTolerance, inf) >= want.lo();
  const bool hi_ok = step(got.hi(), kUlpTolerance, -inf) <= want.hi();
  return lo_ok && hi_ok;
}

struct Tally {
  int passed = 0, failed = 0, skipped = 0;
  std::map<std::string, int> per_op;  // passed cases per operation
};

Tally run_file(const std::string& file) {
  Tally t;
  std::map<std::string, int>& per_op = t.per_op;
  for (const Case& c : load(std::string(IVM_TEST_DATA) + "/" + file)) {
    Interval got;
    bool exact = false;
    if (!compute(c, got, exact)) { ++t.skipped; continue; }
    const Interval want = parse_interval(c.expected);
    const bool ok = exact ? got == want : close_enough(got, want);
    if (ok) { ++t.passed; ++per_op[c.op]; continue; }
    ++t.failed;
    ADD_FAILURE() << file << ":" << c.text << "\n  got " << format_interval(got, 17)
                  << (exact ? " (must be equal)" : " (must contain, within tolerance)");
  }
  std::printf("%s: %d passed, %d failed, %d skipped (operations outside the language)\n",
              file.c_str(), t.passed, t.failed, t.skipped);
  for (const auto& [op, n] : per_op) std::printf("  %-6s %d\n", op.c_str(), n);
  return t;
}

}  // namespace

TEST(Itf1788, ElementaryVectors) {
  const Tally t = run_file("libieeep1788_tests_elem.itl");
  EXPECT_EQ(t.failed, 0);
  EXPECT_GT(t.passed, 2000);  // the parser really read the file
  // The functions added through the operator table, and their inverses (used
  // by the projections): every case of minimal_f_test and minimal_f_dec_test.
  EXPECT_EQ(t.per_op.at("sinh"), 16);
  EXPECT_EQ(t.per_op.at("asinh"), 16);
  EXPECT_EQ(t.per_op.at("cosh"), 16);
  EXPECT_EQ(t.per_op.at("acosh"), 19);
  EXPECT_EQ(t.per_op.at("tanh"), 16);
  EXPECT_EQ(t.per_op.at("atanh"), 24);
}

TEST(Itf1788, Atan2Vectors) {
  const Tally t = run_file("atan2.itl");
  EXPECT_EQ(t.failed, 0);
  EXPECT_GT(t.passed, 30);
}

TEST(Itf1788, ParserReadsNearestDoubles) {
  const Interval x = parse_interval("[0.1,0.1]_com");
  EXPECT_EQ(x, Interval(0.1));
  EXPECT_TRUE(parse_interval("[empty]").is_empty());
  EXPECT_EQ(parse_interval("[-0X1P+0,infinity]"), Interval(-1.0, Interval::inf()));
}

TEST(Itf1788, CloseEnoughRejectsShrinkingAndLooseResults) {
  // The checker itself must be able to fail.
  const Interval want(1.0, 2.0);
  EXPECT_FALSE(close_enough(Interval(std::nextafter(1.0, 2.0), 2.0), want));
  EXPECT_FALSE(close_enough(Interval(0.5, 2.0), want));
  EXPECT_TRUE(close_enough(Interval(std::nextafter(1.0, 0.0), 2.0), want));
}
