"""The paper's figures, one function per figure.

Each function takes shoal's data (the objects of :mod:`shoal.io`, or a file name) and keyword-only
options, draws into the Axes it is given (``ax=``, or ``axes=`` for a figure of several panels)
or into a new figure, passes ``**kwargs`` on to the matplotlib call that draws the data, and
returns the Axes (the Figure for several panels). None of them shows or saves: compose, restyle
and save as you like (``shoal plot`` saves them).

Units are the model's (``docs/MODEL.md``): swimming speed U = 1 and attraction intensity 1 set the
units of length and time. Every figure names the run's parameters in a caption line (keyword
``caption``): the figure's caption on a figure the function makes, a line under the given Axes
where it is given ``ax``/``axes``, so that it draws in those Axes only.

What the figures share lives beside: the figures' plumbing and captions in :mod:`shoal.figure`,
the colours in :mod:`shoal.colours`, what a view holds (strays, box, arrows) in
:mod:`shoal.framing` and the drawing of a frame in :mod:`shoal.school`; their public names are
also shoal.plot's (``shoal.plot.strays_of``, ``shoal.plot.School``, ...).
"""
from __future__ import annotations

import math
import os
import textwrap

import matplotlib
import matplotlib.ticker
import numpy as np
from matplotlib.figure import Figure

from . import io
from .colours import (CLUSTER_ARROW, CLUSTER_COLORS, NOISE_COLOR, PLAIN_COLOR, SCHOOL_ARROW,
                      cluster_colors)
from .figure import (IMPORTED, LENGTH, RUN_PARAMETERS, TIME, caption, caption_of, new_figure,
                     new_panels, put_caption, units_of)
from .framing import (ARROW_FRACTION, MAX_CLUSTER_ARROWS, STRAY_FACTOR, arrowed_clusters,
                      arrows_of, framed, strays_of, typical_spacing, view_of)
from .school import School, smallest_marker

# The figures, and the names shoal.plot held before its framing, colours, captions and School
# had modules of their own (users' scripts and the tests use them as shoal.plot's).
__all__ = ["snapshot", "series", "clusters", "correlation", "turn", "study", "size_bins",
           "run_labels", "POLARIZATION", "PAPER_ORDER_FIT", "STUDY_PARAMETERS",
           "CLUSTER_ARROW", "CLUSTER_COLORS", "NOISE_COLOR", "PLAIN_COLOR", "SCHOOL_ARROW",
           "cluster_colors", "IMPORTED", "LENGTH", "RUN_PARAMETERS", "TIME", "caption",
           "units_of", "ARROW_FRACTION", "MAX_CLUSTER_ARROWS", "STRAY_FACTOR",
           "arrowed_clusters", "arrows_of", "framed", "strays_of", "typical_spacing", "view_of",
           "School", "smallest_marker"]


def _signed(v: float) -> str:
    return f"{'+' if v >= 0 else '−'} {abs(v):.3g}"


def _fit_line(ax, grid, slope, intercept, label):
    """A fitted line y = slope x + intercept over grid, in red (the figures' fits)."""
    return ax.plot(grid, slope * grid + intercept, color="tab:red", label=label)


def _analysis(source) -> io.Analysis:
    return source if isinstance(source, io.Analysis) else io.read_analysis(str(source))


def _trajectory(source) -> io.Trajectory:
    return source if isinstance(source, io.Trajectory) else io.read_trajectory(str(source))


# --- snapshot ------------------------------------------------------------------------------------

def _frame_of(source, analysis, time):
    """(Frame, caption) from a Frame, a Trajectory or a file name, and an optional analysis."""
    if isinstance(source, io.Frame):
        return source, None
    trajectory = _trajectory(source)
    if analysis is not None:
        analysis = _analysis(analysis)
        io.check_pair(trajectory, analysis)
    if time is None:
        index = int(analysis.index[-1]) if analysis is not None else trajectory.frame_count - 1
        if index < 0:
            raise io.ShoalFileError(f"'{trajectory.path}' has no complete frame")
    else:
        index = trajectory.index_at(time)
        if analysis is not None and index not in analysis.index:
            raise io.ShoalFileError(f"time {time:g} is a frame of '{trajectory.path}' that "
                                    f"'{analysis.path}' did not analyse")
    return io.analysis_frame(trajectory, analysis, index), caption(trajectory.attrs)


