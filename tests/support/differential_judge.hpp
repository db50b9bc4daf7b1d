// The differential fuzzer's judge: a spec compiled with compile_spec and
// verified, every verdict compared with the MPFR oracle at the sample points
// (a `safe` question certainly violated at one of them, a `violated` witness
// where the constraint certainly holds, outside the domain or not a point, a
// sign change that is a jump, anything thrown: failures), and the tally of
// the run with its summary. Used by tests/test_verify_differential.cpp.
#pragma once

#include "support/differential_spec.hpp"
#include "support/mpfr_reference.hpp"
#include "verifier/verifier.hpp"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace ivm::test::differential {

struct Tally {
  std::size_t specs = 0, questions = 0, safe = 0, violated = 0, unknown = 0, rejected = 0;
  std::size_t unconfirmed = 0;  // witnesses that MPFR could neither confirm nor refute
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  double verify_seconds = 0, slowest = 0;  // time in verify, and its slowest spec
  std::string slowest_text;                // the slowest spec's text
  std::map<std::string, std::size_t> per_form_unsafe_found;
  std::vector<std::string> rejections;
  std::vector<std::pair<std::string, std::string>> failures;  // spec text, message
  std::map<std::string, std::size_t> causes;                   // failure counts by kind
  double first_failure_seconds = -1;
  std::size_t first_failure_question = 0;
};

// The value of environment variable `name`, or `fallback` when unset or empty.
std::string env_or(const char* name, const std::string& fallback);

// Compiles, verifies and judges one spec. Failures go to the tally. The
// oracle's random sample points are drawn from `rnd`; `verdicts`, when
// given, receives the verdict of every question.
void run_spec(const Spec& spec, std::uint64_t seed, Random& rnd, Tally& t,
              std::vector<ivm::Verdict>* verdicts = nullptr);

// The run's counts, timings, failure causes and rejected specs, on stdout.
void print_summary(const Tally& t, double seconds, std::uint64_t seed);

// Reports the failures, shortest specs first (the most readable ones).
void report_failures(Tally& t);

}  // namespace ivm::test::differential
