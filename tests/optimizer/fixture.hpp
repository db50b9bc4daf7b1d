// What the unit tests of the optimiser's phases share: a compiled spec with
// the models its phases read (Question, whose run() is the opt::Run of the
// phases), and steps made by hand (their admissible boxes given, not
// computed), so that each phase is tested on its own.
#pragma once

#include "optimizer/admissible.hpp"
#include "optimizer/objective.hpp"
#include "optimizer/optimizer.hpp"
#include "optimizer/run.hpp"
#include "parser/spec.hpp"
#include "verifier/model.hpp"

#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ivm::opt_fixture {

using namespace ivm;

// A spec and its models.
class Question {
 public:
  explicit Question(const std::string& text)
      : p_(compile_spec(text, "parts.ivm")), objective_(p_), free_(opt::free_variables(p_)) {
    for (const Constraint& c : p_.constraints) constraints_.push_back(steps::make_model(p_, c));
  }
  Question(const Question&) = delete;
  Question& operator=(const Question&) = delete;

  const Problem& p() const { return p_; }
  const std::vector<std::size_t>& free_vars() const { return free_; }
  std::size_t var(const std::string& name) const {
    const int i = p_.find_var(name);
    if (i < 0) throw std::runtime_error("no variable " + name);
    return static_cast<std::size_t>(i);
  }
  // The phases' view of it, on `threads` threads, with no progress.
  opt::Run run(unsigned threads = 1, const std::atomic<bool>* interrupt = nullptr) const {
    controls_.push_back(std::make_unique<search::RunControl>(interrupt));
    return opt::Run{p_, objective_, constraints_, free_, threads, controls_.back().get(), nullptr};
  }

 private:
  Problem p_;
  opt::ObjectiveModel objective_;
  std::vector<steps::ConstraintModel> constraints_;
  std::vector<std::size_t> free_;
  mutable std::vector<std::unique_ptr<search::RunControl>> controls_;  // one per run()
};

// A step of [lo, hi] whose admissible boxes are `admissible` (one free
// variable: each box one interval).
inline opt::StepResult step(double lo, double hi, std::vector<Box> admissible) {
  opt::StepResult s;
  s.time = Interval(lo, hi);
  s.admissible = std::move(admissible);
  return s;
}
inline Box box1(double lo, double hi) { return Box{Interval(lo, hi)}; }

// The band of the unit tests: p must stay within 0.6 of T, for T in [0, 1].
// With `objective` appended (e.g. "abs(p)"), minimised.
inline std::string band(const std::string& objective = "") {
  std::string text = "time T in [0, 1];\nfree p in [-2, 2];\nconstraints\n  band: -0.6 <= p - T <= 0.6;\n";
  if (!objective.empty()) text += "objective\n  minimize " + objective + ";\n";
  return text + "end\n";
}

}  // namespace ivm::opt_fixture
