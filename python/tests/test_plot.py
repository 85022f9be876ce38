"""Each figure draws the file's data: read back from the Figure's artists."""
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


def _lines(ax):
    return [line for line in ax.get_lines() if len(line.get_xdata()) > 1]


def test_snapshot_draws_the_frame(run):
    t = io.read_trajectory(str(run["h5"]))
    a = io.read_analysis(str(run["analysis"]))
    k = len(a.index) // 2
    ax = plot.snapshot(t, analysis=a, time=float(a.time[k]))
    fish = [c for c in ax.collections if type(c) is PolyCollection][0]
    frame = t.frame(int(a.index[k]))
    np.testing.assert_array_equal(fish.get_offsets(), np.column_stack([frame.x, frame.y]))
    # Each triangle points along its fish's heading: tip minus the middle of its base.
    verts = np.array([p.vertices[:3] for p in fish.get_paths()])
    tip = verts[:, 0] - (verts[:, 1] + verts[:, 2]) / 2
    np.testing.assert_allclose(np.arctan2(tip[:, 1], tip[:, 0]),
                               np.angle(np.exp(1j * frame.theta)), atol=1e-12)
    labels = a.labels(k)
    colors = fish.get_facecolors()[:, :3]
    noise = colors[labels < 0]
    np.testing.assert_allclose(noise, np.broadcast_to(matplotlib.colors.to_rgb(plot.NOISE_COLOR), noise.shape))
    for label in np.unique(labels[labels >= 0]):  # one colour per cluster
        assert len(np.unique(colors[labels == label], axis=0)) == 1
    school, clusters = [c for c in ax.collections if isinstance(c, Quiver)]
    np.testing.assert_allclose([school.U[0], school.V[0]],
                               [a.series["mean_velocity_x"][k], a.series["mean_velocity_y"][k]])
    np.testing.assert_allclose(school.get_offsets()[0], [frame.x.mean(), frame.y.mean()])
    rows = a.clusters_of(k)
    np.testing.assert_allclose(clusters.U, rows["speed"] * np.cos(rows["heading"]))
    np.testing.assert_allclose(clusters.V, rows["speed"] * np.sin(rows["heading"]))
    assert school.scale == clusters.scale  # one scale for every arrow


def test_snapshot_of_many_fish_is_a_density_image(run):
    t = io.read_trajectory(str(run["h5"]))
    ax = plot.snapshot(t, max_markers=100)
    image = [i for i in ax.get_images() if isinstance(i, AxesImage)][0].get_array()
    ax.figure.canvas.draw()
    assert image[..., 3].max() > 0 and (image[..., 3] > 0).sum() <= t.N
    assert not [c for c in ax.collections if type(c) is PolyCollection]
    assert any("150 fish: opacity = fish per" in t.get_text() for t in ax.get_legend().get_texts())


def test_series_lines_are_the_series(run):
    a = io.read_analysis(str(run["analysis"]))
    fig = plot.series(a)
    for ax, name in zip(fig.axes, ("polarization", "cos_orientation", "cluster_count")):
        (line,) = _lines(ax)
        np.testing.assert_array_equal(line.get_xdata(), a.time)
        np.testing.assert_array_equal(line.get_ydata(), a.series[name])


def test_clusters_are_the_distributions(run):
    a = io.read_analysis(str(run["analysis"]))
    fig = plot.clusters([a, str(run["analysis"])], labels=["one", "two"])
    left, right = fig.axes
    counts = a.count_distribution / a.count_distribution.sum()
    sizes = a.size_distribution / a.size_distribution.sum()
    for ax in (left, right):
        assert [t.get_text().split(" (")[0] for t in ax.get_legend().get_texts()] == ["one", "two"]
    def drawn(patch):  # the step's values, its zeros (drawn on a level of their own) as 0
        values, edges, _ = patch.get_data()
        values = np.nan_to_num(values)
        zero = [c for c in patch.axes.texts if c.get_text() == "0"]
        if zero:
            values[values == zero[0].xy[1]] = 0
        return values, edges

    for patch in left.patches:  # fraction of frames with k clusters, a step centred on k
        values, edges = drawn(patch)
        np.testing.assert_array_equal(edges, np.arange(len(counts) + 1) - 0.5)
        np.testing.assert_allclose(values, counts)
    for patch in right.patches:  # per log bin: its clusters' fraction over the sizes it holds
        values, edges = drawn(patch)
        assert edges[0] == 1 and edges[-1] == len(sizes)
        assert np.all(np.diff(edges) >= 1) and len(edges) < 0.5 * len(sizes)
        np.testing.assert_allclose(values * np.diff(edges),
                                   [sizes[lo:hi].sum() for lo, hi in zip(edges[:-1], edges[1:])])
        assert np.sum(values * np.diff(edges)) == pytest.approx(1)
    assert len(left.patches) == len(right.patches) == 2
    with pytest.raises(io.ShoalFileError, match="no clusters"):
        plot.clusters([str(run["bare"])])


