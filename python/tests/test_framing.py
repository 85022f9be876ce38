"""The figures' parts beside shoal.plot (shoal.framing, shoal.colours, the modules' names): the
strays and the view, the cluster colours and arrows, the density cells' colours."""
import csv
import json
import os

import h5py
import matplotlib
import numpy as np
import pytest
from matplotlib.collections import PathCollection, PolyCollection
from matplotlib.image import AxesImage
from matplotlib.quiver import Quiver

from shoal import io, plot

matplotlib.use("Agg")


def test_density_cells_take_the_colour_of_most_of_their_fish():
    rng = np.random.default_rng(2)
    spots = {(0.0, 0.0): [0] * 30 + [-1] * 10, (10.0, 10.0): [1] * 25 + [0] * 5,
             (10.0, 0.0): [-1] * 30}
    xy, labels = [], []
    for (x, y), members in spots.items():
        xy.append(np.array([x, y]) + rng.uniform(-1e-3, 1e-3, size=(len(members), 2)))
        labels += members
    xy, labels = np.concatenate(xy), np.array(labels)
    frame = io.Frame(x=xy[:, 0], y=xy[:, 1], theta=np.zeros(len(labels)), labels=labels)
    ax = plot.snapshot(frame, max_markers=10)
    image = ax.get_images()[0]
    pixels, (x0, x1, y0, y1) = image.get_array(), image.get_extent()
    rgb = plot.cluster_colors(np.array([0, 1, -1]))
    for (x, y), colour in zip(spots, rgb):
        row = int((y - y0) / (y1 - y0) * pixels.shape[0])
        column = int((x - x0) / (x1 - x0) * pixels.shape[1])
        np.testing.assert_allclose(pixels[row, column, :3], colour)
        assert pixels[row, column, 3] > 0.8  # 30 or 40 fish: near the 95th percentile
    assert (pixels[..., 3] > 0).sum() == 3  # three cells hold fish


def test_clusters_side_by_side_differ_in_colour():
    """More clusters than colours: on a 8 x 6 grid of clusters (48, against 7 colours) each
    cluster's colour differs from those of the clusters left, right, above and below it, and
    all seven colours are used; without positions the colours simply cycle."""
    rng = np.random.default_rng(3)
    columns, rows, members = 8, 6, 10
    x, y, labels = [], [], []
    for k in range(columns * rows):
        i, j = divmod(k, rows)
        x.append(i + rng.uniform(-0.05, 0.05, members))
        y.append(j + rng.uniform(-0.05, 0.05, members))
        labels += [k] * members
    x, y, labels = np.concatenate(x), np.concatenate(y), np.array(labels)
    rgb = plot.cluster_colors(labels, x, y)
    colour = {k: tuple(rgb[labels == k][0]) for k in range(columns * rows)}
    for k in range(columns * rows):
        assert (rgb[labels == k] == colour[k]).all()
        i, j = divmod(k, rows)
        if i + 1 < columns:
            assert colour[k] != colour[k + rows], (i, j, "right")
        if j + 1 < rows:
            assert colour[k] != colour[k + 1], (i, j, "above")
    assert len(set(colour.values())) == len(plot.CLUSTER_COLORS)
    cycled = plot.cluster_colors(labels)
    assert tuple(cycled[labels == 14][0]) == tuple(cycled[labels == 0][0])  # 14 colours, in turn


def test_the_palette_does_not_repeat_after_seven_clusters():
    """Fourteen clusters take fourteen colours, none the noise's grey or an arrow's colour."""
    labels = np.repeat(np.arange(14), 3)
    rgb = plot.cluster_colors(labels)
    colours = {tuple(rgb[labels == k][0]) for k in range(14)}
    assert len(colours) == 14
    reserved = {matplotlib.colors.to_rgb(c) for c in (plot.NOISE_COLOR, plot.SCHOOL_ARROW,
                                                        plot.CLUSTER_ARROW, plot.PLAIN_COLOR)}
    assert not colours & reserved


def test_many_clusters_get_arrows_only_for_the_large_ones():
    """5,000 fish in 98 clusters (8 of 400 fish, 90 of 20): arrows for the clusters of at least
    1 % of the fish (50), the largest first, at most MAX_CLUSTER_ARROWS; the legend says so."""
    rng = np.random.default_rng(11)
    sizes = [400] * 8 + [20] * 90
    labels = np.concatenate([np.full(n, k) for k, n in enumerate(sizes)] +
                            [np.full(5000 - sum(sizes), -1)])
    x, y = rng.uniform(0, 200, 5000), rng.uniform(0, 200, 5000)
    clusters = {"label": np.arange(98), "size": np.array(sizes), "speed": np.full(98, 0.9),
                "heading": np.linspace(-3, 3, 98)}
    frame = io.Frame(x=x, y=y, theta=np.zeros(5000), labels=labels, velocity=(0.5, 0.1),
                     clusters=clusters)
    ax = plot.snapshot(frame)
    school, arrows = [c for c in ax.collections if isinstance(c, Quiver)]
    assert len(arrows.U) == 8
    np.testing.assert_allclose(arrows.U, 0.9 * np.cos(clusters["heading"][:8]))
    assert any("8 of 98" in t.get_text() for t in ax.get_legend().get_texts())
    # More large clusters than the cap: the largest MAX_CLUSTER_ARROWS of them.
    many = np.arange(60, 0, -1) * 10
    chosen = plot.arrowed_clusters(many[::-1], int(many.sum()))
    assert len(chosen) == plot.MAX_CLUSTER_ARROWS
    np.testing.assert_array_equal(many[::-1][chosen], np.sort(many[:plot.MAX_CLUSTER_ARROWS]))


