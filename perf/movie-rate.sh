#!/usr/bin/env bash
# The movie rates of docs/performance.md: `shoal movie` (rendering on every core, piped into ffmpeg) of runs of
# 10^3, 10^4 and 10^5 fish, 61 frames each, with their clusters, at the default 960x960.
#   perf/movie-rate.sh [BUILD_DIR] [WORK_DIR]   (default build/ and a temporary folder)
# SHOAL_MOVIE_SIZES sets the runs' sizes (default "1000 10000 100000"); with SHOAL_RESULT=FILE the
# table also goes to FILE as JSON (perf/results.py: perf/run-benchmarks.sh's part movies).
# Besides the rate, the CPU seconds per frame of every process (the renderers and ffmpeg), which
# a busy machine does not inflate much: C cores that do nothing else give about C / that rate.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-build}" && pwd)
work=${2:-$(mktemp -d)}
mkdir -p "$work"
export OMP_PROC_BIND=false OMP_NUM_THREADS=$(nproc)
echo "| fish | frames | seconds | frames/s | CPU s per frame | jobs | load before |"
echo "|---|---|---|---|---|---|---|"
echo "fish,frames,seconds,frames_per_s,cpu_s_per_frame,jobs,load_before" > "$work/movies.csv"
for n in ${SHOAL_MOVIE_SIZES:-1000 10000 100000}; do
  run=$work/movie-$n.h5
  [[ -f $run ]] || "$build/shoal" run --N $n --T 0.6 --save-every 1 --out "$run" --quiet 2>/dev/null
  [[ -f ${run%.h5}.analysis.h5 ]] ||
    "$build/shoal" analyze "$run" --no-correlation --quiet --overwrite 2>/dev/null
  load=$(cut -d' ' -f1 /proc/loadavg)
  TIMEFORMAT="%U %S"
  { time "$build/shoal" movie "$run" --analysis "${run%.h5}.analysis.h5" \
      --out "$work/movie-$n.mp4" >"$work/movie-$n.log" 2>&1; } 2>"$work/movie-$n.time"
  # "shoal: 61 frames in 9.1 s (6.70 frames/s); wrote ..."
  line=$(grep 'frames/s' "$work/movie-$n.log" | tail -1)
  read -r frames seconds rate <<<"$(sed -E 's/.*: ([0-9]+) frames in ([0-9.]+) s \(([0-9.]+) frames.*/\1 \2 \3/' <<<"$line")"
  read -r user sys <"$work/movie-$n.time"
  cpu=$(awk -v u="$user" -v s="$sys" -v f="$frames" 'BEGIN { printf "%.3f", (u + s) / f }')
  echo "| $n | $frames | $seconds | $rate | $cpu | $(nproc) | $load |"
  echo "$n,$frames,$seconds,$rate,$cpu,$(nproc),$load" >> "$work/movies.csv"
done
/usr/bin/python3 - "$here" "$build" "$work/movies.csv" <<'PY'
import csv, os, sys
sys.path.insert(0, sys.argv[1])
import results
rows = [{k: float(v) if "." in v else int(v) for k, v in r.items()} for r in csv.DictReader(open(sys.argv[3]))]
results.write_from_environment(sys.argv[2], os.cpu_count(), rows, "perf/movie-rate.sh")  # OMP_NUM_THREADS=$(nproc)
PY
