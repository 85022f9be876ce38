#!/usr/bin/python3
"""P and the Voronoi-neighbour distance against the flow's intensity I_f (the paper's Fig. 3D,
S8E and Table S1's I_f rows).

Reads the `summary.csv` of sweeps, keeps the complete runs at I_a = 9, I_n = 0.5 and I_f > 0 of
the sizes run at more than one I_f, counts the mills apart (mills.py), and prints per (N, I_f) the
runs, P (`polarization_mean_last80`: mean ± standard deviation over the runs that are not mills,
and the range), the clusters per frame, the runs whose last frame has strays (shoal.framing's
strays_of: fish flung far out) and the VND (`vnd_mean`) of the runs without; then, per N, the
largest I_f up to which every I_f keeps the mean P at or above --cohesive (the school's
cohesion, as the paper reads it: "smaller schools maintain school cohesion at larger values of
I_f"). --png draws P and the VND against I_f, one curve per N.

Usage: PYTHONPATH=build/python flow_sweep.py [--png OUT.png] [--cohesive 0.9] SUMMARY.csv ...
"""
import argparse
import csv
import os

import numpy as np

import mills
from local_structure import strays_at_end  # the strays of a run's last frame (shoal.framing's)


def read(paths):
    runs = []
    for path in paths:
        with open(path, newline="") as fh:
            for row in csv.DictReader(fh):
                if (row["status"] == "complete" and row.get("polarization_mean_last80")
                        and (float(row["Ia"]), float(row["In"])) == (9, 0.5)
                        and float(row["If"]) > 0):
                    trajectory = os.path.join(os.path.dirname(path), row["run"], row["source"])
                    runs.append(dict(N=int(row["N"]), If=float(row["If"]), seed=int(row["seed"]),
                                     P=float(row["polarization_mean_last80"]),
                                     clusters=float(row["clusters_mean"]),
                                     vnd=float(row["vnd_mean"]), path=trajectory))
    # One row per run: a run listed by two studies (the same parameters and seed) counts once.
    return list({(r["N"], r["If"], r["seed"]): r for r in runs}.values())


def classify(run):
    """Adds `mill` (mills.py's state) and `strays` (in the last frame) to a run."""
    c = mills.classify(run["path"]) if run["P"] < 0.5 else None
    run["mill"] = c is not None and c["state"] == "mill"
    run["strays"] = strays_at_end(run["path"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("summaries", nargs="+")
    ap.add_argument("--png")
    ap.add_argument("--cohesive", type=float, default=0.9)
    o = ap.parse_args()
    runs = read(o.summaries)
    # The sizes run at more than one I_f (the other studies' runs at 0.01 join them).
    sizes = sorted(n for n in {r["N"] for r in runs}
                   if len({r["If"] for r in runs if r["N"] == n}) > 1)
    runs = [r for r in runs if r["N"] in sizes]
    for r in runs:
        classify(r)
    print("| N | I_f | runs | mills | P | P, range | clusters a frame | runs with strays | VND "
          "(runs without) |")
    print("|---|---|---|---|---|---|---|---|---|")
    curves = {}
    for n in sizes:
        for i_f in sorted({r["If"] for r in runs if r["N"] == n}):
            g = [r for r in runs if r["N"] == n and r["If"] == i_f]
            kept = [r for r in g if not r["mill"]]
            p = np.array([r["P"] for r in kept])
            sd = f" ± {p.std(ddof=1):.2g}" if len(p) > 1 else ""
            clean = [r["vnd"] for r in kept if r["strays"] == 0]
            vnd = np.mean(clean) if clean else np.nan
            print(f"| {n} | {i_f:g} | {len(g)} | {len(g) - len(kept)} | {p.mean():.3f}{sd} | "
                  f"{p.min():.3f}-{p.max():.3f} | {np.mean([r['clusters'] for r in kept]):.2f} | "
                  f"{sum(r['strays'] > 0 for r in kept)} | "
                  + (f"{vnd:.3f} |" if clean else " |"))
            curves.setdefault(n, []).append((i_f, p.mean(), vnd))
    print()
    print(f"| N | cohesive (mean P ≥ {o.cohesive:g}) up to I_f | first I_f below |")
    print("|---|---|---|")
    for n, c in curves.items():
        held = None
        for i_f, p, _ in c:
            if p < o.cohesive:
                print(f"| {n} | {held if held is not None else 'none'} | {i_f:g} |")
                break
            held = f"{i_f:g}"
        else:
            print(f"| {n} | every I_f run (to {c[-1][0]:g}) | |")
    if o.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True)
        for n, c in curves.items():
            i_f, p, vnd = np.array(c).T
            top.plot(i_f, p, "o-", ms=3, label=f"N = {n}")
            bottom.plot(i_f, vnd, "o-", ms=3)
        top.set_ylabel("P (last 80 %)")
        top.legend(fontsize="small")
        bottom.set_ylabel("VND")
        bottom.set_yscale("log")
        bottom.set_xlabel("I_f")
        bottom.set_xscale("log")
        fig.suptitle("I_a = 9, I_n = 0.5, T = 1000", fontsize="medium")
        fig.tight_layout()
        fig.savefig(o.png, dpi=80)


if __name__ == "__main__":
    main()
