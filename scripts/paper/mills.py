#!/usr/bin/python3
"""Which state each run ends in: polarized school, mill or other (issue 12, the mills).

Per frame: P = |sum p_i| / N and the milling order M = |sum r_i x p_i| / N, r_i the unit vector
from the school's centre of mass to fish i (x the 2D cross product): M = 1 for fish circling the
centre, M ~ 0 for a polarized school. Over the last 80 % of the frames: the means of P and M, and
the state: "mill" where mean M > 0.5 and mean P < 0.5, "polarized" where mean P > 0.8, else
"other". Also the first time from which the run stays in its final state (P > 0.8, or M > 0.5),
and whether it milled at any time ("milled": M > 0.5 and P < 0.5 over 10 time units in a row),
with the time it left the mill for good (out of it for 10 time units in a row) where it did.

Usage: PYTHONPATH=build/python mills.py [--csv OUT.csv] RUN.h5 ...
(prints one line per run, then the fractions)
"""
import argparse
import csv
import sys

import numpy as np

from shoal import io


def orders(x, y, theta):
    px, py = np.cos(theta), np.sin(theta)
    P = np.hypot(px.sum(axis=-1), py.sum(axis=-1)) / x.shape[-1]
    rx = x - x.mean(axis=-1, keepdims=True)
    ry = y - y.mean(axis=-1, keepdims=True)
    rn = np.hypot(rx, ry)
    rn[rn == 0] = 1
    M = np.abs(((rx * py - ry * px) / rn).sum(axis=-1)) / x.shape[-1]
    return P, M


def classify(path):
    """The run's state, or None (said on stderr) for a file left out: not a trajectory, not
    readable, or a run still being written (its last frame short of T)."""
    try:
        if io.file_format(path) != io.TRAJECTORY_FORMAT:
            return None  # e.g. an analysis file beside the run
        run = io.read_trajectory(path)  # its complete frames
        t, T = run.time, float(run.run_parameter("T"))
        if not len(t) or t[-1] < T - 1e-6:
            print(f"mills.py: left out {path}: t = {t[-1] if len(t) else 0:g} of T = {T:g}, "
                  "still being written or stopped", file=sys.stderr)
            return None
        P, M = orders(*run.read_frames())
        info = dict(N=run.N, I_f=float(run.run_parameter("I_f")),
                    seed=int(run.run_parameter("seed")), T=t[-1])
    except (io.ShoalFileError, OSError, KeyError) as e:  # being appended to, or damaged
        print(f"mills.py: left out {path}: cannot read it ({e})", file=sys.stderr)
        return None
    last = slice(len(t) // 5, None)
    p, m = P[last].mean(), M[last].mean()
    state = "mill" if (m > 0.5 and p < 0.5) else ("polarized" if p > 0.8 else "other")
    inside = (P > 0.8) if state == "polarized" else (M > 0.5)
    outside = np.nonzero(~inside)[0]
    settled = t[outside[-1] + 1] if len(outside) and outside[-1] + 1 < len(t) else (
        t[0] if not len(outside) else np.nan)
    in_mill = (M > 0.5) & (P < 0.5)
    spacing = t[1] - t[0]
    run, out, milled, left = 0, 0, False, np.nan
    for k, flag in enumerate(in_mill):
        run, out = (run + 1, 0) if flag else (0, out + 1)
        if run * spacing >= 10:
            milled, left = True, np.nan
        if milled and np.isnan(left) and out * spacing >= 10:  # out of it for 10 time units
            left = t[k - out + 1]
    return dict(path=path, **info, P=p, M=m, state=state, settled=settled, milled=milled,
                left_mill=left)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--csv")
    o = ap.parse_args()
    rows = [r for r in (classify(p) for p in o.runs) if r is not None]
    for r in rows:
        print(f"{r['path']} N {r['N']} If {r['I_f']:g} seed {r['seed']} T {r['T']:g}: "
              f"P {r['P']:.3f} M {r['M']:.3f} {r['state']} (settled at t = {r['settled']:g})"
              + (f"; milled, left the mill at t = {r['left_mill']:g}" if r["milled"] else ""))
    groups = {}
    for r in rows:
        groups.setdefault((r["N"], r["I_f"]), []).append(r)
    for (n, i_f), g in sorted(groups.items()):
        k = sum(r["state"] == "mill" for r in g)
        n_runs = len(g)
        f = k / n_runs
        # Wilson's 68 % interval for a binomial fraction
        z = 1.0
        centre = (f + z * z / (2 * n_runs)) / (1 + z * z / n_runs)
        half = z * np.sqrt(f * (1 - f) / n_runs + z * z / (4 * n_runs**2)) / (1 + z * z / n_runs)
        pol = [r["P"] for r in g if r["state"] == "polarized"]
        print(f"N {n} I_f {i_f:g}: {k} mills in {n_runs} runs, fraction {f:.2f} "
              f"(68 % interval {centre - half:.2f}-{centre + half:.2f}); "
              f"others: {sum(r['state'] == 'other' for r in g)}; mean P of the polarized "
              f"{np.mean(pol) if pol else float('nan'):.3f}; milled at some time: "
              f"{sum(r['milled'] for r in g)}")
    if o.csv:
        with open(o.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
