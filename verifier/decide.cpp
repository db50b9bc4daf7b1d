#include "verifier/decide.hpp"

#include "verifier/bisector.hpp"
#include "verifier/bounders.hpp"
#include "verifier/contractor.hpp"

#include <algorithm>

namespace ivm::steps {

namespace {

class Decider {
 public:
  Decider(const DecideContext& ctx, Cell cell, Workspace& ws)
      : ctx_(ctx), model_(ctx.model), constraint_(*ctx.model.c), ws_(ws), finder_(ctx.problem, ctx.model, ctx.policy, ws) {
    d_.cell = std::move(cell);
  }

  Decision run() {
    const Problem& p = ctx_.problem;
    Box& box = d_.cell.box;
    const int rounds = ctx_.first_cell ? ctx_.policy.first_cell_rounds : ctx_.policy.decide_rounds;
    for (int round = 0; round < rounds; ++round) {
      // 1. Natural enclosure: the cheapest proof, tried first. A box where
      // some sub-expression has no value at any point violates the
      // constraint at each of its points.
      const Enclosure nat = natural(p, model_, box, ws_);
      d_.current = nat.expr;
      if (nat.undefined)
        if (auto f = finder_.certify(midpoint(box))) return violated(std::move(*f), true, false);
      if (nat.defined && satisfied(nat)) return kind(Decision::Kind::Proven);

      // 2. Derivatives: mean-value form, centred determinant and
      // regularity, monotonicity.
      std::vector<Interval> g;
      Enclosure en = natural_with_gradient(p, model_, box, ws_, g);
      const std::vector<double> mid = midpoint(box);
      if (en.continuous && sharpen(box, mid, g, en)) return kind(Decision::Kind::Proven);

      // 3. Witness candidates: the midpoint, the worst corners, the time ends.
      if (auto f = finder_.at_candidates(box, mid, g, en)) {
        const bool everywhere = finder_.proven_on_slab(box, f->witness.point);
        return violated(std::move(*f), everywhere, false);
      }
      // A constant that may be undefined forbids every proof; where the
      // defined part satisfies the constraint no split can find a witness by
      // value either: the box stays undecided as it is.
      if (model_.maybe_undefined_constant && satisfied(en)) return kind(Decision::Kind::Undecided);

      // 4. HC4 on the negated constraint: what it removes is proven to hold
      // (then decide again on what is left). On the first cell, where it
      // removes nothing worth deciding again, the mean-value step.
      const Contraction::Result hc4 = take(contract_negation(p, model_, box, en, ctx_.policy.shrink_ratio, ws_), box);
      if (hc4 == Contraction::Result::Proven) return proven();
      if (hc4 == Contraction::Result::Shrunk) continue;
      if (ctx_.first_cell) {
        const Contraction::Result mv =
            take(contract_mean_value(p, model_, box, en, g, ctx_.policy.shrink_ratio, ws_), box);
        if (mv == Contraction::Result::Proven) return proven();
        if (mv == Contraction::Result::Shrunk) continue;
      }
      // 5. On the first cell: shave the time range, then decide again on
      // what is left.
      if (auto decided = shave_first_cell(box)) return std::move(*decided);
      if (shaved_ && box[p.time_var].width() < ctx_.policy.shrink_ratio * time_before_shaving_ && !reshaped_) {
        reshaped_ = true;
        continue;
      }
      // 6. Bisect, or try harder at a leaf.
      return split_or_leaf(g);
    }
    // Decided again as often as allowed: the cell's time range may still
    // be shaved before it is split.
    if (auto decided = shave_first_cell(box)) return std::move(*decided);
    std::vector<Interval> g;
    d_.current = natural_with_gradient(p, model_, box, ws_, g).expr;
    return split_or_leaf(g);
  }

 private:
  // Records what a contraction removed and, when it shrank the box, makes
  // the box what is left; returns how it ended.
  Contraction::Result take(Contraction&& k, Box& box) {
    d_.removed = hull(d_.removed, k.removed);
    if (k.result == Contraction::Result::Shrunk) box = std::move(k.box);
    return k.result;
  }

  Decision proven() {
    d_.current = Interval::empty();
    return kind(Decision::Kind::Proven);
  }

  // The first cell's time shaving, once: the decision when it proves the
  // box or meets a witness, nothing otherwise (the box is what is left).
  std::optional<Decision> shave_first_cell(Box& box) {
    if (!ctx_.first_cell || ctx_.shave_tests <= 0 || shaved_) return std::nullopt;
    shaved_ = true;
    if (shave_time(box)) return proven();
    if (shaving_witness_) return violated(std::move(*shaving_witness_), false, false);
    return std::nullopt;
  }

  bool satisfied(const Enclosure& e) const { return judge(constraint_, e.expr, e.lo, e.hi) == Judgement::Satisfied; }

  // Sharpens en.expr with the derivative-based bounders (the box's best
  // enclosure becomes d_.current); true when that proves the constraint.
  bool sharpen(const Box& box, const std::vector<double>& mid, const std::vector<Interval>& g, Enclosure& en) {
    const Problem& p = ctx_.problem;
    en.expr = mean_value(p, model_, box, mid, g, en.expr, ws_);
    d_.current = en.expr;
    if (model_.det != kNoNode) {
      const Interval sharp = intersect(en.expr, centred_det(p, model_, box, ws_));
      if (!sharp.is_empty()) en.expr = d_.current = sharp;
      if (satisfied(en) || centred_regular(p, model_, box, ws_)) return true;
    }
    if (satisfied(en)) return true;
    if (constraint_.kind != Constraint::Kind::Bounds) return false;
    for (Side side : {Side::Upper, Side::Lower}) {
      const Interval& bound = bound_of(side, en.lo, en.hi);
      if (side_holds(constraint_, side, en.expr, bound)) continue;
      const Interval sharp = intersect(en.expr, monotone(p, model_, box, g, side, ws_));
      if (!sharp.is_empty()) en.expr = d_.current = sharp;
    }
    return satisfied(en);
  }

