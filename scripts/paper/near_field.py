#!/usr/bin/python3
"""The near-field study (studies/near-field.toml): P against the flow's short-distance switch H.

Reads a study folder made by `shoal sweep studies/near-field.toml`: its summary.csv for each
complete run's parameters, P (polarization_mean_last80) and clusters a frame (clusters_mean), and
each run's trajectory for its state (mills.py: polarized, mill or other), its kicks (ejections.py:
a fish displaced by more than 10 in one time unit) and its strays in the last frame
(shoal.framing.strays_of, the rule of `shoal plot`). Groups the runs by their parameter set
(N, I_a, I_n, I_f, H, initial headings) and prints a markdown table: the runs, P's mean and
standard deviation over the seeds, clusters a frame, the states, kicked fish per 10^6 fish-time
units, strays. Then, at N = 100, (I_a, I_n) = (9, 0.5), which H keep P within the paper's
0.96 +- 0.005; and at each H the fit of 1/(1 - P) against I_a/I_n over the N = 100 sets (the
paper's Fig. S8C: 1.23 I_a/I_n + 3.23, R^2 0.964). --png draws P against H for each (N, I_a,
I_n, headings), the mills left out of the means and counted in the legend.

For the study's runs without flow (I_f = 0: studies/near-field-mills.toml) it also tabulates the
school's density against N under three definitions (Fig. S1B): N over the convex hull's area
(density_mean), N / (pi R_g^2) (density_gyration_mean) and the mean inverse area of the interior
fish's Voronoi cells (density_voronoi_mean), over the polarized runs, with each definition's
Spearman rank correlation with N across those runs.

Per run, the trajectory's numbers are kept in STUDY/near_field_runs.csv (remade where a run's
trajectory is newer), so that running it again as the study goes on reads only the new runs.

Usage: PYTHONPATH=build/python near_field.py [--png OUT.png] STUDY_FOLDER
"""
import argparse
import csv
import os
import sys
from collections import defaultdict

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from correlation_readings import fit as line_fit  # noqa: E402  y = a x + b: a, b, R^2, count
from ejections import kicks  # noqa: E402
from mills import classify  # noqa: E402

from shoal import io  # noqa: E402

PAPER_P_N100 = 0.96
PAPER_TOLERANCE = 0.005
PAPER_FIT = (1.23, 3.23, 0.964)
# Table S1's P at the study's sets (I_f = 0.01): a value or a range.
TABLE_S1 = {(100, 9, 0.5): (0.96, 0.96), (1000, 9, 0.5): (0.79, 0.79), (1000, 9, 0): (0.92, 0.98),
            (10000, 9, 0.5): (0.69, 0.69), (10000, 9, 0): (0.92, 0.98),
            # the table's range over N = 100-1000 (docs/PAPER.md, row 4)
            (1000, 5, 0.5): (0.83, 0.92), (1000, 7, 0.5): (0.87, 0.95)}
# A colour per (I_a, I_n), the same for a curve and its Table S1 range.
COLOURS = {(9, 0.5): "tab:blue", (9, 0): "tab:green", (9, 0.3): "tab:purple", (5, 0.5): "tab:orange",
           (7, 0.5): "tab:red"}
KEYS = ("N", "Ia", "In", "If", "flow-switch-distance", "initial-headings")
CACHED = ("state", "M", "kicks", "fish_time", "strays")
# The density's three definitions (shoal analyze's summary keys).
DENSITIES = {"density_mean": "N / hull area", "density_gyration_mean": "N / (pi R_g^2)",
             "density_voronoi_mean": "interior Voronoi cells"}


def trajectory_numbers(folder, run, cache):
    """The run's state, kicks and strays, from the cache where its trajectory is not newer."""
    path = os.path.join(folder, run, "run.h5")
    mtime = os.path.getmtime(path)
    kept = cache.get(run)
    if kept and float(kept["mtime"]) >= mtime:
        return {k: (kept[k] if k == "state" else float(kept[k])) for k in CACHED}
    state = classify(path)
    k = kicks(path, 10.0)
    numbers = dict(state=state["state"] if state else "unfinished", M=state["M"] if state else
                   np.nan, kicks=k["kicks"], fish_time=k["fish_time"], strays=k["strays"])
    cache[run] = dict(run=run, mtime=mtime, **numbers)
    return numbers


