#!/bin/bash
# The speed-up of benchmarks from one thread count to another on a noisy machine: runs the
# benchmarks matching FILTER at each thread count in turn, and each benchmark program in turn
# (-b, as often as wanted: old and new code side by side), ROUNDS times over, so that a slow
# spell of the machine falls on every count and program alike. Prints each benchmark's median
# time and median counters per thread count, and its speed-up against the first count: the
# median of the rounds' own ratios (each round's times measured minutes apart at most), for the
# time and for each *_ms counter.
#
# Usage: perf/thread-scaling.sh [-b BENCH]... [-r ROUNDS] [-t "1 2"] [-m MIN_TIME] FILTER
#   e.g. perf/thread-scaling.sh -r 7 'delaunay_repair_phases/100000/'
#        perf/thread-scaling.sh -b old/perf/shoal_bench -b build/perf/shoal_bench -r 5 \
#          'whole_step_fmm<Kokkos::OpenMP>/100000/0/0/'
# With SHOAL_RESULT=FILE, the medians and speed-ups also go to FILE as JSON (perf/results.py; the
# first program's, with its context: perf/run-benchmarks.sh's parts threads and memory).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
export SHOAL_RESULT_COMMAND=${SHOAL_RESULT_COMMAND:-perf/thread-scaling.sh $*}
benches=() rounds=5 counts="1 2" min_time=1
while getopts "b:r:t:m:" o; do
  case $o in
    b) benches+=("$OPTARG") ;; r) rounds=$OPTARG ;; t) counts=$OPTARG ;; m) min_time=$OPTARG ;;
    *) sed -n 2,13p "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[ $# -eq 1 ] || { sed -n 2,13p "$0"; exit 2; }
[ ${#benches[@]} -gt 0 ] || benches=(build/perf/shoal_bench)
for bench in "${benches[@]}"; do
  [ -x "$bench" ] || { echo "thread-scaling.sh: no benchmark program $bench (build perf first)" >&2; exit 2; }
done
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMP_PROC_BIND=spread OMP_PLACES=threads
for round in $(seq "$rounds"); do
  for b in "${!benches[@]}"; do
    for t in $counts; do
      OMP_NUM_THREADS=$t "${benches[$b]}" --benchmark_filter="$1" --benchmark_min_time="$min_time" \
        --benchmark_format=json > "$out/b$b.t$t.r$round.json"
    done
  done
done
/usr/bin/python3 - "$here" "$out" "$counts" "$rounds" "${benches[@]}" <<'PY'
import json, os, statistics, sys
here, out, counts, rounds, benches = sys.argv[1], sys.argv[2], sys.argv[3].split(), int(sys.argv[4]), sys.argv[5:]
sys.path.insert(0, here)
import results
# runs[(bench, name, threads)][round] = the benchmark's record
runs = {}
for b in range(len(benches)):
    for t in counts:
        for r in range(1, rounds + 1):
            for rec in json.load(open(f"{out}/b{b}.t{t}.r{r}.json"))["benchmarks"]:
                runs.setdefault((b, rec["name"], t), {})[r] = rec
skip = {"name", "run_name", "run_type", "repetitions", "repetition_index", "threads", "iterations",
        "family_index", "per_family_instance_index", "time_unit", "cpu_time", "aggregate_name"}
print(f"medians of {rounds} rounds, threads {' '.join(counts)}; speed-up against {counts[0]} "
      "thread(s): the median of the rounds' own ratios")
records = []
names = sorted({name for _, name, _ in runs},
               key=lambda n: [int(p) if p.isdigit() else p for p in n.split("/")])
for name in names:
    print(name)
    for b, bench in enumerate(benches):
        base = runs.get((b, name, counts[0]), {})
        if len(benches) > 1:
            print(f"  {bench}")
        for t in counts:
            recs = runs.get((b, name, t), {})
            if not recs:
                continue
            first = next(iter(recs.values()))
            keys = sorted(k for k in first if k not in skip and k != "real_time"
                          and isinstance(first[k], (int, float)))
            med = lambda key: statistics.median(r[key] for r in recs.values() if key in r)
            def speedup(key):
                ratios = [base[r][key] / recs[r][key] for r in recs
                          if r in base and recs[r].get(key) and key in base[r]]
                return statistics.median(ratios) if ratios else float("nan")
            real = [r["real_time"] for r in recs.values()]
            # Counters that stayed 0 (a phase that did not run) have no speed-up to show.
            timed = [k for k in keys if k.endswith("_ms") and speedup(k) == speedup(k)]
            print(f"  {t:>3} threads: {statistics.median(real):.4g} {first['time_unit']} "
                  f"({min(real):.3g}-{max(real):.3g}), speed-up {speedup('real_time'):.2f}x  "
                  + " ".join(f"{k}={med(k):.4g}" for k in keys))
            if t != counts[0] and timed:
                print("      speed-ups: " + " ".join(f"{k}={speedup(k):.2f}x" for k in timed))
            if b == 0:
                # Rates (a counter that is not a time): the median of the rounds' own ratios
                # against the first count, this count's over it.
                rates = [k for k in keys if not k.endswith("_ms")]
                ratio = lambda k: statistics.median(
                    [recs[r][k] / base[r][k] for r in recs if r in base and base[r].get(k)] or [float("nan")])
                records.append({"name": name, "threads": int(t), "rounds": len(recs),
                                "time_unit": first["time_unit"], "real_time": statistics.median(real),
                                "real_time_min": min(real), "real_time_max": max(real),
                                "counters": {k: med(k) for k in keys},
                                "speedup": {k: speedup(k) for k in ["real_time"] + timed},
                                "ratio": {k: ratio(k) for k in rates}})
path = os.environ.get("SHOAL_RESULT")
if path:
    context = json.load(open(f"{out}/b0.t{counts[0]}.r1.json"))["context"]
    context.update(openmp_threads=", ".join(counts), commit=results.commit(),
                   machine=os.environ.get("SHOAL_MACHINE", context.get("host_name", "")),
                   command=os.environ["SHOAL_RESULT_COMMAND"])
    results.write(path, context, records)
PY