def _sweep_run(run, folder, **attrs):
    """The fixture's run and analysis copied as a sweep lays a run out, FOLDER/run.h5 and
    FOLDER/run.analysis.h5, with the run's attributes attrs changed."""
    import shutil
    folder.mkdir(parents=True)
    shutil.copy(run["h5"], folder / "run.h5")
    shutil.copy(run["analysis"], folder / "run.analysis.h5")
    with h5py.File(folder / "run.h5", "r+") as f:
        f.attrs.update(attrs)
    with h5py.File(folder / "run.analysis.h5", "r+") as f:
        f.attrs["source"] = "run.h5"
        f["run"].attrs.update(attrs)  # the analysis's record of its run
    return str(folder / "run.analysis.h5")


def test_clusters_of_a_sweep_s_runs_tell_them_apart(run, tmp_path):
    """Every run of a sweep is run.h5: the legend names the parameters that differ, or, where
    none does, the runs' folders; the caption names each run by the same label."""
    one = _sweep_run(run, tmp_path / "study" / "N150_seed3")
    two = _sweep_run(run, tmp_path / "study" / "N150_seed4", seed=4)
    fig = plot.clusters([one, two])
    for ax in fig.axes:
        assert [t.get_text().split(" (")[0] for t in ax.get_legend().get_texts()] == \
            ["seed 3", "seed 4"]
    assert fig._supxlabel.get_text().splitlines()[1].startswith("seed 4: run.h5: N = 150")
    same = _sweep_run(run, tmp_path / "study" / "again")
    assert plot.run_labels([io.read_analysis(one), io.read_analysis(same)]) == \
        ["N150_seed3", "again"]
    assert plot.run_labels([io.read_analysis(one)]) == ["run.h5"]
    assert fig.axes[1].get_ylabel() == "fraction of clusters of s fish (mean over the bin)"


def test_zeros_of_the_distributions_keep_the_step_lines_whole():
    """A log scale has no 0: a zero between nonzero fractions is drawn on a level of its own
    below every nonzero value and above the Axes' bottom, not left out (which broke the line into
    dashes); nothing is drawn before the first nonzero or after the last."""
    sizes = np.zeros(61, dtype=int)
    sizes[[5, 6, 20, 60]] = [6, 3, 1, 1]
    a = io.Analysis(path="a.analysis.h5", attrs={"N": 60}, index=np.arange(20),
                    step=np.arange(20), time=np.arange(20.0), series={}, table={},
                    offsets=np.zeros(21, dtype=int),
                    count_distribution=np.array([0, 8, 0, 0, 12, 0]), size_distribution=sizes)
    left, right = plot.clusters(a).axes
    for ax in (left, right):
        values, _, _ = ax.patches[0].get_data()
        inside = values[np.nonzero(np.isfinite(values))[0]]
        first, last = np.nonzero(np.isfinite(values))[0][[0, -1]]
        assert np.all(np.isfinite(values[first:last + 1]))
        level = inside.min()
        assert ax.get_ylim()[0] < level < 0.5 * np.min(inside[inside > level])
        assert "0" in [t.get_text() for t in ax.texts]
    values, _, _ = left.patches[0].get_data()
    assert np.isnan(values[[0, 5]]).all()
    # No cluster at all (one fish): the sizes' panel says so.
    none = io.Analysis(**{**a.__dict__, "count_distribution": np.array([20]),
                          "size_distribution": np.zeros(2, dtype=int)})
    left, right = plot.clusters(none).axes
    assert len(right.patches) == 0 and _panel_texts(right) == "no cluster in any analysed frame"
    np.testing.assert_array_equal(left.patches[0].get_data()[0], [1.0])
    np.testing.assert_allclose(values[[1, 4]], [0.4, 0.6])
    assert values[2] == values[3] == pytest.approx(0.4 / 4)


