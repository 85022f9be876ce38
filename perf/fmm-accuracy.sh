#!/usr/bin/env bash
# The FMM's error against the direct sum at the order each tolerance gets (docs/performance.md's
# accuracy table): for --flow-tol 1e-3 ... 1e-12, the order p (shoal_fmm_accuracy --order-for),
# and at that p the largest error of U and of w' relative to the size of each fish's terms
# (perf/fmm_accuracy.cpp), on a uniform disc, two distant clusters and the middle of a run's
# school at T = 20, at 10^3, 3x10^3 and 10^4 fish, theta and leaves as the tolerance chooses them.
#   perf/fmm-accuracy.sh [BUILD_DIR] [WORK_DIR]   (default build/ and a temporary folder)
# SHOAL_ACCURACY_SIZES sets the sizes (default 1000,3000,10000; the run has the largest); with
# SHOAL_RESULT=FILE the rows also go to FILE as JSON (perf/results.py: run-benchmarks.sh's part
# accuracy).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:-build}" && pwd)
work=${2:-$(mktemp -d)}
mkdir -p "$work"
sizes=${SHOAL_ACCURACY_SIZES:-1000,3000,10000}
largest=$(tr ',' '\n' <<<"$sizes" | sort -n | tail -1)
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2} OMP_PROC_BIND=${OMP_PROC_BIND:-spread} OMP_PLACES=${OMP_PLACES:-threads}
school=$work/school-$largest.h5
[[ -f $school ]] || "$build/shoal" run --N "$largest" --T 20 --save-every 2000 --seed 1 \
  --out "$school" --quiet --overwrite
orders=""
: > "$work/orders.tsv"
for decade in 3 4 5 6 7 8 9 10 11 12; do
  p=$("$build/perf/shoal_fmm_accuracy" --order-for "1e-$decade" | tail -1)
  printf '1e-%s\t%s\n' "$decade" "$p" >> "$work/orders.tsv"
  orders=${orders:+$orders,}$p
done
"$build/perf/shoal_fmm_accuracy" --N "$sizes" --orders "$orders" --leaf 0 --theta 0 \
  --cases disc,clusters,file --file "$school" > "$work/accuracy.tsv"
/usr/bin/python3 - "$here" "$build" "$work/orders.tsv" "$work/accuracy.tsv" <<'PY'
import csv, os, sys
sys.path.insert(0, sys.argv[1])
import results
orders = [(float(tol), int(p)) for tol, p in csv.reader(open(sys.argv[3]), delimiter="\t")]
rows = list(csv.DictReader(open(sys.argv[4]), delimiter="\t"))
records = [{"tolerance": tol, "order": p, "case": r["case"], "N": int(r["N"]),
            "leaf": int(r["leaf"]), "theta": float(r["theta"]),
            "err_U": float(r["err_U"]), "err_dw": float(r["err_dw"])}
           for tol, p in orders for r in rows if int(r["p"]) == p]
print("tolerance\tp\tcase\tN\terr_U\terr_dw")
for r in records:
    print(f"{r['tolerance']:.0e}\t{r['order']}\t{r['case']}\t{r['N']}\t{r['err_U']:.2e}\t{r['err_dw']:.2e}")
results.write_from_environment(sys.argv[2], os.environ["OMP_NUM_THREADS"], records,
                               "perf/fmm-accuracy.sh")
PY
