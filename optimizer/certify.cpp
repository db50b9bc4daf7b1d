#include "optimizer/certify.hpp"

#include "optimizer/planner.hpp"
#include "verifier/scheduler.hpp"
#include "verifier/verifier.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <utility>

namespace ivm::opt {

std::vector<Decimal> time_rows(const Problem& p, const std::vector<StepResult>& steps) {
  const Variable& t = p.vars[p.time_var];
  auto exact = [](const std::string& text, double x) {
    return *decimal_number(text.empty() ? *decimal::of_double(x) : text);
  };
  std::vector<Decimal> out{exact(t.lo_exact, t.outer.lo())};
  for (std::size_t k = 0; k + 1 < steps.size(); ++k) out.push_back(shortest_decimal(steps[k].time.hi()));
  out.push_back(exact(t.hi_exact, t.outer.hi()));
  return out;
}

std::string value_text(double x, const Interval& domain) {
  std::string text = fmt::format("{:.12g}", x);
  const double back = std::strtod(text.c_str(), nullptr);
  if (!(domain.lo() <= back && back <= domain.hi())) text = fmt::format("{}", x);
  return text;
}

BoundLaw spelled_law(const Problem& p, const std::vector<std::size_t>& free_vars, const std::vector<Decimal>& times,
                     const std::vector<FreeValues>& rows, const std::vector<std::string>& start,
                     const std::vector<std::string>& end) {
  BoundLaw laws;
  laws.vars = free_vars;
  laws.law.time_name = p.vars[p.time_var].name;
  for (std::size_t v : free_vars) laws.law.names.push_back(p.vars[v].name);
  const std::size_t last = rows.size() - 1;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::vector<Decimal> row;
    for (std::size_t j = 0; j < rows[r].size(); ++j)
      row.push_back(*decimal_number(r == 0 && !start.empty()   ? start[j]
                                    : r == last && !end.empty() ? end[j]
                                                                : value_text(rows[r][j], p.vars[free_vars[j]].outer)));
    laws.law.add_row(times[r], std::move(row));
  }
  for (std::size_t r = 1; r < laws.law.rows(); ++r)
    if (!(laws.law.times[r - 1].enclosure.hi() < laws.law.times[r].enclosure.lo()))
      throw std::logic_error("optimize: two rows of the law closer than a rounding");
  return laws;
}

LawMaxima::LawMaxima(const Problem& p, const BoundLaw& law)
    : p_(p), law_(law), peak_lower_(law.segments(), -Interval::inf()), peak_at_(law.segments()) {}

Maximum LawMaxima::operator()(std::size_t k, double tolerance, std::size_t max_boxes) {
  const LawSegment seg = law_segment(p_, law_, k);
  // The law's rows are the steps' ends, inside the time range: every
  // segment has instants of its own.
  if (seg.empty) throw std::logic_error("optimize: a segment of the law outside the time range");
  const ObjectiveModel som(seg.problem);
  Workspace sws(seg.problem.dag);
  Maximum mx = maximise(seg.problem, som, seg.problem.domain(), tolerance, max_boxes, sws);
  // Where: the instant and uncertain values of that value (the segment's
  // problem has the same variables), where no law can do much better if
  // the law is good.
  if (mx.lower > peak_lower_[k] && mx.at.size() == p_.vars.size()) {
    peak_lower_[k] = mx.lower;
    peak_at_[k] = mx.at;
  }
  return mx;
}

RefinedPeak refine_peak(const Run& run, double alpha_option, const std::vector<double>& lowers,
                        std::vector<double> uppers, const PieceMaximum& piece, bool progress) {
  RefinedPeak out;
  const double reached = lowers.empty() ? 0.0 : *std::max_element(lowers.begin(), lowers.end());
  out.alpha = alpha_option > 0 ? alpha_option : 1e-3 * std::fabs(reached);
  std::vector<std::size_t> refine;
  for (std::size_t k = 0; k < uppers.size(); ++k)
    if (uppers[k] > reached + out.alpha / 2) refine.push_back(k);
  std::mutex mutex;
  steps::run_tasks(
      run.problem.dag, refine.size(), run.threads, std::chrono::milliseconds(0),
      [&](std::size_t i, Workspace&) {
        if (run.stopped()) return;
        const Maximum mx = piece(refine[i], out.alpha / 2, kFineBoxes);
        uppers[refine[i]] = std::min(uppers[refine[i]], mx.upper);
        std::lock_guard<std::mutex> lock(mutex);
        out.boxes += mx.boxes;
        if (progress) run.done_one();
      },
      [] {});
  out.uppers = std::move(uppers);
  return out;
}

