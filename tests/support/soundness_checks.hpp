// The soundness tests' helpers: one `verify --json -` run and its parsed
// report, the report's numbers and ranges (a null range end is infinite),
// MPFR at 256 bits to compare a witness with a decimal read as the real it
// spells, the check that no number of a report is a NaN or an infinity, and
// runs of the command under an address-space limit. Used by
// tests/test_soundness_e2e.cpp.
#pragma once

#include "support/test_support.hpp"

#include <mpfr.h>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

namespace ivm::test::soundness {

// What one `verify --json -` run gave: the exit code, the parsed report (a
// discarded value when stdout is not JSON, e.g. after a bad-input error) and
// stderr.
struct Report {
  int exit_code = -1;
  nlohmann::json j;
  std::string out, err;
  bool has_json() const { return !j.is_discarded() && j.is_object(); }
  const nlohmann::json& c(std::size_t i = 0) const { return j["constraints"][i]; }
};

// Writes `spec` to the temporary file `name` and runs `verify FILE --json - EXTRA` on it.
Report run_verify(const std::string& name, const std::string& spec, const std::string& extra = "");

// The run's exit code, stdout and stderr (shortened), for failure messages.
std::string dump(const Report& r);

// A number of the JSON report, or NaN when it is not one.
double number(const nlohmann::json& v);

// JSON range ends: nlohmann writes infinities as null, and so does the tool on
// purpose: [null, x] is (-inf, x] and [x, null] is [x, +inf). A missing or
// null range is the empty set (no value at all).
double range_lo(const nlohmann::json& r);
double range_hi(const nlohmann::json& r);
bool range_contains(const nlohmann::json& r, double lo, double hi);

// MPFR at 256 bits: far more than the doubles of a witness need.
struct Mp {
  mpfr_t v;
  Mp() { mpfr_init2(v, 256); }
  explicit Mp(double x) : Mp() { mpfr_set_d(v, x, MPFR_RNDN); }  // exact
  explicit Mp(const char* decimal) : Mp() { mpfr_set_str(v, decimal, 10, MPFR_RNDN); }
  Mp(const Mp&) = delete;
  Mp& operator=(const Mp&) = delete;
  ~Mp() { mpfr_clear(v); }
};

// sign(x - decimal), with the decimal read as the real it spells (to 256
// bits, which decides for every double x but one that is within 2^-256 of
// it: none is, for the decimals used here, unless equal).
int cmp_decimal(double x, const char* decimal);

// Every number of a report is a number: nlohmann writes NaN and infinities as
// null, so a null anywhere but in a range end (an unbounded enclosure, or the
// empty set), a unit or an optional text field means the tool produced a NaN
// or an infinity where a value was expected.
void expect_no_null_numbers(const nlohmann::json& j, const std::string& where = "");

// x with 21 significant digits (%.21Lg), for messages.
std::string show_ld(long double x);

// The address-space limit of the runs below. An AddressSanitizer build
// reserves terabytes of shadow address space at start-up, so it cannot run
// under such a limit at all: there the runs go without it (the checks on how
// they end still apply).
inline constexpr const char* kMemoryLimit = ivm::test::kSanitized ? "" : "ulimit -v 3000000; ";

// Runs the command with `args` under kMemoryLimit (stdin empty).
ivm::test::RunResult run_limited(const std::string& args);

// A verdict or a clean error: exit 0 to 4, and exit 4 only with an out-of-memory message.
void expect_clean_end(const ivm::test::RunResult& r, const std::string& what);

}  // namespace ivm::test::soundness
