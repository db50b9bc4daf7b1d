// The differential fuzzer's specs, the oracle's status of their questions
// and the sample points: see differential_spec.hpp.
#include "support/differential_spec.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace ivm::test::differential {

std::vector<std::string> Spec::names() const {
  std::vector<std::string> n;
  for (const auto& v : vars) n.push_back(v.name);
  return n;
}
std::string Spec::text() const {
  std::ostringstream s;
  for (const auto& v : vars)
    if (!v.decl.empty()) s << v.decl << "\n";
  s << "constraints\n";
  for (const auto& q : qs) s << "  " << q.label << ": " << q.text << ";\n";
  return s.str();
}

int Spec::declare(const std::string& name, ivm::VarKind kind, const std::string& a, const std::string& b,
                  bool tolerance, bool implicit) {
  vars.emplace_back();
  VarDecl& v = vars.back();
  v.name = name;
  v.kind = kind;
  const char* kw = kind == ivm::VarKind::Time ? "time" : kind == ivm::VarKind::Free ? "free" : "uncertain";
  if (!implicit) v.decl = std::string(kw) + " " + name + (tolerance ? " = " + a + " +- " + b : " in [" + a + ", " + b + "]") + ";";
  IV x, y;
  enclose_literal(a, x);
  enclose_literal(b, y);
  if (tolerance) {
    mpfr_sub(v.lo.lo.v, x.lo.v, y.hi.v, MPFR_RNDD);
    mpfr_sub(v.lo.hi.v, x.hi.v, y.lo.v, MPFR_RNDU);
    mpfr_add(v.hi.lo.v, x.lo.v, y.lo.v, MPFR_RNDD);
    mpfr_add(v.hi.hi.v, x.hi.v, y.hi.v, MPFR_RNDU);
  } else {
    v.lo.set(x);
    v.hi.set(y);
  }
  v.in_lo = mpfr_get_d(v.lo.hi.v, MPFR_RNDU);
  v.in_hi = mpfr_get_d(v.hi.lo.v, MPFR_RNDD);
  return static_cast<int>(vars.size()) - 1;
}

void Spec::constrain(Form f, int e, int lo, int hi) {
  Question q;
  q.label = "q" + std::to_string(qs.size());
  q.form = f;
  q.expr = e;
  q.var_bound = (lo >= 0 && ar.uses_var(lo)) || (hi >= 0 && ar.uses_var(hi));
  const auto nm = names();
  const std::string E = ar.text(e, nm), A = lo >= 0 ? ar.text(lo, nm) : "", B = hi >= 0 ? ar.text(hi, nm) : "";
  switch (f) {
    case Form::Le: q.text = E + " <= " + A; q.atoms = {{e, lo, Rel::Le}}; break;
    case Form::Lt: q.text = E + " < " + A; q.atoms = {{e, lo, Rel::Lt}}; break;
    case Form::Ge: q.text = E + " >= " + A; q.atoms = {{lo, e, Rel::Le}}; break;
    case Form::Gt: q.text = E + " > " + A; q.atoms = {{lo, e, Rel::Lt}}; break;
    case Form::CLe: q.text = A + " <= " + E; q.atoms = {{lo, e, Rel::Le}}; break;
    case Form::CLt: q.text = A + " < " + E; q.atoms = {{lo, e, Rel::Lt}}; break;
    case Form::CGe: q.text = A + " >= " + E; q.atoms = {{e, lo, Rel::Le}}; break;
    case Form::CGt: q.text = A + " > " + E; q.atoms = {{e, lo, Rel::Lt}}; break;
    case Form::Two: q.text = A + " <= " + E + " <= " + B; q.atoms = {{lo, e, Rel::Le}, {e, hi, Rel::Le}}; break;
    case Form::TwoLt: q.text = A + " < " + E + " < " + B; q.atoms = {{lo, e, Rel::Lt}, {e, hi, Rel::Lt}}; break;
    case Form::TwoLtLe: q.text = A + " < " + E + " <= " + B; q.atoms = {{lo, e, Rel::Lt}, {e, hi, Rel::Le}}; break;
    case Form::TwoLeLt: q.text = A + " <= " + E + " < " + B; q.atoms = {{lo, e, Rel::Le}, {e, hi, Rel::Lt}}; break;
    case Form::Rev: q.text = B + " >= " + E + " >= " + A; q.atoms = {{lo, e, Rel::Le}, {e, hi, Rel::Le}}; break;
    case Form::RevGt: q.text = B + " > " + E + " > " + A; q.atoms = {{lo, e, Rel::Lt}, {e, hi, Rel::Lt}}; break;
    case Form::In: q.text = E + " in [" + A + ", " + B + "]"; q.atoms = {{lo, e, Rel::Le}, {e, hi, Rel::Le}}; break;
    case Form::NeZero: q.text = E + " != 0"; q.atoms = {{e, -1, Rel::Ne}}; break;
    case Form::NeC: q.text = E + " != " + A; q.atoms = {{ar.bin(K::Sub, e, lo), -1, Rel::Ne}}; break;
    case Form::Count: break;
  }
  qs.push_back(std::move(q));
}

