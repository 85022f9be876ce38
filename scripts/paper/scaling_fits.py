#!/usr/bin/python3
"""P against I_a, 1/I_n and I_a/I_n, and the Voronoi-neighbour distance (the paper's Fig. S8A-D).

Reads the `summary.csv` of sweeps (`shoal sweep ... --gather`), keeps the complete runs with
I_f = 0.01 at the five (I_a, I_n) of Fig. S8, leaves out the mills (mean P below 0.5, said on
stderr), and fits by least squares, at each N and over all N pooled as the figure's caption says:
  A. 1/(1 - P) against I_a at I_n = 0.5 (the paper: 3.11 I_a - 1.61, R^2 0.98);
  B. 1/(1 - P) against 1/I_n at I_a = 9 (9.99 / I_n + 5.49, R^2 0.98);
  C. 1/(1 - P) against I_a/I_n, all five (1.23 I_a/I_n + 3.23, R^2 0.964);
  D. the mean Voronoi-neighbour distance against I_a/I_n (the paper gives no fit; the mean over
     every fish, so a few far stragglers lift it).
P is `polarization_mean_last80` (the mean over the last 80 % of the analysed frames), the VND
`vnd_mean`. Prints markdown tables (the means per set, the fits); --png draws the four panels.

Usage: scaling_fits.py [--png OUT.png] SUMMARY.csv ...
"""
import argparse
import csv
import sys

import numpy as np

from correlation_readings import fit as line_fit  # y = a x + b: a, b, R^2, count

PAIRS = [(9, 0.5), (9, 0.3), (9, 0.7), (5, 0.5), (7, 0.5)]
PAPER = {"A": (3.11, -1.61, 0.98), "B": (9.99, 5.49, 0.98), "C": (1.23, 3.23, 0.964)}


def read(paths):
    runs = []
    for path in paths:
        with open(path, newline="") as fh:
            for r in csv.DictReader(fh):
                if r["status"] != "complete" or float(r["If"]) != 0.01:
                    continue
                pair = (float(r["Ia"]), float(r["In"]))
                if pair not in PAIRS:
                    continue
                p = float(r["polarization_mean_last80"])
                if p < 0.5:
                    print(f"scaling_fits.py: left out {path}: {r['run']} (I_a, I_n) = {pair}, "
                          f"mean P {p:.3f}: a mill or a broken school", file=sys.stderr)
                    continue
                runs.append(dict(N=int(r["N"]), Ia=pair[0], In=pair[1], P=p,
                                 vnd=float(r["vnd_mean"])))
    return runs


def fit(x, y):
    """correlation_readings.fit's y = a x + b over the finite points, with the standard error of
    a: (a, b, R^2, se), NaN with fewer than 3 points."""
    a, b, r2, count = line_fit(x, y)
    if count < 3:
        return np.nan, np.nan, np.nan, np.nan
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    residual = y - (a * x + b)
    sxx = (x - x.mean()) @ (x - x.mean())
    se = np.sqrt(residual @ residual / (count - 2) / sxx) if sxx > 0 else np.nan
    return a, b, r2, se


def panels(runs):
    """Per panel: its points (x, y, N) among the runs."""
    inv = lambda r: 1 / (1 - r["P"])
    return {
        "A": [(r["Ia"], inv(r), r["N"]) for r in runs if r["In"] == 0.5],
        "B": [(1 / r["In"], inv(r), r["N"]) for r in runs if r["Ia"] == 9],
        "C": [(r["Ia"] / r["In"], inv(r), r["N"]) for r in runs],
        "D": [(r["Ia"] / r["In"], r["vnd"], r["N"]) for r in runs],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("summaries", nargs="+")
    ap.add_argument("--png")
    o = ap.parse_args()
    runs = read(o.summaries)
    points = panels(runs)
    sizes = sorted({r["N"] for r in runs})
    print("| N | (I_a, I_n) | runs | P | 1/(1 - P) | VND |")
    print("|---|---|---|---|---|---|")
    for n in sizes:
        for ia, i_n in PAIRS:
            g = [r for r in runs if r["N"] == n and (r["Ia"], r["In"]) == (ia, i_n)]
            if g:
                P = np.array([r["P"] for r in g])
                vnd = np.array([r["vnd"] for r in g])
                sd = lambda v: f" ± {v.std(ddof=1):.4f}" if len(v) > 1 else ""
                print(f"| {n} | ({ia:g}, {i_n:g}) | {len(g)} | {P.mean():.4f}{sd(P)} | "
                      f"{np.mean(1 / (1 - P)):.1f} | {vnd.mean():.3f}{sd(vnd)} |")
    print()
    print("| N | runs | A: 1/(1-P) vs I_a | B: vs 1/I_n | C: vs I_a/I_n | D: VND vs I_a/I_n |")
    print("|---|---|---|---|---|---|")
    for label, keep in [(str(n), [n]) for n in sizes] + [("all", sizes)]:
        cells = []
        for panel in "ABCD":
            pts = [p for p in points[panel] if p[2] in keep]
            a, b, r2, se = fit([p[0] for p in pts], [p[1] for p in pts])
            cells.append(f"({a:.3g} ± {se:.2g}) x {b:+.3g} (R² {r2:.2f}, {len(pts)})"
                         if np.isfinite(a)
                         else f"({len(pts)} points)")
        count = sum(r["N"] in keep for r in runs)
        print(f"| {label} | {count} | " + " | ".join(cells) + " |")
    print("| paper | | " + " | ".join(f"{a:.2f} x {b:+.2f} (R² {r2:.3g})"
                                      for a, b, r2 in PAPER.values()) + " | no fit |")
    if o.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 4, figsize=(15, 3.4))
        names = {"A": ("$I_a$ ($I_n$ = 0.5)", "1/(1 − P)"), "B": ("1/$I_n$ ($I_a$ = 9)", "1/(1 − P)"),
                 "C": ("$I_a/I_n$", "1/(1 − P)"), "D": ("$I_a/I_n$", "mean Voronoi-neighbour distance")}
        colours = plt.cm.viridis(np.linspace(0, 0.9, len(sizes)))
        for ax, panel in zip(axes, "ABCD"):
            pts = points[panel]
            for n, c in zip(sizes, colours):
                sel = [p for p in pts if p[2] == n]
                ax.plot([p[0] for p in sel], [p[1] for p in sel], "o", color=c, ms=4,
                        label=f"N = {n}")
            xs = np.linspace(min(p[0] for p in pts), max(p[0] for p in pts), 2)
            if panel in PAPER:
                a, b, _ = PAPER[panel]
                ax.plot(xs, a * xs + b, "k--", lw=1, label="paper")
            a, b, _, _ = fit([p[0] for p in pts if p[2] == 100],
                             [p[1] for p in pts if p[2] == 100])
            if np.isfinite(a):
                ax.plot(xs, a * xs + b, "-", color=colours[0], lw=1, label="shoal, N = 100")
            ax.set_xlabel(names[panel][0])
            ax.set_ylabel(names[panel][1])
            ax.set_title(f"Fig. S8{panel}")
        vnd = [p[1] for p in points["D"]]
        if max(vnd) > 5 * min(vnd):  # a few far stragglers lift the mean of a school above 1
            axes[3].set_yscale("log")
        axes[3].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1))
        lines = [h for h in axes[2].get_lines() if not h.get_label().startswith("N =")]
        axes[2].legend(lines, [h.get_label() for h in lines], fontsize=7, loc="lower right")
        fig.tight_layout()
        fig.savefig(o.png, dpi=90)


if __name__ == "__main__":
    main()
