// Time laws (core/law.hpp, parser/law.hpp): the CSV table and its errors at
// their place, the binding to a spec, and the segment expressions, which must
// be the law itself on each segment and around its knots (checked in exact
// rational arithmetic with MPFR at points of every segment, the knots'
// neighbourhoods included); and a variable replaced by a constant
// (with_constants), folded as the compiler folds it.
#include "core/law.hpp"
#include "parser/law.hpp"
#include "parser/spec.hpp"
#include "support/mpfr_reference.hpp"

#include <gtest/gtest.h>
#include <mpfr.h>

#include <cmath>
#include <string>
#include <vector>

using namespace ivm;

namespace {

const char* kSpec =
    "time T in [0, 1];\nfree phi in [-4, 4];\nfree psi in [-4, 4];\n"
    "constraints\n  c: phi + psi <= 10;\n  d: phi - T >= -10;\n";

std::string brief(const std::string& table, const std::vector<std::string>& fixed = {}) {
  try {
    const Problem p = compile_spec(kSpec, "s.ivm");
    bind_law(p, parse_law_table(table, "law.csv"), fixed);
  } catch (const SpecError& e) {
    return std::to_string(e.where().line) + ":" + std::to_string(e.where().column) + ": " + e.what();
  }
  return "no error";
}

// The law's real value at the double t, in MPFR (exact for these decimals up
// to 256 bits, far below any gap tested).
double exact_law(const std::vector<std::pair<double, double>>& knots, double t) {
  mpfr_t a, r;
  mpfr_inits2(256, a, r, (mpfr_ptr)nullptr);
  std::size_t j = 0;
  while (j + 2 < knots.size() && t > knots[j + 1].first) ++j;
  // v_j + (v_j+1 - v_j) (t - t_j) / (t_j+1 - t_j)
  mpfr_set_d(r, knots[j + 1].second, MPFR_RNDN);
  mpfr_sub_d(r, r, knots[j].second, MPFR_RNDN);
  mpfr_set_d(a, t, MPFR_RNDN);
  mpfr_sub_d(a, a, knots[j].first, MPFR_RNDN);
  mpfr_mul(r, r, a, MPFR_RNDN);
  mpfr_set_d(a, knots[j + 1].first, MPFR_RNDN);
  mpfr_sub_d(a, a, knots[j].first, MPFR_RNDN);
  mpfr_div(r, r, a, MPFR_RNDN);
  mpfr_add_d(r, r, knots[j].second, MPFR_RNDN);
  const double out = mpfr_get_d(r, MPFR_RNDN);
  mpfr_clears(a, r, (mpfr_ptr)nullptr);
  return out;
}

}  // namespace

TEST(LawTable, ReadsFieldsQuotesCommentsAndBlankLines) {
  const LawTable t = parse_law_table(
      "# a law\nT, phi ,psi,note\n\n0,1,2,\"a, \"\"b\"\"\"\n  0.5 ,1.5,2.5,x\n1,2,3,\n", "law.csv");
  ASSERT_EQ(t.header.size(), 4u);
  EXPECT_EQ(t.header[1].text, "phi");
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[0][3].text, "a, \"b\"");
  EXPECT_EQ(t.rows[1][0].text, "0.5");
  EXPECT_EQ(t.rows[1][0].where.line, 5);
  EXPECT_EQ(t.rows[1][0].where.column, 3);
  EXPECT_EQ(t.rows[2][3].text, "");
}