def test_size_bins():
    np.testing.assert_array_equal(plot.size_bins(40), [1, 2, 4, 5, 8, 11, 16, 22, 32, 41])
    np.testing.assert_array_equal(plot.size_bins(1), [1, 2])


def test_correlation_lines_are_c_of_r(run):
    a = io.read_analysis(str(run["analysis"]))
    times = [float(a.time[2]), float(a.time[-1])]
    fig = plot.correlation(a, times=times)
    cv, cs, fit, joint = fig.axes[:4]
    for ax, name in ((cv, "velocity"), (cs, "speed")):
        lines = [l for l in _lines(ax) if len(l.get_xdata()) == len(a.correlation["r"])]
        assert len(lines) == 2
        for line, k in zip(lines, (2, len(a.time) - 1)):
            np.testing.assert_array_equal(line.get_ydata(), a.correlation[name][k])
    good = np.isfinite(a.table["xi"])
    points = [c for c in fit.collections if isinstance(c, PathCollection)][0].get_offsets()
    np.testing.assert_array_equal(points, np.column_stack([a.table["group_length"][good],
                                                           a.table["xi"][good]]))
    (line,) = _lines(fit)
    slope = np.diff(line.get_ydata())[0] / np.diff(line.get_xdata())[0]
    assert slope == pytest.approx(a.attrs["xi_vs_L_slope"], rel=1e-9)
    with pytest.raises(io.ShoalFileError, match="no correlation"):
        plot.correlation(str(run["bare"]))


def test_turn_panels_are_the_turn(run):
    a = io.read_analysis(str(run["analysis"]))
    fig = plot.turn(a)
    kappa, tau, ranks, speed = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"][:4]
    order = np.argsort(a.turn["rank"], kind="stable")
    np.testing.assert_array_equal(kappa.get_images()[0].get_array(), a.turn["curvature"][order])
    np.testing.assert_array_equal(tau.get_images()[0].get_array(),
                                  a.turn["tau"][np.ix_(order, order)])
    np.testing.assert_array_equal(speed.collections[0].get_offsets(),
                                  np.column_stack([a.turn["turning_time"], a.turn["distance"]]))
    (line,) = _lines(speed)
    slope = np.diff(line.get_ydata())[0] / np.diff(line.get_xdata())[0]
    assert slope == pytest.approx(a.attrs["information_speed"], rel=1e-9)
    with pytest.raises(io.ShoalFileError, match="no turn"):
        plot.turn(str(run["bare"]))


DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data")
# What `shoal sweep data/sweep-tiny.toml` wrote (13 runs of 30 and 60 fish to T = 4): its
# summary.csv (columns run, status, the run options by config key, steps, wall_s, the runs'
# summary values) and summary.json (its fits).
SWEEP_SUMMARY = os.path.join(DATA, "sweep-summary.csv")


def write_study(path, pending=("N60_seed2",)):
    """The sweep's summary.csv with the runs `pending` made pending (their summary cells empty, as
    shoal sweep writes a run not yet complete)."""
    with open(SWEEP_SUMMARY, newline="") as f:
        rows = list(csv.reader(f))
    first = rows[0].index("format")  # the first of the summary's columns
    for row in rows[1:]:
        if row[0] in pending:
            row[1] = "pending"
            row[rows[0].index("wall_s")] = ""
            row[first:] = [""] * (len(row) - first)
    with open(path, "w", newline="") as f:
        csv.writer(f, lineterminator="\n").writerows(rows)
    return path


def _runs_drawn(ax):
    """How many runs a study panel draws as points (its scatter plots)."""
    return sum(len(c.get_offsets()) for c in ax.collections if isinstance(c, PathCollection))


def _errorbars(ax):
    """label -> (x, y) of the errorbar lines (means over seeds) of a study panel."""
    return {c.get_label(): (c.lines[0].get_xdata(), c.lines[0].get_ydata()) for c in ax.containers}


