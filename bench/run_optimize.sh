#!/usr/bin/env bash
# Whole-process time of `ivmotion optimize` (issue 9), median of RUNS runs:
# a small tracking question (one free, one uncertain variable, 20 steps) and
# the tilted 5-axis path (phi free, 39 uncertain ranges, legs, singularity,
# leg-force objective) with STEPS steps on 2 threads.
#   bash bench/run_optimize.sh [BUILD_DIR] [RUNS] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-3}
steps=${3:-20}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/track.ivm" <<'SPEC'
time T in [0, 1];
uncertain u in [-0.01, 0.01];
free p in [-2, 2];
constraints
  band: -0.6 <= p - sin(3*T) + u <= 0.6;
objective
  minimize abs(p - T + u);
end
SPEC
python3 - "$build/ivmotion" "$runs" "$steps" "$tmp" <<'PY'
import json, statistics, subprocess, sys, time
exe, runs, steps, tmp = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
def measure(spec, dt, label):
    walls, j = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        p = subprocess.run([exe, "optimize", spec, "--table", f"{tmp}/law.csv", "--dt", str(dt), "--threads", "2",
                            "--json", "-"], capture_output=True, text=True)
        walls.append(time.perf_counter() - t0)
        j = json.loads(p.stdout)
    n = j["stats"]["steps"]
    m = statistics.median(walls)
    print(f"{label:44s} {j['outcome']:9s} {n:4d} steps  whole {m:8.3f} s  ({1e3 * m / n:7.1f} ms/step)  "
          f"peak {j.get('peak_objective')}  boxes {j['stats']['boxes']}")
measure(f"{tmp}/track.ivm", 0.05, "track (1 free, 1 uncertain)")
measure("trajectories/tilted_5axis_free.ivm", 1.0 / steps, f"tilted_5axis_free (39 uncertain, {steps} steps)")
PY
