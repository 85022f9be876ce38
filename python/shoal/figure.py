"""The plumbing every figure of shoal shares (shoal.plot's and shoal.movie's): a new Figure
without pyplot, a grid of panels or the Axes the caller gave, the axes' unit labels, and the
caption line that names a run's parameters and units."""
from __future__ import annotations

import os

import numpy as np
from matplotlib.figure import Figure

from . import io

LENGTH = "(model units)"
TIME = "t (model units)"
# The run's parameters a caption names and run_labels tells runs apart by: (attribute, name).
RUN_PARAMETERS = (("N", "N"), ("I_a", "I_a"), ("I_n", "I_n"), ("I_f", "I_f"), ("gamma", "γ"),
                  ("dt", "dt"), ("seed", "seed"))


def new_figure(width=6.4, height=4.8) -> Figure:
    """A Figure of width x height inches with the constrained layout."""
    # Not pyplot: a Figure of its own needs no GUI backend and is never shown by accident.
    return Figure(figsize=(width, height), layout="constrained")


def new_panels(axes, rows, cols, width, height, **subplot_kw):
    """(Figure, list of rows x cols Axes): the Axes given (axes, any shape, as many as the grid
    has: ValueError otherwise) and their figure, or a new figure of width x height inches."""
    if axes is not None:
        axes = np.asarray(axes, dtype=object).reshape(-1)
        if len(axes) != rows * cols:
            raise ValueError(f"axes: {rows * cols} Axes needed, {len(axes)} given")
        return axes[0].figure, list(axes)
    fig = new_figure(width, height)
    return fig, list(np.asarray(fig.subplots(rows, cols, **subplot_kw)).reshape(-1))


IMPORTED = "shoal import"  # the `source` attribute of shoal import's files (src/import)


def units_of(attrs: dict) -> str:
    """What the lengths and times of a trajectory are: the model's units for a run, and for an
    imported file (source "shoal import") the CSV's, as the file records them."""
    if attrs.get("source") != IMPORTED:
        return "model units: U = 1, attraction 1"
    csv = attrs.get("import_csv")
    parts = [f"imported from '{os.path.basename(str(csv))}'" if csv else "imported tracks"]
    unit, frame_time = attrs.get("import_length_unit"), attrs.get("import_frame_time")
    if unit is not None:
        parts.append(f"length 1 = {unit:g} CSV lengths")
    if frame_time is not None:
        parts.append(f"frames {frame_time:g} time units apart")
    return ", ".join(parts) + " (not the model's units)"


def caption(attrs: dict) -> str:
    """The run's parameters, as a caption line."""
    parts = []
    for key, name in RUN_PARAMETERS:
        if key == "dt" and attrs.get("source") == IMPORTED:
            continue  # an imported file's dt is its frame time, said by units_of
        if attrs.get(key) is not None:
            parts.append(f"{name} = {attrs[key]:g}" if key != "seed" else f"seed {attrs[key]}")
    return ", ".join(parts) + ("; " if parts else "") + units_of(attrs)


def caption_of(analysis: io.Analysis) -> str:
    """The caption line of an analysis: its run's file and parameters (caption)."""
    attrs = dict(analysis.run_attrs)
    attrs.update({k: analysis.attrs[k] for k in ("N",) if k in analysis.attrs})
    source = analysis.attrs.get("source")
    return (f"{source}: " if source else "") + caption(attrs)


def put_caption(ax, text, *, own: bool):
    """The caption line (text: None, False or "" draws none). On a figure the function made
    (own), the figure's caption (supxlabel); on Axes the caller gave, a line under the x label
    of ax, so that the caller's figure caption and other Axes stay as they are."""
    if not text:
        return None
    if own:
        return ax.figure.supxlabel(text, fontsize="x-small", color="0.3")
    # Placed from the x label's box at draw time; the layout engines count it (an Axes text).
    return ax.annotate(text, xy=(0.5, 0.0), xycoords=ax.xaxis.label, xytext=(0, -3),
                       textcoords="offset points", ha="center", va="top", fontsize="x-small",
                       color="0.3", annotation_clip=False)
