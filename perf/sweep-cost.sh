#!/usr/bin/env bash
# The cost model of `shoal sweep --dry-run` (src/study/cost.cpp), measured on this machine in CPU
# seconds: N = 100 ... 20,000 on one thread (ms per step, direct sum below 2,500 fish, FMM from
# there at the default tolerance, and at 10^4 fish at two more tolerances: the order's term), their
# analyses (s per frame) and a process's start; then the least-squares fit of the model's terms.
# With --check, then the model as built against real runs (studies/cost-check.toml: Table S1's
# parameters at 100, 1,000 and 10^4 fish): each run's estimate beside the CPU seconds it took.
#   perf/sweep-cost.sh [--check] [build] [scratch]     # prints a table and the fitted constants
# SHOAL_COST_FIT=0 leaves the fit out (the check alone); SHOAL_COST_STUDY, the check's study file
# (default studies/cost-check.toml); with SHOAL_RESULT=FILE the check's table also goes to FILE as
# JSON (perf/results.py: perf/run-benchmarks.sh's part studies).
set -euo pipefail
check=0
[[ ${1:-} == --check ]] && { check=1; shift; }
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
scratch=${2:-$(mktemp -d)}
shoal=$(realpath "$build/shoal")
build=$(realpath "$build")
study=$(realpath "${SHOAL_COST_STUDY:-$here/../studies/cost-check.toml}")
accuracy=$(realpath "$build/perf/shoal_fmm_accuracy")
mkdir -p "$scratch"
cd "$scratch"
export OMP_NUM_THREADS=1 OMP_PROC_BIND=false
if [[ ${SHOAL_COST_FIT:-1} != 0 ]]; then
# CPU seconds (user + system) of each process: on one thread that is its time on an idle core,
# and it holds on a machine that others share (wall times there are anyone's guess).
cpu() {  # cpu COMMAND...: runs it, prints its CPU seconds
  /usr/bin/time -f '%U %S' -o cpu.txt "$@" > /dev/null 2>&1
  awk '{print $1 + $2}' cpu.txt
}
echo "N,tol,p,steps,frames,run_cpu_s,analyze_cpu_s" > cost.csv
# A process's start: a run of one step of 10 fish, and its analysis.
start_run=$(cpu "$shoal" run --N 10 --T 0.01 --out start.h5 --overwrite --quiet)
start_analyze=$(cpu "$shoal" analyze start.h5 --overwrite --quiet)
default_tol=$("$shoal" run --help | awk '/--flow-tol/ {f = 1} f && /default/ {sub(/.*default /, ""); print $1; exit}')
for spec in 100:50 300:20 1000:6 2000:3 3000:3:$default_tol 10000:1:$default_tol 20000:0.4:$default_tol \
            10000:1:1e-4 10000:1:1e-12 1000:20:none 10000:2:none; do
  IFS=: read -r N T tol <<< "$spec"
  steps=$(awk -v T="$T" 'BEGIN {printf "%d", T / 0.01 + 0.5}')
  flow=(); p=0
  if [[ $tol == none ]]; then flow=(--If 0); p=-1  # without flow: the flow is left out
  elif [[ -n $tol ]]; then flow=(--flow fmm --flow-tol "$tol"); p=$("$accuracy" --order-for "$tol"); fi
  run=$(cpu "$shoal" run --N "$N" --T "$T" --save-every 100 "${flow[@]}" --out "cost-$N.h5" --overwrite --quiet)
  analyze=$(cpu "$shoal" analyze "cost-$N.h5" --overwrite --quiet)
  echo "$N,${tol:-},$p,$steps,$((steps / 100 + 1)),$run,$analyze" >> cost.csv
done
column -s, -t cost.csv
/usr/bin/python3 - "$start_run" "$start_analyze" <<'PY'
import csv, sys
import numpy as np
start_run, start_analyze = float(sys.argv[1]), float(sys.argv[2])
rows = list(csv.DictReader(open("cost.csv")))
N = np.array([float(r["N"]) for r in rows])
steps = np.array([float(r["steps"]) for r in rows])
frames = np.array([float(r["frames"]) for r in rows])
step = (np.array([float(r["run_cpu_s"]) for r in rows]) - start_run) / steps  # frames' output in it
frame = (np.array([float(r["analyze_cpu_s"]) for r in rows]) - start_analyze) / frames
p = np.array([float(r["p"]) for r in rows])
direct, no_flow = p == 0, p < 0
fmm = p > 0
# Least squares on the relative errors. The direct sum's step: a + c N^2 (a linear term came out
# negative: the Delaunay and the kernels are a small part of a here); the FMM's: N (g + h p^2).
def fit(columns, y):
    A = np.column_stack(columns)
    return np.linalg.lstsq(A / y[:, None], np.ones_like(y), rcond=None)[0]
a, c = fit([np.ones(direct.sum()), N[direct] ** 2], step[direct])
g, h = fit([N[fmm], N[fmm] * p[fmm] ** 2], step[fmm])
(b,) = fit([N[no_flow]], step[no_flow])
d, e = fit([N, N * N / 2], frame)
print(f"start_s = {start_run + start_analyze:.3g}  (a run's and an analysis's start)")
print(f"direct: step_fixed_s = {a:.3g}, step_per_pair_s = {c:.3g}")
print(f"no flow: step_per_fish_no_flow_s = {b:.3g}")
print(f"fmm: step_per_fish_fmm_s = {g:.3g}, step_per_fish_order2_s = {h:.3g}")
print(f"analysis_per_fish_s = {d:.3g}, analysis_per_pair_s = {e:.3g}")
for n, p_, s, f_ in zip(N, p, step, frame):
    model = a + c * n * n if p_ == 0 else b * n if p_ < 0 else n * (g + h * p_ * p_)
    print(f"N = {int(n):6d}, p = {int(p_):2d}: step {s*1e3:8.3f} ms, model {model*1e3:8.3f} ms; "
          f"analysis {f_*1e3:8.2f} ms/frame, model {(d*n + e*n*n/2)*1e3:8.2f}")
PY
fi
[[ $check == 1 ]] || exit 0

# The model as built (the constants in src/study/cost.cpp) against real runs, one at a time.
rm -rf check
"$shoal" sweep "$study" --out check --dry-run > dry.txt
"$shoal" sweep "$study" --out check --jobs 1 --threads-per-run 1 --quiet
/usr/bin/python3 - "$here" "$build" <<'PY'
import json, os, re, sys
sys.path.insert(0, sys.argv[1])
import results
summary = {r["run"]: r for r in json.load(open("check/summary.json"))["runs"]}
records = []
print("| run | estimated s | CPU s (run + analysis) | estimate / CPU |\n|---|---|---|---|")
for line in open("dry.txt"):
    m = re.match(r"(\S+)\s+~((?:\d+:)?\d+:\d+)", line)
    if not m:
        continue
    parts = [int(x) for x in m.group(2).split(":")]
    estimate = sum(v * 60 ** k for k, v in enumerate(reversed(parts)))
    status = json.load(open(os.path.join(m.group(1), "status.json")))
    spent = status["attempt_run_cpu_s"] + status["attempt_analyze_cpu_s"]
    run = os.path.basename(m.group(1))
    print(f"| {run} | {estimate} | {spent:.1f} | {estimate / spent:.2f} |")
    records.append({"run": run, "N": summary[run]["N"], "steps": summary[run]["steps"],
                    "estimated_s": estimate, "cpu_s": spent, "estimate_over_cpu": estimate / spent})
results.write_from_environment(sys.argv[2], 1, records, "perf/sweep-cost.sh --check")
PY