TEST(LawTable, SyntaxErrorsAtTheirPlace) {
  auto at = [](const std::string& text) {
    try {
      parse_law_table(text, "law.csv");
    } catch (const SpecError& e) {
      return std::to_string(e.where().line) + ":" + std::to_string(e.where().column) + ": " + e.what();
    }
    return std::string("no error");
  };
  EXPECT_EQ(at(""), "1:1: empty table: no header line");
  EXPECT_EQ(at("# only a comment\n"), "1:1: empty table: no header line");
  EXPECT_EQ(at("T,phi\n"), "1:1: no data row after the header");
  EXPECT_EQ(at("T\n0\n"), "1:1: the header needs the time and at least one more column");
  EXPECT_EQ(at("T,phi,phi\n0,1,2\n"), "1:7: column 'phi' given twice");
  EXPECT_EQ(at("T,,x\n0,1,2\n"), "1:3: empty column name");
  EXPECT_EQ(at("T,phi\n0,1,2\n"), "2:5: 3 fields, the header has 2");
  EXPECT_EQ(at("T,phi,x\n0,1\n"), "2:3: 2 fields, the header has 3");
  EXPECT_EQ(at("T,phi\n0,\"1\n"), "2:3: unterminated quoted field");
  EXPECT_EQ(at("T,phi\n0,1\"2\n"), "2:4: a quote inside an unquoted field");
  EXPECT_EQ(at("T,phi\n0,\"1\" 2\n"), "2:7: expected ',' after a quoted field");
  EXPECT_EQ(at(std::string("T,phi\n0,1\x01\n")), "2:4: not a text file (control byte)");
  std::string big = "T,phi\n";
  for (int i = 0; i <= 100000; ++i) big += std::to_string(i) + ",0\n";
  EXPECT_EQ(at(big), "100002:1: more than 100000 rows: not a law table this tool can verify");
}

TEST(LawBinding, ErrorsAtTheirPlace) {
  EXPECT_EQ(brief("t,phi,psi\n0,0,0\n1,0,0\n"), "1:1: the first column must be the time 'T', not 't'");
  EXPECT_EQ(brief("T,phi\n0,0\n1,0\n"),
            "1:3: no column for the free variable 'psi' (give it a column, or fix it with --fix)");
  EXPECT_EQ(brief("T,phi\n0,0\n1,0\n", {"psi"}), "no error");
  EXPECT_EQ(brief("T,phi,psi\n0,0,0\n0.5,0,0\n0.5,0,0\n1,0,0\n"), "4:1: times must increase strictly: 0.5 after 0.5");
  EXPECT_EQ(brief("T,phi,psi\n0,0,0\n0.1,0,0\n0.10000000000000000001,0,0\n1,0,0\n"),
            "4:1: times 0.1 and 0.10000000000000000001 are closer than the precision of a double");
  EXPECT_EQ(brief("T,phi,psi\n0.001,0,0\n1,0,0\n"),
            "2:1: the table starts at 0.001, after the start of the time range of 'T' (0)");
  EXPECT_EQ(brief("T,phi,psi\n-1,0,0\n0.999,0,0\n"),
            "3:1: the table ends at 0.999, before the end of the time range of 'T' (1)");
  EXPECT_EQ(brief("T,phi,psi\n0,0,0\n1,x,0\n"), "3:3: 'x' is not a finite decimal number");
  EXPECT_EQ(brief("T,phi,psi\n0,0,0\n1,1e400,0\n"), "3:3: '1e400' is not a finite decimal number");
  EXPECT_EQ(brief("T,phi,psi\ninf,0,0\n1,0,0\n"), "2:1: 'inf' is not a finite decimal number");
  EXPECT_EQ(brief("T,phi,psi\n0,0,0\n1,0,4.5\n"), "3:5: '4.5' lies outside the domain of 'psi' [-4, 4]");
  EXPECT_EQ(brief("T,phi,psi\n0,0,0\n"), "2:1: a law needs at least two rows");
  // A wider table than the time range, and extra columns: fine.
  EXPECT_EQ(brief("T,phi,psi,bound\n-1,0,0,x\n2,0,0,\"[1, 2]\"\n"), "no error");
}

