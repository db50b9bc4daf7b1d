// The optimiser fuzzer's oracles: see optimize_oracle.hpp.
#include "support/optimize_oracle.hpp"

#include <algorithm>
#include <variant>

namespace ivm::test::optimize {

namespace {

// ---- the closed form: what the constraints allow each free variable at one instant -----

// An enclosure [lo, hi] of a real, in exact rationals.
struct Q2 {
  mpq_class lo, hi;
};

// A * sin(x), enclosed: MPFR's sin at both roundings of the ends of x,
// widened by |sin'| <= 1 times the width of the rounding of x.
Q2 a_sin(const mpq_class& a, const mpq_class& x) {
  Iv xs = enclose(x), s;
  mpfr_t w;
  mpfr_init2(w, kPrec);
  mpfr_sub(w, xs.hi(), xs.lo(), MPFR_RNDU);
  mpfr_sin(s.lo(), xs.lo(), MPFR_RNDD);
  mpfr_sin(s.hi(), xs.lo(), MPFR_RNDU);
  mpfr_sub(s.lo(), s.lo(), w, MPFR_RNDD);
  mpfr_add(s.hi(), s.hi(), w, MPFR_RNDU);
  mpfr_clear(w);
  Q2 r;
  mpfr_get_q(r.lo.get_mpq_t(), s.lo());
  mpfr_get_q(r.hi.get_mpq_t(), s.hi());
  if (a >= 0) return {a * r.lo, a * r.hi};
  return {a * r.hi, a * r.lo};
}

// The values one free variable may take at one instant: [L, U] with L the
// largest lower bound and U the smallest upper bound (each known within an
// enclosure), intersected with x^2 <= cap.
struct Slice {
  Q2 lower, upper;
  std::optional<mpq_class> cap;
  void at_least(const Q2& b) {
    lower.lo = std::max(lower.lo, b.lo);
    lower.hi = std::max(lower.hi, b.hi);
  }
  void at_most(const Q2& b) {
    upper.lo = std::min(upper.lo, b.lo);
    upper.hi = std::min(upper.hi, b.hi);
  }
  void square_at_most(const mpq_class& c) { cap = cap ? std::min(*cap, c) : c; }
};

mpq_class min_square(const mpq_class& lo, const mpq_class& hi) {
  if (lo <= 0 && hi >= 0) return 0;
  return std::min(lo * lo, hi * hi);
}

// Feasible with a witness value, infeasible, or unknown (a band's enclosed
// edge straddles another bound, or the value nearest 0 is beyond a cap).
Truth decide(const Slice& s, mpq_class& witness) {
  if (s.lower.lo > s.upper.hi) return Truth::Infeasible;
  if (s.cap && (*s.cap < 0 || min_square(s.lower.lo, s.upper.hi) > *s.cap)) return Truth::Infeasible;
  if (s.lower.hi > s.upper.lo) return Truth::Unknown;
  // Inside [L, U] for sure: the middle, or the value nearest 0 under a cap.
  witness = s.cap ? std::clamp(mpq_class(0), s.lower.hi, s.upper.lo) : mpq_class((s.lower.hi + s.upper.lo) / 2);
  if (s.cap && witness * witness > *s.cap) return Truth::Unknown;
  return Truth::Feasible;
}

void restrict(const Band& f, const mpq_class& t, Slice& s) {
  const Q2 c = a_sin(f.A, f.W * t);
  s.at_least({c.lo + f.cu_hi - f.R, c.hi + f.cu_hi - f.R});
  s.at_most({c.lo + f.cu_lo + f.R, c.hi + f.cu_lo + f.R});
}
void restrict(const SqrWall& f, const mpq_class& t, Slice& s) {
  const mpq_class u = ((t - f.t0) * (t - f.t0) - f.r) * 1000000;
  s.at_most({u, u});
}
void restrict(const RootWall& f, const mpq_class& t, Slice& s) { s.square_at_most(t - f.t0); }
void restrict(const Pinch& f, const mpq_class& t, Slice& s) {
  const mpq_class d = t - f.tp;
  const mpq_class g = f.squared ? mpq_class(d * d) : mpq_class(abs(d));
  const mpq_class b = f.low ? mpq_class(f.a - f.k * g) : mpq_class(f.a + f.k * g);
  if (f.low) s.at_least({b, b});
  else s.at_most({b, b});
}
void restrict(const Ordinary& f, const mpq_class& t, Slice& s) {
  // Linear in m: its extremes are at the ends (t >= 0).
  s.at_least({-1 - f.m_lo * t, -1 - f.m_lo * t});
  s.at_most({1 - f.m_hi * t, 1 - f.m_hi * t});
}

// The box at instant t (a point), the uncertain values over their whole domains.
std::vector<Iv> box_at(const Spec& s, const Iv& t) {
  std::vector<Iv> box(s.vars.size());
  box[0] = t;
  for (std::size_t j = 0; j < s.uncertain_count(); ++j) {
    const Var& u = s.uncertain(j);
    const Iv lo = enclose(u.lo), hi = enclose(u.hi);
    Iv& b = box[s.uncertain_var(j)];
    mpfr_set(b.lo(), lo.lo(), MPFR_RNDD);
    mpfr_set(b.hi(), hi.hi(), MPFR_RNDU);
  }
  return box;
}

// Candidate values of free variable i at instant t: the closed form's
// witness first (when it has one), the centres of the bands on it, then a
// grid over its domain (exact binary ends, so the grid lies inside).
std::vector<Iv> candidates(const Spec& s, std::size_t i, double t, const std::optional<mpq_class>& witness) {
  std::vector<Iv> out;
  if (witness) out.push_back(nearest(*witness));
  for (const Constraint& c : s.cs)
    if (const auto* b = std::get_if<Band>(&c.facts); b && b->x == i) {
      const Q2 w = a_sin(b->A, b->W * mpq_class(t));
      out.push_back(nearest((w.lo + w.hi + b->cu_lo + b->cu_hi) / 2));
    }
  const int n = s.free_count == 1 ? 128 : 32;
  const double lo = std::stod(s.free(i).lo), hi = std::stod(s.free(i).hi);
  for (int k = 0; k <= n; ++k) out.push_back(point(lo + (hi - lo) * k / n));
  return out;
}

}  // namespace

Truth closed_form(const Spec& s, const mpq_class& t, std::vector<mpq_class>& witness) {
  std::vector<Slice> slices;
  for (std::size_t i = 0; i < s.free_count; ++i) {
    const mpq_class lo = exact_decimal(s.free(i).lo), hi = exact_decimal(s.free(i).hi);
    slices.push_back({{lo, lo}, {hi, hi}, std::nullopt});
  }
  for (const Constraint& c : s.cs)
    std::visit([&](const auto& f) { restrict(f, t, slices[f.x]); }, c.facts);
  witness.assign(s.free_count, 0);
  Truth all = Truth::Feasible;
  for (std::size_t i = 0; i < s.free_count; ++i) {
    const Truth v = decide(slices[i], witness[i]);
    if (v == Truth::Infeasible) return Truth::Infeasible;
    if (v == Truth::Unknown) all = Truth::Unknown;
  }
  return all;
}

std::optional<mpq_class> known_infeasible_instant(const Spec& s) {
  std::vector<mpq_class> hints{0, mpq_class(1, 4), mpq_class(1, 2), mpq_class(3, 4), 1};
  for (const Constraint& c : s.cs) {
    if (const auto* w = std::get_if<SqrWall>(&c.facts)) hints.push_back(w->t0);
    if (const auto* w = std::get_if<RootWall>(&c.facts)) hints.push_back(w->t0 / 2);
    if (const auto* p = std::get_if<Pinch>(&c.facts)) hints.push_back(p->tp);
  }
  std::vector<mpq_class> witness;
  for (const mpq_class& t : hints)
    if (t >= 0 && t <= 1 && closed_form(s, t, witness) == Truth::Infeasible) return t;
  return std::nullopt;
}

bool feasible_by_construction(const Spec& s, const std::optional<std::string>& max_rate) {
  std::vector<int> bands(s.free_count, 0);
  std::vector<mpq_class> reach(s.free_count, 0), tilt(s.free_count, 0);
  for (const Constraint& c : s.cs) {
    if (const auto* b = std::get_if<Band>(&c.facts)) {
      const std::size_t x = b->x;
      if (++bands[x] > 1 || !(b->cu_hi - b->cu_lo < 2 * b->R)) return false;
      if (max_rate && exact_decimal(*max_rate) < abs(b->A) * b->W) return false;
      reach[x] = abs(b->A) + std::max(mpq_class(abs(b->cu_lo)), mpq_class(abs(b->cu_hi)));
    } else if (const auto* o = std::get_if<Ordinary>(&c.facts)) {
      const std::size_t x = o->x;
      tilt[x] = std::max({tilt[x], mpq_class(abs(o->m_lo)), mpq_class(abs(o->m_hi))});
    } else {
      return false;
    }
  }
  for (std::size_t i = 0; i < s.free_count; ++i) {
    if (!(reach[i] + tilt[i] < 1)) return false;
    if (exact_decimal(s.free(i).lo) > -1 || exact_decimal(s.free(i).hi) < 1) return false;
  }
  return true;
}

Status status(const Evaluator& ev, const Constraint& c) {
  Status s = Status::Holds;
  for (std::size_t k = 0; k + 1 < c.chain.size(); ++k) {
    const Iv& a = ev.value(c.chain[k]);
    const Iv& b = ev.value(c.chain[k + 1]);
    if (mpfr_greater_p(a.lo(), b.hi())) return Status::Fails;
    if (!mpfr_lessequal_p(a.hi(), b.lo())) s = Status::Unclear;
  }
  return s;
}

std::optional<std::vector<Iv>> admissible_point(const Spec& s, double t, const std::vector<mpq_class>* witness) {
  std::vector<std::vector<Iv>> cand;
  for (std::size_t i = 0; i < s.free_count; ++i)
    cand.push_back(candidates(s, i, t,
                              witness ? std::optional<mpq_class>((*witness)[i]) : std::nullopt));
  Evaluator ev(s.ar);
  std::vector<Iv> box = box_at(s, point(t));
  std::vector<std::size_t> idx(s.free_count, 0);
  for (;;) {
    for (std::size_t i = 0; i < s.free_count; ++i) box[Spec::free_var(i)] = cand[i][idx[i]];
    ev.eval(box);
    if (std::all_of(s.cs.begin(), s.cs.end(), [&](const Constraint& c) { return status(ev, c) == Status::Holds; })) {
      std::vector<Iv> p;
      for (std::size_t i = 0; i < s.free_count; ++i) p.push_back(cand[i][idx[i]]);
      return p;
    }
    std::size_t i = 0;  // the next combination (odometer)
    while (i < s.free_count && ++idx[i] == cand[i].size()) idx[i++] = 0;
    if (i == s.free_count) return std::nullopt;
  }
}

}  // namespace ivm::test::optimize
