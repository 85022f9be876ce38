#!/usr/bin/env bash
# The sweep's own cost beside its runs: 100 runs of N = 100, T = 10 (and their analyses) by
# `shoal sweep --jobs 1`, against the same 100 runs and analyses by a shell loop; and the
# sweep's summary alone (--summary-only over the 100 complete runs).
#   perf/sweep-overhead.sh [build] [scratch]
set -euo pipefail
build=${1:-build}
scratch=${2:-$(mktemp -d)}
shoal=$(realpath "$build/shoal")
mkdir -p "$scratch"
cd "$scratch"
rm -rf overhead loop
export OMP_NUM_THREADS=1 OMP_PROC_BIND=false
cat > overhead.toml <<'TOML'
name = "overhead"
[run]
N = 100
T = 10
[[grid]]
seeds = 100
TOML
now() { date +%s.%N; }
a=$(now)
"$shoal" sweep overhead.toml --jobs 1 --threads-per-run 1 --quiet
b=$(now)
mkdir loop
for s in $(seq 100); do
  "$shoal" run --N 100 --T 10 --seed "$s" --out "loop/run$s.h5" --quiet 2>/dev/null
  "$shoal" analyze "loop/run$s.h5" --quiet
done
c=$(now)
"$shoal" sweep overhead.toml --summary-only
d=$(now)
"$shoal" sweep overhead.toml --quiet   # every run complete: the sweep's bookkeeping alone
e=$(now)
awk -v a="$a" -v b="$b" -v c="$c" -v d="$d" -v e="$e" 'BEGIN {
  printf "sweep of 100 runs: %.2f s; shell loop: %.2f s; overhead %.1f ms per run\n", b - a, c - b, (b - a - (c - b)) * 10
  printf "summary of 100 runs: %.3f s; a sweep with nothing left to run: %.3f s (%.1f ms per run)\n", d - c, e - d, (e - d) * 10 }'
