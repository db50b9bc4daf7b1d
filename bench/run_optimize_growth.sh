#!/usr/bin/env bash
# How `ivmotion optimize` grows on the milling example (issue 9): whole-process
# time on 2 threads, median of RUNS runs, and the cost per step
#   * with 0, 12 and 39 uncertain ranges (the others fixed at their nominal
#     value with --fix) at 100 steps;
#   * with 50, 100 and 200 steps at 39 uncertain ranges.
#   bash bench/run_optimize_growth.sh [BUILD_DIR] [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-3}
python3 - "$build/ivmotion" "$runs" <<'PY'
import json, statistics, subprocess, sys, tempfile, time, os
exe, runs = sys.argv[1], int(sys.argv[2])
spec = "trajectories/milling_nategh_free.ivm"
errors = [f"e{ab}{i}{c}" for ab in "ab" for i in range(1, 7) for c in "xyz"] + ["dx", "dy", "dz"]
tmp = tempfile.mkdtemp()
def run(steps, uncertain):
    fixes = []
    for name in errors[: len(errors) - uncertain]:
        fixes += ["--fix", f"{name}=0"]
    walls, j = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        p = subprocess.run([exe, "optimize", spec, "--table", os.path.join(tmp, "law.csv"), "--dt", str(1.0 / steps),
                            "--threads", "2", "--json", "-"] + fixes, capture_output=True, text=True)
        walls.append(time.perf_counter() - t0)
        j = json.loads(p.stdout)
    m = statistics.median(walls)
    print(f"{uncertain:3d} uncertain {steps:4d} steps  {j['outcome']:4s}  whole {m:7.2f} s  "
          f"{1e3 * m / steps:7.1f} ms/step  peak {j.get('peak_objective')}  boxes {j['stats']['boxes']}", flush=True)
for u in (0, 12, 39):
    run(100, u)
for s in (50, 200):
    run(s, 39)
PY
