#!/usr/bin/env bash
# The sweep's own cost beside its runs: 100 runs of N = 100, T = 10 (and their analyses) by
# `shoal sweep --jobs 1`, against the same 100 runs and analyses by a shell loop; and the
# sweep's summary alone (--summary-only over the 100 complete runs).
#   perf/sweep-overhead.sh [build] [scratch]
# SHOAL_SWEEP_RUNS sets the number of runs (default 100); with SHOAL_RESULT=FILE the figures also go
# to FILE as JSON (perf/results.py: perf/run-benchmarks.sh's part studies).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
runs=${SHOAL_SWEEP_RUNS:-100}
build=${1:-build}
scratch=${2:-$(mktemp -d)}
shoal=$(realpath "$build/shoal")
mkdir -p "$scratch"
cd "$scratch"
rm -rf overhead loop
export OMP_NUM_THREADS=1 OMP_PROC_BIND=false
cat > overhead.toml <<TOML
name = "overhead"
[run]
N = 100
T = 10
[[grid]]
seeds = $runs
TOML
# Wall and CPU seconds (user + system, the children's included): on a machine others share, the
# CPU seconds are the figure to trust.
timed() {  # timed LABEL COMMAND...
  /usr/bin/time -f "$1 %e %U %S" -a -o times.txt "${@:2}"
}
: > times.txt
timed sweep "$shoal" sweep overhead.toml --jobs 1 --threads-per-run 1 --quiet
mkdir loop
timed loop bash -c 'for s in $(seq "$1"); do
  "$0" run --N 100 --T 10 --seed "$s" --out "loop/run$s.h5" --quiet
  "$0" analyze "loop/run$s.h5" --quiet
done' "$shoal" "$runs"
timed summary "$shoal" sweep overhead.toml --summary-only
timed nothing-left "$shoal" sweep overhead.toml --quiet
awk -v runs="$runs" '{wall[$1] = $2; cpu[$1] = $3 + $4}
  END {
    printf "%d runs of N = 100, T = 10 (1,000 steps, 11 frames) and their analyses, one at a time:\n", runs
    printf "  shoal sweep: %.2f s wall, %.2f s CPU; a shell loop: %.2f s wall, %.2f s CPU\n", wall["sweep"], cpu["sweep"], wall["loop"], cpu["loop"]
    printf "  the sweep beside the loop: %+.1f ms wall, %+.1f ms CPU per run\n", (wall["sweep"] - wall["loop"]) * 1000 / runs, (cpu["sweep"] - cpu["loop"]) * 1000 / runs
    printf "  --summary-only over the %d: %.3f s wall, %.3f s CPU; a sweep with nothing left: %.3f s wall, %.3f s CPU\n", runs, wall["summary"], cpu["summary"], wall["nothing-left"], cpu["nothing-left"] }' times.txt
/usr/bin/python3 - "$here" "$(realpath "$shoal" | xargs dirname)" "$runs" <<'PY'
import sys
sys.path.insert(0, sys.argv[1])
import results
# One record a timed command (GNU time's wall, user and system seconds), with the runs it covered.
rows = [dict(zip(("what", "wall_s", "user_s", "system_s"), line.split())) for line in open("times.txt")]
results.write_from_environment(sys.argv[2], 1, [
    {"what": r["what"], "runs": int(sys.argv[3]), "N": 100, "T": 10, "wall_s": float(r["wall_s"]),
     "cpu_s": float(r["user_s"]) + float(r["system_s"])} for r in rows], "perf/sweep-overhead.sh")
PY
