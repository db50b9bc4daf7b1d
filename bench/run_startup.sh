#!/usr/bin/env bash
# Start-up cost of the command (issue 7): whole-process wall clock of
# `ivmotion --version` against /bin/true, and of `ivmotion verify` on the seed
# circle, median of RUNS runs each (the launcher's own cost is in every
# figure, so compare differences).
#   bash bench/run_startup.sh [BUILD_DIR] [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-201}
python3 - "$build/ivmotion" "$runs" <<'PY'
import os, statistics, subprocess, sys, time
exe, runs = sys.argv[1], int(sys.argv[2])
def median_ms(cmd):
    walls = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        walls.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(walls)
true = median_ms(["/bin/true"])
version = median_ms([exe, "--version"])
circle = median_ms([exe, "verify", "trajectories/seed_circle.ivm", "--threads", "1"])
check = median_ms([exe, "check", "trajectories/seed_circle.ivm"])
print(f"/bin/true                                 {true:6.2f} ms")
print(f"ivmotion --version                        {version:6.2f} ms  (+{version - true:.2f} ms)")
print(f"ivmotion check seed_circle.ivm            {check:6.2f} ms")
print(f"ivmotion verify seed_circle.ivm -t 1      {circle:6.2f} ms")
PY
