// The spec language's error messages and robustness (parser/).
#include "parser/spec.hpp"
#include "support/spec_errors.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>

using namespace ivm;

namespace {

// The formatted message of the SpecError that compiling `text` throws.
std::string error_of(const std::string& text, const std::string& file = "t.ivm") {
  try {
    compile_spec(text, file);
  } catch (const SpecError& e) {
    return e.format();
  }
  ADD_FAILURE() << "no SpecError for:\n" << text;
  return {};
}

using test::brief;
using test::spec_error;

}  // namespace

TEST(SpecErrors, MissingSemicolonPointsAtTheNextToken) {
  EXPECT_EQ(error_of("constants\n  a = 1\n  b = 2;\nconstraints\n  c: T <= a;\n"),
            "t.ivm:3:3: error: expected ';'\n  b = 2;\n  ^\n");
}

TEST(SpecErrors, UnterminatedStatementAtEndOfFile) {
  EXPECT_EQ(error_of("constraints\n c: T <= 1\n"),
            "t.ivm:2:11: error: expected ';' before the end of the file\n c: T <= 1\n          ^\n");
  EXPECT_EQ(brief("constraints\n c: T <= "), "2:10: expected expression before the end of the file");
}

TEST(SpecErrors, UnknownName) {
  EXPECT_EQ(error_of("constraints\n  c: y <= 1;\n"), "t.ivm:2:6: error: unknown name 'y'\n  c: y <= 1;\n     ^\n");
  EXPECT_EQ(brief("let a = b + 1;\n    b = 2;\nconstraints c: T <= a;"),
            "1:9: 'b' is used before its definition (line 2)");
}

TEST(SpecErrors, NameDefinedTwice) {
  EXPECT_EQ(brief("constants\n a = 1;\n a = 2;\nconstraints c: T <= a;"), "3:2: 'a' is already defined (line 2)");
  EXPECT_EQ(brief("uncertain pi in [0, 1];\nconstraints c: T <= 1;"), "1:11: 'pi' is predefined");
  EXPECT_EQ(brief("uncertain T in [0, 1];\nconstraints c: T <= 1;").substr(0, 30), "1:11: 'T' is the time paramete");
  EXPECT_EQ(brief("constants sin = 1;\nconstraints c: T <= 1;"), "1:11: 'sin' is a function name and cannot be defined");
  // Every function of the operator table is reserved, the newest too.
  for (const char* f : {"sinh", "cosh", "tanh", "atan2", "pow", "min"})
    EXPECT_EQ(brief(std::string("constants ") + f + " = 1;\nconstraints c: T <= 1;"),
              std::string("1:11: '") + f + "' is a function name and cannot be defined");
  EXPECT_EQ(brief("time s in [0, 1];\ntime u in [0, 1];\nconstraints c: s <= 1;"),
            "2:6: the time parameter is already defined (line 1)");
  EXPECT_EQ(brief("constraints\n c: T <= 1;\n c: T >= 0;"), "3:2: constraint name 'c' is already used (line 2)");
}

TEST(SpecErrors, RangeWithLowerAboveUpper) {
  EXPECT_EQ(error_of("uncertain\n x in [2, 1];\nconstraints c: x <= 1;"),
            "t.ivm:2:8: error: empty range: the lower bound is greater than the upper bound\n x in [2, 1];\n       ^\n");
  EXPECT_EQ(brief("uncertain x = 1 +- -0.5;\nconstraints c: x <= 1;"), "1:20: the tolerance must not be negative");
  EXPECT_EQ(brief("constraints c: T in [2, 1];"), "1:16: empty range: the lower bound is greater than the upper bound");
  // Degenerate uncertain ranges are allowed.
  EXPECT_NO_THROW(compile_spec("uncertain x in [1, 1];\nconstraints c: x <= 1;", "t.ivm"));
}

