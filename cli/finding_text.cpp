// The text of a finding (cli/finding_writer.hpp). Units: the constraint's
// after its values (range, bound, excess), the time's after every time (the
// clock's), each variable's after its witness coordinate.
#include "cli/finding_writer.hpp"

#include "cli/json.hpp"
#include "cli/units.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace ivm::cli {

namespace {

std::string num(double x) { return fmt::format("{:.10g}", x); }

// An enclosure printed outward, as `show` (cli/check.hpp) prints it.
std::string shown(const Interval& x, int digits = 10) { return format_interval(x, digits); }

std::string time_ranges(const std::vector<TimeRange>& r, std::size_t max_shown = 4) {
  std::string s;
  for (std::size_t i = 0; i < r.size() && i < max_shown; ++i) {
    if (i) s += ", ";
    s += "[" + format_lower(r[i].lo, 8) + ", " + format_upper(r[i].hi, 8) + "]";
  }
  if (r.size() > max_shown) s += fmt::format(" and {} more", r.size() - max_shown);
  return s;
}

// "e3x = 1e-04 m (upper end), dz = -1e-05 m (lower end), dx = 3e-05 m"
// "e3x = 0.0001 m (upper end), dz = -1e-05 m (lower end), phi = 0.4 rad;
// other uncertainties at their midpoints": a machinist reads the tolerance
// corner first. Uncertain quantities strictly inside their range are only
// listed when few.
std::string describe_point(const Problem& p, const Box& w, const std::vector<std::uint32_t>& vars) {
  std::vector<std::string> at_end, inside;
  for (std::uint32_t v : vars) {
    if (v == p.time_var || p.vars[v].hidden()) continue;
    const Variable& var = p.vars[v];
    const double x = w[v].mid();
    std::string where;
    if (!var.outer.is_degenerate() && var.inner.is_bounded()) {
      if (x == var.inner.hi()) where = " (upper end)";
      else if (x == var.inner.lo()) where = " (lower end)";
    }
    const std::string item = var.name + " = " + num(x) + in_unit(var.unit) + where;
    (where.empty() && var.kind == VarKind::Uncertain ? inside : at_end).push_back(item);
  }
  std::string s;
  auto list = [&s](const std::vector<std::string>& items) {
    for (const auto& item : items) s += (s.empty() ? "" : ", ") + item;
  };
  list(at_end);
  if (inside.size() <= 6) list(inside);
  else
    s += std::string(s.empty() ? "" : "; ") + std::to_string(inside.size()) +
         (s.empty() ? " uncertainties" : " other uncertainties") + " inside their ranges (values in --json)";
  return s;
}

// A limit's value: when its enclosure is (nearly) one number, its end on
// the side of the values it admits (the one a margin is measured from);
// else the enclosure.
std::string limit_value(const Interval& b, Side side) {
  if (b.is_degenerate() || (b.is_bounded() && b.width() < 1e-9 * std::max(1.0, b.mag())))
    return num(side == Side::Upper ? b.lo() : b.hi());
  return shown(b, 6);
}

double witness_instant(const Problem& p, const Witness& w) { return w.point[p.time_var].mid(); }

}  // namespace

Clock spec_clock(const Problem& p) {
  const std::string name = p.vars[p.time_var].name, unit = in_unit(p.vars[p.time_var].unit);
  return Clock{[name, unit](double t) { return name + " = " + num(t) + unit; },
               [name, unit](const std::vector<TimeRange>& r) { return name + " in " + time_ranges(r) + unit; },
               [](const std::vector<TimeRange>& r) { return ranges_json(r); }};
}

std::string FindingText::entry(const Finding& f, std::size_t width) const {
  std::string s = fmt::format("  {:<{}} {:<9}", f.name, width,
                              f.verdict == Verdict::Violated ? "VIOLATED" : verdict_name(f.verdict));
  if (f.verdict == Verdict::Safe) return s + safe(f) + "\n";
  if (f.verdict == Verdict::Unknown)
    return s + " " + undecided(f) + "; range " + shown(f.range) + in_unit(f.unit) + budget_note(f) + "\n";
  const std::string pad(width + 13, ' ');  // continuation lines start where the verdict's text does
  s += failure(f);
  s += "\n" + pad + somewhere(f);
  if (!f.proven_violated.empty()) s += "\n" + pad + everywhere(f);
  const std::string at = witness(f);
  if (!at.empty()) s += "\n" + pad + "witness: " + at;
  if (!f.unknown.empty() || f.budget_exhausted || f.mapping_stopped) s += "\n" + pad + undecided(f) + budget_note(f);
  return s + "\n";
}