def test_study_points_and_fit_of_a_sweep():
    fig = plot.study(SWEEP_SUMMARY)
    ratio, by_n, by_ia, by_in, by_f = fig.axes  # every parameter varies in this sweep
    s = io.read_study(SWEEP_SUMMARY)
    p = s["polarization_mean_last80"]
    at_f = s["If"] == 0.01  # the study's I_f: shoal sweep's fit is over these runs
    np.testing.assert_allclose(ratio.collections[0].get_offsets(),
                               np.column_stack([(s["Ia"] / s["In"])[at_f], 1 / (1 - p[at_f])]))
    fit_line, paper_line = _lines(ratio)
    slope = np.diff(fit_line.get_ydata())[0] / np.diff(fit_line.get_xdata())[0]
    with open(os.path.join(DATA, "sweep-summary.json")) as f:
        fit = json.load(f)["fits"]["order_vs_Ia_over_In"]
    x, y = (s["Ia"] / s["In"])[at_f], 1 / (1 - p[at_f])
    exact = np.polyfit(x, y, 1)
    assert slope == pytest.approx(exact[0], rel=1e-9)
    assert fit_line.get_ydata()[0] == pytest.approx(exact[1], rel=1e-12)  # at I_a/I_n = 0
    # The same points and numbers as shoal sweep's own fit.
    assert fit["points"] == at_f.sum() == 8
    assert exact == pytest.approx([fit["slope"], fit["intercept"]], rel=1e-12)
    assert np.diff(paper_line.get_ydata())[0] / np.diff(paper_line.get_xdata())[0] == \
        pytest.approx(1.23)
    # P against N: a line per (I_a, I_n, I_f) with two N, the means over the seeds.
    lines = _errorbars(by_n)
    assert sorted(lines) == [f"I_a = 9, I_n = 0.5, I_f = {f}" for f in ("0", "0.01", "0.1")]
    nx, ny = lines["I_a = 9, I_n = 0.5, I_f = 0.01"]
    base = (s["Ia"] == 9) & (s["In"] == 0.5) & (s["If"] == 0.01)
    np.testing.assert_array_equal(nx, [30, 60])
    np.testing.assert_allclose(ny, [p[base & (s["N"] == n)].mean() for n in (30, 60)])
    # P against I_f: a line per N (at I_a = 9, I_n = 0.5, the only such combination).
    lines = _errorbars(by_f)
    assert sorted(lines) == ["N = 30, I_a = 9, I_n = 0.5", "N = 60, I_a = 9, I_n = 0.5"]
    np.testing.assert_array_equal(lines["N = 30, I_a = 9, I_n = 0.5"][0], [0, 0.001, 0.01, 0.1])
    n60 = lines["N = 60, I_a = 9, I_n = 0.5"]
    np.testing.assert_array_equal(n60[0], [0, 0.01, 0.1])
    at = (s["N"] == 60) & (s["Ia"] == 9) & (s["In"] == 0.5)
    np.testing.assert_allclose(n60[1], [p[at & (s["If"] == f)].mean() for f in (0, 0.01, 0.1)])
    # Every run is in each panel: on a line, or a grey point.
    for ax in (by_n, by_ia, by_in, by_f):
        assert _runs_drawn(ax) == 13
    assert "13 of 13 runs complete" in fig._supxlabel.get_text()


def write_grid(path, grid, seeds=2):
    """A summary.csv of a full grid: grid maps N, Ia, In, If to their values; P a known
    function of them and the seed."""
    names = ("N", "Ia", "In", "If")
    rows = [["run", "status", *names, "polarization_mean_last80"]]
    for point in np.array(np.meshgrid(*[grid[n] for n in names], indexing="ij")).reshape(4, -1).T:
        n, ia, i_n, i_f = point
        for seed in range(seeds):
            p = 0.3 + 0.001 * n + 0.02 * ia - 0.1 * i_n + i_f + 0.01 * seed
            rows.append([f"N{n:g}_Ia{ia:g}_In{i_n:g}_seed{seed}", "complete", f"{n:g}", f"{ia:g}",
                         f"{i_n:g}", f"{i_f:g}", repr(p)])
    with open(path, "w", newline="") as f:
        csv.writer(f, lineterminator="\n").writerows(rows)
    return str(path)