TEST(SpecErrors, NonFiniteNumber) {
  EXPECT_EQ(error_of("constants a = 1e999;\nconstraints c: T <= a;"),
            "t.ivm:1:15: error: number '1e999' is not finite (too large for a double)\n"
            "constants a = 1e999;\n              ^\n");
  EXPECT_EQ(brief("constants a = 1e;\nconstraints c: T <= a;"), "1:16: malformed number: the exponent has no digits");
}

TEST(SpecErrors, DimensionMismatch) {
  EXPECT_EQ(brief("let v = [1, 2] + [T, 2, 3];\nconstraints c: v <= 1;"),
            "1:18: dimension mismatch: a 2-vector + a 3-vector");
  EXPECT_EQ(brief("let v = [1, T] * [T, 2];\nconstraints c: v <= 1;"),
            "1:18: dimension mismatch: a 2-vector * a 2-vector (use dot(u, v) for a scalar product)");
  EXPECT_EQ(brief("let m = [[1, T], [2]];\nconstraints c: m <= 1;"),
            "1:18: matrix rows must have the same length: expected a 2-vector, got a scalar");
  EXPECT_EQ(brief("constraints c: cross([1, 2], [T, 1]) <= 1;"), "1:22: cross needs 3-vectors, got a 2-vector");
  EXPECT_EQ(brief("constraints c: det([[1, 2, 3], [T, 1, 2]]) <= 1;"),
            "1:20: det needs a square matrix, got a 2x3 matrix");
  EXPECT_EQ(brief("constraints c: [T, 2] <= [1, 2, 3];"),
            "1:16: dimension mismatch in a constraint: a 2-vector and a 3-vector");
}

TEST(SpecErrors, VectorWhereScalarIsNeeded) {
  EXPECT_EQ(brief("uncertain x in [[1, 2], 3];\nconstraints c: x <= 1;"), "1:17: a bound must be a scalar, got a 2-vector");
  EXPECT_EQ(brief("constraints c: rotz([T, 1])[1, 1] <= 1;"), "1:21: the angle must be a scalar, got a 2-vector");
  EXPECT_EQ(brief("constraints c: T <= 1;\nobjective minimize [T, 1];"),
            "2:20: the objective must be a scalar, got a 2-vector");
  EXPECT_EQ(brief("constraints c: T / [1, 2] <= 1;"), "1:20: the divisor must be a scalar, got a 2-vector");
}

TEST(SpecErrors, TimeDomainNeedsPositiveWidth) {
  EXPECT_EQ(brief("time T in [1, 1];\nconstraints c: T <= 1;"),
            "1:12: the time domain must have positive width (lower < upper)");
  EXPECT_EQ(brief("time s = 1 +- 0;\nconstraints c: s <= 1;"),
            "1:10: the time domain must have positive width (lower < upper)");
  EXPECT_EQ(brief("time s in [0, 1];\nconstraints c: T <= 1;"),
            "2:16: unknown name 'T' (the time line names the time parameter otherwise)");
}

TEST(SpecErrors, EmptyFileAndNoConstraints) {
  EXPECT_EQ(error_of(""), "t.ivm:1:1: error: empty file: no constraints\n\n^\n");
  EXPECT_EQ(brief("# only a comment\n\n   # another\n"), "1:1: empty file: no constraints");
  EXPECT_EQ(brief("constants a = 1;\n"), "1:1: no constraints (a spec needs a 'constraints' section)");
}

TEST(SpecErrors, FunctionsAndIndices) {
  EXPECT_EQ(brief("constraints c: foo(T) <= 1;"), "1:16: unknown function 'foo'");
  EXPECT_EQ(brief("constraints c: atan2(T) <= 1;"), "1:16: atan2 expects 2 arguments, got 1");
  EXPECT_EQ(brief("constraints c: sin(T, 1) <= 1;"), "1:16: sin expects 1 argument, got 2");
  EXPECT_EQ(brief("constraints c: euler(T) <= 1;"), "1:16: euler expects 3 arguments, got 1");
  EXPECT_EQ(brief("constants k = 2;\nconstraints c: k(T) <= 1;"), "2:16: 'k' is not a function");
  EXPECT_EQ(brief("constraints c: sin <= 1;"), "1:16: 'sin' is a function: write sin(...)");
  EXPECT_EQ(error_of("let v = [1, T];\nconstraints c: v[3] <= 1;"),
            "t.ivm:2:18: error: index 3 out of range 1..2 (indexing a 2-vector)\nconstraints c: v[3] <= 1;\n"
            "                 ^\n");
  EXPECT_EQ(brief("let m = [[1, T], [2, 3]];\nconstraints c: m[1, 0] <= 1;"),
            "2:21: column index 0 out of range 1..2 (indexing a 2x2 matrix)");
  EXPECT_EQ(brief("constraints c: T[1] <= 1;"), "1:17: indexing a scalar");
  EXPECT_EQ(brief("let v = [1, T];\nconstraints c: v[T] <= 1;"),
            "2:18: expected an integer index (indices are integer literals, from 1)");
}

