#!/bin/sh
# The GPU bundle's run.sh (made by perf/gpu-bundle.sh): on a bare x86-64 Linux machine with an
# NVIDIA GPU and its driver, in under 8 minutes on one H100, it runs
#   1. the test suite, the Cuda backend's kernel tests among them;
#   2. the flow benchmark (pairs per second, FP64) at N = 10^4, 5x10^4, 2x10^5;
#   3. a whole step at N = 10^4 and 5x10^4, split into Delaunay, copies, vision, flow, update;
#   4. the FMM (points per second) at N = 10^4 to 10^6, and a whole step with it at N = 10^4 to
#      10^6, the Delaunay after the flow and beside it (--overlap);
#   5. a run of 5x10^4 fish for 100 steps;
#   6. the CPU's whole step (FMM, OpenMP) at 1, 2, 4, 8 and 16 threads (up to the machine's) at
#      N = 5x10^4 and 10^6, split into its parts, with the speed-ups over one thread;
# and writes the tables to RESULTS_DIR/gpu-tables.md (default: results/ beside this script),
# the full output to RESULTS_DIR/log.txt. Exit status: 0 when every test passed.
#   run.sh [RESULTS_DIR]
set -u
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-$here/results}
mkdir -p "$out"
log=$out/log.txt
tables=$out/gpu-tables.md
: > "$log"

say() { echo "$@" | tee -a "$log"; }

# No GPU, no run: the CUDA programs would only abort in Kokkos' initialisation.
gpu=$(nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader 2>/dev/null | head -1)
if [ -z "$gpu" ] && [ ! -e /dev/nvidia0 ]; then
  echo "run.sh: no NVIDIA GPU here (nvidia-smi lists none and there is no /dev/nvidia0); nothing was run" >&2
  exit 3
fi
# The driver's libcuda, wherever this machine keeps it, for the bundled loader.
for d in /usr/local/nvidia/lib64 /usr/local/nvidia/lib /usr/lib/x86_64-linux-gnu /usr/lib64 \
         /usr/local/cuda/compat /lib/x86_64-linux-gnu; do
  if [ -e "$d/libcuda.so.1" ]; then
    SHOAL_DRIVER_PATH=${SHOAL_DRIVER_PATH:+$SHOAL_DRIVER_PATH:}$d
  fi
done
export SHOAL_DRIVER_PATH=${SHOAL_DRIVER_PATH:-}
export PATH="$here/bin:$PATH" SHOAL_EXECUTABLE="$here/bin/shoal" SHOAL_TEST_DATA="$here/data"
export OMP_PROC_BIND=false
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

say "# shoal on a GPU: $(cat "$here/VERSION")"
say "GPU: ${gpu:-unknown (no nvidia-smi)}; CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //') ($(nproc) threads)"
"$here/bin/shoal" --version 2>&1 | tee -a "$log"

failed=0
for t in shoal_kernel_tests shoal_host_tests shoal_cli_tests shoal_cli_analyze_tests; do
  say "## $t"
  start=$(date +%s)
  if "$here/bin/$t" --gtest_brief=1 >> "$log" 2>&1; then result=passed; else result=FAILED; failed=1; fi
  say "$t: $result in $(($(date +%s) - start)) s"
done

say "## benchmarks"
# One CSV per kind: Google Benchmark's CSV wants the same counters in every row.
for kind in flow_kernel flow_flat whole_step flow_fmm whole_step_fmm; do
  "$here/bin/shoal_bench" --benchmark_filter="^${kind}<Kokkos::Cuda>" --benchmark_min_time=0.2 \
    --benchmark_format=csv > "$work/$kind.csv" 2>> "$log" || failed=1
  cat "$work/$kind.csv" >> "$log"
done
cat "$work/flow_kernel.csv" > "$work/flow.csv"
tail -n +2 "$work/flow_flat.csv" >> "$work/flow.csv"

say "## 5x10^4 fish, 100 steps"
start=$(date +%s.%N)
"$here/bin/shoal" run --N 50000 --T 10 --out "$work/run.h5" --quiet >> "$log" 2>&1 || failed=1
seconds=$(echo "$start $(date +%s.%N)" | awk '{printf "%.1f", $2 - $1}')
say "shoal run --N 50000 --T 10 (100 steps): $seconds s"

say "## the CPU step at 1 to 16 threads"
# Google Benchmark's CSV holds no thread count: one file per count, its rows tagged with it.
cores=$(nproc)
: > "$work/cpu.csv"
for threads in 1 2 4 8 16; do
  [ "$threads" -le "$cores" ] || break
  OMP_NUM_THREADS=$threads OMP_PROC_BIND=spread OMP_PLACES=threads \
    "$here/bin/shoal_bench" --benchmark_filter='^whole_step_fmm<Kokkos::OpenMP>/(50000|1000000)/0/0/' \
    --benchmark_min_time=1 --benchmark_format=csv > "$work/cpu-$threads.csv" 2>> "$log" || failed=1
  cat "$work/cpu-$threads.csv" >> "$log"
  awk -v t="$threads" 'NR == 1 && t == 1 { print "threads," $0 } NR > 1 { print t "," $0 }' \
    "$work/cpu-$threads.csv" >> "$work/cpu.csv"
