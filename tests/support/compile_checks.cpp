// Checks on compiled specs: see compile_checks.hpp.
#include "support/compile_checks.hpp"

#include "core/dag.hpp"
#include "core/interval.hpp"
#include "support/mpfr_reference.hpp"

namespace ivm::test::compile {

const Interval& konst(const Problem& p, NodeId n) {
  static const Interval none = Interval::empty();
  const Interval* v = p.dag.constant(n);
  EXPECT_NE(v, nullptr) << "node " << n << " is not a constant";
  return v ? *v : none;
}

std::vector<Interval> eval_exprs(const Problem& p, const Box& box) {
  Workspace ws(p.dag);
  forward(p.dag, box, ws);
  std::vector<Interval> out;
  for (const Constraint& c : p.constraints) out.push_back(ws.values[c.expr]);
  return out;
}

::testing::AssertionResult encloses_quotient(const Interval& x, double a, double b, int ulps) {
  double lo = 0, hi = 0;
  const bool ok = mpfr_bracket(
      [](mpfr_ptr r, mpfr_srcptr p, mpfr_srcptr q, mpfr_rnd_t rnd) { return mpfr_div(r, p, q, rnd); }, a, b, lo, hi);
  if (!ok || x.is_empty()) return ::testing::AssertionFailure() << "no value";
  if (x.lo() > lo || x.hi() < hi)
    return ::testing::AssertionFailure() << format_interval(x) << " does not contain " << a << "/" << b;
  if (x.hi() - x.lo() > ulps * (hi - lo))
    return ::testing::AssertionFailure() << format_interval(x) << " is too wide for " << a << "/" << b;
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult encloses(const Interval& x, const Real& r, double width) {
  if (!contained(x, r))
    return ::testing::AssertionFailure() << format_interval(x) << " does not contain " << r.nearest();
  if (!(x.hi() - x.lo() <= width))
    return ::testing::AssertionFailure() << format_interval(x) << " is wider than " << width;
  return ::testing::AssertionSuccess();
}

}  // namespace ivm::test::compile
