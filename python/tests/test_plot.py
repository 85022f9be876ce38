"""Each figure draws the file's data: read back from the Figure's artists."""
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
    for ax, dist in zip(fig.axes, (a.count_distribution, a.size_distribution)):
        lines = _lines(ax) or ax.get_lines()
        assert len(lines) == 2
        k = np.nonzero(dist)[0]
        for line in lines:
            np.testing.assert_array_equal(line.get_xdata(), k)
            np.testing.assert_allclose(line.get_ydata(), dist[k] / dist.sum())
    with pytest.raises(io.ShoalFileError, match="no clusters"):
        plot.clusters([str(run["bare"])])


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


def write_study(path):
    """A summary.csv in the shape `shoal sweep` writes, with P = 1 - 1/(0.5 Ia/In + 1)."""
    ia = [1, 2, 4, 9, 9, 9, 9]
    ins = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
    n = [100, 100, 100, 100, 1000, 100, 100]
    f = [0.01, 0.01, 0.01, 0.01, 0.01, 0.0, 0.1]
    rows = ["run,status,N,Ia,In,If,gamma,dt,T,seed,steps,wall_s,polarization_mean_last80,"
            "polarization_std_last80"]
    for i, (a_, b, c, d) in enumerate(zip(ia, ins, n, f)):
        p = 1 - 1 / (0.5 * a_ / b + 1)
        rows.append(f"runs/{i},complete,{c},{a_},{b},{d},1,0.01,100,1,10000,12.5,{p!r},0.01")
    rows.append("runs/late,pending,100,9,0.5,0.01,1,0.01,100,2,,,,")
    path.write_text("\n".join(rows) + "\n")
    return path


def test_study_points_and_fit(tmp_path):
    path = write_study(tmp_path / "summary.csv")
    fig = plot.study(str(path))
    ratio, by_n, by_f = fig.axes
    s = io.read_study(str(path))
    known = np.isfinite(s["polarization_mean_last80"])
    p = s["polarization_mean_last80"][known]
    np.testing.assert_allclose(ratio.collections[0].get_offsets(),
                               np.column_stack([(s["Ia"] / s["In"])[known], 1 / (1 - p)]))
    (line,) = _lines(ratio)
    slope = np.diff(line.get_ydata())[0] / np.diff(line.get_xdata())[0]
    assert slope == pytest.approx(0.5, rel=1e-9)  # 1/(1-P) = 0.5 Ia/In + 1 exactly
    np.testing.assert_array_equal(by_n.collections[0].get_offsets()[:, 0], s["N"][known])
    np.testing.assert_array_equal(by_f.collections[0].get_offsets()[:, 0], s["If"][known])


def test_figures_compose_into_given_axes(run):
    fig = matplotlib.figure.Figure()
    axes = fig.subplots(3, 1)
    assert plot.series(str(run["analysis"]), axes=axes, color="k") is fig
    assert all(_lines(ax)[0].get_color() == "k" for ax in axes[:3])
    ax = fig.add_subplot(4, 1, 4)
    assert plot.snapshot(str(run["h5"]), ax=ax, alpha=0.5) is ax
