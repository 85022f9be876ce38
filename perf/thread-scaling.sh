#!/bin/bash
# The speed-up of benchmarks from one thread count to another on a noisy machine: runs the
# benchmarks matching FILTER at each thread count in turn, ROUNDS times over (so that a slow spell
# of the machine falls on every count alike), and prints each benchmark's median time and median
# counters per thread count, and the speed-up of the medians against the first count.
#
# Usage: perf/thread-scaling.sh [-b BENCH] [-r ROUNDS] [-t "1 2"] [-m MIN_TIME] FILTER
#   e.g. perf/thread-scaling.sh -r 7 'delaunay_repair_phases/100000/'
set -euo pipefail
bench=build/perf/shoal_bench rounds=5 counts="1 2" min_time=1
while getopts "b:r:t:m:" o; do
  case $o in
    b) bench=$OPTARG ;; r) rounds=$OPTARG ;; t) counts=$OPTARG ;; m) min_time=$OPTARG ;;
    *) sed -n 2,9p "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[ $# -eq 1 ] || { sed -n 2,9p "$0"; exit 2; }
[ -x "$bench" ] || { echo "thread-scaling.sh: no benchmark program $bench (build perf first)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMP_PROC_BIND=spread OMP_PLACES=threads
for round in $(seq "$rounds"); do
  for t in $counts; do
    OMP_NUM_THREADS=$t "$bench" --benchmark_filter="$1" --benchmark_min_time="$min_time" \
      --benchmark_format=json > "$out/t$t.r$round.json"
  done
done
/usr/bin/python3 - "$out" "$counts" "$rounds" <<'EOF'
import glob, json, statistics, sys
out, counts, rounds = sys.argv[1], sys.argv[2].split(), int(sys.argv[3])
runs = {}  # (name, threads) -> list of benchmark records
for t in counts:
    for path in glob.glob(f"{out}/t{t}.r*.json"):
        for b in json.load(open(path))["benchmarks"]:
            runs.setdefault((b["name"], t), []).append(b)
names = sorted({name for name, _ in runs}, key=lambda n: [int(p) if p.isdigit() else p for p in n.split("/")])
skip = {"name", "run_name", "run_type", "repetitions", "repetition_index", "threads", "iterations",
        "family_index", "per_family_instance_index", "time_unit", "cpu_time", "aggregate_name"}
print(f"medians of {rounds} rounds, threads {' '.join(counts)}; speed-up against {counts[0]} thread(s)")
for name in names:
    print(name)
    base = None
    for t in counts:
        recs = runs.get((name, t), [])
        if not recs:
            continue
        med = lambda key: statistics.median(r[key] for r in recs if key in r)
        real = med("real_time")
        base = base or real
        keys = sorted(k for k in recs[0] if k not in skip and k != "real_time"
                      and isinstance(recs[0][k], (int, float)))
        spread = f"{min(r['real_time'] for r in recs):.3g}-{max(r['real_time'] for r in recs):.3g}"
        print(f"  {t:>3} threads: {real:.4g} {recs[0]['time_unit']} ({spread}), speed-up {base / real:.2f}x  "
              + " ".join(f"{k}={med(k):.4g}" for k in keys))
EOF