def snapshot(source, *, analysis=None, time=None, ax=None, max_markers=20000, marker_size=None,
             arrow_scale=None, all_fish=False, caption=None, **kwargs):
    """The school at one time: each fish a triangle along its heading, coloured by its cluster
    (noise grey), the school's mean velocity ⟨v⟩ (blue arrow, at the centre of mass) and each
    cluster's (green, at the cluster's centre), all to one scale (given in the legend).

    source: an io.Frame, an io.Trajectory or a trajectory file; analysis: its analysis (an
    io.Analysis or file) for the clusters and ⟨v⟩ (without it: no clusters, and the arrow is the
    mean heading ⟨p⟩); time: the frame (default: the last, or the last analysed). Beyond
    max_markers fish the school is drawn as a density image (see School). The view holds every
    fish but the strays (STRAY_FACTOR; all_fish: every fish), and the title says how many fish
    it leaves out. caption: the caption line (default: the run's parameters; False: none), the
    figure's on a new figure, under this Axes' x label where ax is given (the figure's own caption
    is left alone). kwargs go to the fish's PolyCollection (or image). Returns the Axes."""
    frame, text = _frame_of(source, analysis, time)
    own = ax is None
    school = School(None, max_markers=max_markers, marker_size=marker_size,
                    arrow_scale=arrow_scale, all_fish=all_fish, **kwargs)
    if ax is None:  # a figure of the view's shape
        _, _, hx, hy = school.view(frame)[0]
        ax = new_figure(6.4, 1.2 + 5.0 * float(np.clip(hy / hx, 0.5, 1.6))).add_subplot()
    school.attach(ax)
    school.draw(frame)
    put_caption(ax, text if caption is None else caption, own=own)
    return ax


# --- series --------------------------------------------------------------------------------------

def series(analysis, *, axes=None, caption=None, **kwargs) -> Figure:
    """P(t) and cos∠⟨v⟩(t) (the paper's Fig. 2D–E) and the number of clusters, over the analysed
    frames, in three panels sharing t. caption: the caption line (default: the run's
    parameters; False: none), the figure's on a new figure, under the last given Axes where axes
    are given. kwargs go to each plot. Returns the Figure."""
    a = _analysis(analysis)
    fig, panels = new_panels(axes, 3, 1, 6.4, 6.4, sharex=True)
    t, s = a.time, a.series
    rows = [("polarization", "P", (0, 1.02)), ("cos_orientation", "cos∠⟨v⟩", (-1.02, 1.02)),
            ("cluster_count", "clusters", None)]
    for ax, (name, label, limits) in zip(panels, rows):
        if name == "cluster_count" and not a.has_clusters:
            ax.text(0.5, 0.5, "no clusters (analysed with --no-clusters)", ha="center",
                    va="center", transform=ax.transAxes)
        else:
            options = dict(lw=1.2, marker="o" if len(t) <= 100 else None, ms=3)
            options.update(kwargs)
            if name == "cluster_count":
                options.setdefault("drawstyle", "steps-mid")
            ax.plot(t, s[name], **options)
        ax.set_ylabel(label)
        if limits:
            ax.set_ylim(*limits)
        ax.grid(alpha=0.3)
    panels[-1].set_xlabel(TIME)
    panels[0].set_title(f"polarization, orientation of ⟨v⟩ and clusters over {len(t)} frames")
    put_caption(panels[-1], caption_of(a) if caption is None else caption, own=axes is None)
    return fig


# --- clusters ------------------------------------------------------------------------------------

def size_bins(largest: int) -> np.ndarray:
    """Edges of logarithmic bins of cluster sizes 1..largest: 2^(k/2) rounded down (1, 2, 4, 5,
    8, 11, 16, 22, ...; about seven bins per factor of 10), a bin holding the sizes s with
    edge[i] <= s < edge[i + 1]."""
    edges = np.unique(np.floor(2.0 ** np.arange(0, math.log2(max(largest, 1) + 1) + 0.5, 0.5)))
    edges = edges[edges <= largest]
    return np.append(edges, largest + 1).astype(int)


