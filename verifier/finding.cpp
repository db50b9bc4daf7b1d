#include "verifier/finding.hpp"

namespace ivm {

Verdict verdict_of(bool violated, bool undecided) noexcept {
  if (violated) return Verdict::Violated;
  return undecided ? Verdict::Unknown : Verdict::Safe;
}

Verdict constraint_verdict(const ConstraintReport& r) noexcept {
  return verdict_of(r.witness.has_value(), !r.unknown.empty());
}

Verdict run_verdict(const std::vector<ConstraintReport>& constraints) noexcept {
  bool violated = false, undecided = false;
  for (const ConstraintReport& r : constraints) {
    violated |= r.verdict == Verdict::Violated;
    undecided |= r.verdict == Verdict::Unknown;
  }
  return verdict_of(violated, undecided);
}

}  // namespace ivm