TEST(SpecErrors, ExponentMustBeAnIntegerLiteral) {
  EXPECT_EQ(error_of("constraints c: T^2.5 <= 1;"),
            "t.ivm:1:18: error: expected an integer exponent after '^' (for a real exponent, write pow(x, y))\n"
            "constraints c: T^2.5 <= 1;\n                 ^\n");
  EXPECT_EQ(brief("constraints c: T^T <= 1;"),
            "1:18: expected an integer exponent after '^' (for a real exponent, write pow(x, y))");
  EXPECT_EQ(brief("constraints c: T^2^3 <= 1;"), "1:19: chained '^' is ambiguous: add parentheses, e.g. (x^2)^3");
}

TEST(SpecErrors, SyntaxErrors) {
  EXPECT_EQ(brief("x = 1;"), "1:1: expected a section keyword (constants, uncertain, time, free, let, constraints, "
                                "objective, end) or include");
  EXPECT_EQ(brief("constants\n 3 = 4;"), "2:2: expected a definition 'NAME = expression;'");
  EXPECT_EQ(brief("uncertain x [0, 1];"), "1:13: expected 'in [lower, upper]' or '= value +- tolerance'");
  EXPECT_EQ(brief("uncertain x = 1 + 2;"), "1:20: expected '+-'");
  EXPECT_EQ(brief("constraints c: T;"), "1:17: expected a comparison ('<=', '<', '>=', '>', 'in [lower, upper]' or '!= 0')");
  EXPECT_EQ(brief("constraints c: (T <= 1;"), "1:19: expected ')'");
  EXPECT_EQ(brief("constraints c: 0 <= T >= 1;"), "1:23: a two-sided constraint goes one way: 'lo <= e <= hi' or 'hi >= e >= lo'");
  EXPECT_EQ(brief("constraints c: T <= 1;\nend\nconstants a = 1;"), "3:1: expected end of file after 'end'");
  EXPECT_EQ(brief("objective maximize T;\nconstraints c: T <= 1;"), "1:11: expected 'minimize EXPRESSION;'");
  EXPECT_EQ(brief("constraints c: T <= 1;\nobjective minimize T; minimize T;"), "2:23: the objective is already defined (line 2)");
  EXPECT_EQ(brief("constants a = 2 3;"), "1:17: expected ';'");
  EXPECT_EQ(brief("constants a = 3x;"), "1:16: malformed number");
  EXPECT_EQ(brief("constants a = [];"), "1:16: expected expression");
  EXPECT_EQ(brief("constraints c: sin(T,) <= 1;"), "1:22: expected expression");
}

