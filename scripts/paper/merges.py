#!/usr/bin/python3
"""The merges and splits of a school's clusters, from `shoal analyze`'s labels (Fig. 1C, Fig. 2F-G).

Between two analysed frames, a cluster of the later frame that gathers at least --min-part of the
fish (default 1 % of N) from each of two or more clusters of the earlier one is a merge; a cluster
of the earlier frame whose fish go, --min-part at least each, to two or more clusters of the later
one is a split. An event's size is the fish its parts hold together, as a fraction of N (the
paper's Fig. 1C shows "a massive merging event involving about 20 % of the fish").

Prints the largest events, the clusters per frame and the fish per cluster (Fig. 2F-G), and the
splitting/merging rate. --csv writes every event.

Usage: PYTHONPATH=build/python merges.py RUN.analysis.h5 [--min-part 0.01] [--top 10]
                                         [--csv EVENTS.csv]
"""
import argparse
import csv
import sys

import numpy as np

from shoal import io


def events(labels_before, labels_after, min_part):
    """(kind, parts) of every merge and split between two frames' labels; parts are fish counts."""
    keep = (labels_before >= 0) & (labels_after >= 0)
    pairs, counts = np.unique(np.stack([labels_before[keep], labels_after[keep]]), axis=1,
                              return_counts=True)
    found = []
    for kind, side in (("merge", 1), ("split", 0)):
        for c in np.unique(pairs[side]):
            parts = counts[(pairs[side] == c) & (counts >= min_part)]
            if len(parts) >= 2:
                found.append((kind, sorted(parts.tolist(), reverse=True)))
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("analysis")
    ap.add_argument("--min-part", type=float, default=0.01, help="fraction of N (default 0.01)")
    ap.add_argument("--top", type=int, default=10)
    ap.add_argument("--csv")
    o = ap.parse_args()
    try:
        a = io.read_analysis(o.analysis)
        labels = a.iter_labels()  # raises where the analysis has no clusters
        before = next(labels)
    except io.ShoalFileError as e:
        sys.exit(f"merges.py: {e}")
    times, counts, sizes, n = a.time, a.series["cluster_count"], a.table["size"], a.N
    min_part = max(2, int(np.ceil(o.min_part * n)))
    rows = []
    for k, after in enumerate(labels, start=1):
        for kind, parts in events(before, after, min_part):
            rows.append(dict(kind=kind, t_before=times[k - 1], t_after=times[k],
                             fish=sum(parts), fraction=sum(parts) / n,
                             parts=" ".join(map(str, parts))))
        before = after
    span = times[-1] - times[0]
    print(f"{o.analysis}: N = {n}, {len(times)} frames analysed, t = {times[0]:g}-{times[-1]:g} "
          f"(every {np.median(np.diff(times)):g})")
    print(f"clusters per frame: mean {counts.mean():.2f}, median {np.median(counts):g}, "
          f"range {counts.min()}-{counts.max()}; fish per cluster: mean {sizes.mean():.0f}, "
          f"median {np.median(sizes):.0f}, largest {sizes.max()} "
          f"({len(sizes)} clusters over the frames)")
    for kind in ("merge", "split"):
        of = [r for r in rows if r["kind"] == kind]
        print(f"{kind}s of parts of at least {min_part} fish: {len(of)}, one per "
              f"{span / len(of) if of else float('nan'):.1f} time units; over 10 % of the fish: "
              f"{sum(r['fraction'] >= 0.1 for r in of)}")
        for r in sorted(of, key=lambda r: -int(r["parts"].split()[1]))[:o.top]:
            print(f"  t = {r['t_before']:g}-{r['t_after']:g}: {r['fish']} fish "
                  f"({100 * r['fraction']:.1f} %), parts {r['parts']}")
    if o.csv:
        with open(o.csv, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=["kind", "t_before", "t_after", "fish", "fraction",
                                               "parts"])
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
