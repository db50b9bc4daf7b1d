#!/usr/bin/env bash
# One command for a fresh Debian 12 machine: install what is missing, build
# ivmotion (Release) and run it on a bundled example.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DIVM_BUILD_TESTS=OFF   # the command only: scripts/test.sh builds the tests
cmake --build build
echo "== ivmotion check trajectories/seed_circle.ivm"
./build/ivmotion check trajectories/seed_circle.ivm
echo "== ivmotion verify trajectories/seed_circle.ivm"
./build/ivmotion verify trajectories/seed_circle.ivm