def read_runs(folder):
    columns = io.read_study(os.path.join(folder, "summary.csv"))
    rows = [{name: column[i] for name, column in columns.items()}
            for i in range(len(columns["run"]))]
    cache_path = os.path.join(folder, "near_field_runs.csv")
    cache = {}
    if os.path.exists(cache_path):
        with open(cache_path, newline="") as fh:
            cache = {r["run"]: r for r in csv.DictReader(fh)}
    runs = []
    for r in rows:
        if r.get("status") != "complete":
            continue
        numbers = trajectory_numbers(folder, r["run"], cache)
        runs.append(dict(key=tuple(_value(r[k]) for k in KEYS), seed=int(r["seed"]),
                         P=float(r["polarization_mean_last80"]),
                         clusters=float(r["clusters_mean"]),
                         **{d: float(r.get(d, np.nan)) for d in DENSITIES}, **numbers))
    with open(cache_path + ".tmp", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=("run", "mtime") + CACHED)
        w.writeheader()
        w.writerows(cache[k] for k in sorted(cache))
    os.replace(cache_path + ".tmp", cache_path)
    return runs


def _value(v):
    return str(v) if isinstance(v, (str, np.str_)) else float(v)


def groups_of(runs):
    groups = defaultdict(list)
    for r in runs:
        groups[r["key"]].append(r)
    return dict(sorted(groups.items(), key=lambda kv: tuple(str(x) for x in kv[0])))