SegmentChecks check_segments(const Run& run, const BoundLaw& law, double estimate_peak, LawMaxima& maxima) {
  const Problem& problem = run.problem;
  const std::size_t n = law.segments();
  SegmentChecks out;
  out.proven.assign(n, 0);
  out.upper.assign(n, Interval::inf());
  std::mutex mutex;
  steps::run_tasks(
      problem.dag, n, run.threads, std::chrono::milliseconds(0),
      [&](std::size_t k, Workspace&) {
        if (run.stopped()) return;
        VerifyOptions vo;
        vo.threads = 1;
        vo.interrupt = run.control ? run.control->interrupt_flag() : nullptr;
        const LawSegment seg = law_segment(problem, law, k);
        if (seg.empty) throw std::logic_error("optimize: a segment of the law outside the time range");
        const VerifyReport vr = verify(seg.problem, vo);
        std::size_t used = vr.boxes;
        out.proven[k] = vr.verdict == Verdict::Safe;
        if (out.proven[k]) {
          // A coarse bound first: only the segments that may hold the
          // law's peak are refined to alpha (refine_peak).
          const Maximum mx = maxima(k, kCoarseShare * std::fabs(estimate_peak), kCoarseBoxes);
          out.upper[k] = mx.upper;
          used += mx.boxes;
        }
        std::lock_guard<std::mutex> lock(mutex);
        out.boxes += used;
        run.done_one();
      },
      [] {});
  return out;
}

CertifiedLaw certify_law(const Run& run, const std::vector<StepResult>& steps,
                         const std::vector<std::vector<FreeValues>>& cand, const CertifyOptions& options) {
  const Problem& problem = run.problem;
  CertifiedLaw out;
  out.upper.assign(steps.size(), Interval::inf());
  EdgeCosts costs = edge_costs(run, steps, cand, options.max_rate);
  BannedEdges banned;
  const std::vector<Decimal> times = time_rows(problem, steps);
  for (int attempt = 0;; ++attempt) {
    const std::optional<std::vector<std::size_t>> chosen = plan_path(run, steps, cand, costs, banned);
    if (!chosen) {
      out.end = PhaseEnd::undecided(problem.vars[problem.time_var].outer,
                                    options.max_rate > 0 ? "no law within the admissible values and the largest rate"
                                                         : "no law within the admissible values could be certified");
      return out;
    }
    std::vector<FreeValues> rows(steps.size() + 1);
    for (std::size_t r = 0; r <= steps.size(); ++r) rows[r] = cand[r][(*chosen)[r]];
    if (options.refine)
      rows = refine_rows(run, steps, {options.max_rate, !options.start.empty(), !options.end.empty()}, std::move(rows));
    // The law the table will spell: its decimals are what is certified.
    BoundLaw law = spelled_law(problem, run.free_vars, times, rows, options.start, options.end);
    double estimate_peak = 0;
    {
      Workspace ws(problem.dag);
      for (std::size_t k = 0; k < steps.size(); ++k)
        estimate_peak = std::max(estimate_peak, std::fabs(edge_cost(run, steps[k].time, rows[k], rows[k + 1], ws)));
    }
    if (!std::isfinite(estimate_peak)) estimate_peak = 0;  // maximise's own relative tolerance then
    LawMaxima maxima(problem, law);
    run.phase("verifying the law", steps.size());
    const SegmentChecks checks = check_segments(run, law, estimate_peak, maxima);
    out.boxes += checks.boxes;
    bool all = true;
    for (std::size_t k = 0; k < steps.size(); ++k)
      if (checks.proven[k]) out.upper[k] = checks.upper[k];
    if (run.stopped()) {
      out.end = PhaseEnd::interrupted();
      return out;
    }
    for (std::size_t k = 0; k < steps.size(); ++k)
      if (!checks.proven[k]) {
        all = false;
        banned.insert({k, (*chosen)[k], (*chosen)[k + 1]});
      }
    if (all) {
      run.phase("the law's peak", steps.size());
      RefinedPeak peak = refine_peak(run, options.alpha, maxima.peak_lower(), out.upper, std::ref(maxima), true);
      out.boxes += peak.boxes;
      out.upper = std::move(peak.uppers);
      out.alpha = peak.alpha;
      out.peak_lower = maxima.peak_lower();
      out.peak_at = maxima.peak_at();
      out.law = std::move(law);
      if (run.stopped()) out.end = PhaseEnd::interrupted();
      return out;
    }
    ++out.replans;
    if (attempt >= 16) {
      out.end = PhaseEnd::undecided(problem.vars[problem.time_var].outer,
                                    "no planned law could be certified on every segment");
      return out;
    }
  }
}

}  // namespace ivm::opt