done
awk -F, -v cores="$cores" '
  NR == 1 { gsub(/"/, ""); for (i = 1; i <= NF; ++i) col[$i] = i; next }
  {
    name = $col["name"]; gsub(/"/, "", name); split(name, part, "[<>/]"); n = part[4]
    if ($1 == 1) one[n] = $col["real_time"]
    rows = rows sprintf("| %s | %s | %.1f | %.2fx | %.1f | %.2f | %.1f | %.1f | %.1f | %.1f |\n", n, $1,
                        $col["real_time"], one[n] / $col["real_time"], $col["delaunay_ms"],
                        $col["dt_serial_ms"], $col["dt_busy_ms"], $col["vision_ms"], $col["flow_ms"],
                        $col["update_ms"])
  }
  END {
    print "The CPU step (FMM at the default tolerance, repair, OpenMP, no overlap) on this machine'"'"'s " cores " threads, ms per step:\n"
    print "(the Delaunay'"'"'s serial part: its time on one thread alone; its work: the time its threads spent at work, summed)\n"
    print "| N | threads | ms/step | speed-up | Delaunay | its serial part | its work (thread-ms) | vision | flow | update |\n|---|---|---|---|---|---|---|---|---|---|"
    printf "%s\n", rows
  }' "$work/cpu.csv" > "$work/cpu-table.md"

# The tables, from the benchmarks' CSV (columns found by their header names).
awk -F, -v gpu="${gpu:-unknown GPU}" -v run="$seconds" -v failed="$failed" '
  FNR == 1 { gsub(/"/, ""); for (i = 1; i <= NF; ++i) col[$i] = i; next }
  $1 ~ /^"?flow_(kernel|flat)/ {
    name = $1; gsub(/"/, "", name); split(name, part, "[<>/]")
    flow = flow sprintf("| %s | %s | %.3g | %.4f |\n", part[1], part[4], $col["pairs_per_s"], $col["ns_per_pair"])
  }
  $1 ~ /^"?whole_step_fmm/ {
    name = $1; gsub(/"/, "", name); split(name, part, "[<>/]")
    fmmstep = fmmstep sprintf("| %s | %s | %.2f | %.2f | %.3f | %.3f | %.0f |\n", part[4], part[5] == 1 ? "on" : "off",
                              $col["real_time"], $col["delaunay_ms"], $col["flow_ms"], $col["overlapped_ms"], $col["max_rss_MB"])
    next
  }
  $1 ~ /^"?flow_fmm/ {
    name = $1; gsub(/"/, "", name); split(name, part, "[<>/]")
    fmm = fmm sprintf("| %s | 1e-%s | %s | %.2f | %.3g |\n", part[4], part[5], part[6] == 1 ? "clustered" : "uniform",
                      $col["real_time"], $col["points_per_s"])
    next
  }
  $1 ~ /^"?whole_step/ {
    name = $1; gsub(/"/, "", name); split(name, part, "[<>/]")
    step = step sprintf("| %s | %.2f | %.2f | %.3f | %.3f | %.3f | %.3f |\n", part[4], $col["real_time"],
                        $col["delaunay_ms"], $col["copies_ms"], $col["vision_ms"], $col["flow_ms"], $col["update_ms"])
  }
  END {
    print "GPU: " gpu "\n"
    print "| flow kernel (Cuda) | N | pairs per second | ns per pair |\n|---|---|---|---|"
    printf "%s\n", flow
    print "| whole step (Cuda), N | ms/step | Delaunay (host) | copies | vision | flow | update |"
    print "|---|---|---|---|---|---|---|"
    printf "%s\n", step
    print "| FMM (Cuda), N | tolerance | school | ms | points per second |\n|---|---|---|---|---|"
    printf "%s\n", fmm
    print "| whole step, FMM at the default tolerance + repair (Cuda), N | overlap | ms/step | Delaunay (host) | flow | overlapped | peak RSS MB |"
    print "|---|---|---|---|---|---|---|"
    printf "%s\n", fmmstep
    print "A run of 50,000 fish for 100 steps (shoal run --N 50000 --T 10): " run " s."
    print (failed ? "Some tests FAILED: see log.txt." : "All tests passed.")
  }' "$work/flow.csv" "$work/whole_step.csv" "$work/flow_fmm.csv" "$work/whole_step_fmm.csv" > "$tables"
cat "$work/cpu-table.md" >> "$tables"
cat "$tables" | tee -a "$log"
exit "$failed"
