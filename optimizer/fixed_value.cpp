#include "optimizer/fixed_value.hpp"

#include "optimizer/certify.hpp"
#include "optimizer/lower_bound.hpp"
#include "search/box_search.hpp"
#include "verifier/scheduler.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

namespace ivm::opt {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

FixedChoice choose_fixed_value(const Run& run, const std::vector<StepResult>& steps, const std::vector<Box>& common) {
  const Problem& problem = run.problem;
  Workspace ws(problem.dag);
  double best = kInf;
  FreeValues chosen;
  auto estimate = [&](const FreeValues& x) {
    Box b = problem.domain();
    for (std::size_t j = 0; j < x.size(); ++j) b[run.free_vars[j]] = Interval(x[j]);
    double worst = -kInf;
    for (const StepResult& s : steps) {
      b[problem.time_var] = s.time;
      worst = std::max(worst, estimate_maximum(problem, run.objective, b, 4, ws));
    }
    return worst;
  };
  for (const FreeValues& x : lattice(common, 16, 64)) {
    const double worst = estimate(x);
    if (worst < best) best = worst, chosen = x;
  }
  // Then moved while that lowers its estimated peak, inside the common
  // boxes (the lattice alone can miss the best value by 1/32 of a box).
  for (std::size_t j = 0; j < chosen.size(); ++j) {
    const double width = problem.vars[run.free_vars[j]].outer.width();
    for (double delta = width / 64; delta > width * 1e-6; delta /= 2)
      for (bool moved = true; moved;) {
        moved = false;
        for (double step : {-delta, delta}) {
          FreeValues x = chosen;
          x[j] += step;
          bool in = false;
          for (const Box& c : common) in |= inside(x, c);
          if (!in) continue;
          const double worst = estimate(x);
          if (worst < best) best = worst, chosen = x, moved = true;
        }
      }
  }
  return {chosen, best};
}

namespace {

// Fixed values whose certified peak is bounded step by step: the steps where
// the incumbent peaked first; given up once a step's bound reaches
// `give_up` (the value cannot beat the incumbent).
struct CertifiedValue {
  FreeValues value;
  double peak = kInf;         // certified: no value of it above (coarsely bounded)
  double peak_lower = -kInf;  // certified: its peak is at least this (the value at a point)
  std::vector<double> uppers, lowers;
  std::vector<Box> at;  // per step: where its maximum's lower bound was found
  bool complete = false;
  std::size_t boxes = 0;
};

class FixedCertifier {
 public:
  FixedCertifier(const Run& run, const std::vector<StepResult>& steps, double tolerance)
      : run_(run), steps_(steps), tolerance_(tolerance), order_(steps.size()) {
    for (std::size_t k = 0; k < order_.size(); ++k) order_[k] = k;
  }

  Maximum step_maximum(const FreeValues& x, std::size_t k, double tolerance, std::size_t max_boxes) const {
    const Problem& problem = run_.problem;
    Box b = problem.domain();
    for (std::size_t j = 0; j < x.size(); ++j) b[run_.free_vars[j]] = Interval(x[j]);
    b[problem.time_var] = steps_[k].time;
    Workspace ws(problem.dag);
    return maximise(problem, run_.objective, b, tolerance, max_boxes, ws);
  }

  CertifiedValue certify(const FreeValues& x, double give_up) {
    CertifiedValue c;
    c.value = x;
    const std::size_t n = steps_.size();
    c.uppers.assign(n, kInf);
    c.lowers.assign(n, -kInf);
    c.at.assign(n, Box{});
    std::atomic<bool> abandoned{false};
    std::mutex m;
    steps::run_tasks(
        run_.problem.dag, n, run_.threads, std::chrono::milliseconds(0),
        [&](std::size_t i, Workspace&) {
          if (abandoned || run_.stopped()) return;
          const std::size_t k = order_[i];
          const Maximum mx = step_maximum(x, k, tolerance_, kCoarseBoxes);
          std::lock_guard<std::mutex> lock(m);
          c.uppers[k] = mx.upper;
          c.lowers[k] = mx.lower;
          c.at[k] = mx.at;
          c.boxes += mx.boxes;
          if (mx.lower >= give_up) abandoned = true;  // its peak is surely no better
        },
        [] {});
    c.complete = !abandoned && !run_.stopped();
    if (c.complete) {
      c.peak = *std::max_element(c.uppers.begin(), c.uppers.end());
      c.peak_lower = *std::max_element(c.lowers.begin(), c.lowers.end());
      // The next value is tried on this one's highest steps first.
      std::sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) { return c.uppers[a] > c.uppers[b]; });
    }
    return c;
  }