TEST(LawBinding, KnotsAreTheDecimalsEnclosed) {
  const Problem p = compile_spec(kSpec, "s.ivm");
  const auto laws = bind_law(p, parse_law_table("T,psi,phi\n0,0.1,-1\n1,0.3,2\n", "law.csv"));
  ASSERT_EQ(laws.vars.size(), 2u);
  EXPECT_EQ(p.vars[laws.vars[0]].name, "phi");  // in the spec's order
  EXPECT_EQ(laws.law.names[0], "phi");
  EXPECT_EQ(laws.law.values[0][1].enclosure, enclose_decimal("0.1"));
  EXPECT_EQ(laws.law.values[0][1].text, "0.1");
  EXPECT_FALSE(laws.law.values[0][1].enclosure.is_degenerate());  // 0.1 is no double
  EXPECT_EQ(laws.law.times[1].enclosure, Interval(1.0));
}

TEST(LawSegments, EachSegmentIsTheLawAroundItsKnots) {
  // Knots that are doubles, so that the law's exact value is known in MPFR.
  const std::vector<std::pair<double, double>> knots{{0.0, 1.0}, {0.25, -2.0}, {0.5, 0.5}, {0.625, 3.0}, {1.0, 2.0}};
  const Problem p = compile_spec(kSpec, "s.ivm");
  std::string table = "T,phi,psi\n";
  for (const auto& [t, v] : knots) table += std::to_string(t) + "," + std::to_string(v) + ",0\n";
  const auto laws = bind_law(p, parse_law_table(table, "law.csv"));
  ASSERT_EQ(laws.segments(), 4u);
  test::Random rnd(3);
  for (std::size_t k = 0; k < laws.segments(); ++k) {
    const LawSegment seg = law_segment(p, laws, k);
    ASSERT_FALSE(seg.empty);
    const Interval time = seg.problem.vars[seg.problem.time_var].outer;
    EXPECT_EQ(time, Interval(knots[k].first, knots[k + 1].first));
    // The segment's expression of phi: the `d` constraint is phi - T.
    const Constraint& d = seg.problem.constraints[1];
    Workspace ws(seg.problem.dag);
    std::vector<double> ts{knots[k].first, knots[k + 1].first};
    for (int i = 0; i < 50; ++i) ts.push_back(rnd.uniform(knots[k].first, knots[k + 1].first));
    // Beyond the segment's ends, around the knots (the neighbour's side).
    if (k > 0) ts.push_back(std::nextafter(knots[k].first, -1.0)), ts.push_back(knots[k].first - 1e-3);
    if (k + 2 < knots.size()) ts.push_back(std::nextafter(knots[k + 1].first, 2.0)), ts.push_back(knots[k + 1].first + 1e-3);
    for (double t : ts) {
      Box box = seg.problem.domain();
      box[seg.problem.time_var] = Interval(t);
      forward(seg.problem.dag, box, ws);
      Interval phi;
      {
        RoundingUpward up;
        phi = ws.values[d.expr] + Interval(t);
      }
      const double truth = exact_law(knots, t);
      EXPECT_TRUE(phi.lo() <= truth && truth <= phi.hi()) << "segment " << k << " t " << t << " " << truth << " "
                                                          << format_interval(phi);
      EXPECT_LT(phi.width(), 1e-12);
      // Law::enclose encloses it too.
      const Interval lv = laws.law.enclose(0, Interval(t));
      EXPECT_TRUE(lv.lo() <= truth && truth <= lv.hi()) << t;
    }
  }
  // The whole law, for plots: the same values everywhere on the span.
  const Problem whole = law_problem(p, laws);
  Workspace ws(whole.dag);
  for (int i = 0; i < 200; ++i) {
    const double t = rnd.uniform(0.0, 1.0);
    Box box = whole.domain();
    box[whole.time_var] = Interval(t);
    forward(whole.dag, box, ws);
    RoundingUpward up;
    const Interval phi = ws.values[whole.constraints[1].expr] + Interval(t);
    const double truth = exact_law(knots, t);
    EXPECT_TRUE(phi.lo() <= truth && truth <= phi.hi()) << t;
  }
}

