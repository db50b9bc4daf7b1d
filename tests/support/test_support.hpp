// Helpers shared by the tests: running the ivmotion command, temporary files.
#pragma once

#include <functional>
#include <string>

namespace ivm::test {

// Built with AddressSanitizer (the CI's second build): property tests draw
// a quarter of their random cases there (the instrumented code runs several
// times slower; the Release build runs them all), and quality checks that
// only measure how good an answer is are left to the Release build. The
// build says so itself (IVM_SANITIZED_BUILD, tests/CMakeLists.txt), and the
// compilers' own macros are the fallback.
#if defined(IVM_SANITIZED_BUILD)
inline constexpr bool kSanitized = true;
#elif defined(__SANITIZE_ADDRESS__)  // GCC
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)       // clang
#if __has_feature(address_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif
constexpr int sampled(int cases) { return kSanitized ? cases / 4 : cases; }

struct RunResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs the built ivmotion binary with `args` (a shell-quoted argument string).
RunResult run_ivmotion(const std::string& args);
// The same with VAR=VALUE settings (shell-quoted) in its environment.
RunResult run_ivmotion(const std::string& args, const std::string& environment);

// Writes `text` to a fresh file in a per-test temporary directory; returns its path.
std::string write_temp(const std::string& name, const std::string& text);

// A fresh temporary directory (created once per process).
std::string temp_dir();

// Path of a file in the source tree (e.g. "robots/linuxcnc_hexapod.ivm").
std::string source_path(const std::string& relative);

// Whole content of a file.
std::string read_file(const std::string& path);

// Runs `f` on a thread with a 1 GiB stack and waits for it. libstdc++'s
// std::regex recurses once per character matched, so reading a large SVG
// with it overflows an ordinary stack under AddressSanitizer (whose frames
// are larger); only the touched part of the stack is ever allocated.
void with_large_stack(const std::function<void()>& f);

}  // namespace ivm::test