def run_labels(analyses) -> list:
    """Names that tell the analyses' runs apart: the run parameters whose values differ (``N =
    30, seed 2``) where they tell every run apart, else the shortest ending of the files' paths
    that does, less the part all share (a sweep's ``N30_seed2`` for ``N30_seed2/run.analysis.h5``:
    every run of a sweep is ``run.h5``). One analysis: its run's file name."""
    analyses = list(analyses)
    if len(analyses) == 1:
        a = analyses[0]
        return [os.path.basename(str(a.attrs.get("source") or a.path))]
    values = [[a.run_parameter(key, None) for key, _ in RUN_PARAMETERS] for a in analyses]
    differ = [j for j in range(len(RUN_PARAMETERS)) if len({repr(v[j]) for v in values}) > 1
              and all(v[j] is not None for v in values)]
    if differ:
        names = [", ".join(f"seed {v[j]}" if RUN_PARAMETERS[j][0] == "seed" else
                           f"{RUN_PARAMETERS[j][1]} = {v[j]:g}" for j in differ) for v in values]
        if len(set(names)) == len(names):
            return names
    paths = [io.stem(os.path.normpath(os.path.abspath(str(a.path)))).split(os.sep)
             for a in analyses]
    common = 0  # trailing parts all paths share (run, or run.analysis)
    while common < min(len(p) for p in paths) - 1 and len({p[-1 - common] for p in paths}) == 1:
        common += 1
    for depth in range(1, max(len(p) for p in paths) + 1):
        names = [os.path.join(*(p[:len(p) - common][-depth:] or p[-1:])) for p in paths]
        if len(set(names)) == len(names):
            return names
    return [f"{os.path.join(*p[-2:])} #{i + 1}" for i, p in enumerate(paths)]  # the same file


def clusters(analyses, *, labels=None, axes=None, caption=None, **kwargs) -> Figure:
    """The distributions of the number of clusters per frame and of fish per cluster (the
    paper's Fig. 2F–G), one step line per analysis (several runs overlaid): the fraction of
    frames with k clusters, and the fraction of clusters with s fish, averaged over logarithmic
    bins of s (size_bins; the fraction of the bin's clusters divided by the number of sizes in
    it), on log scales; zeros between nonzero values are drawn on a dotted level marked 0 below
    the data (log scales have no 0). labels: one legend entry per analysis (default: run_labels,
    the parameters or folders that tell the runs apart). caption: the caption lines (default: the runs'
    parameters; False: none), the figure's on a new figure, under the right panel where axes are
    given. kwargs go to the step lines (``Axes.stairs``). Returns the Figure."""
    if isinstance(analyses, (str, io.Analysis)) or not hasattr(analyses, "__iter__"):
        analyses = [analyses]
    analyses = [_analysis(a) for a in analyses]
    for a in analyses:
        if not a.has_clusters:
            raise io.ShoalFileError(f"'{a.path}' has no clusters (analysed with --no-clusters)")
    labels = labels or run_labels(analyses)
    fig, (left, right) = new_panels(axes, 1, 2, 9.6, 4.4)
    colors = matplotlib.colormaps["tab10"].colors
    styles = ("-", "--", ":", "-.")  # runs whose lines coincide stay apart
    steps = {left: [], right: []}  # per panel: (values, edges, label) of each analysis
    for a, label in zip(analyses, labels):
        counts = a.count_distribution / max(a.count_distribution.sum(), 1)
        steps[left].append((counts, np.arange(len(counts) + 1) - 0.5,
                            f"{label} ({len(a.time)} frames)"))
        sizes = a.size_distribution
        edges = size_bins(len(sizes) - 1)
        per_bin = np.add.reduceat(sizes, edges[:-1]) / max(sizes.sum(), 1) / np.diff(edges)
        steps[right].append((per_bin, edges, f"{label} ({int(sizes.sum())} clusters)"))
    for ax, rows in steps.items():
        # A log scale has no 0: zeros within a line's range are drawn on a level of their own
        # below the data, marked 0, so that the step line stays one line.
        positive = [v[v > 0].min() for v, _, _ in rows if np.any(v > 0)]
        zero = min(positive) / 4 if positive else 1e-3
        for i, (values, edges, label) in enumerate(rows):
            options = dict(lw=1.8, baseline=None, color=colors[i % len(colors)],
                           ls=styles[i % len(styles)])
            options.update(kwargs)
            ax.stairs(_support(values, zero), edges, label=label, **options)
        if any(np.any(_support(v, zero) == zero) for v, _, _ in rows):
            ax.axhline(zero, color="0.6", lw=0.8, ls=":", zorder=0)
            ax.annotate("0", xy=(0, zero), xycoords=ax.get_yaxis_transform(), xytext=(-4, 0),
                        textcoords="offset points", ha="right", va="center", fontsize="small")
            ax.set_ylim(bottom=zero / 1.5)
    left.set_xlabel("clusters in a frame")
    left.set_ylabel("fraction of frames")
    left.set_yscale("log")
    left.xaxis.get_major_locator().set_params(integer=True)
    right.set_xlabel("fish in a cluster (logarithmic bins)")
    right.set_ylabel("fraction of clusters of s fish (mean over the bin)")
    if any(a.size_distribution.sum() > 0 for a in analyses):
        right.set_xscale("log")
        right.set_yscale("log")
    else:  # too few fish, or none together: nothing to scale
        for patch in list(right.patches):
            patch.remove()
        _say(right, "no cluster in any analysed frame")
    for ax in (left, right):
        ax.grid(alpha=0.3, which="both")
        if ax.patches:
            ax.legend(fontsize="small")
    left.set_title("number of clusters")
    right.set_title("cluster sizes")
    text = "\n".join(f"{label}: {caption_of(a)}" if len(analyses) > 1 else caption_of(a)
                     for a, label in zip(analyses[:4], labels)) + \
        (f"\nand {len(analyses) - 4} more" if len(analyses) > 4 else "")
    put_caption(right, text if caption is None else caption, own=axes is None)
    return fig