def test_study_shows_every_run_a_panel_per_varied_parameter(tmp_path):
    """4 N x 4 I_a: P against N draws a line per I_a (each run of the 32 in one of them), P
    against I_a a line per N, and there is no panel for I_n and I_f, which do not vary; an
    I_a x I_n study at one N has no panel for N."""
    grid = {"N": [25, 50, 100, 250], "Ia": [1, 2, 4, 8], "In": [0.5], "If": [0.01]}
    fig = plot.study(write_grid(tmp_path / "na.csv", grid))
    ratio, by_n, by_ia = fig.axes
    assert by_n.get_title() == "P against N; a line per I_a"
    assert by_ia.get_title() == "P against I_a; a line per N"
    lines = _errorbars(by_n)
    assert sorted(lines) == [f"I_a = {a}" for a in (1, 2, 4, 8)]
    for a in (1, 2, 4, 8):
        x, y = lines[f"I_a = {a}"]
        np.testing.assert_array_equal(x, grid["N"])
        expected = [0.3 + 0.001 * n + 0.02 * a - 0.05 + 0.01 + 0.005 for n in grid["N"]]
        np.testing.assert_allclose(y, expected, rtol=1e-12)  # the mean of seeds 0 and 1
    assert _runs_drawn(by_n) == 32
    assert sorted(_errorbars(by_ia)) == sorted(f"N = {n}" for n in grid["N"])
    assert by_n.get_xscale() == "log"  # N from 25 to 250
    assert "I_n = 0.5, I_f = 0.01 in all" in fig._supxlabel.get_text()

    fig = plot.study(write_grid(tmp_path / "ain.csv", {"N": [100], "Ia": [1, 3, 9],
                                                        "In": [0.25, 0.5], "If": [0.0]}))
    assert [ax.get_title().split(";")[0] for ax in fig.axes] == \
        ["1/(1 − P) against I_a/I_n, at I_f = 0", "P against I_a", "P against I_n"]
    with pytest.raises(ValueError, match="3 Axes needed, 2 given"):
        plot.study(str(tmp_path / "ain.csv"), axes=matplotlib.figure.Figure().subplots(1, 2))


def test_study_leaves_out_what_is_not_complete(tmp_path):
    fig = plot.study(str(write_study(tmp_path / "summary.csv")))
    ratio, by_n = fig.axes[:2]
    assert len(ratio.collections[0].get_offsets()) == 7
    assert _runs_drawn(by_n) == 12
    x, _ = _errorbars(by_n)["I_a = 9, I_n = 0.5, I_f = 0.01"]
    np.testing.assert_array_equal(x, [30, 60])  # N60_seed1 still there
    assert "12 of 13 runs complete" in fig._supxlabel.get_text()
    everything = [r for r in io.read_study(SWEEP_SUMMARY)["run"]]
    with pytest.raises(io.ShoalFileError, match="no complete run"):
        plot.study(str(write_study(tmp_path / "none.csv", pending=everything)))


def test_figures_compose_into_given_axes(run):
    fig = matplotlib.figure.Figure()
    fig.supxlabel("mine")
    axes = fig.subplots(3, 1)
    assert plot.series(str(run["analysis"]), axes=axes, color="k") is fig
    assert all(_lines(ax)[0].get_color() == "k" for ax in axes[:3])
    # Given Axes, the figure's caption stays the caller's; the run's goes under the last Axes.
    assert fig._supxlabel.get_text() == "mine"
    assert len(axes[2].texts) == 1 and "N = 150" in axes[2].texts[0].get_text()
    ax = fig.add_subplot(4, 1, 4)
    assert plot.snapshot(str(run["h5"]), ax=ax, alpha=0.5) is ax


