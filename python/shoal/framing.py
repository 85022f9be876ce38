"""What a view of the school holds, in numpy alone (no matplotlib): the strays it leaves out,
the box of the fish it frames, their typical spacing, and the arrows a frame draws (the school's
and its largest clusters'), whose tips the view holds too. shoal.plot's snapshot and shoal.movie
frame their views with these."""
from __future__ import annotations

import math

import numpy as np

from . import io

# Cluster arrows (arrows_of): the MAX_CLUSTER_ARROWS largest clusters of at least
# ARROW_FRACTION of the fish; 98 arrows over 5,000 fish hid the school.
MAX_CLUSTER_ARROWS = 20
ARROW_FRACTION = 0.01


# A stray is a fish farther from the school's median position than STRAY_FACTOR times the
# distance within which all but max(2, N/100) of the fish lie (its reach). Close encounters, where
# the dipole flow's 1/r² is large, fling pairs of fish far out: ten fish of the 50,000-fish run
# ended 2,000-23,000 away from a body 400 across, and a view that held them showed the school as a
# dot. A compact, split or milling school has none. The rule has one source, the compiled core's
# (analysis::strays_of, by which `shoal analyze` also bins C(r)); STRAY_FACTOR is its factor, as
# shoal._core.STRAY_FACTOR gives it (here without loading the core).
STRAY_FACTOR = 3.0


def strays_of(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Which fish are strays (above): a boolean mask, by the compiled core's rule."""
    from ._native import core
    return core().strays_of(x, y)


def framed(x: np.ndarray, y: np.ndarray, all_fish: bool = False) -> np.ndarray:
    """The fish a view is made to hold: all but the strays, or every fish (a boolean mask)."""
    return np.ones(len(x), dtype=bool) if all_fish else ~strays_of(x, y)


def view_of(x: np.ndarray, y: np.ndarray, margin: float = 0.06):
    """Centre and half-widths (x, y) of the bounding box of the fish, with a margin."""
    x0, x1, y0, y1 = float(np.min(x)), float(np.max(x)), float(np.min(y)), float(np.max(y))
    half = max(x1 - x0, y1 - y0, 2.0) * margin / 2
    return (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2 + half, (y1 - y0) / 2 + half


def typical_spacing(x: np.ndarray, y: np.ndarray, view) -> float:
    """The fish's mean spacing, from the area they occupy: the cells of a 64 x 64 grid over the
    view that hold a fish (clusters are denser than their bounding box)."""
    cx, cy, hx, hy = view
    cells = 64
    inside = (np.abs(x - cx) <= hx) & (np.abs(y - cy) <= hy)
    ix = np.clip(((x[inside] - cx + hx) / (2 * hx) * cells).astype(int), 0, cells - 1)
    iy = np.clip(((y[inside] - cy + hy) / (2 * hy) * cells).astype(int), 0, cells - 1)
    occupied = max(len(np.unique(iy * cells + ix)), 1)
    return math.sqrt(occupied * (2 * hx / cells) * (2 * hy / cells) / max(int(inside.sum()), 1))


def arrowed_clusters(sizes, n: int) -> np.ndarray:
    """The rows of a frame's cluster table that get an arrow: the clusters of at least
    ARROW_FRACTION of the n fish, the largest first, at most MAX_CLUSTER_ARROWS of them."""
    sizes = np.asarray(sizes)
    order = np.argsort(-sizes, kind="stable")
    order = order[sizes[order] >= ARROW_FRACTION * n]
    return np.sort(order[:MAX_CLUSTER_ARROWS])


def cluster_arrows(x: np.ndarray, y: np.ndarray, labels: np.ndarray, clusters: dict):
    """(origins, vectors) of a frame's arrowed clusters (arrowed_clusters), one row each: at the
    centre of the cluster's fish, its mean velocity (the table's speed and heading). clusters:
    the frame's rows of the cluster table (label, speed, heading; size, or counted from labels)."""
    sizes = (clusters["size"] if "size" in clusters else
             [np.count_nonzero(labels == k) for k in clusters["label"]])
    rows = arrowed_clusters(sizes, len(x))
    chosen = np.asarray(clusters["label"])[rows]
    shifted = np.asarray(labels).astype(np.int64) + 1  # noise (-1) to 0
    top = int(np.max(chosen, initial=-1)) + 2
    count = np.bincount(shifted, minlength=top)
    sum_x = np.bincount(shifted, weights=x, minlength=top)
    sum_y = np.bincount(shifted, weights=y, minlength=top)
    origins, vectors = [], []
    for k, speed, heading in zip(chosen, np.asarray(clusters["speed"])[rows],
                                 np.asarray(clusters["heading"])[rows]):
        origins.append([sum_x[k + 1] / count[k + 1], sum_y[k + 1] / count[k + 1]])
        vectors.append([speed * np.cos(heading), speed * np.sin(heading)])
    return (np.array(origins, dtype=float).reshape(-1, 2),
            np.array(vectors, dtype=float).reshape(-1, 2))


def arrows_of(frame: io.Frame):
    """(origins, vectors), one row per arrow: first the school's (at its centre of mass: ⟨v⟩,
    or the mean heading ⟨p⟩ without an analysis), then each arrowed cluster's (cluster_arrows)."""
    if frame.velocity is not None:
        v = frame.velocity
    else:  # no analysis, so no flow: the mean heading <p>
        v = (float(np.mean(np.cos(frame.theta))), float(np.mean(np.sin(frame.theta))))
    origins = np.array([[float(np.mean(frame.x)), float(np.mean(frame.y))]])
    vectors = np.array([list(v)], dtype=float)
    if frame.clusters is not None and frame.labels is not None:
        o, w = cluster_arrows(frame.x, frame.y, frame.labels, frame.clusters)
        origins, vectors = np.vstack([origins, o]), np.vstack([vectors, w])
    return origins, vectors