 private:
  const Run& run_;
  const std::vector<StepResult>& steps_;
  const double tolerance_;
  std::vector<std::size_t> order_;
};

// A box of fixed values with a lower bound of the peak of every value in it.
struct FixedCell {
  Box q;
  double lower = -kInf;
};
struct LowerFirst {
  bool operator()(const FixedCell& a, const FixedCell& b) const { return a.lower < b.lower; }
};

// The branch and bound on the fixed value: a value's peak is at least the
// objective at any real instant and uncertain value, so the largest lower
// end of the objective over a box Q of values, at the points where certified
// values peaked, bounds every value of Q from below. The box with the
// smallest bound is split; once narrow, its middle value is certified (and
// becomes the incumbent when its peak is lower). Done when no open box can
// hold a value more than alpha below the incumbent.
class FixedDecider {
 public:
  FixedDecider(const Run& run, FixedCertifier& certifier, CertifiedValue incumbent, double alpha)
      : run_(run), certifier_(certifier), best_(std::move(incumbent)), alpha_(alpha) {
    add_points(best_);
  }

  FixedCell cell(Box q) {
    FixedCell c{std::move(q), -kInf};
    const Problem& p = run_.problem;
    for (const Box& point : points_) {
      Box at = point;
      for (std::size_t j = 0; j < run_.free_vars.size(); ++j) at[run_.free_vars[j]] = c.q[j];
      const Interval e = enclose_objective(p, run_.objective, at, ws_);
      if (!e.is_empty()) c.lower = std::max(c.lower, e.lo());
      if (c.lower >= target()) break;  // already out of the running
    }
    return c;
  }

  bool goal_reached(const FixedCell& next) {
    if (next.lower >= target() || cells_ >= kMaxCells || run_.stopped()) {
      lowest_open_ = next.lower;
      return true;
    }
    return false;
  }

  search::Step<FixedCell> decide(FixedCell cell) {
    ++cells_;
    const Problem& p = run_.problem;
    // The relatively widest range, and whether the box is narrow enough for
    // its middle value to be worth certifying.
    int widest = -1;
    double share = 0;
    for (std::size_t j = 0; j < cell.q.size(); ++j) {
      const double s = cell.q[j].width() / std::max(p.vars[run_.free_vars[j]].outer.width(), 1e-300);
      const double mid = cell.q[j].mid();
      if (s > share && cell.q[j].lo() < mid && mid < cell.q[j].hi()) share = s, widest = static_cast<int>(j);
    }
    if (share <= kCertifyShare && certified_ < kMaxCertified) {
      FreeValues mid;
      for (const Interval& x : cell.q) mid.push_back(x.mid());
      ++certified_;
      CertifiedValue c = certifier_.certify(mid, best_.peak);
      boxes_ += c.boxes;
      add_points(c);
      // Better by the middle of its certified bounds (both are coarse).
      if (c.complete && c.peak + c.peak_lower < best_.peak + best_.peak_lower) best_ = std::move(c);
    }
    if (widest < 0 || share <= kResolutionShare) {
      settled_lower_ = std::min(settled_lower_, cell.lower);
      return search::Step<FixedCell>::settled();
    }
    Box l = cell.q, r = cell.q;
    const Interval b = cell.q[widest];
    l[widest] = Interval(b.lo(), b.mid());
    r[widest] = Interval(b.mid(), b.hi());
    FixedCell first = this->cell(std::move(l)), second = this->cell(std::move(r));
    return search::Step<FixedCell>::split(std::move(first), std::move(second));
  }

