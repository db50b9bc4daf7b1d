// The differential fuzzer's judge: see differential_judge.hpp.
#include "support/differential_judge.hpp"

#include "parser/spec.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>

namespace ivm::test::differential {

namespace {

struct Judge {
  const Spec& s;
  const ivm::Problem& p;
  std::vector<int> index;  // my variable -> problem variable
  PointSetter ps;
  Evaluator ev;

  Judge(const Spec& spec, const ivm::Problem& prob) : s(spec), p(prob), ps(spec), ev(spec.ar) {
    for (const auto& v : s.vars) index.push_back(p.find_var(v.name));
  }

  // Loads a witness box; false (with why) if it is not a point of the domain.
  bool load_box(const ivm::Box& box, std::string& why) {
    if (box.size() != p.vars.size()) {
      why = "witness box has the wrong size";
      return false;
    }
    for (std::size_t i = 0; i < s.vars.size(); ++i) {
      const int k = index[i];
      if (k < 0) { why = "variable " + s.vars[i].name + " missing from the problem"; return false; }
      const ivm::Interval x = box[static_cast<std::size_t>(k)];
      if (x.is_empty() || x.lo() != x.hi()) { why = "witness coordinate of " + s.vars[i].name + " is not a point"; return false; }
      if (mpfr_cmp_d(s.vars[i].lo.hi.v, x.lo()) > 0 || mpfr_cmp_d(s.vars[i].hi.lo.v, x.lo()) < 0) {
        why = "witness coordinate of " + s.vars[i].name + " = " + fmt_g(x.lo(), 17) + " is outside its domain";
        return false;
      }
      ps.slot(i).set_d(x.lo(), x.hi());
      ps.raw()[i] = &ps.slot(i);
    }
    return true;
  }

  std::string box_text(const ivm::Box& box) const {
    std::string t;
    for (std::size_t i = 0; i < s.vars.size(); ++i)
      t += (i ? ", " : "") + s.vars[i].name + " = " + fmt_g(box[static_cast<std::size_t>(index[i])].lo(), 17);
    return t;
  }

  // Sign of the != expression at the loaded point: +1 / -1 certified, 0 a
  // certified zero or undefined point, 2 inconclusive.
  int ne_sign(const Question& q) {
    ev.eval(ps.raw());
    const IV& d = ev.value(q.atoms[0].a);
    if (d.def == Def::No) return 0;
    if (d.def != Def::Yes) return 2;
    if (d.is_zero()) return 0;
    if (mpfr_sgn(d.lo.v) > 0) return 1;
    if (mpfr_sgn(d.hi.v) < 0) return -1;
    return 2;
  }

