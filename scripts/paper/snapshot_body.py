#!/usr/bin/python3
"""Snapshots of a school's body at given times, side by side (the paper's Fig. 1C).

`shoal plot snapshot` frames every fish; in the 50,000-fish run ten fish that close encounters
flung 2,000-23,000 away would shrink the school to a dot. This draws the box of the fish within
the --quantile of distances from the median position (default 0.999), and says how many are left
outside. Colours, arrows and the density image are shoal.plot's (School).

Usage: PYTHONPATH=build/python snapshot_body.py RUN.h5 RUN.analysis.h5 T1,T2,... OUT.png
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from shoal import io, plot


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("analysis")
    ap.add_argument("times")
    ap.add_argument("out")
    ap.add_argument("--quantile", type=float, default=0.999)
    o = ap.parse_args()
    trajectory, analysis = io.read_trajectory(o.run), io.read_analysis(o.analysis)
    times = [float(t) for t in o.times.split(",")]
    fig, axes = plt.subplots(1, len(times), figsize=(5.2 * len(times), 5.6), squeeze=False)
    for ax, t in zip(axes[0], times):
        frame = io.analysis_frame(trajectory, analysis, trajectory.index_at(t))
        r = np.hypot(frame.x - np.median(frame.x), frame.y - np.median(frame.y))
        body = r <= np.quantile(r, o.quantile)
        view = plot.view_of(frame.x[body], frame.y[body])
        school = plot.School(None, arrow_scale=0.2 * max(view[2:]))
        school.attach(ax)
        school.draw(frame, view=view)
        ax.text(0.5, -0.2, f"{int((~body).sum())} fish outside the view", fontsize=10,
                ha="center", transform=ax.transAxes)
    fig.tight_layout()
    fig.savefig(o.out, dpi=90)


if __name__ == "__main__":
    main()
