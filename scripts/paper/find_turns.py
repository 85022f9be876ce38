#!/usr/bin/python3
"""Free turns in a run: windows in which a cohesive, polarized school changes its heading.

The school's heading phi(t) is the angle of sum_i p_i. A turn is a time t where phi changes by
more than --angle (degrees) between t - w and t + w (w = --half-width), the school stays
polarized before and after it (P > --min-p at both ends), and the largest set of fish connected
by pairs closer than --cut holds all but --max-stray of them at t (one school, not a split). Of
the turns within 2w of each other only the sharpest is kept. Prints one window per line as
`T0:T1`, ready for `shoal analyze --turn T0:T1`, with the angle turned and P; windows that start
before --from are left out (the transient).

Usage: PYTHONPATH=build/python find_turns.py [--from 200] [--half-width 2.5] [--angle 45] RUN.h5
"""
import argparse
import sys

import numpy as np

from correlation_readings import body  # the largest set of fish connected by pairs < cut
from shoal import io


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--from", dest="t0", type=float, default=200.0)
    ap.add_argument("--half-width", type=float, default=2.5)
    ap.add_argument("--angle", type=float, default=45.0)
    ap.add_argument("--min-p", type=float, default=0.9)
    ap.add_argument("--cut", type=float, default=2.0)
    ap.add_argument("--max-stray", type=float, default=0.05, help="fraction of the fish")
    o = ap.parse_args()
    run = io.read_trajectory(o.run)
    t, n = run.time, run.N
    sx = np.empty(len(t))
    sy = np.empty(len(t))
    for k, frame in enumerate(run.iter_frames()):
        sx[k], sy[k] = np.cos(frame.theta).sum(), np.sin(frame.theta).sum()
    phi = np.unwrap(np.arctan2(sy, sx))
    P = np.hypot(sx, sy) / n
    h = t[1] - t[0]
    w = max(1, int(round(o.half_width / h)))
    turned = np.full(len(t), 0.0)
    turned[w:-w] = np.degrees(np.abs(phi[2 * w:] - phi[:-2 * w]))
    candidates = [k for k in np.argsort(-turned)
                  if turned[k] > o.angle and t[k] - o.half_width >= o.t0
                  and P[k - w] > o.min_p and P[k + w] > o.min_p]
    kept = []
    for k in candidates:
        if any(abs(k - j) < 2 * w for j in kept):
            continue
        frame = run.frame(int(k))
        if len(body(frame.x, frame.y, o.cut)) < (1 - o.max_stray) * n:
            continue
        kept.append(k)
    for k in sorted(kept):
        print(f"{t[k] - o.half_width:g}:{t[k] + o.half_width:g}  turned {turned[k]:.0f} deg, "
              f"P {P[k - w]:.3f} -> {P[k]:.3f} -> {P[k + w]:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
