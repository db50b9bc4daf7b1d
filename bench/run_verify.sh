#!/usr/bin/env bash
# Whole-process timings of `ivmotion verify` (median of N runs, wall clock),
# with the solving time the JSON report gives, for the issue-3 goals.
#   bash bench/run_verify.sh [BUILD_DIR] [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-31}
python3 - "$build/ivmotion" "$runs" <<'PY'
import json, statistics, subprocess, sys, time
exe, runs = sys.argv[1], int(sys.argv[2])
def measure(args, expect):
    walls, solves, verdict = [], [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        p = subprocess.run([exe, "verify", *args, "--json", "-"], capture_output=True, text=True)
        walls.append(time.perf_counter() - t0)
        j = json.loads(p.stdout)
        solves.append(j["stats"]["seconds"])
        verdict = j["verdict"]
    ok = "ok" if verdict == expect else f"UNEXPECTED (wanted {expect})"
    print(f"{' '.join(args):58s} {verdict:9s} whole {1e3*statistics.median(walls):8.2f} ms   "
          f"solving {1e3*statistics.median(solves):8.3f} ms   {ok}")
print(f"median of {runs} runs, {exe}")
measure(["trajectories/seed_circle.ivm", "--threads", "1"], "safe")
measure(["trajectories/seed_circle.ivm"], "safe")
measure(["trajectories/seed_circle_tight.ivm", "--threads", "1"], "safe")
measure(["trajectories/seed_circle_tight_violated.ivm", "--threads", "1"], "violated")
measure(["trajectories/seed_circle_tolerance.ivm", "--threads", "1"], "violated")
# Issue 6: the singularity margin |det(Jinv)| >= det_eps over 39 tolerances (goal < 1 s).
measure(["trajectories/nategh_circle_tilt.ivm", "--threads", "1"], "safe")
measure(["trajectories/nategh_circle_tilt.ivm"], "safe")
PY
