#!/usr/bin/env bash
# Two builds' benchmarks side by side in one run: A B A B ... for R rounds, each round every
# benchmark of each build, the medians of each and the median of the rounds' own ratios B/A
# (so a drift of the machine's speed during the run cancels), ms per call and each part that
# both report (flow_ms, delaunay_ms, ..., the FMM's sort_ms, m2l_ms, ...). Names may differ
# between the builds (a benchmark that gained an argument): pair them with FILTER_A and
# FILTER_B, in the same order; FILTER_B "same" is FILTER_A.
#   perf/side-by-side.sh [-r ROUNDS] [-t THREADS] [-m MIN_TIME] A_BENCH FILTER_A B_BENCH FILTER_B
# e.g. the whole step at 5x10^4 and 10^6 of an older build against this one at 1e-6:
#   perf/side-by-side.sh OLD/build/perf/shoal_bench 'whole_step_fmm<Kokkos::OpenMP>/(50000|1000000)/0/' \
#     build/perf/shoal_bench 'whole_step_fmm<Kokkos::OpenMP>/(50000|1000000)/0/6/'
set -euo pipefail
rounds=3 threads=2 min_time=0.5
while getopts "r:t:m:" o; do
  case $o in r) rounds=$OPTARG ;; t) threads=$OPTARG ;; m) min_time=$OPTARG ;; *) exit 2 ;; esac
done
shift $((OPTIND - 1))
[[ $# -eq 4 ]] || { sed -n '2,11p' "$0" >&2; exit 2; }
filter_b=$4
[[ $filter_b == same ]] && filter_b=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=$threads OMP_PROC_BIND=spread OMP_PLACES=threads
for r in $(seq "$rounds"); do
  for side in A B; do
    if [[ $side == A ]]; then bench=$1 filter=$2; else bench=$3 filter=$filter_b; fi
    "$bench" --benchmark_filter="$filter" --benchmark_min_time="$min_time" \
      --benchmark_format=json > "$work/$side-$r.json"
    grep -q '"run_name"' "$work/$side-$r.json" ||
      { echo "side-by-side: no benchmark of $bench matches $filter" >&2; exit 2; }
  done
done
python3 - "$work" "$rounds" "$1" "$3" <<'PY'
import json, statistics, sys
work, rounds, a_bench, b_bench = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
PARTS = ("delaunay_ms", "vision_ms", "flow_ms", "update_ms",  # the step's
         "sort_ms", "tree_ms", "lists_ms", "up_ms", "m2l_ms", "down_ms", "eval_ms")  # the FMM's
runs = {(side, r): [b for b in json.load(open(f"{work}/{side}-{r}.json"))["benchmarks"]
                    if b.get("run_type") != "aggregate"]
        for side in "AB" for r in range(1, rounds + 1)}
first_a, first_b = runs["A", 1], runs["B", 1]
if len(first_a) != len(first_b) or not first_a:
    sys.exit(f"side-by-side: the filters match {len(first_a)} and {len(first_b)} benchmarks: "
             "they must pair one to one")
print(f"A: {a_bench}\nB: {b_bench}\n{rounds} rounds, A B A B, medians; ratio: the median of "
      "the rounds' B/A")
print("| A | B | figure | A | B | B/A |\n|---|---|---|---|---|---|")
for k, (a0, b0) in enumerate(zip(first_a, first_b)):
    for figure in ("real_time",) + PARTS:
        if figure not in a0 or figure not in b0:
            continue
        av = [runs["A", r][k][figure] for r in range(1, rounds + 1)]
        bv = [runs["B", r][k][figure] for r in range(1, rounds + 1)]
        ratios = [b / a for a, b in zip(av, bv) if a > 0]
        ratio = f"{statistics.median(ratios):.3f}" if ratios else "-"  # a part A never ran
        name = "ms" if figure == "real_time" else figure
        print(f"| {a0['name'].split('/min_time')[0].split('/manual_time')[0]} | "
              f"{b0['name'].split('/min_time')[0].split('/manual_time')[0]} | {name} | "
              f"{statistics.median(av):.2f} | {statistics.median(bv):.2f} | {ratio} |")
PY
