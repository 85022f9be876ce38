#!/usr/bin/env python3
"""The performance tables, made from Google Benchmark's JSON as perf/run-benchmarks.sh keeps it.

A results folder (perf/results/DATE_COMMIT_MACHINE/) holds JSON files by part: t1.json and
t2.json (the direct flow kernel and whole steps at 1 and 2 OpenMP threads, Serial in t1), fmm.json
(the FMM and whole steps with it), analysis.json, delaunay.json, delaunay-t1.json and
delaunay-aged.json, order.json, fmm-leaf.json: Google Benchmark's; threads.json, memory.json,
movies.json, sweep-overhead.json, sweep-cost.json and fmm-accuracy.json: the scripts'
(perf/results.py: a context and records).
Each table is a header and rows of strings, made here only, for the script's output (markdown) and
for the documentation's tables alike. A table is read from the newest folder that holds its file.

    perf/tables.py [RESULTS_DIR]    print every table of the folder (default: the newest)
"""
import json
import math
import os
import re
import sys

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
SCHOOLS = {"0": "uniform disc", "1": "clustered"}


def measured_at(folder, part=None):
    """When the folder's PART.json (without part: the latest of its JSON files) was measured: its
    context's date (ISO 8601), "" where none says."""
    names = [f"{part}.json"] if part else [f for f in os.listdir(folder) if f.endswith(".json")]
    dates = [""]
    for name in names:
        try:
            with open(os.path.join(folder, name)) as f:
                dates.append(str(json.load(f).get("context", {}).get("date", "")))
        except (OSError, ValueError, AttributeError):
            pass
    return max(dates)


def newest(results=RESULTS, part=None):
    """The newest results folder: its name starts with its date (YYYY-MM-DD), and folders of one
    day are ordered by when their JSON was measured (the context's date), not by their commits'
    names; with part, the newest that holds PART.json (a folder of a few parts leaves the others'
    tables to older folders)."""
    folders = sorted((d for d in os.listdir(results)
                      if re.match(r"\d{4}-\d{2}-\d{2}_", d)
                      and os.path.isdir(os.path.join(results, d))),
                     key=lambda d: (d[:10], measured_at(os.path.join(results, d), part), d))
    if not folders:
        raise FileNotFoundError(f"no results folder (DATE_COMMIT_MACHINE) in {results}")
    if part is None:
        return os.path.join(results, folders[-1])
    holding = [d for d in folders if os.path.isfile(os.path.join(results, d, f"{part}.json"))]
    if not holding:
        raise FileNotFoundError(f"no results folder in {results} holds {part}.json: "
                                f"`{PARTS[part]}` makes it")
    return os.path.join(results, holding[-1])


def load(folder, part):
    path = os.path.join(folder, f"{part}.json")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path} is missing: `{PARTS.get(part, 'perf/run-benchmarks.sh')}` makes it")
    with open(path) as f:
        data = json.load(f)
    if ("benchmarks" not in data and "records" not in data) or "context" not in data:
        raise ValueError(f"{path}: neither Google Benchmark's JSON nor perf/results.py's "
                         "(no 'benchmarks' or 'records', or no 'context')")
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


def _sig(v, digits=3):
    """v to `digits` significant figures, without an exponent: 0.0862, 5.8, 69.7, 1,323."""
    if v == 0 or not math.isfinite(v):
        return f"{v:g}"
    decimals = max(0, digits - 1 - math.floor(math.log10(abs(v))))
    return f"{round(v, decimals):,.{decimals}f}"


def _fish(n):
    """A school's size as the page writes it: 10^4, 5×10^4, 1500."""
    e = len(str(n)) - 1
    lead, rest = divmod(n, 10 ** e)
    if rest or e < 3:
        return f"{n}"
    return f"10^{e}" if lead == 1 else f"{lead}×10^{e}"


def _args(b):
    """The benchmark's family and its arguments: ("delaunay_repair_aged", [100000, 3000, 500])."""
    kind, *args = _name(b).split("/")
    return kind, [int(a) for a in args if a.isdigit()]


def _delaunay(folder, part):
    return {_args(b)[1][0]: b for b in _median(load(folder, part)["benchmarks"])
            if _args(b)[0] == "delaunay_repair_vs_rebuild"}


