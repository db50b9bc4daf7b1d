#include "optimizer/candidates.hpp"

#include "core/law.hpp"
#include "optimizer/planner.hpp"
#include "optimizer/rate_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <utility>

namespace ivm::opt {

std::optional<FreeValues> pinned_row(const std::vector<std::string>& texts, std::size_t free_count, const char* which) {
  std::optional<FreeValues> row;
  if (texts.empty()) return row;
  if (texts.size() != free_count)
    throw std::invalid_argument(std::string("the law's ") + which + " needs one value per free variable");
  row.emplace();
  for (const std::string& text : texts) {
    if (!decimal_number(text))
      throw std::invalid_argument(std::string("the law's ") + which + " value '" + text + "' is not a decimal");
    row->push_back(std::strtod(text.c_str(), nullptr));
  }
  return row;
}

namespace {

// Values of the free variable sampled per instant for the rate-limited plans.
constexpr std::size_t kRatePlanSamples = 256;

// The admissible boxes at row r: those of the steps it joins, intersected.
std::vector<Box> row_boxes(const std::vector<StepResult>& steps, std::size_t r) {
  return r == 0              ? steps[0].admissible
         : r == steps.size() ? steps[r - 1].admissible
                             : intersections(steps[r - 1].admissible, steps[r].admissible);
}

// The candidates of row r before any is carried on: the pinned value (none
// if it is not admissible), or the lattice in the row's boxes and, in each
// box, the value best for the objective at the row's instant (estimated on
// a grid: the law can follow the pointwise best).
std::vector<FreeValues> own_candidates(const Run& run, const std::vector<StepResult>& steps, std::size_t r, int per,
                                       const std::optional<FreeValues>& pin) {
  const std::vector<Box> at = row_boxes(steps, r);
  std::vector<FreeValues> out = lattice(at, per, 32);
  if (pin) {
    out.clear();
    for (const Box& b : at)
      if (inside(*pin, b)) {
        out.push_back(*pin);
        break;
      }
    return out;
  }
  if (run.problem.objective) {
    Workspace ws(run.problem.dag);
    const double t = r < steps.size() ? steps[r].time.lo() : steps[r - 1].time.hi();
    for (const Box& b : at) {
      double best = Interval::inf();
      FreeValues arg;
      for (const FreeValues& x : lattice({b}, 64, 64)) {
        const double c = edge_cost(run, Interval(t), x, x, ws);
        if (c < best) best = c, arg = x;
      }
      if (!arg.empty()) out.push_back(arg);
    }
  }
  return out;
}

// Values carried on from the previous row (unchanged, and as far as the
// largest rate allows either way) where they stay admissible, so that a
// slow or constant law exists whenever the sets allow one. Those carried
// from a candidate that a law from the first row can reach (within the
// rate, inside the sets) come first: with a small --max-rate the lattices
// are out of reach of each other, and a cap filled with their values would
// lose the slow chain from a pinned start. At most 64 candidates per row.
void carry_on(const std::vector<StepResult>& steps, const CandidateOptions& options,
              std::vector<std::vector<FreeValues>>& cand) {
  std::vector<char> reach_prev(cand[0].size(), 1);
  for (std::size_t r = 1; r <= steps.size(); ++r) {
    const std::vector<Box>& before = steps[r - 1].admissible;
    const double dt_r = steps[r - 1].time.hi() - steps[r - 1].time.lo();
    auto reachable_from = [&](const FreeValues& x, const FreeValues& y) {
      if (options.max_rate > 0)
        for (std::size_t v = 0; v < x.size(); ++v)
          if (std::fabs(y[v] - x[v]) > options.max_rate * dt_r * 0.999) return false;
      return segment_inside(x, y, before);
    };
    if (!(r == steps.size() && options.last)) {  // a pinned last row: that value only
      const std::vector<Box> at = row_boxes(steps, r);
      std::vector<FreeValues> first, rest;
      for (std::size_t i = 0; i < cand[r - 1].size(); ++i) {
        const FreeValues& x = cand[r - 1][i];
        std::vector<FreeValues> moves{x};
        if (options.max_rate > 0)
          for (double sgn : {-1.0, 1.0}) {
            FreeValues y = x;
            for (double& c : y) c += sgn * options.max_rate * dt_r * 0.999;
            moves.push_back(y);
          }
        for (const FreeValues& y : moves) {
          bool in_some = false;
          for (const Box& b : at) in_some |= inside(y, b);
          if (in_some && segment_inside(x, y, before)) (reach_prev[i] ? first : rest).push_back(y);
        }
      }
      for (auto* list : {&first, &rest})
        for (FreeValues& y : *list) {
          if (cand[r].size() >= 64) break;
          if (std::find(cand[r].begin(), cand[r].end(), y) == cand[r].end()) cand[r].push_back(std::move(y));
        }
    }
    std::vector<char> reach(cand[r].size(), 0);
    for (std::size_t j = 0; j < cand[r].size(); ++j)
      for (std::size_t i = 0; i < cand[r - 1].size() && !reach[j]; ++i)
        reach[j] = reach_prev[i] && reachable_from(cand[r - 1][i], cand[r][j]);
    reach_prev = std::move(reach);
  }
}

// Under a rate limit, with one free variable: the rows of the best constant
// law and of the bottleneck law within the rate (optimizer/rate_plan.hpp),
// first in each row, so that the path search always has them (a lattice
// out of each other's reach had none, or a worse one than doing nothing).
void add_rate_plans(const Run& run, const std::vector<StepResult>& steps, const CandidateOptions& options,
                    std::vector<std::vector<FreeValues>>& cand) {
  if (run.free_vars.size() != 1 || !run.problem.objective) return;
  const SampledCosts costs = sample_costs(run, steps, kRatePlanSamples);
  RatePlanOptions o;
  if (options.first) o.first = (*options.first)[0];
  if (options.last) o.last = (*options.last)[0];
  for (const double rate : {0.0, options.max_rate}) {
    o.max_rate = rate;
    const std::optional<RatePlan> plan = rate_limited_plan(steps, costs, o);
    if (!plan) continue;
    for (std::size_t r = 0; r < cand.size(); ++r)
      if (std::find(cand[r].begin(), cand[r].end(), plan->rows[r]) == cand[r].end())
        cand[r].insert(cand[r].begin(), plan->rows[r]);
  }
}

}  // namespace

CandidatesPhase candidate_rows(const Run& run, const std::vector<StepResult>& steps, const CandidateOptions& options) {
  CandidatesPhase out;
  out.rows.resize(steps.size() + 1);
  for (std::size_t r = 0; r <= steps.size(); ++r) {
    const std::optional<FreeValues>& pin = r == 0 ? options.first : r == steps.size() ? options.last : std::nullopt;
    out.rows[r] = own_candidates(run, steps, r, options.per_box, pin);
    if (!out.rows[r].empty()) continue;
    if (pin)
      out.end = PhaseEnd::undecided(steps[r == 0 ? 0 : r - 1].time,
                                    r == 0 ? "the law's start value is not admissible on the first step"
                                           : "the law's end value is not admissible on the last step");
    else
      out.end = PhaseEnd::undecided(Interval(steps[std::min(r, steps.size() - 1)].time.lo()),
                                    "the admissible values of the steps that meet there do not overlap: no continuous law");
    return out;
  }
  if (options.max_rate > 0) add_rate_plans(run, steps, options, out.rows);
  carry_on(steps, options, out.rows);
  return out;
}

}  // namespace ivm::opt
