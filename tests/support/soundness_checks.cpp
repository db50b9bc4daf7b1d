// The soundness tests' helpers: see soundness_checks.hpp.
#include "support/soundness_checks.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>

namespace ivm::test::soundness {

using nlohmann::json;

Report run_verify(const std::string& name, const std::string& spec, const std::string& extra) {
  const std::string path = ivm::test::write_temp(name, spec);
  const auto r = ivm::test::run_ivmotion("verify '" + path + "' --json - " + extra);
  Report run;
  run.exit_code = r.exit_code;
  run.out = r.out;
  run.err = r.err;
  run.j = json::parse(r.out, nullptr, false);
  return run;
}

std::string dump(const Report& r) {
  return "exit " + std::to_string(r.exit_code) + "\nstdout:\n" + r.out.substr(0, 4000) + "\nstderr:\n" +
         r.err.substr(0, 2000);
}

double number(const json& v) { return v.is_number() ? v.get<double>() : std::nan(""); }

double range_lo(const json& r) { return r.is_array() && r.size() == 2 && r[0].is_null() ? -INFINITY : number(r[0]); }
double range_hi(const json& r) { return r.is_array() && r.size() == 2 && r[1].is_null() ? INFINITY : number(r[1]); }
bool range_contains(const json& r, double lo, double hi) {
  return r.is_array() && r.size() == 2 && range_lo(r) <= lo && hi <= range_hi(r);
}

int cmp_decimal(double x, const char* decimal) {
  Mp a(x), b(decimal);
  return mpfr_cmp(a.v, b.v);
}

void expect_no_null_numbers(const json& j, const std::string& where) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      if (v.is_null() && k != "unit" && k != "range" && k != "witness_value" && k != "witness_other_value")
        ADD_FAILURE() << "null (NaN or infinity) at " << where << "/" << k;
      if (k == "witness" || k == "witness_other" || k == "stats" || k == "violated" || k == "unknown") {
        // Points, counters and time ranges: every entry a finite number.
        const std::function<void(const json&, const std::string&)> all_numbers = [&](const json& x,
                                                                                   const std::string& at) {
          if (x.is_structured()) {
            for (const auto& [k2, v2] : x.items()) all_numbers(v2, at + "/" + k2);
          } else {
            EXPECT_TRUE(x.is_number() && std::isfinite(x.get<double>())) << at << " = " << x.dump();
          }
        };
        all_numbers(v, where + "/" + k);
      } else {
        expect_no_null_numbers(v, where + "/" + k);
      }
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) expect_no_null_numbers(j[i], where + "/" + std::to_string(i));
  }
}

std::string show_ld(long double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.21Lg", x);
  return buf;
}

ivm::test::RunResult run_limited(const std::string& args) {
  // The limit is set in the inner shell only; exec keeps the exit status (a
  // signal shows as 128 + its number).
  const std::string base = ivm::test::temp_dir() + "/limited";
  const std::string cmd = "sh -c \"" + std::string(kMemoryLimit) + "exec '" + std::string(IVM_BINARY) + "' " + args +
                          "\" >'" + base + ".out' 2>'" + base + ".err' </dev/null";
  const int status = std::system(cmd.c_str());
  ivm::test::RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ivm::test::read_file(base + ".out");
  r.err = ivm::test::read_file(base + ".err");
  return r;
}

void expect_clean_end(const ivm::test::RunResult& r, const std::string& what) {
  EXPECT_TRUE(r.exit_code >= 0 && r.exit_code <= 4) << what << ": exit " << r.exit_code << "\n" << r.err.substr(0, 2000);
  if (r.exit_code == 4) {
    EXPECT_NE(r.err.find("out of memory"), std::string::npos) << what << "\n" << r.err;
  }
}

}  // namespace ivm::test::soundness
