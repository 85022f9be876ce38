#!/usr/bin/python3
"""Density, nearest- and Voronoi-neighbour distances against N (the paper's Fig. 3C and S1B-E).

Reads the `summary.csv` of sweeps, keeps the complete runs at I_a = 9, I_n = 0.5 (with flow,
I_f = 0.01, and without, I_f = 0), leaves out the mills (mean P below 0.5) and, apart, the runs
whose last frame has strays (shoal.framing.strays_of: fish flung far out by close encounters, which
make the convex hull's density and the means of NND and VND over every fish meaningless), and
prints per (I_f, N) the means over runs of `density_mean` (N over the convex hull's area),
`nnd_mean`, `vnd_mean` and `vnd_second_shell_mean`, and each one's Spearman rank correlation with
N over the runs kept (its trend, with its p-value). --png draws the four against N.

Usage: PYTHONPATH=build/python local_structure.py [--png OUT.png] [--max-n 1000] SUMMARY.csv ...
"""
import argparse
import csv
import os
import sys

import numpy as np
from scipy.stats import spearmanr

from shoal import framing, io

KEYS = [("density_mean", "density"), ("nnd_mean", "NND"), ("vnd_mean", "VND"),
        ("vnd_second_shell_mean", "VND, 2nd shell")]


def strays_at_end(path):
    """The strays of a run's last complete frame (shoal.framing.strays_of)."""
    run = io.read_trajectory(path)
    last = run.frame(run.frame_count - 1)
    return int(framing.strays_of(last.x, last.y).sum())


def read(paths, max_n):
    runs = []
    for path in paths:
        with open(path, newline="") as fh:
            for row in csv.DictReader(fh):
                if row["status"] != "complete" or not row.get("density_mean"):
                    continue
                n, ia, i_n, i_f = (int(row["N"]), float(row["Ia"]), float(row["In"]),
                                   float(row["If"]))
                if (ia, i_n) != (9, 0.5) or i_f not in (0.0, 0.01) or n > max_n:
                    continue
                p = float(row["polarization_mean_last80"])
                if p < 0.5:
                    print(f"left out, a mill (P = {p:.2f}): {row['run']} of {path}",
                          file=sys.stderr)
                    continue
                trajectory = os.path.join(os.path.dirname(path), row["run"], row["source"])
                runs.append(dict(name=row["run"], N=n, If=i_f, P=p,
                                 strays=strays_at_end(trajectory),
                                 **{k: float(row[k]) for k, _ in KEYS}))
    return runs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("summaries", nargs="+")
    ap.add_argument("--png")
    ap.add_argument("--max-n", type=int, default=1000)
    o = ap.parse_args()
    runs = read(o.summaries, o.max_n)
    print("| I_f | N | runs | with strays | P | " + " | ".join(label for _, label in KEYS) + " |")
    print("|---|---|---|---|---|" + "---|" * len(KEYS))
    for i_f in (0.01, 0.0):
        for n in sorted({r["N"] for r in runs if r["If"] == i_f}):
            group = [r for r in runs if r["If"] == i_f and r["N"] == n]
            kept = [r for r in group if r["strays"] == 0]
            cells = [f"{np.mean([r[k] for r in kept]):.3g}" if kept else "" for k, _ in KEYS]
            p = f"{np.mean([r['P'] for r in kept]):.3f}" if kept else ""
            print(f"| {i_f:g} | {n} | {len(group)} | {len(group) - len(kept)} | {p} | "
                  + " | ".join(cells) + " |")
    print()
    print("| I_f | runs kept | N | " + " | ".join(label for _, label in KEYS) + " |")
    print("|---|---|---|" + "---|" * len(KEYS))
    for i_f in (0.01, 0.0):
        kept = [r for r in runs if r["If"] == i_f and r["strays"] == 0]
        if len(kept) < 3:
            continue
        n = [r["N"] for r in kept]
        cells = []
        for k, _ in KEYS:
            rho, pv = spearmanr(n, [r[k] for r in kept])
            cells.append(f"ρ = {rho:+.2f} (p = {pv:.2g})")
        print(f"| {i_f:g} | {len(kept)} | {min(n)}-{max(n)} | " + " | ".join(cells) + " |")
    if o.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 2, figsize=(9, 6.4), sharex=True)
        for ax, (k, label) in zip(axes.flat, KEYS):
            for i_f, colour in ((0.01, "tab:blue"), (0.0, "tab:orange")):
                kept = [r for r in runs if r["If"] == i_f and r["strays"] == 0]
                ax.plot([r["N"] for r in kept], [r[k] for r in kept], "o", color=colour, ms=4,
                        label=f"I_f = {i_f:g}")
            ax.set_ylabel(label)
            ax.set_yscale("log" if k == "density_mean" else "linear")
        for ax in axes[1]:
            ax.set_xlabel("N")
        axes[0, 0].legend(fontsize="small")
        stray = sum(r["strays"] > 0 for r in runs)
        fig.suptitle(f"I_a = 9, I_n = 0.5; one point per run, T = 1000 ({stray} runs with strays "
                     "and the mills left out)", fontsize="medium")
        fig.tight_layout()
        fig.savefig(o.png, dpi=80)


if __name__ == "__main__":
    main()
