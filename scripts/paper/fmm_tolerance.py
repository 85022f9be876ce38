#!/usr/bin/python3
"""Which FMM tolerances are indistinguishable from the direct sum (studies/fmm-tolerance.toml).

Reads the study's summary.csv. For each N and each --flow-tol, pairs every FMM run with the
direct-sum run of the same seed and compares three per-run measures: P over the last 80 % of
the frames (polarization_mean_last80), the clusters a frame (clusters_mean) and the dominant
frequency of dP/dt (dominant_frequency_dPdt). The test is a paired sign-flip permutation test
of the mean difference (all 2^n sign patterns for n <= 16 pairs, else 20,000 drawn), two-sided;
a tolerance passes a measure where p >= 0.05. Beside p, the smallest mean difference the test
would detect with a power of 80 % at the 5 % level, 2.8 sd/sqrt(n) (sd of the paired
differences), says how sharp each "indistinguishable" is.

Prints a markdown table, a row per (N, tolerance, measure), and the loosest tolerance that
passes every measure at every N, as every finer one does.

Usage: PYTHONPATH=build/python fmm_tolerance.py STUDY_FOLDER/summary.csv
"""
import argparse
import itertools
from collections import defaultdict

import numpy as np

from shoal import io

MEASURES = {"P": "polarization_mean_last80", "clusters": "clusters_mean",
            "f(dP/dt)": "dominant_frequency_dPdt"}
ALPHA = 0.05


def sign_flip_p(d, rng):
    """Two-sided p of the mean of paired differences d under random signs."""
    d = np.asarray(d, dtype=float)
    observed = abs(d.mean())
    if len(d) <= 16:
        signs = np.array(list(itertools.product((-1, 1), repeat=len(d))))
    else:
        signs = rng.choice((-1, 1), size=(20000, len(d)))
    means = np.abs((signs * d).mean(axis=1))
    return float((means >= observed - 1e-15).mean())


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("summary", help="the study's summary.csv")
    args = parser.parse_args()
    s = io.read_study(args.summary)
    complete = s["status"] == "complete"
    runs = defaultdict(dict)  # (N, method, tol) -> seed -> row index
    for i in np.nonzero(complete)[0]:
        tol = float(s["flow-tol"][i]) if s["flow"][i] == "fmm" else 0.0
        runs[(int(s["N"][i]), str(s["flow"][i]), tol)][int(s["seed"][i])] = i
    rng = np.random.default_rng(1)
    print("| N | flow-tol | measure | pairs | direct (mean) | FMM − direct | p | detectable "
          "at 80 % | verdict |")
    print("|---|---|---|---|---|---|---|---|---|")
    passing = defaultdict(set)  # tol -> N where every measure passes
    sizes = sorted({k[0] for k in runs})
    for (N, method, tol) in sorted(runs):
        if method != "fmm":
            continue
        direct = runs.get((N, "direct", 0.0), {})
        seeds = sorted(set(runs[(N, method, tol)]) & set(direct))
        ok = len(seeds) >= 2
        for name, column in MEASURES.items():
            a = np.array([s[column][runs[(N, method, tol)][k]] for k in seeds], dtype=float)
            b = np.array([s[column][direct[k]] for k in seeds], dtype=float)
            keep = np.isfinite(a) & np.isfinite(b)
            d = a[keep] - b[keep]
            if len(d) < 2:
                print(f"| {N} | {tol:g} | {name} | {len(d)} | | | | | too few pairs |")
                ok = False
                continue
            p = sign_flip_p(d, rng)
            detectable = 2.8 * d.std(ddof=1) / np.sqrt(len(d))
            same = p >= ALPHA
            ok &= same
            print(f"| {N} | {tol:g} | {name} | {len(d)} | {b[keep].mean():.4g} | {d.mean():+.3g} | "
                  f"{p:.3f} | {detectable:.3g} | {'same' if same else 'differs'} |")
        if ok:
            passing[tol].add(N)
    # The loosest tolerance that passes at every N with every finer one (a finer tolerance that
    # fails leaves no looser one standing, whatever its own test says).
    tolerances = sorted({k[2] for k in runs if k[1] == "fmm"})
    every = []
    for tol in tolerances:
        if passing[tol] != set(sizes):
            break
        every.append(tol)
    if every:
        loosest = max(every)
        print(f"\nThe loosest tolerance indistinguishable from the direct sum at every N "
              f"({', '.join(map(str, sizes))}): {loosest:g}; with a margin of 100: "
              f"{loosest / 100:g}")
    else:
        print("\nNo tolerance is indistinguishable from the direct sum at every N.")


if __name__ == "__main__":
    main()
