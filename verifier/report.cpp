#include "verifier/report.hpp"

#include "verifier/finding.hpp"

#include <algorithm>
#include <cmath>

namespace ivm::steps {

void add_range(std::vector<TimeRange>& v, double lo, double hi) {
  if (!v.empty() && v.back().hi >= lo && v.back().lo <= hi) {
    v.back().lo = std::min(v.back().lo, lo);
    v.back().hi = std::max(v.back().hi, hi);
  } else {
    v.push_back({lo, hi});
  }
}

void merge_ranges(std::vector<TimeRange>& v) {
  std::sort(v.begin(), v.end(), [](const TimeRange& a, const TimeRange& b) { return a.lo < b.lo; });
  std::vector<TimeRange> out;
  for (const auto& r : v) add_range(out, r.lo, r.hi);
  v = std::move(out);
}

bool better_witness(const Witness& a, double excess_a, const Witness& b, double excess_b, std::size_t time_var) {
  if (excess_a != excess_b) return excess_a > excess_b;
  auto span = [&](const Witness& w) {
    return w.other ? std::fabs(w.other->at(time_var).mid() - w.point[time_var].mid()) : 0.0;
  };
  return span(a) < span(b);
}

ConstraintReport aggregate(const std::string& name, std::span<const SliceResult* const> parts,
                           const SliceResult& whole, std::size_t time_var) {
  ConstraintReport cr;
  cr.name = name;
  double best = -Interval::inf();
  for (const SliceResult* part : parts) {
    const SliceResult& r = *part;
    cr.boxes += r.boxes;
    cr.budget_exhausted |= r.budget_exhausted;
    cr.mapping_stopped |= r.mapping_stopped;
    cr.range = hull(cr.range, r.range);
    cr.violated.insert(cr.violated.end(), r.violated.begin(), r.violated.end());
    cr.proven_violated.insert(cr.proven_violated.end(), r.proven_violated.begin(), r.proven_violated.end());
    cr.unknown.insert(cr.unknown.end(), r.unknown.begin(), r.unknown.end());
    if (r.witness && (!cr.witness || better_witness(*r.witness, r.excess, *cr.witness, best, time_var))) {
      cr.witness = r.witness;
      best = r.excess;
      cr.excess = r.excess;
      cr.broken_bound = r.broken;
    }
  }
  if (!cr.witness && whole.witness) {
    cr.witness = whole.witness;
    cr.violated.insert(cr.violated.end(), whole.violated.begin(), whole.violated.end());
  }
  // A witness whose box was split for mapping, when no part of it settled
  // with a counterexample: its own instants (a sign change: the instants
  // between which the zero lies).
  if (cr.witness && cr.violated.empty()) {
    const double t = cr.witness->point[time_var].mid();
    const double u = cr.witness->other ? cr.witness->other->at(time_var).mid() : t;
    cr.violated.push_back({std::min(t, u), std::max(t, u)});
  }
  merge_ranges(cr.violated);
  merge_ranges(cr.proven_violated);
  merge_ranges(cr.unknown);
  cr.verdict = constraint_verdict(cr);
  return cr;
}

}  // namespace ivm::steps

namespace ivm {

VerifyReport merge_reports(const std::vector<VerifyReport>& parts, std::size_t time_var) {
  VerifyReport out;
  if (parts.empty()) return out;
  out.constraints.resize(parts.front().constraints.size());
  for (const VerifyReport& part : parts) {
    out.boxes += part.boxes;
    out.seconds += part.seconds;
    if (part.stopped && !out.stopped) {
      out.stopped = true;
      out.stop_reason = part.stop_reason;
    }
    for (std::size_t ci = 0; ci < part.constraints.size(); ++ci) {
      const ConstraintReport& r = part.constraints[ci];
      ConstraintReport& m = out.constraints[ci];
      m.name = r.name;
      if (m.vars.empty()) m.vars = r.vars;
      m.max_boxes = std::max(m.max_boxes, r.max_boxes);
      m.boxes += r.boxes;
      m.budget_exhausted |= r.budget_exhausted;
      m.mapping_stopped |= r.mapping_stopped;
      m.range = hull(m.range, r.range);
      m.violated.insert(m.violated.end(), r.violated.begin(), r.violated.end());
      m.proven_violated.insert(m.proven_violated.end(), r.proven_violated.begin(), r.proven_violated.end());
      m.unknown.insert(m.unknown.end(), r.unknown.begin(), r.unknown.end());
      if (r.witness && (!m.witness || steps::better_witness(*r.witness, r.excess, *m.witness, m.excess, time_var))) {
        m.witness = r.witness;
        m.excess = r.excess;
        m.broken_bound = r.broken_bound;
      }
    }
  }
  for (ConstraintReport& m : out.constraints) {
    steps::merge_ranges(m.violated);
    steps::merge_ranges(m.proven_violated);
    steps::merge_ranges(m.unknown);
    m.verdict = constraint_verdict(m);
  }
  out.verdict = run_verdict(out.constraints);
  return out;
}

}  // namespace ivm