def _support(values, zero):
    """The values with NaN (nothing drawn) before the first nonzero and after the last, and the
    zeros between at the level `zero`."""
    values = np.asarray(values, dtype=float)
    nonzero = np.nonzero(values > 0)[0]
    out = np.full(len(values), np.nan)
    if len(nonzero):
        inside = values[nonzero[0]:nonzero[-1] + 1]
        out[nonzero[0]:nonzero[-1] + 1] = np.where(inside > 0, inside, zero)
    return out


# --- correlation ---------------------------------------------------------------------------------

def _say(ax, text, width=48):
    """An empty panel's reason, in its middle, in lines of at most width characters; no ticks
    (the panel has no data to scale)."""
    lines = [textwrap.fill(part, width) for part in text.split("\n")]
    ax.text(0.5, 0.5, "\n".join(lines), ha="center", va="center", transform=ax.transAxes,
            fontsize="small", color="0.25")
    ax.set_xticks([])
    ax.set_yticks([])


def _chosen_frames(a: io.Analysis, times, count=4):
    if times is not None:
        return [a.frame_at(t) for t in times]
    finite = np.nonzero(np.isfinite(a.series["xi"]))[0]
    pool = finite if len(finite) else np.arange(len(a.time))
    picks = np.unique(np.round(np.linspace(0, len(pool) - 1, min(count, len(pool)))).astype(int))
    return [int(pool[i]) for i in picks]


