#!/usr/bin/env bash
# ivmotion gcode --optimize on trajectories/gcode/fiveaxis.ngc with --dt 4
# (issue 19: under 2 s on 2 cores on the seed machine), --threads 1 and 2:
# median wall-clock seconds of RUNS runs, the whole process, and whether
# the tables of both thread counts are the same (they must be).
#   bash bench/run_gcode_optimize.sh [BUILD_DIR] [RUNS] [MACHINES...]
# MACHINES are names under robots/ without _machine.ivm (default:
# seed_gough; nategh_agheli is the README's, about 3 times slower).
# THREADS="2" in the environment runs one thread count only (default "1 2").
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-5}
shift $(( $# > 2 ? 2 : $# )) || true
machines=${*:-seed_gough}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for m in $machines; do
  python3 - "$build/ivmotion" "robots/${m}_machine.ivm" "$runs" "$work" "${THREADS:-1 2}" <<'PY'
import filecmp, os, statistics, subprocess, sys, time
exe, machine, runs, work = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
counts = [int(t) for t in sys.argv[5].split()]
program = "trajectories/gcode/fiveaxis.ngc"
for threads in counts:
    walls = []
    for _ in range(runs):
        t0 = time.perf_counter()
        p = subprocess.run([exe, "gcode", program, "--machine", machine, "--optimize", "--dt", "4",
                            "--table", f"{work}/law{threads}.csv", "--emit", f"{work}/out{threads}.ngc",
                            "--threads", str(threads)], capture_output=True, text=True)
        walls.append(time.perf_counter() - t0)
        if p.returncode != 0:
            sys.exit(f"gcode --optimize exited {p.returncode}: {p.stdout[-500:]} {p.stderr[-500:]}")
    # The load after the runs: another build on a 2-core machine halves --threads 2.
    print(f"{machine}: --threads {threads}: {statistics.median(walls):5.2f} s (median of {runs}; "
          f"min {min(walls):.2f}, max {max(walls):.2f}; load average {os.getloadavg()[0]:.2f})")
for threads in counts[1:]:
    same = filecmp.cmp(f"{work}/law{counts[0]}.csv", f"{work}/law{threads}.csv", shallow=False)
    print(f"{machine}: the tables of --threads {counts[0]} and {threads} are {'the same' if same else 'DIFFERENT'}")
    if not same:
        sys.exit(1)
PY
done
