#!/usr/bin/python3
"""xi against L over the polarized frames of several runs (docs/PAPER.md, "xi against L").

Reads the per-frame CSVs of correlation_readings.py (--csv), one per group of runs (a grid of
studies/paper-xi.toml), and prints, for the school's body (the fish without its stragglers) and
the whole school, one row per run (frames, P, L, xi) and the fits xi = a L + b over one point per
run and over every frame, per group and pooled; with --figure, the body's xi against its L, one
point per run, beside the paper's line xi = 0.37 L - 0.84 (Fig. 3D).

Usage: xi_fit.py [--reading pU] [--figure OUT.png] [--markdown OUT.md] LABEL=READINGS.csv ...
"""
import argparse
import csv
import sys

import numpy as np

from correlation_readings import fit  # xi = a L + b over the finite points: a, b, R^2, count

PAPER = (0.37, -0.84)  # Fig. 3D: xi = 0.37 L - 0.84, R^2 = 0.83, polarized schools, N <= 1000


def read(path, reading):
    """Per run (in file order): N, its frames' P, L and xi of the body and of the school."""
    runs = {}
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            run = runs.setdefault(row["path"], {"N": int(row["N"]), "P": [], "L": [], "xi": [],
                                                "body_L": [], "body_xi": [], "body_n": []})
            run["P"].append(float(row["P"]))
            run["L"].append(float(row["L"]))
            run["xi"].append(float(row["xi_" + reading]))
            run["body_L"].append(float(row["body_L"]))
            run["body_xi"].append(float(row["body_xi_" + reading]))
            run["body_n"].append(float(row["body_n"]))
    return runs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("groups", nargs="+", metavar="LABEL=READINGS.csv")
    ap.add_argument("--reading", default="pU", help="the velocity's reading: pU, disp, disp10, ...")
    ap.add_argument("--figure")
    ap.add_argument("--markdown")
    o = ap.parse_args()
    groups = []
    for g in o.groups:
        label, sep, path = g.partition("=")
        if not sep:
            sys.exit(f"xi_fit.py: {g!r} is not LABEL=READINGS.csv")
        groups.append((label, read(path, o.reading)))

    lines = [f"ξ read with the velocity `{o.reading}`; frames with P > 0.9 from t = 200; the body "
             "is the largest set of fish connected by pairs closer than 2.", "",
             "| group | N | frames | P | L, school | ξ, school | fish in the body | L, body | ξ, body | ξ / L, body |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    fits, plotted = [], []
    pooled = {k: [] for k in ("runL", "runxi", "L", "xi", "wL", "wxi")}
    for label, runs in groups:
        runL, runxi, allL, allxi = [], [], [], []
        for run in sorted(runs.values(), key=lambda r: r["N"]):
            m = lambda key: float(np.nanmean(run[key]))
            lines.append(f"| {label} | {run['N']} | {len(run['P'])} | {m('P'):.3f} | {m('L'):.1f} | "
                         f"{m('xi'):.2f} | {m('body_n'):.0f} | {m('body_L'):.1f} | {m('body_xi'):.2f} | "
                         f"{m('body_xi') / m('body_L'):.2f} |")
            runL.append(m("body_L"))
            runxi.append(m("body_xi"))
            allL += run["body_L"]
            allxi += run["body_xi"]
            pooled["wL"].append(m("L"))
            pooled["wxi"].append(m("xi"))
        fits.append((label, fit(runL, runxi), fit(allL, allxi)))
        pooled["runL"] += runL
        pooled["runxi"] += runxi
        pooled["L"] += allL
        pooled["xi"] += allxi
        plotted.append((label, runL, runxi))
    fits.append(("pooled", fit(pooled["runL"], pooled["runxi"]), fit(pooled["L"], pooled["xi"])))
    whole = fit(pooled["wL"], pooled["wxi"])
    lines += ["", "Fits ξ = a L + b of the body (the paper: a = 0.37, b = −0.84, R² = 0.83):", "",
              "| group | a, one point per run | b | R² | runs | a, every frame | b | R² | frames |",
              "|---|---|---|---|---|---|---|---|---|"]
    for label, r, f in fits:
        lines.append(f"| {label} | {r[0]:.3f} | {r[1]:+.2f} | {r[2]:.2f} | {r[3]} | {f[0]:.3f} | "
                     f"{f[1]:+.2f} | {f[2]:.2f} | {f[3]} |")
    L, xi = np.asarray(pooled["runL"]), np.asarray(pooled["runxi"])
    ok = np.isfinite(L) & np.isfinite(xi)
    ratio = xi[ok] / L[ok]
    k = (xi[ok] * L[ok]).sum() / (L[ok] ** 2).sum()  # the proportional fit xi = k L
    lines += ["", f"The body's ξ / L over the {ok.sum()} runs: median {np.median(ratio):.3f}, "
              f"{np.percentile(ratio, 10):.3f}-{np.percentile(ratio, 90):.3f} (10th-90th percentile); "
              f"the proportional fit ξ = k L gives k = {k:.3f}; "
              f"the paper's line is {PAPER[0] * 10 + PAPER[1]:.2f} at L = 10 ({(PAPER[0] * 10 + PAPER[1]) / 10:.2f} L) "
              f"and {PAPER[0] * 20 + PAPER[1]:.2f} at L = 20 ({(PAPER[0] * 20 + PAPER[1]) / 20:.2f} L)."]
    lines += ["", f"The whole school (its L set by stragglers), pooled, one point per run: a = "
              f"{whole[0]:.3f}, b = {whole[1]:+.2f}, R² = {whole[2]:.2f} ({whole[3]} runs)."]
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if o.markdown:
        with open(o.markdown, "w") as fh:
            fh.write(text)

    if o.figure:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(5.2, 4.0), dpi=100)
        for label, runL, runxi in plotted:
            ax.plot(runL, runxi, "o", label=label, ms=5)
        top = max(pooled["runL"]) * 1.1
        Ls = np.linspace(0, top, 50)
        ax.plot(Ls, PAPER[0] * Ls + PAPER[1], "k--", lw=1, label="paper: 0.37 L − 0.84")
        a, b = fits[-1][1][:2]
        ax.plot(Ls, a * Ls + b, "k-", lw=1, label=f"shoal, pooled: {a:.2f} L {b:+.2f}")
        ax.plot(Ls, k * Ls, "k:", lw=1, label=f"shoal, proportional: {k:.2f} L")
        ax.set_xlabel("L, the school's body")
        ax.set_ylabel(f"ξ ({o.reading})")
        ax.set_xlim(0, top)
        ax.set_ylim(0, None)
        ax.legend(fontsize=7, loc="upper left")
        ax.set_title("ξ against L, one point per run, N = 100–1000", fontsize=9)
        fig.tight_layout()
        fig.savefig(o.figure)


if __name__ == "__main__":
    sys.exit(main())