def _disc(rng, n, centre=(0.0, 0.0), radius=10.0):
    r, phi = radius * np.sqrt(rng.uniform(size=n)), rng.uniform(0, 2 * np.pi, n)
    return centre[0] + r * np.cos(phi), centre[1] + r * np.sin(phi)


def test_strays_are_left_out_of_the_view_and_counted():
    """Three fish flung thousands away (as close encounters do) are left out of the snapshot's
    view, which then frames the school of radius 10, and the title counts them; all_fish frames
    them too. A school split in two, a ring (a mill) and a small school have no strays; a pair
    flung out of 100 fish is two."""
    rng = np.random.default_rng(5)
    x, y = _disc(rng, 1000)
    x, y = np.append(x, [5000.0, 0.0, 3000.0]), np.append(y, [0.0, -8000.0, 3000.0])
    frame = io.Frame(x=x, y=y, theta=np.zeros(len(x)))
    np.testing.assert_array_equal(np.nonzero(plot.strays_of(x, y))[0], [1000, 1001, 1002])
    ax = plot.snapshot(frame)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert -13 < x0 < -10 and 10 < x1 < 13 and -13 < y0 < -10 and 10 < y1 < 13
    assert ax.get_title().endswith("; 3 fish outside the view")
    ax = plot.snapshot(frame, all_fish=True)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert x0 < -10 and x1 > 5000 and y0 < -8000 and y1 > 3000
    assert "outside" not in ax.get_title()

    a, b = _disc(rng, 500), _disc(rng, 500, centre=(300.0, 0.0))
    assert not plot.strays_of(np.append(a[0], b[0]), np.append(a[1], b[1])).any()
    phi = rng.uniform(0, 2 * np.pi, 1000)
    ring = 50 + rng.uniform(-2, 2, 1000)
    assert not plot.strays_of(ring * np.cos(phi), ring * np.sin(phi)).any()
    assert not plot.strays_of(*_disc(rng, 30)).any()
    # A pair flung out of 100 fish (2 %, as in a run at I_f = 0.5): both are strays.
    x, y = _disc(rng, 100)
    x[:2], y[:2] = [57800.0, 57800.05], [0.0, 0.0]
    np.testing.assert_array_equal(np.nonzero(plot.strays_of(x, y))[0], [0, 1])


@pytest.mark.skipif(os.environ.get("SHOAL_PYTHON_BINDINGS") == "OFF",
                    reason="built with SHOAL_ENABLE_PYTHON_BINDINGS=OFF")
