#!/usr/bin/python3
"""Kicks: fish moved much farther in one time unit than a swimmer can (U = 1, plus the flow).

The dipole flow of a fish falls off as 1/r^2 and has no near field: two fish that come closer
than a body length (a = sqrt(I_f)) carry each other off at a speed that grows without bound as
they close. Such a pair leaves its school at up to 10^4-10^5 U and becomes a stray (shoal.framing's
strays_of). This counts the kicks in trajectories: per time unit (frames read one time unit
apart), a fish displaced by more than --threshold. Per run: the fish-time units seen, the kicks,
how many of them were pairs (two fish kicked in the same time unit, within 1 of each other
before it), the largest, and the strays of the last frame. Then the
rate of kicks per 10^6 fish-time units per (N, I_f, dt).

Usage: PYTHONPATH=build/python ejections.py [--threshold 10] RUN.h5 ...
"""
import argparse
import os

import numpy as np

from shoal import framing, io


def kicks(path, threshold):
    run = io.read_trajectory(path)
    t = run.time
    n_frames = len(t)
    stride = max(1, int(round(1.0 / (t[1] - t[0])))) if n_frames > 1 else 1
    x, y = run.read_frames(slice(None, None, stride), names=("x", "y"))
    d = np.hypot(np.diff(x, axis=0), np.diff(y, axis=0))
    frames, fish = np.nonzero(d > threshold)
    pairs = 0
    for k in np.unique(frames):
        who = fish[frames == k]
        if len(who) == 2 and np.hypot(*(np.array([x[k, who[0]] - x[k, who[1]],
                                                  y[k, who[0]] - y[k, who[1]]]))) < 1.0:
            pairs += 1
    return dict(run=path, N=run.N, If=float(run.run_parameter("I_f")),
                dt=float(run.run_parameter("dt")),
                fish_time=float(x.shape[1] * (len(x) - 1) * stride * (t[1] - t[0])),
                kicks=len(fish), events=len(np.unique(frames)), pairs=pairs,
                largest=float(d.max()) if d.size else 0.0,
                strays=int(framing.strays_of(x[-1], y[-1]).sum()))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--threshold", type=float, default=10.0)
    o = ap.parse_args()
    rows = [kicks(p, o.threshold) for p in o.runs]
    print(f"kicks: a displacement of more than {o.threshold:g} in one time unit")
    print()
    print("| run | N | I_f | dt | fish-time units | fish kicked | time units with kicks | "
          "of them pairs | largest kick | strays at the end |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        name = os.path.relpath(r["run"], os.path.commonpath([x["run"] for x in rows]))
        print(f"| {name} | {r['N']} | {r['If']:g} | {r['dt']:g} | {r['fish_time']:.3g} | "
              f"{r['kicks']} | {r['events']} | {r['pairs']} | {r['largest']:.3g} | {r['strays']} |")
    print()
    print("| N | I_f | dt | runs | fish-time units | kicked fish per 10^6 fish-time units |")
    print("|---|---|---|---|---|---|")
    for key in sorted({(r["N"], r["If"], r["dt"]) for r in rows}):
        g = [r for r in rows if (r["N"], r["If"], r["dt"]) == key]
        ft, k = sum(r["fish_time"] for r in g), sum(r["kicks"] for r in g)
        print(f"| {key[0]} | {key[1]:g} | {key[2]:g} | {len(g)} | {ft:.3g} | {k / ft * 1e6:.3g} "
              f"({k} fish) |")


if __name__ == "__main__":
    main()
