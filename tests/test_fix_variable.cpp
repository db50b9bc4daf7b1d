// fix_variable (core/problem.hpp): a value is accepted only when its real
// number lies inside the variable's real domain; exact decimal comparison
// where the bounds are known exactly.
#include "core/problem.hpp"
#include "parser/spec.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

using namespace ivm;

namespace {

const char* const kSpec =
    "time T in [0, 1];\n"
    "constants\n  tol = 1e-4;\n"
    "uncertain\n"
    "  x in [0, 0.1];\n"
    "  y = 0 +- tol;\n"
    "  z in [0, pi/4];\n"
    "  w in [-0.1, 1/2];\n"
    "  e = 0.3 +- 1e-30;\n"
    "constraints\n  c: x + y + z + w + e + T <= 5;\n";

// "" when accepted, else the message.
std::string fix(const std::string& name, const std::string& value) {
  Problem p = compile_spec(kSpec, "t.ivm");
  try {
    fix_variable(p, name, value);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  const Variable& v = p.vars[static_cast<std::size_t>(p.find_var(name))];
  EXPECT_TRUE(v.outer.contains(v.outer.lo()) && v.outer == enclose_decimal(value)) << name << "=" << value;
  return "";
}

bool outside(const std::string& msg) { return msg.find("lies outside the domain") != std::string::npos; }
bool unsure(const std::string& msg) { return msg.find("cannot be shown to lie inside") != std::string::npos; }

}  // namespace

TEST(FixVariable, DecimalBoundsAreComparedExactly) {
  EXPECT_EQ(fix("x", "0.1"), "");
  EXPECT_EQ(fix("x", "0.1000"), "");
  EXPECT_EQ(fix("x", "1e-1"), "");
  EXPECT_EQ(fix("x", "0"), "");
  EXPECT_EQ(fix("x", "-0"), "");
  EXPECT_EQ(fix("x", "0.05"), "");
  EXPECT_EQ(fix("x", "0.09999999999999999999999"), "");
  // Just above 0.1, though its enclosure meets the domain's.
  EXPECT_TRUE(outside(fix("x", "0.10000000000000000001")));
  EXPECT_TRUE(outside(fix("x", "0.1000000000000000055511151231257827")));  // the double above 0.1
  EXPECT_TRUE(outside(fix("x", "-1e-300")));
  EXPECT_TRUE(outside(fix("x", "-1e-400")));
  EXPECT_TRUE(outside(fix("x", "7")));
  EXPECT_EQ(fix("w", "-0.1"), "");
  EXPECT_EQ(fix("w", "0.5"), "");  // 1/2 is a double: known exactly
  EXPECT_TRUE(outside(fix("w", "-0.10000000000000000001")));
  EXPECT_TRUE(outside(fix("w", "0.50000000000000000001")));
}

TEST(FixVariable, PlusMinusBoundsAreExactSums) {
  EXPECT_EQ(fix("y", "1e-4"), "");  // tol is the literal 1e-4
  EXPECT_EQ(fix("y", "-0.0001"), "");
  EXPECT_TRUE(outside(fix("y", "1.00000000000000000001e-4")));
  EXPECT_TRUE(outside(fix("y", "-0.000100000000000000000001")));
  EXPECT_EQ(fix("e", "0.300000000000000000000000000001"), "");
  EXPECT_EQ(fix("e", "0.299999999999999999999999999999"), "");
  EXPECT_TRUE(outside(fix("e", "0.3000000000000000000000000000011")));
}

TEST(FixVariable, InexactBoundsNeedTheEnclosureInside) {
  EXPECT_EQ(fix("z", "0.785398163397448"), "");  // below pi/4 = 0.78539816339744830961...
  EXPECT_TRUE(unsure(fix("z", "0.7853981633974483")));  // enclosure meets pi/4's
  EXPECT_TRUE(outside(fix("z", "0.8")));
  EXPECT_TRUE(outside(fix("z", "-0.1")));
}

TEST(FixVariable, BadRequests) {
  EXPECT_NE(fix("nosuch", "1").find("no variable named"), std::string::npos);
  EXPECT_NE(fix("T", "0.5").find("time parameter"), std::string::npos);
  EXPECT_NE(fix("x", "abc").find("not a finite decimal"), std::string::npos);
  EXPECT_NE(fix("x", "1e999").find("not a finite decimal"), std::string::npos);
  EXPECT_NE(fix("x", "").find("not a finite decimal"), std::string::npos);
}

TEST(FixVariable, FixingTwiceUsesTheFixedValue) {
  Problem p = compile_spec(kSpec, "t.ivm");
  fix_variable(p, "x", "0.05");
  EXPECT_NO_THROW(fix_variable(p, "x", "0.050"));
  EXPECT_THROW(fix_variable(p, "x", "0.0500000000000000000001"), std::invalid_argument);
}

TEST(Decimal, CompareAddSub) {
  using namespace decimal;
  EXPECT_EQ(compare("0.1", "1e-1"), 0);
  EXPECT_EQ(compare("-0", "0"), 0);
  EXPECT_EQ(compare("0.10000000000000000001", "0.1"), 1);
  EXPECT_EQ(compare("-2", "-10"), 1);
  EXPECT_EQ(compare("1e-400", "0"), 1);
  EXPECT_EQ(compare("-1e-400", "0"), -1);
  EXPECT_EQ(compare("123.456e2", "12345.6"), 0);
  EXPECT_EQ(compare(".5", "5."), -1);
  EXPECT_EQ(compare("9.99", "10"), -1);
  EXPECT_FALSE(compare("1e", "1").has_value());
  EXPECT_FALSE(compare("1e99999999999999999999", "1").has_value());
  EXPECT_EQ(add("0.1", "0.2"), "3e-1");
  EXPECT_EQ(sub("0", "1e-4"), "-1e-4");
  EXPECT_EQ(sub("0.3", "1e-30"), "299999999999999999999999999999e-30");
  EXPECT_EQ(add("-5", "5"), "0");
  EXPECT_EQ(add("999", "1"), "1e3");
  EXPECT_FALSE(add("1e100000", "1e-100000").has_value());  // too many digits
  EXPECT_EQ(of_double(0.5), "5e-1");
  EXPECT_EQ(of_double(0.1), "1000000000000000055511151231257827021181583404541015625e-55");
  EXPECT_EQ(of_double(-3.0), "-3");
  EXPECT_EQ(compare(*of_double(0x1p-1074), "4.9406564584124654e-324"), 1);
}
