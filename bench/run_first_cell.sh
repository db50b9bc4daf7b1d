#!/usr/bin/env bash
# The first cell's contraction (issue 18): 24 safe questions of the seed
# circle with one leg bounded 1e-3 or 1e-6 above its true largest length,
# with and without control errors (bench/tools/first_cell_questions.py), each
# verified RUNS times on one thread: its boxes and the median solve time the
# command reports (and the whole process's wall clock). With a second build
# directory, the same for it side by side (before / after a change).
#   bash bench/run_first_cell.sh [BUILD_DIR] [RUNS] [OTHER_BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-51}
other=${3:-}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
python3 bench/tools/first_cell_questions.py "$dir" >/dev/null
python3 - "$dir" "$runs" "$build/ivmotion" ${other:+"$other/ivmotion"} <<'PY'
import glob, json, os, statistics, subprocess, sys, time
qdir, runs, exes = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
def measure(exe, spec):
    solve, wall, boxes, verdict = [], [], None, None
    for _ in range(runs):
        t0 = time.perf_counter()
        r = subprocess.run([exe, "verify", spec, "--threads", "1", "--json", "-"], capture_output=True, text=True)
        wall.append(time.perf_counter() - t0)
        j = json.loads(r.stdout)
        solve.append(j["stats"]["seconds"])
        boxes, verdict = j["stats"]["boxes"], j["verdict"]
    return boxes, verdict, 1e3 * statistics.median(solve), 1e3 * statistics.median(wall)
head = "question".ljust(26) + "".join(f"{'boxes':>7}{'solve ms':>10}{'wall ms':>9}" for _ in exes)
print(head)
worst = [0.0] * len(exes)
for spec in sorted(glob.glob(os.path.join(qdir, "*.ivm"))):
    row = os.path.basename(spec).ljust(26)
    for k, exe in enumerate(exes):
        boxes, verdict, solve, wall = measure(exe, spec)
        if verdict != "safe":
            print(f"{spec}: {exe} says {verdict}", file=sys.stderr)
            sys.exit(1)
        worst[k] = max(worst[k], boxes)
        row += f"{boxes:7d}{solve:10.3f}{wall:9.2f}"
    print(row)
print("most boxes: " + ", ".join(str(w) for w in worst))
PY