def delaunay(folder):
    """The repair against the rebuild, the medians of 3 repetitions at 2 threads, and the speed-up
    at 1 thread (delaunay-t1.json)."""
    two, one = _delaunay(folder, "delaunay"), _delaunay(folder, "delaunay-t1")
    rows = [[_fish(n), _sig(b["rebuild_ms"]), _sig(b["repair_ms"]), f"{b['speedup']:.1f}×",
             f"{one[n]['speedup']:.1f}×" if n in one else "", _sig(b["flips_per_step"])]
            for n, b in sorted(two.items())]
    return ["N", "rebuild ms", "repair ms", "speed-up, 2 threads", "speed-up, 1 thread",
            "flips per step"], rows


def delaunay_aged(folder):
    """The aged repair (never rebuilt) against one rebuilt after every P repairs: ms per step of
    the last 1,000 steps (all, if fewer), rebuilds included."""
    rows = []
    for b in _median(load(folder, "delaunay-aged")["benchmarks"]):
        kind, (n, steps, every) = _args(b)
        change = 100 * (b["every_ms"] / b["never_ms"] - 1)
        rows.append((n, every, [_fish(n), f"{every:,}", f"{steps:,}", _sig(b["never_ms"]),
                                _sig(b["every_ms"]), f"{change:+.0f} %".replace("-", "−")]))
    return ["N", "P", "steps", "never (ms)", "every P (ms)", "change"], [r for *_, r in sorted(rows)]


def order(folder):
    """Whole steps with the FMM, the Delaunay after the flow, in index order and re-sorted into
    Morton order every S steps: ms per step and its parts."""
    rows = []
    for b in _median(load(folder, "order")["benchmarks"]):
        kind, (n, every) = _args(b)
        rows.append((n, every, [_fish(n), f"Morton, every {every}" if every else "index",
                                _sig(b["real_time"])] +
                     [_sig(b[k]) for k in ("delaunay_ms", "vision_ms", "flow_ms", "update_ms")] +
                     # a run of fewer steps than `every` (10^6 fish in 5 s) times no re-sort
                     [("" if not every else _sig(b["sort_ms"]) if b["sort_ms"] > 0 else "none timed")]))
    return ["N", "order", "step (ms)", "Delaunay (ms)", "vision (ms)", "flow (ms)", "update (ms)",
            "sort (ms)"], [r for *_, r in sorted(rows)]


def _scaling(folder, part):
    """perf/thread-scaling.sh's records by benchmark: {name: {threads: record}}."""
    by = {}
    for r in load(folder, part)["records"]:
        by.setdefault(_name(r), {})[r["threads"]] = r
    return by


def threads(folder):
    """Whole steps with the FMM at 1 and 2 threads (the medians of the rounds; the speed-ups the
    median of the rounds' own ratios), the Delaunay's share, its serial part and its work."""
    rows = []
    for name, t in _scaling(folder, "threads").items():
        one, two = t[1], t[2]
        n = _args({"name": name})[1][0]
        rows.append((n, [_fish(n), f"{two['rounds']}",
                         f"{_sig(one['real_time'])} → {_sig(two['real_time'])}",
                         f"{two['speedup']['real_time']:.2f}×",
                         f"{_sig(one['counters']['delaunay_ms'])} → {_sig(two['counters']['delaunay_ms'])}",
                         f"{two['speedup']['delaunay_ms']:.2f}×",
                         _sig(two["counters"]["dt_serial_ms"]), _sig(two["counters"]["dt_busy_ms"])]))
    return ["N", "rounds", "step, 1 → 2 threads (ms)", "speed-up", "Delaunay, 1 → 2 (ms)",
            "speed-up", "its serial part on 2 threads (ms)", "its work on 2 threads (thread-ms)"], \
        [r for _, r in sorted(rows)]


