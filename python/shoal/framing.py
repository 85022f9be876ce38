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
# dot. A compact, split or milling school has none. `shoal analyze` bins C(r) out to twice the
# same distance (correlation_reach in src/analysis/analyze.cpp): keep the two alike.
STRAY_FACTOR = 3.0


def strays_of(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Which fish are strays (above): a boolean mask."""
    n = len(x)
    kept = n - min(n, max(2, n // 100))
    if kept == 0:
        return np.zeros(n, dtype=bool)
    r = np.hypot(x - np.median(x), y - np.median(y))
    reach = max(float(np.partition(r, kept - 1)[kept - 1]), 1.0)
    return r > STRAY_FACTOR * reach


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


def arrows_of(frame: io.Frame):
    """(origins, vectors), one row per arrow: first the school's (at its centre of mass: ⟨v⟩,
    or the mean heading ⟨p⟩ without an analysis), then each arrowed cluster's (arrowed_clusters;
    at its centre: its mean velocity)."""
    if frame.velocity is not None:
        v = frame.velocity
    else:  # no analysis, so no flow: the mean heading <p>
        v = (float(np.mean(np.cos(frame.theta))), float(np.mean(np.sin(frame.theta))))
    origins = [[float(np.mean(frame.x)), float(np.mean(frame.y))]]
    vectors = [list(v)]
    c = frame.clusters
    if c is not None and frame.labels is not None:
        sizes = (c["size"] if "size" in c else
                 [np.count_nonzero(frame.labels == k) for k in c["label"]])
        rows = arrowed_clusters(sizes, len(frame.x))
        for k, speed, heading in zip(c["label"][rows], c["speed"][rows], c["heading"][rows]):
            members = frame.labels == k
            origins.append([np.mean(frame.x[members]), np.mean(frame.y[members])])
            vectors.append([speed * np.cos(heading), speed * np.sin(heading)])
    return np.array(origins, dtype=float), np.array(vectors, dtype=float)