  // Bisects between two points of opposite certified signs. Empty when it
  // ends at a zero, a possibly undefined point or a possible pole; else why not.
  std::string check_sign_change(const Question& q, const ivm::Box& pa, const ivm::Box& pb, int sa) {
    const std::size_t n = s.vars.size();
    std::vector<std::unique_ptr<Num>> a, b, m;
    for (std::size_t i = 0; i < n; ++i) {
      a.push_back(std::make_unique<Num>());
      b.push_back(std::make_unique<Num>());
      m.push_back(std::make_unique<Num>());
      mpfr_set_d(a[i]->v, pa[static_cast<std::size_t>(index[i])].lo(), MPFR_RNDN);
      mpfr_set_d(b[i]->v, pb[static_cast<std::size_t>(index[i])].lo(), MPFR_RNDN);
    }
    auto load = [&](const std::vector<std::unique_ptr<Num>>& x) {
      for (std::size_t i = 0; i < n; ++i) {
        mpfr_set(ps.slot(i).lo.v, x[i]->v, MPFR_RNDD);
        mpfr_set(ps.slot(i).hi.v, x[i]->v, MPFR_RNDU);
        ps.slot(i).def = Def::Yes;
        ps.raw()[i] = &ps.slot(i);
      }
    };
    for (int it = 0; it < 160; ++it) {
      for (std::size_t i = 0; i < n; ++i) {
        mpfr_add(m[i]->v, a[i]->v, b[i]->v, MPFR_RNDN);
        mpfr_div_2ui(m[i]->v, m[i]->v, 1, MPFR_RNDN);
      }
      load(m);
      const int sm = ne_sign(q);
      if (sm == 0 || sm == 2) return "";
      if (sm == sa) std::swap(a, m);
      else std::swap(b, m);
    }
    // The segment [a, b] is tiny. Over its hull, an expression that is
    // defined and continuous (no sign() or atan2 cut straddled) has a zero
    // by the intermediate value theorem; a possibly undefined one may have a
    // pole there (undefined: a violation too). A jump is a zero only if the
    // expression is 0 at the jump itself.
    for (std::size_t i = 0; i < n; ++i) {
      mpfr_min(ps.slot(i).lo.v, a[i]->v, b[i]->v, MPFR_RNDD);
      mpfr_max(ps.slot(i).hi.v, a[i]->v, b[i]->v, MPFR_RNDU);
      ps.slot(i).def = Def::Yes;
      ps.raw()[i] = &ps.slot(i);
    }
    ev.eval(ps.raw());
    if (ev.value(q.atoms[0].a).def != Def::Jump) return "";
    ev.set_limit_mode(true);
    ev.eval(ps.raw());
    ev.set_limit_mode(false);
    const IV& d = ev.value(q.atoms[0].a);
    if (d.def != Def::Yes || d.contains_zero()) return "";
    return "the sign change is a jump of a defined expression, not a zero (at the jump, within 2^-160, the value is " +
           fmt_g(d.mid_d(), 6) + ")";
  }
};

ivm::VerifyOptions fuzz_options() {
  ivm::VerifyOptions o;
  o.threads = 1;
  o.max_boxes_per_constraint = 20000;
  o.time_limit = 0.5;
  return o;
}

}  // namespace

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

void run_spec(const Spec& spec, std::uint64_t seed, Random& rnd, Tally& t, std::vector<ivm::Verdict>* verdicts) {
  const std::string text = spec.text();
  auto fail = [&](const std::string& what, const std::string& cause = "other") {
    ++t.causes[cause];
    if (t.first_failure_seconds < 0) {
      t.first_failure_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t.start).count();
      t.first_failure_question = t.questions;
    }
    std::ostringstream m;
    m << "[" << cause << "] " << what << "\n--- spec (reproduce with IVM_DIFF_SEED=" << seed << " IVM_DIFF_QUESTIONS=1) ---\n" << text << "---";
    t.failures.emplace_back(text, m.str());
  };
  ++t.specs;
  ivm::Problem problem;
  try {
    problem = ivm::compile_spec(text, "fuzz.ivm");
  } catch (const ivm::SpecError& e) {
    ++t.rejected;
    if (t.rejections.size() < 5) t.rejections.push_back(e.format() + text);
    return;
  } catch (const std::exception& e) {
    fail(std::string("compile_spec threw a non-SpecError exception: ") + e.what(), "exception");
    return;
  }
  if (problem.constraints.size() != spec.qs.size()) {
    fail("the problem has " + std::to_string(problem.constraints.size()) + " constraints, the spec " +
         std::to_string(spec.qs.size()));
    return;
  }
  ivm::VerifyReport report;
  try {
    const auto t0 = std::chrono::steady_clock::now();
    report = ivm::verify(problem, fuzz_options());
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t.verify_seconds += dt;
    if (dt > t.slowest) {
      t.slowest = dt;
      t.slowest_text = text;
    }
  } catch (const std::exception& e) {
    fail(std::string("verify threw: ") + e.what(), "exception");
    return;
  }
  if (report.constraints.size() != spec.qs.size()) {
    fail("the report has " + std::to_string(report.constraints.size()) + " constraints");
    return;
  }
  Judge j(spec, problem);
  const std::vector<Sample> samples = make_samples(spec, rnd);
  // Oracle status of every question at every sample (first violation kept).
  std::vector<int> first_violation(spec.qs.size(), -1);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    j.ev.eval(j.ps.at(samples[k]));
    for (std::size_t qi = 0; qi < spec.qs.size(); ++qi)
      if (first_violation[qi] < 0 && question_status(j.ev, spec.qs[qi]) == Status::Violated)
        first_violation[qi] = static_cast<int>(k);
  }
  for (std::size_t qi = 0; qi < spec.qs.size(); ++qi) {
    const Question& q = spec.qs[qi];
    const ivm::ConstraintReport& cr = report.constraints[qi];
    ++t.questions;
    if (verdicts) verdicts->push_back(cr.verdict);
    const std::string head = "question " + q.label + " (" + kFormName[static_cast<int>(q.form)] + "): ";
    if (cr.name != q.label) {
      fail(head + "report names it '" + cr.name + "'");
      continue;
    }
    switch (cr.verdict) {
      case ivm::Verdict::Unknown: ++t.unknown; break;
      case ivm::Verdict::Safe:
        ++t.safe;
        if (first_violation[qi] >= 0) {
          const Sample& p = samples[static_cast<std::size_t>(first_violation[qi])];
          j.ev.eval(j.ps.at(p));
          const bool undef = [&] {
            for (const Atom& at : q.atoms)
              if (j.ev.value(at.a).def == Def::No || (at.b >= 0 && j.ev.value(at.b).def == Def::No)) return true;
            return false;
          }();
          // Named as the compiler sees it: `a op b` with variables on both
          // sides is `a - b op 0`, an upper bound for <= / <, a lower one for >= / >.
          std::string cause = "SAFE but undefined at a point";
          const bool one_sided = q.form <= Form::CGt;
          const bool textual_upper = q.form == Form::Le || q.form == Form::Lt || q.form == Form::CLe || q.form == Form::CLt;
          if (!undef)
            for (const Atom& at : q.atoms)
              if (atom_status(j.ev, at) == Status::Violated) {
                const bool lower = q.var_bound && one_sided ? !textual_upper : at.b == q.expr;
                cause = std::string("SAFE but violated: ") + (at.rel == Rel::Ne ? "!= 0" : lower ? "lower bound" : "upper bound") +
                        (at.rel == Rel::Lt ? ", strict" : at.rel == Rel::Le ? ", non-strict" : "") +
                        (q.var_bound ? " (bound depends on the variables)" : "");
                break;
              }
          fail(head + "verify says SAFE, but MPFR certifies " + (undef ? "an undefined expression" : "a violation") +
               " at " + describe(spec, p), cause);
        }
        break;
      case ivm::Verdict::Violated: {
        ++t.violated;
        ++t.per_form_unsafe_found[kFormName[static_cast<int>(q.form)]];
        if (!cr.witness) {
          fail(head + "verify says VIOLATED without a witness", "VIOLATED without a witness");
          break;
        }
        const ivm::Witness& w = *cr.witness;
        std::string why;
        if (!j.load_box(w.point, why)) {
          fail(head + "verify says VIOLATED: " + why, "VIOLATED with a witness that is not a point of the domain");
          break;
        }
        if (q.form == Form::NeZero || q.form == Form::NeC) {
          const int s1 = j.ne_sign(q);
          if (!w.other) {
            if (s1 == 1 || s1 == -1)
              fail(head + "verify says VIOLATED (a zero) at " + j.box_text(w.point) + ", where MPFR certifies a nonzero value", "VIOLATED != 0 at a certified nonzero");
            else if (s1 == 2) ++t.unconfirmed;
            break;
          }
          if (s1 == 0) break;  // the first point is already a zero
          if (!j.load_box(*w.other, why)) {
            fail(head + "verify says VIOLATED by a sign change: second point: " + why, "VIOLATED with a witness that is not a point of the domain");
            break;
          }
          const int s2 = j.ne_sign(q);
          if (s2 == 0) break;
          if (s1 == 2 || s2 == 2) { ++t.unconfirmed; break; }
          if (s1 == s2) {
            fail(head + "verify says VIOLATED by a sign change between " + j.box_text(w.point) + " and " +
                 j.box_text(*w.other) + ", but MPFR gives the same sign at both", "VIOLATED != 0: no sign change");
            break;
          }
          const std::string jump = j.check_sign_change(q, w.point, *w.other, s1);
          if (!jump.empty())
            fail(head + "verify says VIOLATED by a sign change between " + j.box_text(w.point) + " and " +
                 j.box_text(*w.other) + ": " + jump, "VIOLATED != 0: a jump, not a zero");
          break;
        }
        j.ev.eval(j.ps.raw());
        const Status st = question_status(j.ev, q);
        if (st == Status::Holds)
          fail(head + "verify says VIOLATED at " + j.box_text(w.point) + ", where MPFR certifies that it holds", "VIOLATED at a point where it holds");
        else if (st == Status::Inconclusive)
          ++t.unconfirmed;
        break;
      }
    }
  }
}

