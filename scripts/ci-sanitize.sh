#!/usr/bin/env bash
# CI's sanitizer and fuzzing steps (.ci/run): the sanitize preset (ASan + UBSan, clang) built and
# its suite run (CMakePresets.json says what it leaves out), with zero sanitizer reports; then each
# libFuzzer target of the readers for SHOAL_FUZZ_SECONDS (default 60) from its seeds. A fuzzer
# that finds a crash, a leak or a hang (an input over 10 s) exits non-zero and prints the input's
# path (crash-*, leak-*, timeout-* under build-sanitize/fuzz/); keep it in tests/data/fuzz/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${SHOAL_FUZZ_SECONDS:-60}

cmake --preset sanitize
cmake --build --preset sanitize
rm -f build-sanitize/sanitizer-report.*
status=0
ctest --preset sanitize || status=$?
if compgen -G 'build-sanitize/sanitizer-report.*' >/dev/null; then
  echo "ci-sanitize: sanitizer reports:" >&2
  cat build-sanitize/sanitizer-report.* >&2
  status=1
fi
((status == 0)) || exit "$status"

fuzz=build-sanitize/fuzz
export LSAN_OPTIONS=suppressions=$PWD/sanitize/lsan.supp
asan_supp=suppressions=$PWD/sanitize/asan.supp
export ASAN_OPTIONS=$asan_supp
run_fuzzer() {  # name, then seed folders
  local name=$1
  shift
  local corpus=$fuzz/corpus-$name
  mkdir -p "$corpus"
  local log=$fuzz/$name.log status=0
  (cd "$fuzz" && "./shoal_${name}_fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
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
run_fuzzer config "$PWD/fuzz/corpus/config"
# The trajectory fuzzers unwind slowly, so that a leak's stack names its frames inside HDF5
# (sanitize/lsan.supp); the config fuzzer, which needs none, runs 7 times faster without (2,680
# inputs a second against 385 here).
export ASAN_OPTIONS=$asan_supp:fast_unwind_on_malloc=0:malloc_context_size=30
extra=()
run_fuzzer trajectory "$PWD/$fuzz/seeds/trajectory"
extra=(-max_len=64)
run_fuzzer trajectory_layout