def correlation(analysis, *, times=None, axes=None, bins=20, caption=None, **kwargs) -> Figure:
    """The paper's Fig. 3C–G: C(r) of the velocity fluctuations at chosen frames (times; default
    four spread over the run) with ξ marked, the speed correlation likewise, ξ against the
    cluster's length L over the polarized clusters with the fit ξ = a L + b, and the joint density
    of (L, ξ) as a heat map (bins per axis). caption: the caption line (default: the run's
    parameters; False: none), the figure's on a new figure, under the last given Axes where axes
    are given. kwargs go to the C(r) lines. Returns the Figure."""
    a = _analysis(analysis)
    if a.correlation is None:
        raise io.ShoalFileError(f"'{a.path}' has no correlation (analysed with --no-correlation)")
    fig, (cv, cs, fit, joint) = new_panels(axes, 2, 2, 9.6, 8.0)
    r = a.correlation["r"]
    frames = _chosen_frames(a, times)
    colors = matplotlib.colormaps["viridis"](np.linspace(0, 0.85, len(frames)))
    for ax, what in ((cv, "velocity"), (cs, "speed")):
        c = np.asarray(a.correlation[what])
        ax.set_xlabel("r " + LENGTH)
        ax.set_ylabel(f"C(r), {what} fluctuations")
        ax.grid(alpha=0.3)
        # One fish has no pair: shoal analyze writes no bins (F x 0, or 0 x 0).
        if len(r) == 0 or c.ndim != 2 or c.shape[1] == 0 or c.shape[0] != len(a.time):
            _say(ax, f"too few fish for C(r) (N = {a.attrs.get('N', len(r))}): no pair")
            continue
        drawn = 0
        for k, color in zip(frames, colors):
            row = c[k]
            options = dict(color=color, lw=1.2, label=f"t = {a.time[k]:g}")
            options.update(kwargs)
            if not np.any(np.isfinite(row)):  # undefined at this frame: no line, a legend entry
                ax.plot([], [], ls="none", label=f"t = {a.time[k]:g}: undefined")
                continue
            ax.plot(r, row, **options)
            drawn += 1
            xi = a.series["xi"][k]
            if what == "velocity" and np.isfinite(xi):
                ax.plot([xi], [0.0], "o", color=color, ms=5)
        if drawn == 0:
            ax.clear()
            ax.set_xlabel("r " + LENGTH)
            ax.set_ylabel(f"C(r), {what} fluctuations")
            reason = a.dataset_attribute(f"correlation/{what}", "undefined_reason")
            times_text = ", ".join(f"{a.time[k]:g}" for k in frames)
            _say(ax, f"C(r) undefined (NaN) at t = {times_text}" +
                 (f":\n{reason}" if reason else ""))
            continue
        ax.axhline(0, color="0.5", lw=0.8)
        ax.legend(fontsize="small")
    cv.set_title("velocity correlation (dots: ξ)")
    cs.set_title("speed correlation")

    table = a.table or {}
    xi = table.get("xi", np.array([]))
    good = np.isfinite(xi)
    length, xi = table.get("group_length", np.array([]))[good], xi[good]
    if len(length):
        fit.scatter(length, xi, s=8, color="tab:blue", alpha=0.6, label="polarized clusters")
    else:
        _say(fit, "no polarized cluster")
    slope, intercept = a.attrs.get("xi_vs_L_slope"), a.attrs.get("xi_vs_L_intercept")
    if len(length) and slope is not None and np.isfinite(slope):
        grid = np.linspace(0, length.max() * 1.05, 50)
        r2 = a.attrs.get("xi_vs_L_r2", math.nan)
        _fit_line(fit, grid, slope, intercept,
                  f"ξ = {slope:.3g} L {_signed(intercept)}, R² = {r2:.3f}")
    fit.set_xlabel("L " + LENGTH)
    fit.set_ylabel("ξ " + LENGTH)
    fit.set_title("correlation length against cluster length")
    fit.grid(alpha=0.3)
    if len(length):
        fit.legend(fontsize="small")
    if len(length):
        *_, image = joint.hist2d(length, xi, bins=bins, cmap="magma_r", cmin=1)
        bar = fig.colorbar(image, ax=joint, label="clusters")
        bar.locator = matplotlib.ticker.MaxNLocator(integer=True)  # counts
        bar.update_ticks()
    else:
        _say(joint, "no polarized cluster")
    joint.set_xlabel("L " + LENGTH)
    joint.set_ylabel("ξ " + LENGTH)
    joint.set_title("joint density of (L, ξ)")
    put_caption(joint, caption_of(a) if caption is None else caption, own=axes is None)
    return fig


# --- turn ----------------------------------------------------------------------------------------

