#!/usr/bin/env bash
# Builds the parser's libFuzzer target with clang and runs it for a bounded
# time: usage run_fuzz.sh BUILD_DIR SECONDS. Fails on a crash, a leak, a
# sanitizer report, a hang (-timeout) or a memory blow-up (-rss_limit_mb).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build-fuzz}
seconds=${2:-60}
# -O1 -g1: the grammar compiles in half the time of -O2 -g, and a fuzz run
# of bounded time needs coverage more than speed.
cmake -S . -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DIVM_FUZZ=ON -DIVM_BUILD_TESTS=OFF \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" >/dev/null
cmake --build "$build" --target fuzz_parser
mkdir -p "$build/fuzz_corpus"
"$build/tests/fuzz/fuzz_parser" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 -dict=tests/fuzz/spec.dict "$build/fuzz_corpus" tests/fuzz/corpus 2>&1 | tail -n 25
echo "fuzz: ${seconds} s without a crash, a leak or a hang"
