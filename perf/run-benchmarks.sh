#!/usr/bin/env bash
# The performance tables of docs/performance.md: the flow kernel (ns per pair) and whole steps (ms per step,
# split into parts) on Serial and on OpenMP at 1 and 2 threads; the analyses (HDBSCAN, C(r), the
# turning delays) at 2 threads; the FMM (points per second, its crossover with the direct sum,
# whole steps with it) at 2 threads.
#   perf/run-benchmarks.sh [BUILD_DIR] [core|analysis|fmm|all]   (default build/ all)
set -euo pipefail
build=${1:-build}
part=${2:-all}
bench=$build/perf/shoal_bench
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export OMP_PROC_BIND=spread OMP_PLACES=threads

if [[ $part == analysis || $part == all ]]; then
  OMP_NUM_THREADS=2 "$bench" --benchmark_filter='^(hdbscan|correlation|turn)' \
    --benchmark_format=json --benchmark_min_time=0.5 > "$out/analysis.json"
  python3 - "$out/analysis.json" <<'PY'
import json, sys
print("| analysis (OpenMP 2) | size | time | rate |\n|---|---|---|---|")
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    name = b["name"].split("/manual_time")[0].replace("/iterations:1", "")
    kind, *size = name.split("/")
    if kind.startswith("hdbscan"):
        rate = f"{b['points_per_s'] / 1e3:.0f} k points/s"
    elif kind == "correlation_frame":
        rate = f"{b['pairs_per_s'] / 1e6:.0f} M pairs/s"
    else:
        rate = f"{b['multiply_adds_per_s'] / 1e9:.2f} G multiply-adds/s"
    what = " x ".join(size) + (" fish x frames" if kind == "turn_delays" else " fish")
    print(f"| {kind} | {what} | {b['real_time']:.1f} ms | {rate} |")
PY
fi
if [[ $part == fmm || $part == all ]]; then
  OMP_NUM_THREADS=2 "$bench" --benchmark_filter='^(flow_fmm|whole_step_fmm)<Kokkos::OpenMP>' \
    --benchmark_format=json --benchmark_min_time=0.5 > "$out/fmm.json"
  python3 - "$out/fmm.json" <<'PY'
import json, sys
schools = {"0": "uniform disc", "1": "clustered"}
print("| FMM (OpenMP 2) | N | tolerance | p | ms | points/s | sort | tree | lists | up | M2L | down | L2P+P2P | workspace MB |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
steps = []
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    name = b["name"].split("/manual_time")[0]
    kind, *args = name.split("/")
    if kind.startswith("whole_step_fmm"):
        steps.append((int(args[0]), int(args[1]), b))
        continue
    n, tol, school = args
    print(f"| {schools[school]} | {n} | 1e-{tol} | {b['order']:.0f} | {b['real_time']:.1f} | "
          f"{b['points_per_s'] / 1e6:.2f} M | {b['sort_ms']:.1f} | {b['tree_ms']:.1f} | "
          f"{b['lists_ms']:.1f} | {b['up_ms']:.1f} | {b['m2l_ms']:.1f} | {b['down_ms']:.1f} | "
          f"{b['eval_ms']:.1f} | {b['workspace_MB']:.0f} |")
# The scaling table: ms per step and per part, and the local log-log slope of each against N
# from the row above (1: linear).
import math
print("\n| whole step, FMM 1e-10 + repair (OpenMP 2) | ms/step | Delaunay | vision | flow | update | µs per fish | slope of step, Delaunay, flow |")
print("|---|---|---|---|---|---|---|---|")
parts = ("delaunay_ms", "vision_ms", "flow_ms", "update_ms")
last = None
for n, overlap, b in steps:
    if overlap:
        continue
    row = [b["real_time"]] + [b[p] for p in parts]
    slope = ""
    if last:
        k = math.log(n / last[0])
        slope = ", ".join(f"{math.log(row[i] / last[1][i]) / k:.2f}" for i in (0, 1, 3))
    print(f"| N = {n} | " + " | ".join(f"{v:.2f}" for v in row) +
          f" | {1e3 * row[0] / n:.2f} | {slope} |")
    last = (n, row)
print("\n| the Delaunay beside the flow (--overlap) | N | off ms/step | on ms/step | on/off |")
print("|---|---|---|---|---|")
off = {n: b for n, o, b in steps if not o}
for n, overlap, b in steps:
    if overlap and n in off:
        print(f"| OpenMP 2 | {n} | {off[n]['real_time']:.1f} | {b['real_time']:.1f} | "
              f"{b['real_time'] / off[n]['real_time']:.2f} |")
PY
fi
[[ $part == core || $part == all ]] || exit 0

for threads in 1 2; do
  OMP_NUM_THREADS=$threads "$bench" --benchmark_filter='^(flow_kernel|flow_tiled|whole_step)<Kokkos::(OpenMP|Serial)>' \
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
