"""The drawing of one frame of a school in an Axes (School): the fish as triangles along their
headings (or a density image beyond max_markers), coloured by cluster, and the arrows to scale;
redrawable frame after frame, so that shoal.plot's snapshot draws one frame and shoal.movie every
frame with it."""
from __future__ import annotations

import math

import matplotlib.colors
import numpy as np
from matplotlib.collections import PolyCollection
from matplotlib.lines import Line2D
from matplotlib.path import Path
from matplotlib.transforms import Affine2D

from . import io
from .colours import CLUSTER_ARROW, NOISE_COLOR, PLAIN_COLOR, SCHOOL_ARROW, cluster_colors
from .figure import LENGTH
from .framing import ARROW_FRACTION, arrows_of, framed, typical_spacing, view_of


def smallest_marker(n: int) -> float:
    """The least size of a fish's triangle, in points: 10 up to 30 fish, down to 1.5 from 1,300
    on. The grid of typical_spacing sees a few fish far apart as dense (two fish drew two specks
    of under 4 points); a few fish leave room for large marks."""
    return float(np.clip(10.0 * math.sqrt(30.0 / max(n, 1)), 1.5, 10.0))


class School:
    """The fish of one frame in an Axes, redrawable frame after frame (the movie does so).

    Up to ``max_markers`` fish each is a triangle pointing along its heading, of a size in points
    that follows the fish per unit of the view; beyond that the fish become a density image
    (_draw_density: cells of k x k pixels, coloured by the cluster most of their fish belong to
    and more opaque where more fish are; a million triangles would be one blot, and slow)."""

    def __init__(self, ax, *, max_markers: int = 20000, marker_size: float | None = None,
                 arrow_scale: float | None = None, all_fish: bool = False, **kwargs):
        self.ax, self.max_markers, self.marker_size = ax, max_markers, marker_size
        self.all_fish = all_fish
        self.arrow_scale, self.kwargs = arrow_scale, kwargs
        self.fish = self.image = self.school_arrow = self.cluster_arrows = self._verts = None
        if ax is not None:
            self.attach(ax)

    def attach(self, ax):
        """Draw into ax from now on (a School made with ax=None computes views only)."""
        self.ax = ax
        ax.set_xlabel("x " + LENGTH)
        ax.set_ylabel("y " + LENGTH)

    def _triangles(self, theta: np.ndarray, size_pt: float) -> np.ndarray:
        # A triangle along +x, in points (scaled to pixels by the collection's transform).
        base = np.array([[1.0, 0.0], [-0.5, 0.38], [-0.5, -0.38]]) * (size_pt / 1.5)
        c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
        return np.stack([c * base[:, 0] - s * base[:, 1], s * base[:, 0] + c * base[:, 1]], axis=-1)

    def _axes_pixels(self):
        fig = self.ax.figure
        w, h = fig.get_size_inches() * fig.dpi
        pos = self.ax.get_position()
        return max(int(w * pos.width), 16), max(int(h * pos.height), 16)

    def view(self, frame: io.Frame):
        """(view, arrow scale) of a frame: the box of its fish (strays left out unless all_fish)
        widened to hold the arrows' tips, and the arrows' length per unit speed (arrow_scale, or
        0.2 of the fish box's half-width)."""
        held = framed(frame.x, frame.y, self.all_fish)
        view = view_of(frame.x[held], frame.y[held])
        scale = self.arrow_scale if self.arrow_scale is not None else 0.2 * max(view[2:])
        origins, vectors = arrows_of(frame)
        tips = origins + scale * vectors
        x = np.concatenate([[view[0] - view[2], view[0] + view[2]], tips[:, 0]])
        y = np.concatenate([[view[1] - view[3], view[1] + view[3]], tips[:, 1]])
        return view_of(x, y, margin=0.03), scale

    def draw(self, frame: io.Frame, view=None):
        """Draws the frame; view (cx, cy, hx, hy): the region shown (default: self.view)."""
        ax, n = self.ax, len(frame.x)
        if view is None:
            view, scale = self.view(frame)
        else:
            scale = self.arrow_scale if self.arrow_scale is not None else 0.2 * max(view[2:])
        cx, cy, hx, hy = view
        # Equal aspect: the Axes' box shrinks along the shorter side of the view.
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlim(cx - hx, cx + hx)
        ax.set_ylim(cy - hy, cy + hy)
        rgb = (cluster_colors(frame.labels, frame.x, frame.y) if frame.labels is not None
               else np.tile(matplotlib.colors.to_rgb(PLAIN_COLOR), (n, 1)))
        self.dense = n > self.max_markers
        if not self.dense:
            self._draw_markers(frame, rgb, view)
        else:
            self._draw_density(frame, rgb, (cx - hx, cx + hx, cy - hy, cy + hy))
        self._draw_arrows(frame, scale)
        p = float(np.hypot(np.mean(np.cos(frame.theta)), np.mean(np.sin(frame.theta))))
        title = f"t = {frame.time:g}, P = {p:.3f}" if math.isfinite(frame.time) else f"P = {p:.3f}"
        if frame.labels is not None:
            count = len(np.unique(frame.labels[frame.labels >= 0]))
            title += f", {count} cluster{'' if count == 1 else 's'}"
        outside = int(np.count_nonzero((np.abs(frame.x - cx) > hx) | (np.abs(frame.y - cy) > hy)))
        if outside:
            title += f"; {outside:,} fish outside the view"
        ax.set_title(title, pad=36)

    def _draw_markers(self, frame, rgb, view):
        ax = self.ax
        size = self.marker_size
        if size is None:  # 1.5 spacings of the fish, in points, within smallest_marker and 12
            points_per_unit = self._axes_pixels()[0] * 72.0 / ax.figure.dpi / (2 * max(view[2:]))
            spacing = typical_spacing(frame.x, frame.y, view) * points_per_unit
            size = float(np.clip(1.5 * spacing, smallest_marker(len(frame.x)), 12.0))
        verts = self._triangles(frame.theta, size)
        offsets = np.column_stack([frame.x, frame.y])
        if self.fish is None:
            options = dict(linewidths=0, zorder=2)
            options.update(self.kwargs)
            self.fish = PolyCollection([], offsets=offsets, offset_transform=ax.transData,
                                       facecolors=rgb, **options)
            self.fish.set_transform(Affine2D().scale(ax.figure.dpi / 72.0))
            ax.add_collection(self.fish)
        if self._verts is None or len(self._verts) != len(verts):
            # One Path per fish, each a view of one (n, 4, 2) array that every redraw fills in
            # place: building n Paths was most of a movie frame's drawing time at 10^4 fish.
            self._verts = np.zeros((len(verts), 4, 2))
            codes = np.array([Path.MOVETO, Path.LINETO, Path.LINETO, Path.CLOSEPOLY],
                             dtype=Path.code_type)
            self.fish._paths = [Path(v, codes) for v in self._verts]  # (set_paths: set_verts)
        self._verts[:, :3] = verts
        self._verts[:, 3] = verts[:, 0]
        self.fish.set_offsets(offsets)
        self.fish.set_facecolor(rgb)
        self.fish.stale = True

    def _draw_density(self, frame, rgb, extent):
        """The fish as an image of k x k-pixel cells, k such that a cell holds about four fish
        where the school is (one pixel where they are that dense): each cell has the colour of
        the cluster most of its fish belong to and is the more opaque the more fish it holds."""
        w, h = self._axes_pixels()
        x0, x1, y0, y1 = extent
        view = ((x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2, (y1 - y0) / 2)
        spacing_px = typical_spacing(frame.x, frame.y, view) * w / (x1 - x0)
        self.cell_pixels = k = max(1, int(math.ceil(2 * spacing_px)))
        w, h = max(w // k, 1), max(h // k, 1)
        ix = np.floor((frame.x - x0) / (x1 - x0) * w).astype(np.int64)
        iy = np.floor((frame.y - y0) / (y1 - y0) * h).astype(np.int64)
        inside = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
        cell = iy[inside] * w + ix[inside]
        count = np.bincount(cell, minlength=w * h).astype(float)
        image = np.zeros((w * h, 4))
        if frame.labels is None:
            image[cell, :3] = rgb[inside]
        else:  # per cell the most frequent label (ties: the smallest), and that fish's colour
            labels = frame.labels[inside].astype(np.int64)
            fish = np.nonzero(inside)[0]
            pairs, first, votes = np.unique(cell * (labels.max() + 2) + labels + 1,
                                            return_index=True, return_counts=True)
            cells = pairs // (labels.max() + 2)
            order = np.lexsort((-votes, cells))  # by cell, most votes first
            lead = np.ones(len(order), dtype=bool)
            lead[1:] = cells[order][1:] != cells[order][:-1]
            winners = order[lead]
            image[cells[winners], :3] = rgb[fish[first[winners]]]
        full = np.percentile(count[count > 0], 95) if np.any(count > 0) else 1.0
        image[:, 3] = np.where(count > 0, np.clip(0.25 + 0.75 * count / full, 0, 1), 0)
        image = image.reshape(h, w, 4)
        if self.image is None:
            options = dict(interpolation="nearest", zorder=2)
            options.update(self.kwargs)
            self.image = self.ax.imshow(image, extent=extent, origin="lower", **options)
        else:
            self.image.set_data(image)
            self.image.set_extent(extent)

    def _draw_arrows(self, frame, scale):
        """To scale: every arrow is its velocity times `scale` (length per unit speed)."""
        ax = self.ax
        origins, vectors = arrows_of(frame)
        (cx, cy), v = origins[0], vectors[0]
        # Lengths in data units (to scale), shafts 2.5 points wide whatever the Axes' size.
        quiver = dict(angles="xy", scale_units="xy", scale=1.0 / scale, units="dots",
                      width=2.5 * ax.figure.dpi / 72, headwidth=3.5, zorder=4,
                      edgecolor="white", linewidth=0.5)
        if self.school_arrow is None:
            self.school_arrow = ax.quiver([cx], [cy], [v[0]], [v[1]], color=SCHOOL_ARROW,
                                          **quiver)
        else:
            self.school_arrow.set_offsets([[cx, cy]])
            self.school_arrow.set_UVC([v[0]], [v[1]])
        if self.cluster_arrows is not None:
            self.cluster_arrows.remove()
            self.cluster_arrows = None
        legend = [Line2D([], [], color=SCHOOL_ARROW, lw=2,
                         label="school ⟨v⟩" if frame.velocity is not None
                         else "school ⟨p⟩ (no analysis)")]
        if len(origins) > 1:
            self.cluster_arrows = ax.quiver(origins[1:, 0], origins[1:, 1], vectors[1:, 0],
                                            vectors[1:, 1], color=CLUSTER_ARROW, **quiver)
            total = len(frame.clusters["label"])
            label = "cluster ⟨v⟩"
            if len(origins) - 1 < total:  # say which clusters have one
                label += (f" ({len(origins) - 1} of {total}: the largest, "
                          f"≥ {math.ceil(ARROW_FRACTION * len(frame.x))} fish)")
            legend.append(Line2D([], [], color=CLUSTER_ARROW, lw=2, label=label))
            legend.append(Line2D([], [], color=NOISE_COLOR, marker="s" if self.dense else "^",
                                 ls="", label="noise"))
        if self.dense:
            legend.append(Line2D([], [], color=PLAIN_COLOR, marker="s", ls="", alpha=0.6,
                                 label=f"{len(frame.x):,} fish: opacity = fish per "
                                       + ("pixel" if self.cell_pixels == 1 else
                                          f"{self.cell_pixels}×{self.cell_pixels} pixels")))
        # Above the Axes, where it hides no fish; its title gives the arrows' scale.
        ax.legend(handles=legend, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=4,
                  fontsize="x-small", title_fontsize="x-small", frameon=False,
                  borderaxespad=0.2, title=f"arrows to scale: speed 1 = {scale:.3g} length units")