void print_summary(const Tally& t, double seconds, std::uint64_t seed) {
  std::printf("[differential] seed %llu: %zu specs, %zu questions in %.1f s (%.1f questions/s); safe %zu, violated %zu, "
              "unknown %zu (%.1f%%); %zu specs rejected by the compiler; %zu witnesses not decidable in MPFR; %zu failures\n",
              static_cast<unsigned long long>(seed), t.specs, t.questions, seconds,
              seconds > 0 ? static_cast<double>(t.questions) / seconds : 0.0, t.safe, t.violated, t.unknown,
              t.questions ? 100.0 * static_cast<double>(t.unknown) / static_cast<double>(t.questions) : 0.0, t.rejected,
              t.unconfirmed, t.failures.size());
  std::printf("[differential] %.1f s in verify (slowest spec %.2f s:\n%s), the rest in the generator and the oracle\n",
              t.verify_seconds, t.slowest, t.slowest_text.c_str());
  if (t.first_failure_seconds >= 0)
    std::printf("[differential] first failure after %.2f s, at question %zu\n", t.first_failure_seconds,
                t.first_failure_question + 1);
  for (const auto& [cause, n] : t.causes) std::printf("[differential]   failures: %-60s %zu\n", cause.c_str(), n);
  for (const auto& [form, n] : t.per_form_unsafe_found) std::printf("[differential]   violated found, %-14s %zu\n", form.c_str(), n);
  for (const auto& r : t.rejections) std::printf("[differential] rejected spec:\n%s\n", r.c_str());
  std::fflush(stdout);
}

void report_failures(Tally& t) {
  std::stable_sort(t.failures.begin(), t.failures.end(),
                   [](const auto& a, const auto& b) { return a.first.size() < b.first.size(); });
  const std::size_t shown = std::min<std::size_t>(t.failures.size(), std::stoull(env_or("IVM_DIFF_SHOW", "25")));
  for (std::size_t i = 0; i < shown; ++i) ADD_FAILURE() << t.failures[i].second;
  if (t.failures.size() > shown) ADD_FAILURE() << (t.failures.size() - shown) << " more failures not shown";
}

}  // namespace ivm::test::differential