def test_a_redrawn_school_is_the_new_frame(run):
    """The movie redraws one School frame after frame (its triangles rewritten in place): the
    pixels equal those of a School that draws the second frame alone."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    t = io.read_trajectory(str(run["h5"]))
    first, second = t.frame(3), t.frame(t.frame_count - 1)
    view = plot.view_of(second.x, second.y)

    def pixels(frames):
        fig = matplotlib.figure.Figure(figsize=(4, 4), dpi=80)
        school = plot.School(fig.add_subplot(), arrow_scale=1.0)
        for frame in frames:
            school.draw(frame, view=view)
        FigureCanvasAgg(fig).draw()
        return np.asarray(fig.canvas.buffer_rgba()).copy()

    redrawn, fresh = pixels([first, second]), pixels([second])
    np.testing.assert_array_equal(redrawn, fresh)
    assert not np.array_equal(pixels([first]), fresh)


def write_trajectory(path, n, attrs, frames=3, seed=0):
    """A trajectory of n fish scattered over a disc of radius about 10, written with h5py."""
    rng = np.random.default_rng(seed)
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "shoal-trajectory"
        for key, value in attrs.items():
            f.attrs[key] = value
        f["frames/time"] = np.arange(frames, dtype=float)
        f["frames/step"] = np.arange(frames) * 100
        for name, scale in (("x", 10.0), ("y", 10.0)):
            f[f"frames/{name}"] = rng.normal(scale=scale, size=(frames, n))
        f["frames/theta"] = rng.uniform(-np.pi, np.pi, size=(frames, n))
    return str(path)


def _texts(ax):
    return [t.get_text() for t in ax.texts]


def test_a_snapshot_in_given_axes_draws_there_only(tmp_path):
    """Two snapshots side by side each carry their own run's caption, under their own Axes, and
    the figure's caption is the caller's; caption= replaces or (False) leaves out the line."""
    run = dict(N=40, I_a=9.0, I_n=0.5, I_f=0.01, gamma=1.0, dt=0.01, seed=1)
    a = write_trajectory(tmp_path / "a.h5", 40, run)
    b = write_trajectory(tmp_path / "b.h5", 40, {**run, "I_a": 2.0, "seed": 2}, seed=1)
    fig = matplotlib.figure.Figure(layout="constrained")
    fig.supxlabel("my caption")
    left, right = fig.subplots(1, 2)
    assert plot.snapshot(a, ax=left) is left and plot.snapshot(b, ax=right) is right
    assert fig._supxlabel.get_text() == "my caption"
    (one,), (two,) = _texts(left), _texts(right)
    assert "I_a = 9," in one and "seed 1;" in one
    assert "I_a = 2," in two and "seed 2;" in two
    fig.canvas.draw()  # each caption lies under its Axes' x label, within the Axes' column
    for ax in (left, right):
        caption, label = ax.texts[0].get_window_extent(), ax.xaxis.label.get_window_extent()
        assert caption.y1 <= label.y0 + 1e-6
        box = ax.get_position().transformed(fig.transFigure)
        assert box.x0 - 40 < (caption.x0 + caption.x1) / 2 < box.x1 + 40
    ax = matplotlib.figure.Figure().add_subplot()
    assert _texts(plot.snapshot(a, ax=ax, caption="run A")) == ["run A"]
    ax = matplotlib.figure.Figure().add_subplot()
    assert _texts(plot.snapshot(a, ax=ax, caption=False)) == [] and ax.figure._supxlabel is None
    # On a figure of its own the caption is the figure's, as before.
    assert "I_a = 9," in plot.snapshot(a).figure._supxlabel.get_text()


def test_an_imported_file_is_captioned_in_its_own_units(tmp_path):
    """shoal import's file records the CSV and its units: the caption says so, not "model
    units: U = 1"."""
    from conftest import shoal
    rows = ["frame,id,x,y"] + [f"{k},{i},{30 * i + 3 * k},{10 * i}"
                               for k in range(4) for i in range(3)]
    (tmp_path / "tracks.csv").write_text("\n".join(rows) + "\n")
    shoal("import", tmp_path / "tracks.csv", "--out", tmp_path / "tracks.h5", "--length-unit", 30,
          "--frame-time", 0.04, "--quiet")
    text = plot.snapshot(str(tmp_path / "tracks.h5")).figure._supxlabel.get_text()
    assert text == ("N = 3; imported from 'tracks.csv', length 1 = 30 CSV lengths, frames 0.04 "
                    "time units apart (not the model's units)")
    run = write_trajectory(tmp_path / "run.h5", 3, dict(N=3, I_a=9.0))
    assert plot.snapshot(run).figure._supxlabel.get_text() == \
        "N = 3, I_a = 9; model units: U = 1, attraction 1"


def _analysis_copy(run, path, change):
    """The run's analysis copied to path, then changed by change(h5py.File)."""
    import shutil
    shutil.copy(run["analysis"], path)
    with h5py.File(path, "r+") as f:
        change(f)
    return str(path)


def _panel_texts(ax):
    """The panel's texts, lines joined by spaces (a long reason is wrapped)."""
    return " ".join(" ".join(t.get_text().split()) for t in ax.texts)