TEST(SpecErrors, InvalidBytes) {
  EXPECT_EQ(brief("constants\n a = 1; \xff\n"), "2:9: invalid UTF-8 byte 0xFF (byte 19)");
  EXPECT_EQ(brief(std::string("constants a = 1;\0 b", 19)), "1:17: NUL byte in the file (byte 17): not a text file");
  EXPECT_EQ(brief("constants a = 1;\x01"), "1:17: invalid control character 0x01 (byte 17)");
  // UTF-8 in comments is fine, outside it is a syntax error.
  EXPECT_NO_THROW(compile_spec("# caf\xc3\xa9 \xe2\x89\xa4\nconstraints c: T <= 1;", "t.ivm"));
  EXPECT_EQ(brief("constraints c: T \xe2\x89\xa4 1;"), "1:18: expected a comparison ('<=', '<', '>=', '>', 'in [lower, upper]' or '!= 0')");
  // The printed line keeps tabs and replaces unprintable bytes.
  const SpecError e = spec_error("constants\n\ta = 1;\t\xff\n");
  EXPECT_EQ(e.line_text(), "\ta = 1;\t?");
  EXPECT_EQ(e.format(), "t.ivm:2:9: error: invalid UTF-8 byte 0xFF (byte 19)\n\ta = 1;\t?\n\t      \t^\n");
}

TEST(SpecErrors, CarriageReturnsAreNotPartOfTheLine) {
  EXPECT_EQ(error_of("constants\r\n a = b;\r\nconstraints c: T <= 1;\r\n"),
            "t.ivm:2:6: error: unknown name 'b'\n a = b;\n     ^\n");
}

TEST(SpecRobustness, DeepNestingIsAnErrorNotACrash) {
  const std::string deep = "constraints c: " + std::string(10000, '(') + "T" + std::string(10000, ')') + " <= 1;";
  EXPECT_EQ(brief(deep), "1:272: brackets nested deeper than 256");
  const std::string deepv = "constants a = " + std::string(300, '[') + "1" + std::string(300, ']') + ";";
  EXPECT_EQ(brief(deepv), "1:271: brackets nested deeper than 256");
  // 256 levels are fine.
  const std::string ok = "constraints c: " + std::string(256, '(') + "T" + std::string(256, ')') + " <= 1;";
  EXPECT_NO_THROW(compile_spec(ok, "t.ivm"));
}

TEST(SpecRobustness, LongChainsDoNotRecurse) {
  std::string sum = "constraints c: T";
  for (int i = 0; i < 1000000; ++i) sum += i % 2 ? " + T" : " - 1";
  sum += " <= 1;";
  Problem p = compile_spec(sum, "t.ivm");
  ASSERT_EQ(p.constraints.size(), 1u);
  std::string prod = "constraints c: T";
  for (int i = 0; i < 300000; ++i) prod += i % 2 ? "*T" : "/2";
  prod += " <= 1;";
  EXPECT_NO_THROW(compile_spec(prod, "t.ivm"));
  std::string neg = "constraints c: " + std::string(1000001, '-') + "T <= 1;";
  Problem q = compile_spec(neg, "t.ivm");
  EXPECT_EQ(q.dag.node(q.constraints[0].expr).op, Op::Neg);
  std::string neg2 = "constraints c: " + std::string(1000000, '-') + "T <= 1;";
  Problem r = compile_spec(neg2, "t.ivm");
  EXPECT_EQ(r.dag.node(r.constraints[0].expr).op, Op::Var);
  std::string idx = "let v = [T, 2];\nconstraints c: [v, v]";
  for (int i = 0; i < 100000; ++i) idx += "[1]";  // row 1, then component 1, then a scalar: error
  idx += " <= 1;";
  EXPECT_EQ(brief(idx), "2:28: indexing a scalar");
}

TEST(SpecRobustness, LargeFileCompiles) {
  std::string text = "constants\n";
  int i = 0;
  while (text.size() < 5000000) {
    text += "  k" + std::to_string(i) + " = " + std::to_string(i) + ".25e-3 * (1 + pi) - " + std::to_string(i % 7) +
            ";  # a comment\n";
    ++i;
  }
  text += "let\n  s0 = T;\n";
  int j = 1;
  while (text.size() < 10000000) {
    text += "  s" + std::to_string(j) + " = s" + std::to_string(j - 1) + " * 0.5 + k" + std::to_string(j % i) +
            " * sin(T);\n";
    ++j;
  }
  text += "constraints\n  c1: s" + std::to_string(j - 1) + " <= 1e6;\n  c2: s1 in [-1, 1];\n";
  Problem p = compile_spec(text, "big.ivm");
  EXPECT_EQ(p.constraints.size(), 2u);
  EXPECT_GT(p.dag.size(), static_cast<std::size_t>(j));
}

