#!/usr/bin/env python3
"""The performance tables, made from Google Benchmark's JSON as perf/run-benchmarks.sh keeps it.

A results folder (perf/results/DATE_COMMIT_MACHINE/) holds one JSON file per part: t1.json and
t2.json (the direct flow kernel and whole steps at 1 and 2 OpenMP threads, Serial in t1), fmm.json
(the FMM and whole steps with it) and analysis.json. Each table is a header and rows of strings,
made here only, for the script's output (markdown) and for the documentation's tables alike.

    perf/tables.py [RESULTS_DIR]    print every table of the folder (default: the newest)
"""
import json
import math
import os
import re
import sys

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
SCHOOLS = {"0": "uniform disc", "1": "clustered"}


def newest(results=RESULTS):
    """The newest results folder: its name starts with its date (YYYY-MM-DD)."""
    folders = sorted(d for d in os.listdir(results)
                     if re.match(r"\d{4}-\d{2}-\d{2}_", d) and os.path.isdir(os.path.join(results, d)))
    if not folders:
        raise FileNotFoundError(f"no results folder (DATE_COMMIT_MACHINE) in {results}")
    return os.path.join(results, folders[-1])


def load(folder, part):
    path = os.path.join(folder, f"{part}.json")
    with open(path) as f:
        data = json.load(f)
    if "benchmarks" not in data or "context" not in data:
        raise ValueError(f"{path}: not Google Benchmark's JSON (no 'benchmarks' or 'context')")
    return data


def _name(b):
    """The benchmark's name without Google Benchmark's suffixes (min_time, manual_time, ...); an
    aggregate's is its runs' (run_name: the name without _median, _mean, ...)."""
    return re.sub(r"/(min_time:[0-9.]+|manual_time|real_time|iterations:\d+|repeats:\d+)", "",
                  b.get("run_name", b["name"]))


def _median(benchmarks):
    """One entry per benchmark: the median where repetitions were run, else the run itself."""
    runs, medians = {}, {}
    for b in benchmarks:
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                medians[_name(b)] = b
        else:
            runs.setdefault(_name(b), b)
    return [medians.get(n, b) for n, b in runs.items()]


def _direct_rows(folder):
    rows = []
    for threads in (1, 2):
        for b in _median(load(folder, f"t{threads}")["benchmarks"]):
            m = re.match(r"(\w+)<Kokkos::(\w+)>/(\d+)$", _name(b))
            if not m:
                continue
            kind, space, n = m.groups()
            if space == "Serial" and threads == 2:
                continue  # Serial ignores the thread count
            rows.append((kind, space if space == "Serial" else f"OpenMP {threads}", int(n), b))
    return rows


def flow_kernel(folder):
    rows = [[space, f"{n}", f"{b['ns_per_pair']:.3f}"]
            for kind, space, n, b in _direct_rows(folder) if kind == "flow_kernel"]
    return ["flow kernel", "N", "ns per pair"], rows


def whole_step(folder):
    rows = [[space, f"{n}", f"{b['real_time']:.2f}", f"{b['delaunay_ms']:.2f}",
             f"{b['copies_ms']:.3f}", f"{b['vision_ms']:.2f}", f"{b['flow_ms']:.2f}",
             f"{b['update_ms']:.2f}", f"{b['output_ms_per_frame']:.2f}"]
            for kind, space, n, b in _direct_rows(folder) if kind == "whole_step"]
    return ["whole step", "N", "ms/step", "Delaunay", "copies", "vision", "flow", "update",
            "output/frame"], rows


def _fmm_benchmarks(folder):
    flows, steps = [], []
    for b in _median(load(folder, "fmm")["benchmarks"]):
        kind, *args = _name(b).split("/")
        if kind == "flow_fmm<Kokkos::OpenMP>":
            flows.append((int(args[0]), int(args[1]), args[2], b))
        elif kind == "whole_step_fmm<Kokkos::OpenMP>" and int(args[2]) == 0:
            steps.append((int(args[0]), int(args[1]), b))  # at the default tolerance
    return flows, steps


def fmm(folder):
    """The FMM at 10^3 to 10^6 fish: each school, each tolerance that its largest school has."""
    flows, _ = _fmm_benchmarks(folder)
    largest = max(n for n, d, s, b in flows)
    decades = sorted({d for n, d, s, b in flows if n == largest})
    rows = [[SCHOOLS[s], f"{n}", f"1e-{d}", f"{b['order']:.0f}", f"{b['real_time']:.1f}",
             f"{b['points_per_s'] / 1e6:.2f} M", f"{b['sort_ms']:.1f}", f"{b['tree_ms']:.1f}",
             f"{b['lists_ms']:.1f}", f"{b['up_ms']:.1f}", f"{b['m2l_ms']:.1f}",
             f"{b['down_ms']:.1f}", f"{b['eval_ms']:.1f}", f"{b['workspace_MB']:.0f}"]
            for s in sorted(SCHOOLS) for d in decades
            for n, dd, ss, b in sorted(flows) if ss == s and dd == d and n in (1000, 10000, 100000, 1000000)]
    return ["school", "N", "tolerance", "p", "ms", "points/s", "sort", "tree", "lists", "up",
            "M2L", "down", "L2P+P2P", "workspace MB"], rows