  CertifiedValue& best() { return best_; }
  // No fixed value of the boxes searched peaks below it.
  double proven_lower() const { return std::min(settled_lower_, lowest_open_); }
  std::size_t boxes() const { return boxes_; }

 private:
  static constexpr std::size_t kMaxCells = 256;
  static constexpr int kMaxCertified = 12;
  static constexpr std::size_t kPointsPerValue = 4;  // a value's highest points bound the peak near it

  // A box whose values all peak at least this high holds none better than
  // the incumbent by alpha once its peak is certified to alpha / 2: the
  // incumbent's peak is at least peak_lower.
  double target() const { return best_.peak_lower - alpha_ / 2; }
  static constexpr double kCertifyShare = 1.0 / 32;
  static constexpr double kResolutionShare = 1e-6;

  // The points where a certified value peaked on its highest steps (those
  // bounded before it was given up, if it was), as real points (each
  // variable inside the range it really takes): each value tried adds where
  // it is worst, so the bounds learn every region's worst case (u = 1 for
  // some values, u = 0 for others).
  void add_points(const CertifiedValue& c) {
    const Problem& p = run_.problem;
    std::vector<std::size_t> order;
    for (std::size_t k = 0; k < c.at.size(); ++k)
      if (!c.at[k].empty()) order.push_back(k);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return c.lowers[a] > c.lowers[b]; });
    if (order.size() > kPointsPerValue) order.resize(kPointsPerValue);
    for (std::size_t k : order) {
      Box point = c.at[k];
      for (std::size_t v = 0; v < point.size(); ++v) point[v] = real_value(p, v, c.at[k][v].mid());
      points_.push_back(std::move(point));
    }
  }

  const Run& run_;
  FixedCertifier& certifier_;
  CertifiedValue best_;
  const double alpha_;
  Workspace ws_{run_.problem.dag};
  std::vector<Box> points_;
  std::size_t cells_ = 0, boxes_ = 0;
  int certified_ = 0;
  double settled_lower_ = kInf, lowest_open_ = kInf;
};

}  // namespace

FixedValue best_fixed_value(const Run& run, const std::vector<StepResult>& steps, double alpha_option) {
  const Problem& problem = run.problem;
  FixedValue out;
  std::vector<Box> common = steps[0].admissible;
  for (std::size_t k = 1; k < steps.size() && !common.empty(); ++k) common = intersections(common, steps[k].admissible);
  if (common.empty() || !problem.objective) return out;
  const FixedChoice choice = choose_fixed_value(run, steps, common);
  if (choice.value.empty()) return out;
  run.phase("the best fixed value", steps.size());
  // The estimate's choice certified first: the incumbent of the search.
  FixedCertifier certifier(run, steps, kCoarseShare * std::fabs(choice.estimate));
  CertifiedValue first = certifier.certify(choice.value, kInf);
  out.boxes += first.boxes;
  if (run.stopped()) {
    out.end = PhaseEnd::interrupted();
    return out;
  }
  const double alpha = alpha_option > 0 ? alpha_option : 1e-3 * std::fabs(first.peak);
  FixedDecider decider(run, certifier, std::move(first), alpha);
  search::BestFirst<FixedCell, LowerFirst> open;
  for (const Box& b : merged(common)) open.push(decider.cell(b));
  search::Limits limits;
  search::explore(open, decider, limits);
  out.boxes += decider.boxes();
  CertifiedValue& best = decider.best();
  // Its peak as the law's: to alpha / 2 where the peak may be.
  const RefinedPeak peak = refine_peak(
      run, alpha_option, best.lowers, best.uppers,
      [&](std::size_t k, double tolerance, std::size_t max_boxes) {
        return certifier.step_maximum(best.value, k, tolerance, max_boxes);
      },
      false);
  out.boxes += peak.boxes;
  if (run.stopped()) {
    out.end = PhaseEnd::interrupted();
    return out;
  }
  out.value = best.value;
  out.peak = *std::max_element(peak.uppers.begin(), peak.uppers.end());
  out.lower = std::min(decider.proven_lower(), out.peak);
  return out;
}

}  // namespace ivm::opt