TEST(LawSegments, ASegmentOutsideTheTimeRangeIsEmpty) {
  const Problem p = compile_spec(kSpec, "s.ivm");
  const auto laws = bind_law(p, parse_law_table("T,phi,psi\n-2,0,0\n-1,0,0\n0.5,0,0\n1,0,0\n", "law.csv"));
  EXPECT_TRUE(law_segment(p, laws, 0).empty);
  EXPECT_FALSE(law_segment(p, laws, 1).empty);
  EXPECT_EQ(law_segment(p, laws, 1).problem.vars[0].outer, Interval(0.0, 0.5));
}

// A template's parameter replaced by one value (gcode --optimize binds a
// block's numbers so): the expressions are those of the spec with the value
// written as a constant, folded as the compiler folds it, whatever domain
// the parameter's variable still has.
TEST(LawConstants, AVariableReplacedByAConstantIsFoldedAway) {
  const char* spec =
      "time T in [0, 1];\nuncertain\n  p in [0, 1];\nfree phi in [-4, 4];\n"
      "constraints\n  c: sin(p)*T + phi <= 10;\n";
  const Problem p = compile_spec(spec, "s.ivm");
  const std::size_t pv = static_cast<std::size_t>(p.find_var("p"));
  const Problem folded = with_constants(p, {{pv, Interval(0.5)}});
  auto operations = [](const Dag& dag) {  // the nodes evaluated anew at every box
    std::size_t n = 0;
    for (NodeId id = 0; id < dag.size(); ++id) n += dag.is_constant(id) ? 0 : 1;
    return n;
  };
  EXPECT_LT(operations(folded.dag), operations(p.dag));  // sin(0.5) is a constant
  EXPECT_TRUE(p.dag.depends_on(p.constraints[0].expr, pv));
  EXPECT_FALSE(folded.dag.depends_on(folded.constraints[0].expr, pv));
  ASSERT_EQ(folded.vars.size(), p.vars.size());
  Box box = p.domain();
  box[p.time_var] = Interval(0.25);
  box[static_cast<std::size_t>(p.find_var("phi"))] = Interval(1.0);
  Workspace ws(folded.dag);
  forward(folded.dag, box, ws);  // p still over [0, 1] in the box: it occurs nowhere
  const Interval c = ws.values[folded.constraints[0].expr];
  const double truth = std::sin(0.5) * 0.25 + 1;
  EXPECT_TRUE(c.lo() <= truth && truth <= c.hi()) << c.lo() << " " << c.hi();
  EXPECT_LT(c.hi() - c.lo(), 1e-14);
}

// ---- the Law value type and its CSV codec ------------------------------------

TEST(LawValue, ShortestDecimalsReadBackAsTheirDoubleAndAreEnclosed) {
  EXPECT_EQ(shortest_decimal(0.24).text, "0.24");
  EXPECT_EQ(shortest_decimal(1e-5).text, "1e-05");
  EXPECT_EQ(shortest_decimal(0.1 + 0.2).text, "0.30000000000000004");
  test::Random rnd(7);
  for (int i = 0; i < 2000; ++i) {
    const double x = rnd.uniform(-1e3, 1e3) * std::pow(10.0, static_cast<int>(rnd.uniform(-12, 12)));
    const Decimal d = shortest_decimal(x);
    EXPECT_EQ(d.nearest, x) << d.text;
    // The real number the text spells lies in the enclosure (MPFR, exact
    // to 200 bits, rounded both ways).
    mpfr_t lo, hi;
    mpfr_inits2(200, lo, hi, static_cast<mpfr_ptr>(nullptr));
    mpfr_set_str(lo, d.text.c_str(), 10, MPFR_RNDD);
    mpfr_set_str(hi, d.text.c_str(), 10, MPFR_RNDU);
    EXPECT_LE(d.enclosure.lo(), mpfr_get_d(lo, MPFR_RNDD)) << d.text;
    EXPECT_GE(d.enclosure.hi(), mpfr_get_d(hi, MPFR_RNDU)) << d.text;
    mpfr_clears(lo, hi, static_cast<mpfr_ptr>(nullptr));
  }
  EXPECT_FALSE(decimal_number("1e400"));
  EXPECT_FALSE(decimal_number("nan"));
  EXPECT_FALSE(decimal_number("0x1p3"));
}