def turn(analysis, *, axes=None, caption=None, **kwargs) -> Figure:
    """Information transfer in a turn (the paper's Fig. 4): the curvature κ_i(t) of each fish
    and the delays τ_ij, fish sorted by rank; the turning time against rank; the distance
    d = sqrt(rank/ρ) against the turning time with the fitted information speed c. kwargs go to
    the scatter plots. caption: the caption line (default: the run's parameters; False: none),
    the figure's on a new figure, under the last given Axes where axes are given. Returns the
    Figure."""
    a = _analysis(analysis)
    if a.turn is None:
        raise io.ShoalFileError(f"'{a.path}' has no turn (analyse with --turn T0:T1)")
    tr = a.turn
    order = np.argsort(tr["rank"], kind="stable")
    fig, (kappa, tau, ranks, speed) = new_panels(axes, 2, 2, 10.4, 8.0)  # room for 2 colorbars
    t = tr["time"]
    curvature = tr["curvature"][order]
    limit = np.nanpercentile(np.abs(curvature), 99) or 1.0
    image = kappa.imshow(curvature, aspect="auto", origin="lower", cmap="RdBu_r",
                         vmin=-limit, vmax=limit, extent=(t[0], t[-1], 0.5, len(order) + 0.5),
                         interpolation="nearest")
    fig.colorbar(image, ax=kappa, label="κ (1/model length)")
    kappa.set_xlabel(TIME)
    kappa.set_ylabel("fish, by rank")
    kappa.set_title("curvature")
    delays = tr["tau"][np.ix_(order, order)]
    limit = np.nanmax(np.abs(delays)) or 1.0
    image = tau.imshow(delays, origin="lower", cmap="PuOr", vmin=-limit, vmax=limit,
                       extent=(0.5, len(order) + 0.5, 0.5, len(order) + 0.5),
                       interpolation="nearest")
    fig.colorbar(image, ax=tau, label="τ_ij (model time; < 0: i turns first)")
    tau.set_xlabel("fish j, by rank")
    tau.set_ylabel("fish i, by rank")
    tau.set_title("delays")
    options = dict(s=8, color="tab:blue")
    options.update(kwargs)
    ranks.scatter(tr["rank"], tr["turning_time"], **options)
    ranks.set_xlabel("rank")
    ranks.set_ylabel("turning time " + TIME)
    ranks.set_title("turning order")
    ranks.grid(alpha=0.3)
    speed.scatter(tr["turning_time"], tr["distance"], **options)
    c, d0 = a.attrs.get("information_speed"), a.attrs.get("information_speed_intercept")
    if c is not None and np.isfinite(c):
        grid = np.linspace(np.min(tr["turning_time"]), np.max(tr["turning_time"]), 50)
        r2 = a.attrs.get("information_speed_r2", math.nan)
        _fit_line(speed, grid, c, d0, f"d = c t {_signed(d0)}, c = {c:.3g}, R² = {r2:.3f}")
        speed.legend(fontsize="small")
    speed.set_xlabel("turning time " + TIME)
    speed.set_ylabel("d = sqrt(rank/ρ) " + LENGTH)
    speed.set_title("information speed")
    speed.grid(alpha=0.3)
    put_caption(speed, caption_of(a) if caption is None else caption, own=axes is None)
    return fig


# --- study ---------------------------------------------------------------------------------------

POLARIZATION = "polarization_mean_last80"
# The paper's Fig. S-IaIn C: 1/(1 - P) = 1.23 I_a/I_n + 3.23, R² = 0.964 (the line shoal sweep's
# table.md compares with).
PAPER_ORDER_FIT = (1.23, 3.23, 0.964)


def _most_common(rows) -> tuple:
    """The most frequent row of a list of tuples (ties: the first in sorted order)."""
    values, counts = np.unique(np.asarray(rows, dtype=float), axis=0, return_counts=True)
    return tuple(values[int(np.argmax(counts))])


def _fixed(names, values) -> str:
    return ", ".join(f"{n} = {v:g}" for n, v in zip(names, values))


def _means_by(x, y):
    """The distinct x and the mean and standard deviation of y at each."""
    keys = np.unique(x)
    return keys, np.array([y[x == k].mean() for k in keys]), np.array([y[x == k].std() for k in keys])