std::string FindingText::bound_broken(const Finding& f, std::string_view its) const {
  if (!f.broken) return "";
  const bool upper = *f.broken == Side::Upper;
  return fmt::format(" {} {} {} bound {}{}", upper ? "over" : "under", its, upper ? "upper" : "lower", num(f.bound),
                     in_unit(f.unit));
}

std::string FindingText::excess(const Finding& f) const {
  return " by at least " + format_lower(f.excess, 4) + in_unit(f.unit);
}

std::string FindingText::at_witness(const Finding& f) const {
  if (!f.witness) return "";
  return " at " + clock_.instant(witness_instant(problem_, *f.witness));
}

std::string FindingText::somewhere(const Finding& f) const {
  return "violated somewhere in " + clock_.ranges(f.violated);
}

std::string FindingText::everywhere(const Finding& f) const {
  return "violated at every instant of " + clock_.ranges(f.proven_violated);
}

std::string FindingText::undecided(const Finding& f) const {
  return f.unknown.empty() ? std::string("undecided") : "undecided for " + clock_.ranges(f.unknown);
}

std::string FindingText::budget_note(const Finding& f, Budget budget) const {
  if (f.budget_exhausted)
    return budget == Budget::Own ? fmt::format(" (box budget of {} exhausted: raise --max-boxes)", f.max_boxes)
                                 : std::string(" (box budget exhausted: raise --max-boxes)");
  if (f.mapping_stopped) return " (mapping of the violated ranges stopped at its budget)";
  return "";
}

// How the witness breaks the constraint: undefined there, a sign change or
// a zero of `!= 0`, or a bound broken by a certified excess.
std::string FindingText::failure(const Finding& f) const {
  if (!f.witness) return " violated";
  const Witness& w = *f.witness;
  const std::string cu = in_unit(f.unit);
  std::string s;
  if (w.undefined) {
    s = " expression undefined" + at_witness(f);
  } else if (f.kind == Constraint::Kind::NotZero) {
    if (w.other)
      s = fmt::format(" crosses zero: {}{} at {}, {}{} at {}", shown(w.value, 6), cu,
                      clock_.instant(witness_instant(problem_, w)), shown(w.other_value, 6), cu,
                      clock_.instant(w.other->at(problem_.time_var).mid()));
    else
      s = " is zero" + at_witness(f);
  } else if (f.broken) {
    s = bound_broken(f, "its") + excess(f) + at_witness(f);
  } else {
    s = " violated" + at_witness(f);  // a violation of bounds always names its side (witness.cpp)
  }
  if (w.maybe_undefined) s += " (or undefined there)";
  return s;
}

// " range [0.1, 0.2] m; limits 0 <= .. <= 0.95 m; margin 0.75 m".
std::string FindingText::safe(const Finding& f) const {
  const std::string cu = in_unit(f.unit);
  std::string s = " range " + shown(f.range) + cu + "; " + limits(f);
  if (!std::isnan(f.margin)) s += "; margin " + format_lower(f.margin, 4) + cu;
  return s;
}

std::string FindingText::limits(const Finding& f) const {
  if (f.kind == Constraint::Kind::NotZero) return "limit != 0";
  const Limit &lo = f.lower, &hi = f.upper;
  std::string s;
  if (lo.present && hi.present)
    s = "limits " + limit_value(lo.over_domain, Side::Lower) + (lo.strict ? " < " : " <= ") + ".." +
        (hi.strict ? " < " : " <= ") + limit_value(hi.over_domain, Side::Upper);
  else if (hi.present)
    s = std::string("limit ") + (hi.strict ? "< " : "<= ") + limit_value(hi.over_domain, Side::Upper);
  else
    s = std::string("limit ") + (lo.strict ? "> " : ">= ") + limit_value(lo.over_domain, Side::Lower);
  return s + in_unit(f.unit);
}

std::string FindingText::witness(const Finding& f) const {
  return f.witness ? describe_point(problem_, f.witness->point, f.vars) : std::string();
}

}  // namespace ivm::cli
