#include "verifier/bisector.hpp"

#include <cmath>

namespace ivm::steps {

std::optional<std::size_t> choose_var(const Problem& p, const ConstraintModel& m, const Cell& cell,
                                      const std::vector<Interval>& gradient, double resolution,
                                      const SearchPolicy& policy) {
  const Box& box = cell.box;
  int best = -1;
  double best_score = -1;
  bool time_at_resolution = false;
  for (std::size_t j = 0; j < m.vars.size(); ++j) {
    const std::uint32_t v = m.vars[j];
    const double w = box[v].width();
    const double dom = p.vars[v].outer.width();
    // A range of two adjacent doubles cannot be split.
    const double cut = box[v].mid();
    if (w <= 0 || !(box[v].lo() < cut && cut < box[v].hi())) continue;
    if (v != p.time_var &&
        (cell.uncertain_splits >= policy.max_uncertain_splits || w <= dom * policy.uncertain_min_share))
      continue;
    double score = gradient.size() == m.vars.size() && gradient[j].is_bounded() ? gradient[j].mag() * w : Interval::inf();
    if (!std::isfinite(score))
      score = v == p.time_var ? 1e307 : 1e300 * (dom > 0 && std::isfinite(dom) ? w / dom : 1.0);
    if (score > best_score) {
      best_score = score;
      best = static_cast<int>(v);
      time_at_resolution = v == p.time_var && w <= resolution;
    }
  }
  if (best < 0 || time_at_resolution) return std::nullopt;
  return static_cast<std::size_t>(best);
}

std::pair<Cell, Cell> bisect(const Cell& cell, std::size_t var, std::size_t time_var) {
  const Interval b = cell.box[var];
  const double cut = b.mid();
  std::pair<Cell, Cell> halves{cell, cell};
  auto& [left, right] = halves;
  left.weight = right.weight = cell.weight / 2;
  left.box[var] = Interval(b.lo(), cut);
  right.box[var] = Interval(cut, b.hi());
  if (var != time_var) {
    ++left.uncertain_splits;
    ++right.uncertain_splits;
  }
  return halves;
}

}  // namespace ivm::steps
