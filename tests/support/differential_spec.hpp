// The differential fuzzer's specs and what its oracle knows of them: the
// variables with the exact real ends of their domains, the constraints (the
// text written to the spec file and the atoms `a <= b`, `a < b`, `e != 0` the
// oracle checks), the oracle's status of a question at a point, and the
// sample points (every corner at the exact ends, inner corners, a time grid,
// random points). Used by tests/test_verify_differential.cpp, through
// differential_generator.hpp and differential_judge.hpp.
#pragma once

#include "core/problem.hpp"
#include "support/differential_evaluator.hpp"
#include "support/mpfr_reference.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace ivm::test::differential {

struct VarDecl {
  std::string name;
  ivm::VarKind kind = ivm::VarKind::Uncertain;
  std::string decl;   // the declaration line ("" for the implicit T)
  IV lo, hi;          // enclosures of the exact real ends
  double in_lo = 0, in_hi = 0;  // the doubles inside the real domain
};

enum class Rel { Le, Lt, Ne };
struct Atom {
  int a = -1, b = -1;  // a rel b; for Ne, a is the expression compared with 0
  Rel rel = Rel::Le;
};

enum class Form {
  Le, Lt, Ge, Gt, CLe, CLt, CGe, CGt, Two, TwoLt, TwoLtLe, TwoLeLt, Rev, RevGt, In, NeZero, NeC, Count
};
constexpr const char* kFormName[] = {"e <= c", "e < c", "e >= c", "e > c", "c <= e", "c < e", "c >= e", "c > e",
                                     "lo <= e <= hi", "lo < e < hi", "lo < e <= hi", "lo <= e < hi",
                                     "hi >= e >= lo", "hi > e > lo", "e in [lo, hi]", "e != 0", "e != c"};

struct Question {
  std::string label, text;
  Form form = Form::Le;
  int expr = -1;  // the constrained expression
  bool var_bound = false;  // a bound depends on the variables
  std::vector<Atom> atoms;
};

enum class Status { Holds, Violated, Inconclusive };

struct Spec {
  Arena ar;
  std::vector<VarDecl> vars;
  std::vector<Question> qs;
  bool time_line = true;

  std::vector<std::string> names() const;
  std::string text() const;

  // Declares a variable with domain [lo, hi] (decimal strings) or c +- d.
  int declare(const std::string& name, ivm::VarKind kind, const std::string& a, const std::string& b,
              bool tolerance, bool implicit = false);

  // Adds a constraint; lo / hi are arena nodes (hi unused for one-sided forms).
  void constrain(Form f, int e, int lo, int hi = -1);
};

// The oracle's status of one atom / one question at the point last evaluated.
Status atom_status(const Evaluator& ev, const Atom& at);
Status question_status(const Evaluator& ev, const Question& q);

// A sample point: each coordinate is a double, or an exact end of the domain.
struct Coord {
  int kind = 0;  // 0 double, 1 exact lower end, 2 exact upper end
  double x = 0;
};
using Sample = std::vector<Coord>;

class PointSetter {
 public:
  explicit PointSetter(const Spec& s) : s_(s), store_(new IV[s.vars.size()]) {
    for (std::size_t i = 0; i < s.vars.size(); ++i) ptrs_.push_back(&store_[i]);
  }
  const std::vector<const IV*>& at(const Sample& p);
  std::vector<const IV*>& raw() { return ptrs_; }
  IV& slot(std::size_t i) { return store_[i]; }

 private:
  const Spec& s_;
  std::unique_ptr<IV[]> store_;
  std::vector<const IV*> ptrs_;
};

// The sample point as text, for messages.
std::string describe(const Spec& s, const Sample& p);

// The points the oracle evaluates a spec at (the random ones drawn from `rnd`).
std::vector<Sample> make_samples(const Spec& s, Random& rnd);

}  // namespace ivm::test::differential