def test_strays_are_the_compiled_core_s_rule():
    """strays_of is the core's stray rule (the one by which shoal analyze bins C(r)): the same
    mask as the rule written out in numpy on schools of every size, odd and even (the median of
    an even count is the mean of the middle two), with and without fish flung out."""
    from shoal import _core, framing

    def by_numpy(x, y):
        n = len(x)
        kept = n - min(n, max(2, n // 100))
        if kept == 0:
            return np.zeros(n, dtype=bool)
        r = np.hypot(x - np.median(x), y - np.median(y))
        return r > 3.0 * max(float(np.partition(r, kept - 1)[kept - 1]), 1.0)

    assert framing.STRAY_FACTOR == _core.STRAY_FACTOR == 3.0
    rng = np.random.default_rng(11)
    flagged = 0
    for n in [0, 1, 2, 3, 4, 10, 99, 100, 101, 1000]:
        for _ in range(10):
            x, y = rng.standard_normal(n) * rng.uniform(0.5, 30), rng.standard_normal(n)
            x[: n // 50 + 1] *= 100.0  # a few fish flung out
            mask = framing.strays_of(x, y)
            assert mask.dtype == bool and mask.shape == (n,)
            np.testing.assert_array_equal(mask, by_numpy(x, y))
            flagged += int(mask.sum())
    assert flagged > 50  # the rule was tried on strays, not only on compact schools
    assert framing.strays_of([0.0, 0.0, 0.0, 1e6], [0, 0, 0, 0]).tolist() == [False] * 3 + [True]


@pytest.mark.skipif(os.environ.get("SHOAL_PYTHON_BINDINGS") == "OFF",
                    reason="built with SHOAL_ENABLE_PYTHON_BINDINGS=OFF")
def test_strays_do_not_start_kokkos():
    """strays_of calls the compiled core, but Kokkos starts only at the first call that needs it
    (shoal.plot and shoal.movie never start it): the core states OMP_PROC_BIND as it starts
    Kokkos, which strays_of leaves unset and hdbscan sets."""
    import subprocess
    import sys
    code = ("import ctypes, numpy as np\n"
            "from shoal import framing, _core\n"
            "getenv = ctypes.CDLL(None).getenv\n"
            "getenv.restype = ctypes.c_char_p\n"
            "framing.strays_of(np.arange(10.0), np.zeros(10))\n"
            "print(getenv(b'OMP_PROC_BIND'))\n"
            "_core.hdbscan(np.arange(10.0), np.zeros(10))\n"
            "print(getenv(b'OMP_PROC_BIND'))\n")
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_PROC_BIND", "OMP_PLACES")}
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["None", "b'false'"]


def test_strays_without_the_compiled_core_are_a_clear_import_error(tmp_path):
    """Where shoal._core is not built, strays_of says what is missing and how to build it (the
    package's sources alone, python/shoal, hold no compiled core)."""
    import pathlib
    import shutil
    import subprocess
    import sys
    source = pathlib.Path(__file__).resolve().parents[1] / "shoal"
    shutil.copytree(source, tmp_path / "shoal", ignore=shutil.ignore_patterns("_core*"))
    code = ("from shoal import framing\n"
            "try:\n"
            "    framing.strays_of([0.0, 1.0, 2.0], [0.0, 0.0, 0.0])\n"
            "except ImportError as e:\n"
            "    print(e)\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            env={**os.environ, "PYTHONPATH": str(tmp_path)})
    assert result.returncode == 0, result.stderr
    assert "needs shoal's compiled core (shoal._core)" in result.stdout
    assert "build/python" in result.stdout


def test_the_modules_beside_plot_keep_plot_s_names():
    """shoal.plot's names from before its framing, colours, captions and School had modules of
    their own are the same objects there (users' scripts use shoal.plot.strays_of & co.)."""
    from shoal import colours, figure, framing, school
    for name in plot.__all__:
        assert hasattr(plot, name), name
    assert plot.strays_of is framing.strays_of and plot.STRAY_FACTOR == framing.STRAY_FACTOR
    assert plot.School is school.School and plot.cluster_colors is colours.cluster_colors
    assert plot.caption is figure.caption and plot.RUN_PARAMETERS is figure.RUN_PARAMETERS


def test_framing_needs_no_matplotlib():
    """shoal.framing (the strays, the view) is numpy alone: scripts that count strays load no
    matplotlib."""
    import subprocess
    import sys
    code = ("import sys, numpy as np; from shoal import framing\n"
            "assert 'matplotlib' not in sys.modules\n"
            "assert framing.strays_of(np.append(np.zeros(99), 1e6), np.zeros(100)).sum() == 1\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_no_module_of_shoal_uses_another_s_private_names():
    """What one module of the package takes from another is public (movie.py once drew with
    plot's _new_figure, plot.py read attributes with io's _value)."""
    import ast
    import pathlib
    import shoal
    folder = pathlib.Path(shoal.__file__).parent
    modules = {p.stem for p in folder.glob("*.py")}
    found = []
    for path in sorted(folder.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module in modules:
                found += [f"{path.name}: from .{node.module} import {a.name}" for a in node.names
                          if a.name.startswith("_")]
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in modules - {path.stem} and node.attr.startswith("_")):
                found.append(f"{path.name}: {node.value.id}.{node.attr}")
    assert found == []


def test_cluster_arrows_are_at_the_clusters_centres(run):
    """framing.cluster_arrows (the snapshot's and the movie's view's arrows): each arrowed
    cluster's arrow at the mean position of its fish, its speed along its heading."""
    from shoal import framing
    t, a = io.read_trajectory(str(run["h5"])), io.read_analysis(str(run["analysis"]))
    checked = 0
    for k, i in enumerate(a.index):
        frame = io.analysis_frame(t, a, int(i))
        origins, vectors = framing.cluster_arrows(frame.x, frame.y, frame.labels, frame.clusters)
        rows = framing.arrowed_clusters(frame.clusters["size"], len(frame.x))
        assert origins.shape == vectors.shape == (len(rows), 2)
        for (ox, oy), (vx, vy), row in zip(origins, vectors, rows):
            members = frame.labels == frame.clusters["label"][row]
            np.testing.assert_allclose((ox, oy), (frame.x[members].mean(), frame.y[members].mean()),
                                       rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(np.hypot(vx, vy), frame.clusters["speed"][row], rtol=1e-12)
            checked += 1
        every, _ = framing.arrows_of(frame)
        np.testing.assert_array_equal(every[1:], origins)
    assert checked >= len(a.index)  # a cluster or more in every frame
    none = framing.cluster_arrows(np.zeros(3), np.zeros(3), np.full(3, -1),
                                  {"label": np.arange(0), "size": np.arange(0),
                                   "speed": np.arange(0.0), "heading": np.arange(0.0)})
    assert none[0].shape == none[1].shape == (0, 2)
