#!/usr/bin/env bash
# The parser's libFuzzer target (clang, AddressSanitizer and
# UndefinedBehaviorSanitizer) for a bounded time: arbitrary bytes into the
# spec compiler must give a clear error or a problem, never a crash, a leak,
# a hang or a memory blow-up. Needs clang++ (apt-get install clang).
#   bash scripts/fuzz.sh [SECONDS]   (default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang++ >/dev/null || { echo "scripts/fuzz.sh: needs clang++ (apt-get install clang)" >&2; exit 3; }
bash tests/fuzz/run_fuzz.sh build-fuzz "${1:-60}"