def fmm_tolerance(folder):
    """The FMM's cost against its tolerance on a uniform disc, every decade the folder has."""
    flows, _ = _fmm_benchmarks(folder)
    sizes = sorted({n for n, d, s, b in flows if s == "0"})
    by = {(n, d): b for n, d, s, b in flows if s == "0"}
    decades = sorted({d for n, d in by})
    rows = []
    for d in decades:
        cells = [f"1e-{d}", f"{next(b for (n, dd), b in by.items() if dd == d)['order']:.0f}"]
        cells += [f"{by[(n, d)]['real_time']:.2f}" if (n, d) in by else "" for n in sizes
                  if n in (10000, 100000)]
        rows.append(cells)
    return ["tolerance", "p", "ms at 10^4", "ms at 10^5"], rows


def fmm_step(folder):
    """Whole steps with the FMM at the default tolerance, overlap off, and the local log-log
    slope against the row above."""
    _, steps = _fmm_benchmarks(folder)
    parts = ("delaunay_ms", "vision_ms", "flow_ms", "update_ms")
    rows, last = [], None
    for n, overlap, b in sorted(steps):
        if overlap:
            continue
        row = [b["real_time"]] + [b[p] for p in parts]
        slope = ""
        if last:
            k = math.log(n / last[0])
            slope = ", ".join(f"{math.log(row[i] / last[1][i]) / k:.2f}" for i in (0, 1, 3))
        tolerance = f"{b['tolerance']:.0e}" if "tolerance" in b else ""
        rows.append([f"{n}", tolerance] + [f"{v:.2f}" for v in row] +
                    [f"{1e3 * row[0] / n:.2f}", slope])
        last = (n, row)
    return ["N", "tolerance", "ms/step", "Delaunay", "vision", "flow", "update", "µs per fish",
            "slope of step, Delaunay, flow"], rows


def overlap(folder):
    _, steps = _fmm_benchmarks(folder)
    off = {n: b for n, o, b in steps if not o}
    rows = [[f"{n}", f"{off[n]['real_time']:.1f}", f"{b['real_time']:.1f}",
             f"{b['real_time'] / off[n]['real_time']:.2f}"]
            for n, o, b in sorted(steps) if o and n in off]
    return ["N", "off ms/step", "on ms/step", "on/off"], rows


def analysis(folder):
    rows = []
    for b in _median(load(folder, "analysis")["benchmarks"]):
        kind, *size = _name(b).split("/")
        if kind.startswith("hdbscan"):
            rate = f"{b['points_per_s'] / 1e3:.0f} k points/s"
        elif kind == "correlation_frame":
            rate = f"{b['pairs_per_s'] / 1e6:.0f} M pairs/s"
        else:
            rate = f"{b['multiply_adds_per_s'] / 1e9:.2f} G multiply-adds/s"
        what = " × ".join(size) + (" fish × frames" if kind == "turn_delays" else " fish")
        unit = "s" if b["real_time"] >= 1000 and b.get("time_unit") == "ms" else b.get("time_unit", "ms")
        time = b["real_time"] / 1000 if unit == "s" else b["real_time"]
        rows.append([kind, what, f"{time:.3g} {unit}", rate])
    return ["analysis", "size", "time", "rate"], rows


TABLES = {"flow-kernel": (flow_kernel, "t1"), "whole-step": (whole_step, "t1"),
          "fmm": (fmm, "fmm"), "fmm-tolerance": (fmm_tolerance, "fmm"),
          "fmm-step": (fmm_step, "fmm"), "overlap": (overlap, "fmm"),
          "analysis": (analysis, "analysis")}


def machine(folder, part):
    """What made a part's figures: the machine, compiler, flags, Kokkos, threads, commit, date."""
    c = load(folder, part)["context"]
    return {"date": c.get("date", ""), "host": c.get("host_name", ""),
            "cpu": c.get("cpu", ""), "cores": c.get("num_cpus", ""),
            "mhz": c.get("mhz_per_cpu", ""), "compiler": c.get("compiler", ""),
            "flags": c.get("cxx_flags", ""), "kokkos": c.get("kokkos", ""),
            "threads": c.get("openmp_threads", ""), "commit": c.get("commit", ""),
            "command": c.get("command", ""), "shoal": c.get("shoal", "")}


def describe(folder, part):
    m = machine(folder, part)
    threads = f"{m['threads']} OpenMP thread{'' if m['threads'] == '1' else 's'}"
    return (f"Measured {m['date'][:10]} at commit {m['commit']} on {m['cpu']} ({m['cores']} cores), "
            f"{m['compiler']}, `{m['flags']}`, {m['kokkos']}, {threads}; remade by "
            f"`{m['command']}`.")


def markdown(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return "\n".join(lines + ["| " + " | ".join(r) + " |" for r in rows])


def main(argv):
    folder = argv[1] if len(argv) > 1 else newest()
    for name, (table, part) in TABLES.items():
        if not os.path.exists(os.path.join(folder, f"{part}.json")):
            continue
        print(f"## {name}\n\n{describe(folder, part)}\n\n{markdown(*table(folder))}\n")


if __name__ == "__main__":
    main(sys.argv)
