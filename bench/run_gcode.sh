#!/usr/bin/env bash
# ivmotion gcode on generated programs of 1 000, 10 000 and 100 000 blocks
# (bench/tools/gen_gcode.py: a pocket of lines and I J K arcs, every block
# safe) on the seed Gough machine (robots/seed_gough_machine.ivm: 6 leg
# strokes over 39 uncertain ranges), --threads 2: median wall-clock seconds
# of RUNS runs, blocks per second, and the peak memory (max RSS of
# /usr/bin/time -v) of the median run.
#   bash bench/run_gcode.sh [BUILD_DIR] [RUNS] [SIZES...]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-3}
shift $(( $# > 2 ? 2 : $# )) || true
sizes=${*:-1000 10000 100000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for n in $sizes; do
  python3 bench/tools/gen_gcode.py "$n" > "$work/p$n.ngc"
  python3 - "$build/ivmotion" "$work/p$n.ngc" "$n" "$runs" <<'PY'
import re, statistics, subprocess, sys, time
exe, prog, n, runs = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
rows = []
for _ in range(runs):
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-v", exe, "gcode", prog, "--machine", "robots/seed_gough_machine.ivm",
                        "--threads", "2"], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"gcode exited {p.returncode}: {p.stdout[-500:]} {p.stderr[-500:]}")
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    rows.append((wall, rss))
rows.sort()
wall, rss = rows[len(rows) // 2]
print(f"{n:>7} blocks: {wall:7.2f} s, {n / wall:9.0f} blocks/s, peak memory {rss / 1024:6.1f} MiB "
      f"(median of {runs}, --threads 2)")
PY
done
