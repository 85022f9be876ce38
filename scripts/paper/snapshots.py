#!/usr/bin/python3
"""Snapshots of a run at given times, side by side (the paper's Fig. 1C): `shoal plot snapshot`'s
figure, one panel per time, strays left out of each view as there (each title counts them).

Usage: PYTHONPATH=build/python snapshots.py RUN.h5 RUN.analysis.h5 T1,T2,... OUT.png
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from shoal import io, plot


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("analysis")
    ap.add_argument("times")
    ap.add_argument("out")
    o = ap.parse_args()
    trajectory, analysis = io.read_trajectory(o.run), io.read_analysis(o.analysis)
    times = [float(t) for t in o.times.split(",")]
    fig, axes = plt.subplots(1, len(times), figsize=(5.2 * len(times), 5.6), squeeze=False)
    for ax, t in zip(axes[0], times):
        plot.snapshot(trajectory, analysis=analysis, time=t, ax=ax)
    fig.tight_layout()
    fig.savefig(o.out, dpi=90)


if __name__ == "__main__":
    main()
