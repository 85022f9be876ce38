#!/usr/bin/env bash
# The performance tables of docs/performance.md, kept as data: Google Benchmark's JSON of each part
# into perf/results/DATE_COMMIT_MACHINE/ (the machine's name from SHOAL_MACHINE, default the host's),
# then the tables that perf/tables.py makes of it (the documentation's tables read the newest folder).
#   core:     the direct flow kernel (ns per pair) and whole steps split into parts, Serial and
#             OpenMP at 1 and 2 threads (t1.json, t2.json)
#   fmm:      the FMM (points per second, each tolerance, its crossover with the direct sum) and
#             whole steps with it, 2 threads (fmm.json)
#   analysis: HDBSCAN, C(r), the turning delays, 2 threads (analysis.json)
#   delaunay: the repair against the rebuild, 3 repetitions, at 2 threads (delaunay.json) and 1
#             (delaunay-t1.json); the aged repair against one that rebuilds every P, 2 threads
#             (delaunay-aged.json)
#   order:    whole steps with the FMM in index order and re-sorted every 10 steps, 1 thread
#             (order.json)
#   threads:  perf/thread-scaling.sh of whole steps with the FMM, 1 against 2 threads, 3 rounds
#             (threads.json)
#   memory:   perf/thread-scaling.sh of perf/bench_memory.cpp, 5 rounds (memory.json)
#   movies:   perf/movie-rate.sh (movies.json)
#   studies:  perf/sweep-overhead.sh (sweep-overhead.json) and perf/sweep-cost.sh --check
#             (sweep-cost.json)
#   accuracy: perf/fmm-accuracy.sh, the FMM's error at each tolerance's order (fmm-accuracy.json)
#   leaf:     the FMM's time against its leaf size at each order, Serial and OpenMP at 2 threads
#             (fmm-leaf.json)
#   perf/run-benchmarks.sh [BUILD_DIR] [core|analysis|fmm|delaunay|order|threads|memory|movies|studies|accuracy|leaf|all] [OUT_DIR]
#   (default build/ all; `all` runs every part)
# SHOAL_BENCH_FILTER narrows every part's filter (a regex the names, as --benchmark_list_tests
# prints them, must also match: its test runs the parts at 1,000 fish); SHOAL_BENCH_MIN_TIME sets Google Benchmark's minimum time (0.5 s);
# SHOAL_BENCH_ROUNDS the rounds of the parts threads and memory. The scripts' own knobs
# (SHOAL_MOVIE_SIZES, SHOAL_SWEEP_RUNS, SHOAL_COST_STUDY, SHOAL_COST_FIT, SHOAL_ACCURACY_SIZES)
# pass through to them.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
part=${2:-all}
bench=$build/perf/shoal_bench
commit=$(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)
git -C "$here" diff --quiet HEAD 2>/dev/null || commit="$commit+changes"
machine=${SHOAL_MACHINE:-$(hostname -s)}
out=${3:-$here/results/$(date -u +%F)_${commit}_${machine}}
mkdir -p "$out"
export OMP_PROC_BIND=spread OMP_PLACES=threads

filter() {  # FILTER: the part's filter, narrowed by SHOAL_BENCH_FILTER: the names that match both
  if [[ -z ${SHOAL_BENCH_FILTER:-} ]]; then echo "$1"; return; fi
  local names
  names=$("$bench" --benchmark_list_tests --benchmark_filter="$1" 2>/dev/null |
          grep -E -- "$SHOAL_BENCH_FILTER" | paste -sd '|') || true
  [[ -n $names ]] || { echo "run-benchmarks: no benchmark matches $1 and $SHOAL_BENCH_FILTER" >&2; return 1; }
  echo "^($names)\$"
}

run() {  # PART FILE THREADS FILTER [ARGS...]: one file's JSON, written whole or not at all
  local context="commit=$commit,machine=$machine,command=perf/run-benchmarks.sh build $1"
  local filter
  filter=$(filter "$4") || exit 1
  OMP_NUM_THREADS=$3 "$bench" --benchmark_filter="$filter" --benchmark_min_time="${SHOAL_BENCH_MIN_TIME:-0.5}" \
    --benchmark_format=json --benchmark_context="$context" "${@:5}" > "$out/$2.json.part"
  grep -q '"run_name"' "$out/$2.json.part" || { echo "run-benchmarks: no benchmark matches $filter" >&2; exit 1; }
  mv "$out/$2.json.part" "$out/$2.json"
}

script() {  # PART FILE SCRIPT ARGS...: a script's JSON (perf/results.py), written whole or not at all
  SHOAL_RESULT="$out/$2.json" SHOAL_RESULT_COMMAND="perf/run-benchmarks.sh build $1" \
    SHOAL_MACHINE=$machine "$here/$3" "${@:4}" >&2
  [[ -f $out/$2.json ]] || { echo "run-benchmarks: perf/$3 wrote no $2.json" >&2; exit 1; }
}

scaling() {  # PART FILE ROUNDS FILTER: perf/thread-scaling.sh, 1 against 2 threads
  local filter
  filter=$(filter "$4") || exit 1
  script "$1" "$2" thread-scaling.sh -b "$bench" -r "${SHOAL_BENCH_ROUNDS:-$3}" \
    -m "${SHOAL_BENCH_MIN_TIME:-0.5}" "$filter"
}

if [[ $part == analysis || $part == all ]]; then
  run analysis analysis 2 '^(hdbscan|correlation|turn)'
fi
if [[ $part == fmm || $part == all ]]; then
  run fmm fmm 2 '^(flow_fmm|whole_step_fmm)<Kokkos::OpenMP>'
fi
if [[ $part == core || $part == all ]]; then
  for threads in 1 2; do
    run core "t$threads" "$threads" '^(flow_kernel|flow_tiled|whole_step)<Kokkos::(OpenMP|Serial)>'
  done
fi
if [[ $part == delaunay || $part == all ]]; then
  run delaunay delaunay 2 '^delaunay_repair_vs_rebuild/' --benchmark_repetitions=3
  run delaunay delaunay-t1 1 '^delaunay_repair_vs_rebuild/' --benchmark_repetitions=3
  run delaunay delaunay-aged 2 '^delaunay_repair_aged/'
fi
if [[ $part == order || $part == all ]]; then
  run order order 1 '^whole_step_order<Kokkos::OpenMP>/(1000|10000|100000|1000000)/(0|10)/'
fi
if [[ $part == threads || $part == all ]]; then
  scaling threads threads 3 '^whole_step_fmm<Kokkos::OpenMP>/(1000|10000|50000|100000|1000000)/0/0/'
fi
if [[ $part == memory || $part == all ]]; then
  scaling memory memory 5 '^memory_'
fi
if [[ $part == movies || $part == all ]]; then
  script movies movies movie-rate.sh "$build"
fi
if [[ $part == studies || $part == all ]]; then
  script studies sweep-overhead sweep-overhead.sh "$build"
  script studies sweep-cost sweep-cost.sh --check "$build"
fi
if [[ $part == accuracy || $part == all ]]; then
  OMP_NUM_THREADS=2 script accuracy fmm-accuracy fmm-accuracy.sh "$build"
fi
if [[ $part == leaf || $part == all ]]; then
  run leaf fmm-leaf 2 '^flow_fmm_leaf<Kokkos::(Serial|OpenMP)>'
fi
echo "run-benchmarks: results in $out" >&2
python3 "$here/tables.py" "$out"