def test_an_undefined_speed_correlation_is_an_empty_panel_that_says_why(run, tmp_path):
    """Without flow every speed is 1: the analysis writes NaN rows in /correlation/speed and
    says why in its attribute undefined_reason. The panel draws no line and gives the reason;
    where only some frames are NaN, those get a legend entry saying so and no line."""
    reason = "every fish swims at speed 1 (no flow): no speed fluctuations"

    def undefined(f):
        f["correlation/speed"][...] = np.nan
        f["correlation/speed"].attrs["undefined_reason"] = reason

    a = io.read_analysis(_analysis_copy(run, tmp_path / "noflow.analysis.h5", undefined))
    fig = plot.correlation(a)
    cv, cs = fig.axes[:2]
    assert _lines(cs) == [] and reason in _panel_texts(cs) and "undefined" in _panel_texts(cs)
    assert len([l for l in _lines(cv) if len(l.get_xdata()) == len(a.correlation["r"])]) == 4
    # Without the attribute: still an empty panel that says the values are NaN.
    plain = io.read_analysis(_analysis_copy(
        run, tmp_path / "plain.analysis.h5",
        lambda f: f["correlation/speed"].__setitem__(Ellipsis, np.nan)))
    cs = plot.correlation(plain).axes[1]
    assert _lines(cs) == [] and "undefined (NaN)" in _panel_texts(cs)

    def one_frame(f):
        f["correlation/speed"][2] = np.nan
    a = io.read_analysis(_analysis_copy(run, tmp_path / "one.analysis.h5", one_frame))
    times = [float(a.time[2]), float(a.time[-1])]
    cs = plot.correlation(a, times=times).axes[1]
    (line,) = [l for l in _lines(cs) if len(l.get_xdata()) == len(a.correlation["r"])]
    np.testing.assert_array_equal(line.get_ydata(), a.correlation["speed"][-1])
    assert f"t = {a.time[2]:g}: undefined" in [t.get_text() for t in cs.get_legend().get_texts()]


@pytest.mark.parametrize("shape", [(0, 0), "F x 0"])
def test_correlation_of_too_few_fish_says_so(run, tmp_path, shape):
    """One fish has no pair: /correlation/velocity and speed have no bins, (0, 0) or F x 0;
    both panels say there are too few fish, and the figure is drawn."""
    def one_fish(f):
        frames = len(f["frames/time"])
        dims = (0, 0) if shape == (0, 0) else (frames, 0)
        for name in ("velocity", "speed"):
            del f[f"correlation/{name}"]
            f[f"correlation/{name}"] = np.zeros(dims)
        del f["correlation/r"]
        f["correlation/r"] = np.zeros(0)
        f.attrs["N"] = 1

    a = io.read_analysis(_analysis_copy(run, tmp_path / "one.analysis.h5", one_fish))
    fig = plot.correlation(a)
    fig.canvas.draw()
    for ax in fig.axes[:2]:
        assert _lines(ax) == [] and "too few fish for C(r) (N = 1)" in _panel_texts(ax)


def test_a_real_one_fish_analysis_plots(tmp_path):
    """shoal run and analyze of one fish, then shoal plot correlation: a figure, no traceback."""
    from conftest import shoal
    h5 = tmp_path / "one.h5"
    shoal("run", "--N", 1, "--T", 1, "--save-every", 25, "--out", h5, "--quiet")
    shoal("analyze", h5, "--quiet")
    result = shoal("plot", "correlation", tmp_path / "one.analysis.h5", check=False)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "one.correlation.png").stat().st_size > 0


def test_a_few_fish_are_visible_marks(tmp_path):
    """Two fish far apart (the grid of typical_spacing sees them as dense): each triangle is
    at least 10 points long."""
    frame = io.Frame(x=np.array([-1.1, -0.98]), y=np.array([0.86, -0.04]), theta=np.zeros(2))
    ax = plot.snapshot(frame)
    fish = [c for c in ax.collections if type(c) is PolyCollection][0]
    verts = np.array([p.vertices[:3] for p in fish.get_paths()])  # points (the transform: dpi/72)
    length = verts[:, 0, 0] - verts[:, 1, 0]
    np.testing.assert_allclose(length, 10.0, rtol=1e-12)
    assert plot.smallest_marker(10 ** 4) == 1.5
