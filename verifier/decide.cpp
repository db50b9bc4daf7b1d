#include "verifier/decide.hpp"

#include "verifier/bisector.hpp"
#include "verifier/bounders.hpp"
#include "verifier/contractor.hpp"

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
    for (int round = 0; round < ctx_.policy.decide_rounds; ++round) {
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

      // 4. HC4 on the negated constraint: what it removes is proven to hold.
      const Contraction k = contract_negation(p, model_, box, en, ctx_.policy.shrink_ratio, ws_);
      d_.removed = hull(d_.removed, k.removed);
      if (k.result == Contraction::Result::Proven) {
        d_.current = Interval::empty();
        return kind(Decision::Kind::Proven);
      }
      if (k.result == Contraction::Result::Shrunk) {
        box = k.box;
        continue;  // decide again on what is left
      }
      // 5. Bisect, or try harder at a leaf.
      return split_or_leaf(g);
    }
    std::vector<Interval> g;
    d_.current = natural_with_gradient(p, model_, box, ws_, g).expr;
    return split_or_leaf(g);
  }

 private:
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
};

}  // namespace

Decision decide(const DecideContext& ctx, Cell cell, Workspace& ws) { return Decider(ctx, std::move(cell), ws).run(); }

}  // namespace ivm::steps
