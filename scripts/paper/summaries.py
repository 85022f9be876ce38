#!/usr/bin/python3
"""Mean, spread and count of `shoal analyze` summary values, grouped by run parameters.

Reads RUN.summary.json files (and each one's trajectory for its parameters), groups them by
(N, I_a, I_n, I_f) and prints, per group and key: mean +- standard deviation (min-max) [runs].
Runs whose state is a mill (scripts/paper/mills.py) can be left out with --exclude-mills.

Usage: PYTHONPATH=build/python summaries.py [--keys polarization_mean_last80,speed_mean]
                                            [--exclude-mills] X.summary.json ...
"""
import argparse
import json
import os

import numpy as np

import mills
from shoal import io


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("summaries", nargs="+")
    ap.add_argument("--keys", default="polarization_mean_last80,speed_mean,clusters_mean,"
                    "nnd_mean,vnd_mean,density_mean,group_length_mean,xi_mean")
    ap.add_argument("--exclude-mills", action="store_true")
    o = ap.parse_args()
    keys = o.keys.split(",")
    groups = {}
    for path in o.summaries:
        s = json.load(open(path))
        run = os.path.join(os.path.dirname(path), os.path.basename(s["source"]))
        r = io.read_trajectory(run)
        key = (r.N,) + tuple(float(r.run_parameter(p)) for p in ("I_a", "I_n", "I_f"))
        if o.exclude_mills:
            c = mills.classify(run)
            if c is not None and c["state"] == "mill":
                continue
        groups.setdefault(key, []).append(s)
    for (n, ia, i_n, i_f), g in sorted(groups.items()):
        print(f"N {n} I_a {ia:g} I_n {i_n:g} I_f {i_f:g}: {len(g)} runs")
        for k in keys:
            v = np.array([s.get(k, np.nan) for s in g], dtype=float)
            v = v[np.isfinite(v)]
            if len(v):
                print(f"  {k}: {v.mean():.4g} +- {v.std(ddof=1) if len(v) > 1 else 0:.2g} "
                      f"({v.min():.4g}-{v.max():.4g}) [{len(v)}]")


if __name__ == "__main__":
    main()