# The study's parameters (summary.csv's columns), their names and units on the axes.
STUDY_PARAMETERS = (("N", "N", "N (fish)"), ("Ia", "I_a", "I_a (1/√time)"),
                    ("In", "I_n", "I_n (1/√time)"), ("If", "I_f", "I_f (length³/time)"))


def _spread_scale(ax, values):
    """A log x axis where the values span a factor of 10 or more (symlog about 0 where one is 0)."""
    positive = values[values > 0]
    if len(positive) and positive.max() / positive.min() >= 10:
        if np.any(values == 0):
            ax.set_xscale("symlog", linthresh=positive.min(), linscale=0.5)
        elif len(positive) == len(values):
            ax.set_xscale("log")
        else:
            return
        distinct = np.unique(values)
        if len(distinct) <= 8:  # the study's values as ticks (a log axis labels only decades)
            ax.set_xticks(distinct, [f"{v:g}" for v in distinct])
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())


def study(summary, *, axes=None, caption=None, **kwargs) -> Figure:
    """A study's polarization (the paper's Figs. S-IaIn and Table S1), from the summary.csv of
    ``shoal sweep`` (columns ``run``, ``status``, the run options by config key ``N``, ``Ia``,
    ``In``, ``If``, ..., and the runs' summary values, P being ``polarization_mean_last80``, the
    mean over the last 80 % of a run), over its complete runs, one panel each:

    - 1/(1 − P) against I_a/I_n over the runs at the study's I_f (the I_f most runs have, as
      shoal sweep's fit), with the least-squares line and the paper's (dashed), where I_a/I_n
      takes two values or more there (or no parameter varies);
    - for each parameter of N, I_a, I_n, I_f that varies over the study (none for one that does
      not), P against it: a line per combination of the values of the other varied parameters
      that has two values or more of it (the mean over the seeds ± their standard deviation, and
      each run), and the runs of the combinations with one value as grey points (they are on the
      lines of the other panels).

    summary: the dict of io.read_study or a summary.csv. axes: as many Axes as panels (1 + the
    parameters that vary, less the first where it is left out). caption: the caption line
    (default: the runs complete and what P is; False: none), the figure's on a new figure, under
    the last given Axes where axes are given. kwargs go to the scatter plots of the runs. Returns
    the Figure."""
    table = summary if isinstance(summary, dict) else io.read_study(str(summary))
    # The file by its folder (the study's) and name, wherever the folder is.
    name = ("the study summary" if isinstance(summary, dict) else
            "'" + os.path.join(*os.path.normpath(os.path.abspath(str(summary))).split(os.sep)[-2:]) + "'")
    missing = [c for c in ("N", "Ia", "In", "If") if c not in table]
    if missing:
        raise io.ShoalFileError(f"{name} lacks the column(s) {', '.join(missing)}")
    if POLARIZATION not in table:  # shoal sweep adds the summary's columns once a run is complete
        raise io.ShoalFileError(f"{name} has no complete run with a polarization yet")
    try:
        columns = {c: np.asarray(table[c], dtype=float) for c in ("N", "Ia", "In", "If", POLARIZATION)}
    except ValueError:
        raise io.ShoalFileError(f"{name} has a value of N, Ia, In, If or {POLARIZATION} that is "
                                f"not a number") from None
    status = np.asarray(table["status"]).astype(str)
    done = (status == "complete") & np.isfinite(columns[POLARIZATION])
    if not np.any(done):
        raise io.ShoalFileError(f"{name} has no complete run with a polarization yet")
    values = {c: columns[c][done] for c in columns}
    p = values[POLARIZATION]
    ia, i_n, i_f = values["Ia"], values["In"], values["If"]
    base_f = _most_common([(v,) for v in i_f])[0]
    at_f = (i_f == base_f) & (i_n > 0) & (p < 1)
    x, y = ia[at_f] / i_n[at_f], 1.0 / (1.0 - p[at_f])
    varied = [row for row in STUDY_PARAMETERS if len(np.unique(values[row[0]])) > 1]
    with_ratio = len(np.unique(x)) >= 2 or not varied
    count = int(with_ratio) + len(varied)
    cols = min(count, 3)
    rows = -(-count // cols)
    fig, panels = new_panels(axes, rows, cols, 4.6 * cols, 4.4 * rows)
    if axes is None:  # the grid's cells past the last panel
        for extra in panels[count:]:
            fig.delaxes(extra)
    elif len(panels) != count:
        raise ValueError(f"axes: {count} Axes needed, {len(panels)} given")
    panels = panels[:count]
    options = dict(s=14, alpha=0.5, zorder=3)
    options.update(kwargs)

    if with_ratio:
        ratio = panels[0]
        ratio.scatter(x, y, label=f"runs ({len(x)})", **{**options, "color": "tab:blue",
                                                          "alpha": options.get("alpha", 1.0)})
        grid = np.linspace(0, (x.max() if len(x) else 1) * 1.05, 50)
        if len(np.unique(x)) >= 2:
            slope, intercept = np.polyfit(x, y, 1)
            r2 = 1 - np.sum((y - (slope * x + intercept)) ** 2) / np.sum((y - y.mean()) ** 2)
            _fit_line(ratio, grid, slope, intercept,
                      f"fit: {slope:.3g} I_a/I_n {_signed(intercept)}, R² = {r2:.3f}")
        a_, b_, r2_ = PAPER_ORDER_FIT
        ratio.plot(grid, a_ * grid + b_, color="0.4", ls="--", lw=1,
                   label=f"paper: {a_:g} I_a/I_n + {b_:g}, R² = {r2_:g}")
        ratio.set_xlabel("I_a / I_n (1/√time)")
        ratio.set_ylabel("1 / (1 − P)")
        ratio.set_title(f"1/(1 − P) against I_a/I_n, at I_f = {base_f:g}", fontsize="medium")
        ratio.legend(fontsize="small")
        ratio.grid(alpha=0.3)

    for ax, (key, label, axis) in zip(panels[int(with_ratio):], varied):
        others = [row for row in varied if row[0] != key]
        combos = (np.unique(np.column_stack([values[o[0]] for o in others]), axis=0)
                  if others else np.zeros((1, 0)))
        lines = []
        lone = np.zeros(len(p), dtype=bool)
        for combo in combos:
            these = np.ones(len(p), dtype=bool)
            for (o, _, _), v in zip(others, combo):
                these &= values[o] == v
            if len(np.unique(values[key][these])) < 2:
                lone |= these
            else:
                lines.append((combo, these))
        colors = (matplotlib.colormaps["tab10"].colors if len(lines) <= 10 else
                  matplotlib.colormaps["viridis"](np.linspace(0, 0.9, len(lines))))
        for (combo, these), color in zip(lines, colors):
            keys, mean, std = _means_by(values[key][these], p[these])
            ax.scatter(values[key][these], p[these], **{"color": color, **options})
            ax.errorbar(keys, mean, yerr=std, color=color, lw=1.2, marker="o", ms=4, capsize=3,
                        zorder=4, label=_fixed([o[1] for o in others], combo) if others
                        else "mean ± s.d. over seeds")
        if lone.any():
            ax.scatter(values[key][lone], p[lone], color="0.6", s=options["s"], zorder=2,
                       label=f"runs on no line ({int(lone.sum())}: one {label} at their "
                             f"{', '.join(o[1] for o in others)})")
        _spread_scale(ax, values[key])
        ax.set_xlabel(axis)
        ax.set_ylabel("P (mean over the last 80 %)")
        per = f"; a line per {', '.join(o[1] for o in others)}" if others else ""
        ax.set_title(f"P against {label}{per}", fontsize="medium")
        if lines or lone.any():
            ax.legend(fontsize="x-small" if len(lines) > 6 else "small",
                      ncol=2 if len(lines) > 8 else 1)
        ax.grid(alpha=0.3)
    fixed = [f"{row[1]} = {values[row[0]][0]:g}" for row in STUDY_PARAMETERS if row not in varied]
    text = (f"{name}: {int(done.sum())} of {len(status)} runs complete" +
            (f" ({', '.join(fixed)} in all)" if fixed else "") +
            "; P: the mean polarization over the last 80 % of each run; model units: U = 1, "
            "attraction 1")
    put_caption(panels[-1], text if caption is None else caption, own=axes is None)
    return fig
