#!/usr/bin/env bash
# The README's performance tables: the flow kernel (ns per pair) and whole steps (ms per step,
# split into parts) on Serial and on OpenMP at 1 and 2 threads.
#   perf/run-benchmarks.sh [BUILD_DIR]   (default build/)
set -euo pipefail
build=${1:-build}
bench=$build/perf/shoal_bench
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMP_PROC_BIND=spread OMP_PLACES=threads
for threads in 1 2; do
  OMP_NUM_THREADS=$threads "$bench" --benchmark_filter='<Kokkos::(OpenMP|Serial)>' \
    --benchmark_format=json --benchmark_min_time=0.5 > "$out/t$threads.json"
done
python3 - "$out" <<'PY'
import json, re, sys
rows = []
for threads in (1, 2):
    for b in json.load(open(f"{sys.argv[1]}/t{threads}.json"))["benchmarks"]:
        kind, space, n = re.match(r"(\w+)<Kokkos::(\w+)>/(\d+)", b["name"]).groups()
        if space == "Serial" and threads == 2:
            continue  # Serial ignores the thread count
        rows.append((kind, space if space == "Serial" else f"OpenMP {threads}", int(n), b))
print("| flow kernel | N | ns per pair |\n|---|---|---|")
for kind, space, n, b in rows:
    if kind == "flow_kernel":
        print(f"| {space} | {n} | {b['ns_per_pair']:.3f} |")
print("\n| whole step | N | ms/step | Delaunay | copies | vision | flow | update | output/frame |")
print("|---|---|---|---|---|---|---|---|---|")
for kind, space, n, b in rows:
    if kind == "whole_step":
        print(f"| {space} | {n} | {b['real_time']:.2f} | {b['delaunay_ms']:.2f} | "
              f"{b['copies_ms']:.3f} | {b['vision_ms']:.2f} | {b['flow_ms']:.2f} | "
              f"{b['update_ms']:.2f} | {b['output_ms_per_frame']:.2f} |")
PY