  // Whether the bounders prove the constraint on all of `box` (natural, then
  // the derivative-based forms); `range` receives the enclosure they found.
  // When they do not, the box's witness candidates are tried: `witness`
  // receives a certified counterexample found there.
  bool proven_by_bounders(const Box& box, Interval& range, std::optional<Found>& witness) {
    const Problem& p = ctx_.problem;
    const Enclosure nat = natural(p, model_, box, ws_);
    range = nat.expr;
    if (nat.defined && satisfied(nat)) return true;
    std::vector<Interval> g;
    Enclosure en = natural_with_gradient(p, model_, box, ws_, g);
    const std::vector<double> mid = midpoint(box);
    if (nat.defined && en.continuous) {
      const Interval kept = d_.current;
      const bool proven = sharpen(box, mid, g, en);
      range = en.expr;
      d_.current = kept;
      if (proven) return true;
    }
    witness = finder_.at_candidates(box, mid, g, en);
    return false;
  }

  // Shaves the time range of `box` from both ends: a slab at an end that the
  // bounders prove is removed (its enclosure joins `removed`), and after two
  // in a row the next slab is twice as wide; one they cannot prove is
  // halved, down to a minimum width, where that end stays. An end where the
  // constraint cannot be proven even at the instant itself stays at once
  // (no slab from it can be proven: a violation, or a bound touched there).
  // True when the two ends meet: the constraint holds on the whole box.
  bool shave_time(Box& box) {
    const Problem& p = ctx_.problem;
    const std::size_t tv = p.time_var;
    Interval& t = box[tv];
    time_before_shaving_ = t.width();
    if (!(t.width() > 0)) return false;
    // Not the resolution: shaving splits no box, and a coarser resolution
    // must never cost more boxes.
    const double min_width = t.width() * ctx_.policy.shave_min_share;
    double lo = t.lo(), hi = t.hi();
    int tests = 0;
    bool witnessed = false;  // at the current end
    auto proven = [&](const Interval& time, Interval& range) {
      ++tests;
      Box slab = box;
      slab[tv] = time;
      std::optional<Found> found;
      const bool ok = proven_by_bounders(slab, range, found);
      if (found && !shaving_witness_) shaving_witness_ = std::move(found);
      witnessed = found.has_value() || witnessed;
      return ok;
    };
    for (const bool from_low : {true, false}) {
      double width = (hi - lo) * ctx_.policy.shave_first_share;
      bool last_proven = false, front_checked = false;
      witnessed = false;
      while (lo < hi && tests < ctx_.shave_tests) {
        const bool whole = !(width < hi - lo);
        const double cut = whole ? (from_low ? hi : lo) : from_low ? lo + width : hi - width;
        Interval range;
        if (proven(from_low ? Interval(lo, cut) : Interval(cut, hi), range)) {
          d_.removed = hull(d_.removed, range);
          (from_low ? lo : hi) = cut;
          if (last_proven) width *= 2;
          last_proven = true;
          front_checked = false;
          continue;
        }
        last_proven = false;
        // A counterexample in the slab: the constraint fails beyond this
        // end, which stays (the slices map where).
        if (witnessed) break;
        if (!front_checked) {
          front_checked = true;
          const double front = from_low ? lo : hi;
          Interval at;
          if (!proven(Interval(front), at)) break;
        }
        if (!(width > min_width)) break;
        width = whole ? (hi - lo) / 2 : width / 2;
      }
    }
    if (!(lo < hi)) return true;
    t = Interval(lo, hi);
    return false;
  }

  Decision split_or_leaf(const std::vector<Interval>& g) {
    if (auto var = choose_var(ctx_.problem, model_, d_.cell, g, ctx_.resolution, ctx_.policy)) {
      d_.var = *var;
      return kind(Decision::Kind::Split);
    }
    const Box& box = d_.cell.box;
    if (ctx_.policy.refine_leaves)
      if (auto f = finder_.refined(box, g)) {
        const bool everywhere = finder_.proven_on_slab(box, f->witness.point);
        return violated(std::move(*f), everywhere, true);
      }
    if (auto f = finder_.sign_change_across(box, ctx_.resolution)) return violated(std::move(*f), false, true);
    return kind(Decision::Kind::Undecided);
  }

  Decision kind(Decision::Kind k) {
    d_.kind = k;
    return std::move(d_);
  }
  Decision violated(Found f, bool everywhere, bool leaf) {
    d_.found = std::move(f);
    d_.proven_everywhere = everywhere;
    d_.leaf = leaf;
    return kind(Decision::Kind::Violated);
  }

  const DecideContext& ctx_;
  const ConstraintModel& model_;
  const Constraint& constraint_;
  Workspace& ws_;
  WitnessFinder finder_;
  Decision d_;
  bool shaved_ = false;
  bool reshaped_ = false;  // decided again once after the shaving
  double time_before_shaving_ = 0;
  std::optional<Found> shaving_witness_;  // the first counterexample the shaving met
};

}  // namespace

Decision decide(const DecideContext& ctx, Cell cell, Workspace& ws) { return Decider(ctx, std::move(cell), ws).run(); }

}  // namespace ivm::steps