def table(groups):
    lines = ["| N | I_a | I_n | H | headings | runs | P | sd | clusters | polarized / mill / other "
             "| kicked per 10^6 fish-time | strays |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for (N, Ia, In, If, H, headings), rs in groups.items():
        P = np.array([r["P"] for r in rs])
        states = [r["state"] for r in rs]
        fish_time = sum(r["fish_time"] for r in rs)
        rate = 1e6 * sum(r["kicks"] for r in rs) / fish_time if fish_time else np.nan
        lines.append(
            f"| {N:g} | {Ia:g} | {In:g} | {H:g} | {headings} | {len(rs)} | {P.mean():.3f} | "
            f"{P.std(ddof=1) if len(P) > 1 else 0:.3f} | "
            f"{np.mean([r['clusters'] for r in rs]):.2f} | {states.count('polarized')} / "
            f"{states.count('mill')} / {states.count('other')} | {rate:.0f} | "
            f"{np.mean([r['strays'] for r in rs]):.1f} |")
    return "\n".join(lines)


def verdicts(groups):
    out = []
    at_paper = {k[4]: rs for k, rs in groups.items()
                if k[0] == 100 and k[1] == 9 and k[2] == 0.5 and k[5] == "random"}
    if at_paper:
        out.append(f"N = 100, (9, 0.5): which H keep P within {PAPER_P_N100} +- "
                   f"{PAPER_TOLERANCE}")
        for H, rs in sorted(at_paper.items()):
            P = np.mean([r["P"] for r in rs])
            ok = abs(P - PAPER_P_N100) <= PAPER_TOLERANCE
            out.append(f"- H = {H:g}: P = {P:.4f} ({len(rs)} runs): {'keeps' if ok else 'misses'}")
    fits, mills = defaultdict(list), defaultdict(int)
    for k, rs in groups.items():
        if k[0] == 100 and k[2] > 0 and k[5] == "random":
            # The mills left out, as scripts/paper/scaling_fits.py leaves them: another state.
            fits[k[4]] += [(k[1] / k[2], 1 / (1 - r["P"])) for r in rs if r["state"] != "mill"]
            mills[k[4]] += sum(r["state"] == "mill" for r in rs)
    if fits:
        out.append("")
        out.append("| H | 1/(1 - P) = a I_a/I_n + b: a | b | R^2 | runs | sets | mills left out |")
        out.append("|---|---|---|---|---|---|---|")
        for H, points in sorted(fits.items()):
            x, y = np.array(points).T
            sets = len(np.unique(x))
            if sets < 2:
                continue
            a, b, r2, n = line_fit(x, y)
            out.append(f"| {H:g} | {a:.3f} | {b:.2f} | {r2:.3f} | {n} | {sets} | {mills[H]} |")
        out.append(f"| paper | {PAPER_FIT[0]} | {PAPER_FIT[1]} | {PAPER_FIT[2]} | | 5 | |")
    return "\n".join(out)


def densities(groups):
    """Without flow: each definition's mean and sd over the polarized runs of each N, and its
    Spearman rank correlation with N across those runs ("" where the study has no such runs)."""
    from scipy.stats import spearmanr
    by_n = defaultdict(list)
    for (N, Ia, In, If, H, headings), rs in groups.items():
        if If == 0:
            by_n[N] += [r for r in rs if r["state"] == "polarized"]
    if not by_n:
        return ""
    names = list(DENSITIES)
    lines = ["Without flow, the density against N (polarized runs; mean ± sd over the runs):", "",
             "| N | runs | " + " | ".join(DENSITIES[d] for d in names) + " |",
             "|---|---|" + "---|" * len(names)]
    for N, rs in sorted(by_n.items()):
        cells = []
        for d in names:
            v = np.array([r[d] for r in rs])
            cells.append(f"{v.mean():.1f} ± {v.std(ddof=1):.1f}" if len(v) > 1 else f"{v.mean():.1f}")
        lines.append(f"| {N:g} | {len(rs)} | " + " | ".join(cells) + " |")
    every = [r | {"N": N} for N, rs in by_n.items() for r in rs]
    if len(by_n) > 1:
        cells = []
        for d in names:
            rho, p = spearmanr([r["N"] for r in every], [r[d] for r in every])
            cells.append(f"ρ = {rho:+.2f} (p = {p:.2g})")
        lines.append(f"| Spearman with N | {len(every)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def draw(groups, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    curves, mills = defaultdict(list), defaultdict(int)
    for (N, Ia, In, If, H, headings), rs in groups.items():
        # A mill is another state (P ~ 0.2): drawn apart from the schools' mean, as a count.
        P = np.array([r["P"] for r in rs if r["state"] != "mill"])
        mills[(N, Ia, In, headings)] += sum(r["state"] == "mill" for r in rs)
        if len(P):
            curves[(N, Ia, In, headings)].append((H, P.mean(), P.std(ddof=1) if len(P) > 1 else 0))
    panels = sorted({k[0] for k in curves})
    fig, axes = plt.subplots(1, len(panels), figsize=(5.6 * len(panels), 5.4), squeeze=False)
    for ax, N in zip(axes[0], panels):
        right = max(h for k, points in curves.items() if k[0] == N for h, *_ in points)
        shown = sorted({(Ia, In) for (n, Ia, In, _) in curves if n == N})
        for (n, Ia, In, headings), points in sorted(curves.items(), key=lambda kv: str(kv[0])):
            if n != N:
                continue
            H, P, sd = np.array(sorted(points)).T
            m = mills[(n, Ia, In, headings)]
            ax.errorbar(H, P, yerr=sd, marker="o" if headings == "random" else "s", capsize=3,
                        linestyle="-" if headings == "random" else "--",
                        color=COLOURS.get((Ia, In)),
                        label=f"({Ia:g}, {In:g}), {headings}" +
                        (f" ({m} mill{'s' if m > 1 else ''} left out)" if m else ""))
        if N == 100:
            ax.axhspan(PAPER_P_N100 - PAPER_TOLERANCE, PAPER_P_N100 + PAPER_TOLERANCE,
                       color="0.85", label="paper, (9, 0.5): 0.96 ± 0.005")
        # Table S1's value (or range) for each (I_a, I_n) drawn here: a bar right of the curves.
        width = max(right, 0.01)
        bars = [(k, v) for k, v in sorted(TABLE_S1.items())
                if k[0] == N and N != 100 and (k[1], k[2]) in shown]
        for j, ((n, Ia, In), (low, high)) in enumerate(bars):
            x = right + width * (0.06 + 0.045 * j)
            ax.plot([x, x], [low - 0.005, high + 0.005], color=COLOURS.get((Ia, In)), lw=5,
                    alpha=0.45, solid_capstyle="butt",
                    label=f"Table S1, ({Ia:g}, {In:g}): {low:g}" + (f"-{high:g}" if high > low else ""))
        ax.set_xlabel("switch distance H")
        ax.set_ylabel("P (mean over the last 80 %)")
        ax.set_title(f"N = {N:g}")
        ax.legend(fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("study", help="the study's folder (summary.csv, a folder per run)")
    parser.add_argument("--png", help="draw P against H here")
    args = parser.parse_args()
    runs = read_runs(args.study)
    if not runs:
        sys.exit(f"near_field.py: no complete run in {args.study}")
    groups = groups_of(runs)
    print(table(groups))
    print()
    print(verdicts(groups))
    density_table = densities(groups)
    if density_table:
        print()
        print(density_table)
    if args.png:
        draw(groups, args.png)


if __name__ == "__main__":
    main()
