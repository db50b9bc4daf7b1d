#!/usr/bin/env bash
# The whole test suite: install what is missing, build Release with tests and
# run them; build the tests again with AddressSanitizer and
# UndefinedBehaviorSanitizer and run them. The parser's libFuzzer target is
# not part of it (its clang build and run took 75 s of the 15 minutes CI
# has): `bash scripts/fuzz.sh [SECONDS]` runs it.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh --tests
jobs=$(nproc)
# One test more than cores: many tests wait on the processes they start
# (ivmotion, rs274, python), and a third test fills that time.
test_jobs=$((jobs + 1))

echo "== Release build and tests"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DIVM_BUILD_TESTS=ON
cmake --build build -j "$jobs"
ctest --test-dir build --output-on-failure -j "$test_jobs"

echo "== AddressSanitizer + UndefinedBehaviorSanitizer build and tests"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIVM_BUILD_TESTS=ON -DIVM_SANITIZE=ON
cmake --build build-asan -j "$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j "$test_jobs" -E consumer_find_package

echo "== all tests passed"
