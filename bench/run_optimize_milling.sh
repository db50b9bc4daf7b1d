#!/usr/bin/env bash
# The optimiser's quality on milling (issue 19): the bundled milling example and three
# variants (bench/milling/: another tilt; force and joint-centre tolerances; a contour
# where the best phi lies on a leg's stroke limit), without a rate limit and with
# --max-rate 1, 0.5, 0.25, 0.1 and 0.01. Per run: the law's certified peak, the proven
# bound below it (for laws of any rate), the best fixed phi's certified peak and its
# proven bound, the pointwise limit (min over phi of the worst case, max over T) computed
# densely by bench/pointwise_limit, the law's excess over that limit, and the median
# whole-process time of RUNS runs (2 threads).
#   bash bench/run_optimize_milling.sh [BUILD_DIR] [RUNS] [RATES...]
# BUILD_DIR must be configured with -DIVM_BUILD_BENCH=ON (for bench/pointwise_limit).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-1}
shift $(( $# > 2 ? 2 : $# )) || true
rates=("$@")
[ ${#rates[@]} -gt 0 ] || rates=(0 1 0.5 0.25 0.1 0.01)
[ -x "$build/bench/pointwise_limit" ] || { echo "build $build/bench/pointwise_limit first (-DIVM_BUILD_BENCH=ON)" >&2; exit 3; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 - "$build" "$runs" "$tmp" "${rates[@]}" <<'PY'
import json, statistics, subprocess, sys, time
build, runs, tmp, rates = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:]
cases = [("milling", "trajectories/milling_nategh_free.ivm"), ("tilt", "bench/milling/tilt.ivm"),
         ("tolerances", "bench/milling/tolerances.ivm"), ("stroke", "bench/milling/stroke.ivm")]
print(f"{'case':11s} {'rate':>5s} {'law peak':>10s} {'proven >=':>10s} {'fixed':>10s} {'fixed >=':>10s} "
      f"{'pointwise':>10s} {'excess':>8s} {'time':>7s}")
for name, spec in cases:
    limit = json.loads(subprocess.run([f"{build}/bench/pointwise_limit", spec], capture_output=True, text=True,
                                      check=True).stdout)["limit"]
    for rate in rates:
        cmd = [f"{build}/ivmotion", "optimize", spec, "--table", f"{tmp}/law.csv", "--threads", "2", "--json", "-"]
        if float(rate) > 0:
            cmd += ["--max-rate", rate]
        walls = []
        for _ in range(runs):
            t0 = time.perf_counter()
            p = subprocess.run(cmd, capture_output=True, text=True)
            walls.append(time.perf_counter() - t0)
        j = json.loads(p.stdout)
        peak = j.get("peak_objective")
        fmt = lambda x: f"{x:10.2f}" if isinstance(x, (int, float)) else f"{'-':>10s}"
        excess = f"{100 * (peak / limit - 1):7.2f}%" if isinstance(peak, (int, float)) else f"{j['outcome']:>8s}"
        print(f"{name:11s} {rate if float(rate) > 0 else 'none':>5s} {fmt(peak)} {fmt(j.get('best_peak_lower'))} "
              f"{fmt(j.get('peak_objective_fixed'))} {fmt(j.get('fixed_lower_bound'))} {limit:10.2f} {excess} "
              f"{statistics.median(walls):6.2f}s", flush=True)
PY
