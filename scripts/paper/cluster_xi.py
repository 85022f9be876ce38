#!/usr/bin/python3
"""The (L, xi) of the polarized clusters of a run (the paper's Fig. 3G, at N = 10^4).

Reads the clusters' table of `shoal analyze` analyses (clusters/table: each cluster's P, its
length L = the largest distance between two of its fish, and xi, the first zero of C(r) of its
velocity fluctuations), keeps the clusters with P > 0.9 whose xi was computed (at least
--corr-min-size fish), and prints how many there are, their L and xi, the median xi / L, and the
share at or below the paper's line xi = 0.37 L - 0.84 (Fig. 3D); --png draws the joint density
beside the line.

Usage: PYTHONPATH=build/python cluster_xi.py [--png OUT.png] [--from T] LABEL=RUN.analysis.h5 ...
"""
import argparse
import sys

import numpy as np

from shoal import io

LINE = (0.37, -0.84)


def read(path, t0):
    a = io.read_analysis(path)
    if not a.has_clusters:
        raise io.ShoalFileError(f"'{path}' has no clusters (analysed with --no-clusters)")
    t, time = a.table, a.time
    frame, p, length, xi = t["frame"], t["polarization"], t["group_length"], t["xi"]
    keep = (p > 0.9) & np.isfinite(xi) & (time[frame] >= t0)
    return length[keep], xi[keep], len(np.unique(frame[keep]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", metavar="LABEL=RUN.analysis.h5")
    ap.add_argument("--png")
    ap.add_argument("--from", dest="t0", type=float, default=200.0)
    o = ap.parse_args()
    print(f"clusters with P > 0.9 and a xi, from t = {o.t0:g}; the paper's line xi = "
          f"{LINE[0]} L {LINE[1]:+}")
    print()
    print("| run | clusters | frames | L (median, 5-95 %) | xi (median, 5-95 %) | xi / L (median) "
          "| at or below the line |")
    print("|---|---|---|---|---|---|---|")
    groups = []
    for g in o.runs:
        label, sep, path = g.rpartition("=")  # a label may hold "=" (N = 1000)
        if not sep:
            sys.exit(f"cluster_xi.py: {g!r} is not LABEL=RUN.analysis.h5")
        try:
            length, xi, frames = read(path, o.t0)
        except io.ShoalFileError as e:
            sys.exit(f"cluster_xi.py: {e}")
        groups.append((label, length, xi))
        if not len(xi):
            print(f"| {label} | 0 | {frames} | | | | |")
            continue
        line = LINE[0] * length + LINE[1]
        q = lambda v: f"{np.median(v):.3g} ({np.percentile(v, 5):.3g}-{np.percentile(v, 95):.3g})"
        print(f"| {label} | {len(xi):,} | {frames} | {q(length)} | {q(xi)} | "
              f"{np.median(xi / length):.3f} | {np.mean(xi <= line):.1%} |")
    if o.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.colors import LogNorm

        fig, axes = plt.subplots(1, len(groups), figsize=(4.6 * len(groups), 4.2), squeeze=False)
        for ax, (label, length, xi) in zip(axes[0], groups):
            if len(xi):
                top = float(np.percentile(length, 99.5))
                high = min(LINE[0] * top + LINE[1], 1.3 * float(np.percentile(xi, 99.5)))
                ax.hist2d(length, xi, bins=60, range=[[0, top], [0, max(high, 1.0)]],
                          norm=LogNorm(), cmap="viridis")
                ax.plot([0, top], [LINE[1], LINE[0] * top + LINE[1]], "--", color="0.6",
                        label="the paper's line (Fig. 3D)")
                ax.legend(fontsize="small", loc="upper left")
            ax.set_xlabel("cluster length L")
            ax.set_ylabel("ξ")
            ax.set_title(f"{label}: {len(xi):,} polarized clusters", fontsize="medium")
        fig.tight_layout()
        fig.savefig(o.png, dpi=80)


if __name__ == "__main__":
    main()
