#!/usr/bin/env bash
# ivmotion gcode on whole shop programs (bench/tools/gen_gcode_shop.py: tool changes, G81 /
# G83 / G82 canned cycles with G98 / G99 and L repeats, a pocket contour in an O-word
# subroutine called in a while loop, a chamfer in a repeat loop, G28; about 100 lines of text
# whatever the size) on the seed Gough machine (robots/seed_gough_machine.ivm, 39 uncertain
# ranges), --threads 2. For each size, two cases: every block safe, and two thirds of the
# blocks violated (parts on fixture stations the legs cannot reach). Per case: the median
# wall-clock seconds of RUNS runs (text report to /dev/null), blocks per second, the peak
# memory (max RSS of /usr/bin/time -v) of the median run, then one run with --json to a
# temporary file (its seconds and peak memory; its summary is checked against the counts the
# generator expects). Then the reader alone: one read of the program (ivmotion reads it
# whole once to count and check it, then again as it verifies), measured as the same program
# stopped by an (ABORT, ...) at its end (exit 3 after the whole first pass) less the same
# stopped at its first line (start-up and the machine's compile only).
#   bash bench/run_gcode_programs.sh [BUILD_DIR] [RUNS] [SIZES...]   (build 3 "10000 100000")
# Before each run it waits (at most IVM_BENCH_MAX_WAIT seconds, default 300) while the 1-minute
# load average is above IVM_BENCH_LOAD (default 1.5; this script's own runs raise it too) or
# other processes keep more than IVM_BENCH_BUSY cores busy (default 0.3, sampled over 2 s from
# /proc/stat); each line gives the highest load average seen at the start of its runs, and
# "(busy)" if a run had to start on a busy machine all the same.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-3}
shift $(( $# > 2 ? 2 : $# )) || true
sizes=${*:-10000 100000}
exe="$build/ivmotion"
[[ -x "$exe" ]] || { echo "run_gcode_programs.sh: no $exe (build it first)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "run_gcode_programs.sh: needs /usr/bin/time (GNU time)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "ivmotion gcode on shop programs, robots/seed_gough_machine.ivm, --threads 2, median of $runs;" \
     "$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(date -u +%F)"
for n in $sizes; do
  python3 bench/tools/gen_gcode_shop.py "$n" > "$work/safe$n.ngc"
  python3 bench/tools/gen_gcode_shop.py "$n" --violated 2/3 > "$work/violated$n.ngc"
  python3 - "$exe" "$work" "$n" "$runs" "${IVM_BENCH_MAX_WAIT:-300}" "${IVM_BENCH_BUSY:-0.3}" \
    "${IVM_BENCH_LOAD:-1.5}" <<'PY'
import json, os, re, statistics, subprocess, sys, time
exe, work, n, runs, max_wait, busy_max, load_max = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), \
    float(sys.argv[5]), float(sys.argv[6]), float(sys.argv[7])
machine = "robots/seed_gough_machine.ivm"
ncpu = os.cpu_count() or 1
flags = {"busy": False, "load": 0.0}

def cpu_busy(seconds=2.0):
    """Cores kept busy by other processes (this script sleeps meanwhile)."""
    def sample():
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
        idle = v[3] + v[4]
        return sum(v[:8]) - idle, sum(v[:8])
    b0, t0 = sample(); time.sleep(seconds); b1, t1 = sample()
    return ncpu * (b1 - b0) / max(1, t1 - t0)

def wait_quiet():
    deadline = time.monotonic() + max_wait
    while (busy := cpu_busy()) > busy_max or load() > load_max:
        if time.monotonic() > deadline:
            flags["busy"] = True
            print(f"  (machine busy: {busy:.2f} cores in use by others, load {load():.2f}; measuring anyway)",
                  file=sys.stderr)
            break
        time.sleep(5)
    flags["load"] = max(flags["load"], load())

def load():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])

frontend = ()  # the front end's options (the cases below)

def run(prog, extra=(), ok=(0, 1)):
    wait_quiet()
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-v", exe, "gcode", prog, "--machine", machine, "--threads", "2", *frontend,
                        *extra],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    if p.returncode not in ok:
        sys.exit(f"gcode {prog} exited {p.returncode}: {p.stderr[-800:]}")
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    return wall, rss

