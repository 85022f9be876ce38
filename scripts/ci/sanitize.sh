#!/usr/bin/env bash
# CI's sanitizer and fuzzing steps (.ci/run): the sanitize preset (ASan + UBSan, clang) built and
# its suite run (CMakePresets.json says what it leaves out), with zero sanitizer reports; then each
# libFuzzer target of the readers from its seeds: a fixed number of inputs (SHOAL_FUZZ_RUNS
# times each fuzzer's share; about 30 s each here) from a fixed seed (SHOAL_FUZZ_SEED, default 1),
# so that a commit fuzzes the same inputs on every run, and a failure is the commit's, not
# chance's; SHOAL_FUZZ_SECONDS (default 120) caps each in time. Run it with other seeds and more
# runs to search further. A fuzzer that finds a crash, a leak or a hang (an input over 10 s)
# exits non-zero and prints the input's path (crash-*, leak-*, timeout-* under
# build-sanitize/fuzz/); keep it in tests/data/fuzz/.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${SHOAL_FUZZ_SECONDS:-120}
seed=${SHOAL_FUZZ_SEED:-1}
scale=${SHOAL_FUZZ_RUNS:-1}

scripts/ci/sanitized-suite.sh sanitize

fuzz=build-sanitize/fuzz
export LSAN_OPTIONS=suppressions=$PWD/sanitize/lsan.supp
# A damaged length in a file makes HDF5 ask for gigabytes (a variable-length string's, under
# H5Aread: tests/data/fuzz/trajectory/vlen-string-length). On a real machine such a malloc fails
# or is never touched, and HDF5 reports an error that shoal refuses the file with; the fuzzers let
# the malloc fail (allocator_may_return_null) and limit memory by what is used (-rss_limit_mb),
# not by the size asked for (-malloc_limit_mb, which defaults to the RSS limit).
asan_supp=suppressions=$PWD/sanitize/asan.supp:allocator_may_return_null=1
export ASAN_OPTIONS=$asan_supp
run_fuzzer() {  # name, inputs (times SHOAL_FUZZ_RUNS), then seed folders
  local name=$1 runs=$(($2 * scale))
  shift 2
  local corpus=$fuzz/corpus-$name
  mkdir -p "$corpus"
  local log=$fuzz/$name.log status=0
  (cd "$fuzz" && "./shoal_${name}_fuzzer" -seed="$seed" -runs="$runs" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
     -malloc_limit_mb=1048576 \
     -print_final_stats=1 "${extra[@]}" "corpus-$name" "$@") >"$log" 2>&1 || status=$?
  # The whole report where it failed (a leak's stack runs to 30 frames), else the statistics.
  if ((status != 0)) && grep -q '^==[0-9]*==ERROR' "$log"; then
    sed -n '/^==[0-9]*==ERROR/,$p' "$log"
  else
    tail -25 "$log"
  fi
  return "$status"
}
extra=(-dict="$PWD/fuzz/config.dict")
run_fuzzer config 80000 "$PWD/fuzz/corpus/config"
# The trajectory fuzzers unwind slowly, so that a leak's stack names its frames inside HDF5
# (sanitize/lsan.supp); the config fuzzer, which needs none, runs 7 times faster without (2,680
# inputs a second against 385 here).
export ASAN_OPTIONS=$asan_supp:fast_unwind_on_malloc=0:malloc_context_size=30
extra=()
run_fuzzer trajectory 800 "$PWD/$fuzz/seeds/trajectory"
extra=(-max_len=64)
run_fuzzer trajectory_layout 700
