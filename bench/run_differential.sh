#!/usr/bin/env bash
# Throughput of the verifier's differential fuzzer (questions per second):
# runs tests/test_verify_differential for SECONDS with SEED and prints its
# summary line.
#   bash bench/run_differential.sh [BUILD_DIR] [SECONDS] [SEED]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
seconds=${2:-60}
seed=${3:-20240611}
IVM_DIFF_SECONDS=$seconds IVM_DIFF_QUESTIONS=100000000 IVM_DIFF_SEED=$seed "$build/tests/test_verify_differential" \
  --gtest_filter='*RandomSpecs*' | grep '^\[differential\] seed'
