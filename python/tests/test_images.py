"""Image regression: figures of fixed synthetic data against baselines committed in
python/tests/baseline (made by this file: SHOAL_UPDATE_BASELINES=1 rewrites them). The data do
not come from a run, so that a change in the simulator or the analyses cannot move them; the
tolerance is matplotlib's compare_images RMS over the pixels, 0.5 (of 255): the same packages
give the same pixels (RMS 0 here), while turning the school's arrow moves the RMS to 1.6."""
import os
import shutil

import numpy as np
import pytest
from matplotlib.testing.compare import compare_images

from shoal import io, plot

BASELINE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "baseline")
TOLERANCE = 0.5


def synthetic_frame():
    rng = np.random.default_rng(7)  # PCG64: the same numbers on every numpy
    centres = np.array([[0.0, 0.0], [9.0, 4.0], [3.0, -8.0]])
    sizes = [120, 60, 40]
    xy = np.concatenate([c + rng.normal(scale=1.6, size=(n, 2)) for c, n in zip(centres, sizes)]
                        + [rng.uniform(-6, 14, size=(12, 2))])
    labels = np.concatenate([np.full(n, k) for k, n in enumerate(sizes)] + [np.full(12, -1)])
    theta = np.concatenate([np.full(n, h) + rng.normal(scale=0.2, size=n)
                            for n, h in zip(sizes, (0.3, 1.9, -2.2))]
                           + [rng.uniform(-np.pi, np.pi, 12)])
    clusters = {"label": np.arange(3), "size": np.array(sizes),
                "speed": np.array([0.97, 0.9, 0.95]), "heading": np.array([0.3, 1.9, -2.2])}
    return io.Frame(x=xy[:, 0], y=xy[:, 1], theta=theta, time=12.5, labels=labels,
                    velocity=(0.35, 0.28), clusters=clusters)


def synthetic_analysis():
    t = np.linspace(0, 50, 201)
    series = {"polarization": 0.9 + 0.05 * np.sin(t / 3), "cos_orientation": np.cos(t / 8),
              "cluster_count": np.round(3 + 2 * np.sin(t / 5))}
    return io.Analysis(path="synthetic.analysis.h5", attrs={"N": 1000, "source": "synthetic.h5"},
                       index=np.arange(len(t)), step=np.arange(len(t)) * 25, time=t,
                       series=series, table={}, offsets=np.zeros(len(t) + 1, dtype=int),
                       run_attrs={"N": 1000, "I_a": 9, "I_n": 0.5, "I_f": 0.01, "gamma": 1,
                                  "dt": 0.01, "seed": 1})


FIGURES = {
    "snapshot": lambda: plot.snapshot(synthetic_frame()).figure,
    "series": lambda: plot.series(synthetic_analysis()),
    # A sweep's summary, committed (data/): fixed numbers too.
    "study": lambda: plot.study(os.path.join(os.path.dirname(BASELINE), "data",
                                             "sweep-summary.csv")),
}


SIZES = {"study": (13.8, 8.8)}  # five panels (every parameter of the sweep varies), 2 x 3


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_figure_matches_its_baseline(name, tmp_path):
    figure = FIGURES[name]()
    figure.set_size_inches(*SIZES.get(name, (6.4, 5.0)))
    actual = tmp_path / f"{name}.png"
    figure.savefig(actual, dpi=80)
    expected = os.path.join(BASELINE, f"{name}.png")
    if os.environ.get("SHOAL_UPDATE_BASELINES") == "1":
        shutil.copy(actual, expected)
    assert compare_images(expected, str(actual), tol=TOLERANCE) is None


def test_a_moved_arrow_fails(tmp_path):
    """The tolerance is tight enough to see a change of the school's arrow."""
    frame = synthetic_frame()
    moved = io.Frame(**{**frame.__dict__, "velocity": (0.35, -0.28)})
    figure = plot.snapshot(moved).figure
    figure.set_size_inches(6.4, 5.0)
    figure.savefig(tmp_path / "snapshot.png", dpi=80)
    assert compare_images(os.path.join(BASELINE, "snapshot.png"), str(tmp_path / "snapshot.png"),
                          tol=TOLERANCE) is not None