def median_run(prog, ok=(0, 1)):
    rows = sorted(run(prog, ok=ok) for _ in range(runs))
    return rows[len(rows) // 2], rows

linuxcnc = subprocess.run(["/usr/bin/python3", "-c", "import gcode"], capture_output=True).returncode == 0
cases = [("safe", "all safe", ()), ("violated", "2/3 violated", ())]
if linuxcnc:  # LinuxCNC's own interpreter as the front end (package linuxcnc-uspace); the violated
    # program changes G55 before each tool change, which that front end refuses (docs/gcode.md)
    cases += [("safe", "all safe, linuxcnc", ("--interpreter", "linuxcnc"))]
for case, label, frontend in cases:
    prog = f"{work}/{case}{n}.ngc"
    text = open(prog).read()
    expected = int(re.search(r"\(Expected: (\d+) violated blocks", text).group(1))
    flags["busy"], flags["load"] = False, 0.0
    (wall, rss), rows = median_run(prog)
    jpath = f"{work}/{case}{n}.json"
    jwall, jrss = run(prog, ["--json", jpath])
    with open(jpath) as f:
        summary = json.load(f)["summary"]
    os.remove(jpath)
    if summary["blocks"] != n or summary["violated"] != expected or summary["unknown"] != 0:
        sys.exit(f"{prog}: {summary} (expected {n} blocks, {expected} violated, 0 unknown)")
    spread = f"{rows[0][0]:.2f}..{rows[-1][0]:.2f} s"
    print(f"{n:>7} blocks, {label:<20}: {wall:7.2f} s, {n / wall:7.0f} blocks/s, peak {rss / 1024:5.1f} MiB "
          f"(runs {spread}) | --json: {jwall:6.2f} s, peak {jrss / 1024:5.1f} MiB | "
          f"{summary['violated']} violated | load {flags['load']:.2f}{' (busy)' if flags['busy'] else ''}", flush=True)

# The reader alone: the 2/3-violated program stopped by (ABORT, ...) at its end, less at its start
# (the built-in reader; for LinuxCNC's, the same with --interpreter linuxcnc).
frontend = ()
text = open(f"{work}/violated{n}.ngc").read()
main = text.index("\nG21 G17") + 1
tail = text.index("\nG91 G28 Z0") + 1
abort = "(ABORT, reader benchmark)\n"
for name, at in (("abort_start", main), ("abort_end", tail)):
    with open(f"{work}/{name}{n}.ngc", "w") as f:
        f.write(text[:at] + abort + text[at:])
flags["busy"], flags["load"] = False, 0.0
(s_wall, s_rss), _ = median_run(f"{work}/abort_start{n}.ngc", ok=(3,))
(e_wall, e_rss), _ = median_run(f"{work}/abort_end{n}.ngc", ok=(3,))
one = e_wall - s_wall
print(f"{n:>7} blocks, reader alone: {one:7.3f} s a pass, {n / one:7.0f} blocks/s (2 passes a run; "
      f"start-up and machine {s_wall:.3f} s, peak {s_rss / 1024:.1f} MiB; after one pass "
      f"{e_rss / 1024:.1f} MiB) | load {flags['load']:.2f}{' (busy)' if flags['busy'] else ''}", flush=True)
if linuxcnc:
    frontend = ("--interpreter", "linuxcnc")
    text = open(f"{work}/safe{n}.ngc").read()
    main = text.index("\nG21 G17") + 1
    tail = text.index("\nG91 G28 Z0") + 1
    for name, at in (("abort_start", main), ("abort_end", tail)):
        with open(f"{work}/{name}_safe{n}.ngc", "w") as f:
            f.write(text[:at] + abort + text[at:])
    flags["busy"], flags["load"] = False, 0.0
    (s_wall, s_rss), _ = median_run(f"{work}/abort_start_safe{n}.ngc", ok=(3,))
    (e_wall, e_rss), _ = median_run(f"{work}/abort_end_safe{n}.ngc", ok=(3,))
    one = e_wall - s_wall
    print(f"{n:>7} blocks, LinuxCNC's reader alone: {one:7.3f} s a pass, {n / one:7.0f} blocks/s (start-up, "
          f"machine and LinuxCNC {s_wall:.3f} s, peak {s_rss / 1024:.1f} MiB; after one pass {e_rss / 1024:.1f} MiB) "
          f"| load {flags['load']:.2f}{' (busy)' if flags['busy'] else ''}", flush=True)
PY
done
