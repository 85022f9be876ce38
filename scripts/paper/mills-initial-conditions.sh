#!/bin/sh
# The mills without flow against the initial condition (docs/PAPER.md, "The mills"): N = 100,
# I_f = 0, the paper's I_a = 9 and I_n = 0.5, T = 200 (a mill forms by t = 10 and a school that
# escapes one does so by t = 120), seeds 1-20 for each of six starts that the paper's "random"
# allows. Skips runs already made; then counts the states with mills.py.
#   scripts/paper/mills-initial-conditions.sh [OUT_DIR] [SEEDS]     (defaults: paper-ic, 20)
# One run is about 1.5 s of CPU; run it with nice -n 10 on a shared machine.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
shoal=${SHOAL:-$here/../../build/shoal}
# mills.py reads the runs through shoal.io: the package beside the executable (build/python).
export PYTHONPATH="$(dirname "$shoal")/python${PYTHONPATH:+:$PYTHONPATH}"
out=${1:-paper-ic}
seeds=${2:-20}
mkdir -p "$out"
for start in "square 1 random" "disc 0.25 random" "disc 4 random" "disc 1 aligned" \
             "disc 1 spread:3.14159" "disc 1 random"; do
  set -- $start
  tag=$1_d$2_$(echo "$3" | cut -d: -f1)
  for s in $(seq 1 "$seeds"); do
    run=$out/${tag}_s$s.h5
    [ -e "$run" ] && continue
    /usr/bin/python3 "$here/initial_state.py" --N 100 --seed "$s" --shape "$1" --density "$2" \
      --headings "$3" "$out/init_${tag}_s$s.h5"
    OMP_NUM_THREADS=1 "$shoal" run --init "$out/init_${tag}_s$s.h5" --T 200 --If 0 --seed "$s" \
      --out "$run.part" --quiet
    mv "$run.part" "$run"
  done
  echo "$tag: $(/usr/bin/python3 "$here/mills.py" "$out/${tag}"_s*.h5 | grep '^N ')"
done