def projection(folder, cores=56, smallest=10000):
    """Amdahl from the 2-thread rows of the threads part, for a node of `cores` cores like these (a
    projection, not a measurement): the Delaunay its serial part plus its work / cores; the flow,
    vision, update and copies (1.7-1.9x on 2 threads here) their 2-thread time / (cores / 2); the sort
    the serial fraction its 1 -> 2 speed-up implies. T = 1000 is 10^5 steps."""
    rows = []
    for name, t in _scaling(folder, "threads").items():
        one, two, speedup = t[1]["counters"], t[2]["counters"], t[2]["speedup"]
        n = _args({"name": name})[1][0]
        if n < smallest:
            continue  # a step of under a millisecond on 2 threads: nothing to share
        delaunay = two["dt_serial_ms"] + two["dt_busy_ms"] / cores
        flow = two["flow_ms"] / (cores / 2)
        other = sum(two[k] for k in ("vision_ms", "update_ms", "copies_ms")) / (cores / 2)
        sort = None
        if one.get("sort_ms", 0) > 0 and speedup.get("sort_ms", 0) > 1:
            serial = min(1.0, 2 / speedup["sort_ms"] - 1)
            sort = one["sort_ms"] * (serial + (1 - serial) / cores)
        step = delaunay + flow + other + (sort or 0)
        minutes = step * 1e5 / 6e4
        rows.append((n, [_fish(n), _sig(step), _sig(delaunay), _sig(flow), _sig(other),
                         "" if sort is None else _sig(sort),
                         f"{minutes:.1f} min" if minutes < 120 else f"{minutes / 60:.1f} h"]))
    return ["N", "step (ms)", "Delaunay (ms)", "flow (ms)", "vision, update, copies (ms)",
            "sort (ms)", "T = 1000"], [r for _, r in sorted(rows)]


def memory(folder):
    """perf/bench_memory.cpp at 1 and 2 threads: its counter (each thread's work is fixed, so the
    counter, not the time, is the measure) and the median of the rounds' own ratios."""
    rows = []
    for name, t in _scaling(folder, "memory").items():
        kind, args = _args({"name": name})
        if kind == "memory_triad":
            what, counter, unit = f"streaming triad, 3 × {args[0]} MB", "GB_per_s", "GB/s"
        else:
            chains = f"{args[1]} chain{'s' if args[1] > 1 else ''} a thread"
            what = f"{args[0]} MB, {chains}" + (" (in cache: the control)" if args[0] <= 1 else "")
            counter, unit = "loads_per_us", "loads/µs"
        rows.append(((kind, args), [what, f"{_sig(t[1]['counters'][counter])} {unit}",
                                    f"{_sig(t[2]['counters'][counter])} {unit}",
                                    f"{t[2]['ratio'][counter]:.2f}×"]))
    return ["benchmark", "1 thread", "2 threads", "1 → 2 threads"], [r for _, r in sorted(rows)]


def movies(folder):
    rows = [[_fish(r["fish"]), f"{r['frames_per_s']:.1f}", f"{r['cpu_s_per_frame']:.3f}"]
            for r in sorted(load(folder, "movies")["records"], key=lambda r: r["fish"])]
    return ["fish", "frames/s", "CPU s per frame (renderers and ffmpeg)"], rows


def sweep_overhead(folder):
    """The sweep's own cost: RUNS runs and their analyses by `shoal sweep --jobs 1`, the same by a
    shell loop, their difference per run, the summary alone and a sweep with nothing left."""
    by = {r["what"]: r for r in load(folder, "sweep-overhead")["records"]}
    runs = by["sweep"]["runs"]
    per = {k: 1e3 * (by["sweep"][k] - by["loop"][k]) / runs for k in ("wall_s", "cpu_s")}
    rows = [[f"`shoal sweep --jobs 1 --threads-per-run 1`, {runs} runs", f"{by['sweep']['wall_s']:.2f}",
             f"{by['sweep']['cpu_s']:.2f}"],
            [f"a shell loop of `shoal run` and `shoal analyze`, {runs} runs", f"{by['loop']['wall_s']:.2f}",
             f"{by['loop']['cpu_s']:.2f}"],
            ["the sweep beside the loop, per run (ms)", f"{per['wall_s']:+.1f}", f"{per['cpu_s']:+.1f}"],
            [f"`--summary-only` over the {runs}", f"{by['summary']['wall_s']:.2f}", f"{by['summary']['cpu_s']:.2f}"],
            ["a sweep with nothing left to run", f"{by['nothing-left']['wall_s']:.2f}",
             f"{by['nothing-left']['cpu_s']:.2f}"]]
    return ["what", "wall s", "CPU s"], rows


def sweep_cost(folder):
    rows = [[f"`{r['run']}`", f"{r['N']:,}", f"{r['steps']:,}", f"{r['estimated_s']} s",
             f"{r['cpu_s']:.1f} s", f"{r['estimate_over_cpu']:.2f}"]
            for r in load(folder, "sweep-cost")["records"]]
    return ["run", "N", "steps", "estimated", "CPU it took", "estimate / CPU"], rows