Status atom_status(const Evaluator& ev, const Atom& at) {
  if (at.rel == Rel::Ne) {
    const IV& d = ev.value(at.a);
    if (d.def == Def::No) return Status::Violated;
    if (d.def != Def::Yes) return Status::Inconclusive;
    if (d.is_zero()) return Status::Violated;
    return d.contains_zero() ? Status::Inconclusive : Status::Holds;
  }
  const IV& a = ev.value(at.a);
  const IV& b = ev.value(at.b);
  if (a.def == Def::No || b.def == Def::No) return Status::Violated;
  if (a.def != Def::Yes || b.def != Def::Yes) return Status::Inconclusive;
  const int c_hold = mpfr_cmp(a.hi.v, b.lo.v), c_viol = mpfr_cmp(a.lo.v, b.hi.v);
  if (at.rel == Rel::Le) {
    if (c_hold <= 0) return Status::Holds;
    if (c_viol > 0) return Status::Violated;
  } else {
    if (c_hold < 0) return Status::Holds;
    if (c_viol >= 0) return Status::Violated;
  }
  return Status::Inconclusive;
}

Status question_status(const Evaluator& ev, const Question& q) {
  bool all_hold = true;
  for (const Atom& at : q.atoms) {
    const Status s = atom_status(ev, at);
    if (s == Status::Violated) return s;
    all_hold &= s == Status::Holds;
  }
  return all_hold ? Status::Holds : Status::Inconclusive;
}

const std::vector<const IV*>& PointSetter::at(const Sample& p) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i].kind == 1) ptrs_[i] = &s_.vars[i].lo;
    else if (p[i].kind == 2) ptrs_[i] = &s_.vars[i].hi;
    else {
      store_[i].set_d(p[i].x, p[i].x);
      ptrs_[i] = &store_[i];
    }
  }
  return ptrs_;
}

std::string describe(const Spec& s, const Sample& p) {
  std::ostringstream o;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (i) o << ", ";
    o << s.vars[i].name << " = ";
    if (p[i].kind == 1) o << "(exact lower end)";
    else if (p[i].kind == 2) o << "(exact upper end)";
    else {
      char b[40];
      std::snprintf(b, sizeof b, "%.17g", p[i].x);
      o << b;
    }
  }
  return o.str();
}

std::vector<Sample> make_samples(const Spec& s, Random& rnd) {
  const std::size_t n = s.vars.size();
  std::vector<Sample> out;
  auto rand_double = [&](std::size_t i) {
    const VarDecl& v = s.vars[i];
    return v.in_lo == v.in_hi ? v.in_lo : std::clamp(rnd.uniform(v.in_lo, v.in_hi), v.in_lo, v.in_hi);
  };
  // Every corner, at the exact ends.
  for (std::size_t m = 0; m < (std::size_t{1} << n); ++m) {
    Sample p(n);
    for (std::size_t i = 0; i < n; ++i) p[i].kind = (m >> i) & 1 ? 2 : 1;
    out.push_back(p);
  }
  // Inner corners (doubles), with the time at each inner end.
  for (std::size_t m = 0; m < (std::size_t{1} << n); ++m) {
    Sample p(n);
    for (std::size_t i = 0; i < n; ++i) p[i].x = (m >> i) & 1 ? s.vars[i].in_hi : s.vars[i].in_lo;
    out.push_back(p);
  }
  // A grid along time (variable 0), the others at an end or inside.
  const int grid = 64;
  for (int k = 0; k <= grid; ++k) {
    Sample p(n);
    const VarDecl& t = s.vars[0];
    p[0].x = k == 0 ? t.in_lo : k == grid ? t.in_hi : t.in_lo + (t.in_hi - t.in_lo) * k / grid;
    for (std::size_t i = 1; i < n; ++i) {
      const int c = rnd.pick(3);
      p[i].kind = c == 0 ? 1 : c == 1 ? 2 : 0;
      p[i].x = rand_double(i);
    }
    out.push_back(p);
  }
  // Random points.
  for (int k = 0; k < 64; ++k) {
    Sample p(n);
    for (std::size_t i = 0; i < n; ++i) {
      const int c = rnd.pick(5);
      p[i].kind = c == 0 ? 1 : c == 1 ? 2 : 0;
      p[i].x = rand_double(i);
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace ivm::test::differential