TEST(SpecRobustness, GarbageGivesErrorsNotCrashes) {
  std::mt19937 rng(12345);
  const std::string alphabet = "constraints let uncertain time end include ()[],;:+-*/^<>=!#\n\t 0123456789.eTxpi";
  for (int round = 0; round < 2000; ++round) {
    std::string text;
    const int n = static_cast<int>(rng() % 200);
    for (int k = 0; k < n; ++k) {
      if (round % 3 == 0) text += static_cast<char>(rng() % 256);
      else text += alphabet[rng() % alphabet.size()];
    }
    if (round % 2) text = "constraints c: " + text;
    try {
      compile_spec(text, "g.ivm");
    } catch (const SpecError& e) {
      EXPECT_GE(e.where().line, 1);
      EXPECT_GE(e.where().column, 1);
      EXPECT_FALSE(e.format().empty());
    }
  }
}

TEST(SpecErrors, BadUnits) {
  EXPECT_EQ(error_of("constants a = 1 unit \"\";\nconstraints c: T <= a;"),
            "t.ivm:1:22: error: empty unit: write the unit between the quotes, e.g. unit \"m\"\n"
            "constants a = 1 unit \"\";\n                     ^\n");
  EXPECT_EQ(brief("constants a = 1 unit \"m;\nconstraints c: T <= a;"),
            "1:22: unterminated unit string: missing the closing '\"'");
  EXPECT_EQ(brief("constraints c: T <= 1 unit \"s"), "1:28: unterminated unit string: missing the closing '\"'");
  EXPECT_EQ(brief("constants a = 1 unit \"" + std::string(33, 'm') + "\";\nconstraints c: T <= a;"),
            "1:22: unit too long (at most 32 characters)");
  EXPECT_NO_THROW(compile_spec("constants a = 1 unit \"" + std::string(32, 'm') + "\";\nconstraints c: T <= a;", "t.ivm"));
  EXPECT_EQ(brief("uncertain x in [0, 1] unit m;\nconstraints c: x <= 1;"),
            "1:28: expected a unit in double quotes after 'unit', e.g. unit \"m\"");
  EXPECT_EQ(brief("constraints\n  c: T <= 1 unit;"), "2:17: expected a unit in double quotes after 'unit', e.g. unit \"m\"");
  EXPECT_EQ(brief("constraints c: T <= 1 unit"),
            "1:27: expected a unit in double quotes after 'unit', e.g. unit \"m\" before the end of the file");
  EXPECT_EQ(brief("time T in [0, 1] unit \"s\" \"m\";\nconstraints c: T <= 1;"), "1:27: expected ';'");
  EXPECT_EQ(brief("constants a = 1 unit \"m\ts\";\nconstraints c: T <= a;").substr(0, 25), "1:24: a unit is printable");
  EXPECT_EQ(brief("constants a = 1 unit \"\xc2\xb5m\";\nconstraints c: T <= a;").substr(0, 25), "1:23: a unit is printable");
  EXPECT_EQ(brief("constants a = 1 unit \" m\";\nconstraints c: T <= a;"), "1:23: a unit must not start with a space");
  EXPECT_EQ(brief("constants a = 1 unit \"m \";\nconstraints c: T <= a;"), "1:24: a unit must not end with a space");
  // Reserved words cannot be defined; `unit` is not one: it is a name unless a
  // string follows it (more in test_papercuts.cpp). A unit on an objective is
  // not part of the language.
  EXPECT_EQ(brief("constants in = 1;\nconstraints c: T <= 1;"), "1:11: expected a definition 'NAME = expression;'");
  EXPECT_EQ(brief("constraints c: unit <= 1;"), "1:16: unknown name 'unit'");
  EXPECT_EQ(brief("constraints c: T <= unit \"s\";"), "1:21: expected expression");
  EXPECT_EQ(brief("constraints c: T <= 1;\nobjective minimize T unit \"s\";"), "2:22: expected ';'");
}