def _exp(v):
    """v in two significant figures with a short exponent: 9.8e-7."""
    mantissa, exponent = f"{v:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def fmm_accuracy(folder):
    """The order each tolerance gets and, at it, the largest error of U and of w' over the sizes,
    relative to the size of each fish's terms, on each school (perf/fmm-accuracy.sh)."""
    by = {}
    for r in load(folder, "fmm-accuracy")["records"]:
        cell = by.setdefault((r["tolerance"], r["order"]), {}).setdefault(r["case"], [0.0, 0.0])
        cell[0], cell[1] = max(cell[0], r["err_U"]), max(cell[1], r["err_dw"])
    cases = ("disc", "clusters", "file")
    rows = [[f"`{tol:.0e}`".replace("e-0", "e-"), str(p),
             ", ".join(_exp(errors[c][0]) for c in cases if c in errors),
             ", ".join(_exp(errors[c][1]) for c in cases if c in errors)]
            for (tol, p), errors in sorted(by.items(), reverse=True)]
    return ["`--flow-tol`", "p", "U: disc, clusters, school", "w′: disc, clusters, school"], rows


def fmm_leaf(folder):
    """The FMM on a uniform disc at each order p and leaf size (flow_fmm_leaf, the fastest
    evaluation of each): per backend and N, for each p the fastest leaf and the time of the leaf
    that runs take (default_leaf, fmm_leaf_size_for) over the fastest's."""
    by = {}
    for b in _median(load(folder, "fmm-leaf")["benchmarks"]):
        kind, (n, p, leaf) = _args(b)
        space = re.search(r"<Kokkos::(\w+)>", kind).group(1)
        by.setdefault((space, n), {}).setdefault(p, {})[leaf] = b
    orders = sorted({p for cells in by.values() for p in cells})
    rows = []
    for (space, n), cells in sorted(by.items(), key=lambda kv: (kv[0][0] != "OpenMP", kv[0][1])):
        row = [space, _fish(n)]
        for p in orders:
            leaves = cells.get(p, {})
            if not leaves:
                row.append("")
                continue
            fastest = min(leaves, key=lambda leaf: leaves[leaf]["best_ms"])
            default = int(next(iter(leaves.values()))["default_leaf"])
            ratio = (f"{leaves[default]['best_ms'] / leaves[fastest]['best_ms']:.2f}"
                     if default in leaves else "")
            row.append(f"{fastest}: {ratio}")
        rows.append(row)
    return ["backend", "N"] + [f"p = {p}" for p in orders], rows


TABLES = {"flow-kernel": (flow_kernel, "t1"), "whole-step": (whole_step, "t1"),
          "fmm": (fmm, "fmm"), "fmm-tolerance": (fmm_tolerance, "fmm"),
          "fmm-step": (fmm_step, "fmm"), "overlap": (overlap, "fmm"),
          "analysis": (analysis, "analysis"),
          "delaunay": (delaunay, "delaunay"), "delaunay-aged": (delaunay_aged, "delaunay-aged"),
          "order": (order, "order"), "threads": (threads, "threads"),
          "threads-projection": (projection, "threads"), "memory": (memory, "memory"),
          "movies": (movies, "movies"), "sweep-overhead": (sweep_overhead, "sweep-overhead"),
          "sweep-cost": (sweep_cost, "sweep-cost"),
          "fmm-accuracy": (fmm_accuracy, "fmm-accuracy"), "fmm-leaf": (fmm_leaf, "fmm-leaf")}

# The command that makes each file (a missing one's error names it).
PARTS = {"t1": "perf/run-benchmarks.sh build core", "t2": "perf/run-benchmarks.sh build core",
         "fmm": "perf/run-benchmarks.sh build fmm", "analysis": "perf/run-benchmarks.sh build analysis",
         "delaunay": "perf/run-benchmarks.sh build delaunay",
         "delaunay-t1": "perf/run-benchmarks.sh build delaunay",
         "delaunay-aged": "perf/run-benchmarks.sh build delaunay",
         "order": "perf/run-benchmarks.sh build order",
         "threads": "perf/run-benchmarks.sh build threads",
         "memory": "perf/run-benchmarks.sh build memory",
         "movies": "perf/run-benchmarks.sh build movies",
         "sweep-overhead": "perf/run-benchmarks.sh build studies",
         "sweep-cost": "perf/run-benchmarks.sh build studies",
         "fmm-accuracy": "perf/run-benchmarks.sh build accuracy",
         "fmm-leaf": "perf/run-benchmarks.sh build leaf"}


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
    counts = m["threads"].replace(", ", " and ")  # perf/thread-scaling.sh's: "1, 2"
    threads = f"{counts} OpenMP thread{'' if counts == '1' else 's'}"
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