TEST(LawValue, AtRunsTheRowsAndHoldsBeyondThem) {
  Law law;
  law.time_name = "T";
  law.names = {"phi", "psi"};
  law.add_row(*decimal_number("0"), {*decimal_number("1"), *decimal_number("0")});
  law.add_row(*decimal_number("0.5"), {*decimal_number("2"), *decimal_number("-1")});
  law.add_row(*decimal_number("2"), {*decimal_number("-1"), *decimal_number("0.5")});
  EXPECT_EQ(law.segments(), 2u);
  EXPECT_EQ(law.column("psi"), std::optional<std::size_t>(1));
  EXPECT_FALSE(law.column("T"));
  EXPECT_DOUBLE_EQ(law.at(0, -3), 1);
  EXPECT_DOUBLE_EQ(law.at(0, 0.25), 1.5);
  EXPECT_DOUBLE_EQ(law.at(0, 0.5), 2);
  EXPECT_DOUBLE_EQ(law.at(0, 1.25), 0.5);
  EXPECT_DOUBLE_EQ(law.at(1, 1.25), -0.25);
  EXPECT_DOUBLE_EQ(law.at(1, 7), 0.5);
  EXPECT_TRUE(law.slope(0, 1).contains(-2.0));
  const Interval e = law.enclose(0, Interval(0.25, 1.25));
  EXPECT_TRUE(e.lo() <= 0.5 && 2 <= e.hi());
  EXPECT_THROW(law.add_row(*decimal_number("3"), {*decimal_number("1")}), std::invalid_argument);
}

TEST(LawCodec, WhatIsWrittenReadsBackAsTheSameLaw) {
  const Problem p = compile_spec(kSpec, "s.ivm");
  Law law;
  law.time_name = "T";
  law.names = {"phi", "psi"};
  law.note_names = {"bound", "ranges"};
  const char* times[] = {"0", "0.1", "0.30000000000000004", "1"};
  const char* phis[] = {"-0.5", "1e-05", "3.25", "-4"};
  for (int r = 0; r < 4; ++r)
    law.add_row(*decimal_number(times[r]), {*decimal_number(phis[r]), *decimal_number("0.1")},
                r < 3 ? std::vector<std::string>{"1.5", "[0, 1] say \"x\""} : std::vector<std::string>{});
  const std::string csv = write_law_csv(law);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "T,phi,psi,bound,ranges");
  EXPECT_NE(csv.find("0.1,1e-05,0.1,1.5,\"[0, 1] say \"\"x\"\"\"\n"), std::string::npos) << csv;
  const LawTable table = parse_law_table(csv, "law.csv");
  EXPECT_EQ(table.rows[0][4].text, "[0, 1] say \"x\"");
  EXPECT_EQ(table.rows[3][3].text, "");
  const BoundLaw back = bind_law(p, table);
  ASSERT_EQ(back.law.rows(), 4u);
  for (std::size_t r = 0; r < 4; ++r) {
    EXPECT_EQ(back.law.times[r].text, law.times[r].text);
    EXPECT_EQ(back.law.times[r].enclosure, law.times[r].enclosure);
    for (std::size_t c = 0; c < 2; ++c) {
      EXPECT_EQ(back.law.values[r][c].text, law.values[r][c].text);
      EXPECT_EQ(back.law.values[r][c].enclosure, law.values[r][c].enclosure);
    }
  }
}
