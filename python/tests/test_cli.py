"""`shoal plot`: every kind writes the requested file; bad input exits 2, names the problem and
writes nothing."""
import os
import shutil

import matplotlib.image
import numpy as np
import pytest

from conftest import shoal
from test_plot import write_study


def not_blank(png):
    pixels = matplotlib.image.imread(png)[..., :3]
    return pixels.std() > 0.02 and (pixels < 0.5).mean() > 0.002  # something dark was drawn


@pytest.mark.parametrize("kind, file", [("snapshot", "h5"), ("series", "analysis"),
                                        ("clusters", "analysis"), ("correlation", "analysis"),
                                        ("turn", "analysis"), ("study", None)])
def test_every_kind_writes_its_png(run, tmp_path, kind, file):
    source = run[file] if file else write_study(tmp_path / "summary.csv")
    out = tmp_path / f"{kind}.png"
    shoal("plot", kind, source, "--out", out, "--size", "900x700")
    assert matplotlib.image.imread(out).shape[:2] == (700, 900)
    assert not_blank(out)


def test_snapshot_with_analysis_and_time_and_the_other_formats(run, tmp_path):
    shoal("plot", "snapshot", run["h5"], "--analysis", run["analysis"], "--time", 3,
          "--out", tmp_path / "s.pdf")
    assert (tmp_path / "s.pdf").read_bytes()[:5] == b"%PDF-"
    shoal("plot", "series", run["analysis"], "--out", tmp_path / "s.svg")
    assert b"<svg" in (tmp_path / "s.svg").read_bytes()[:500]


def test_default_output_is_beside_the_file(run):
    shoal("plot", "series", run["analysis"])
    assert (run["folder"] / "school.series.png").exists()


@pytest.mark.parametrize("args, message", [
    (["snapshot", "{folder}/none.h5"], "none.h5' does not exist"),
    (["series", "{h5}"], "is not a shoal-analysis file"),
    (["snapshot", "{analysis}"], "is not a shoal-trajectory file"),
    (["scatter", "{h5}"], "unknown kind 'scatter'"),
    (["snapshot", "{h5}", "--time", "99"], "time 99 is not a time of the frames"),
    (["snapshot", "{h5}", "--analysis", "{bare}", "--time", "0.25"], "did not analyse"),
    (["correlation", "{bare}"], "has no correlation"),
    (["turn", "{bare}"], "has no turn"),
    (["clusters", "{bare}"], "has no clusters"),
    (["series", "{analysis}", "--time", "1"], "--time does not apply to 'series'"),
    (["series", "{analysis}", "--out", "{folder}/x.jpg"], "must be .png, .pdf or .svg"),
    (["series", "{analysis}", "{analysis}"], "'series' takes one file"),
    (["series", "{analysis}", "--size", "big"], "--size must be WIDTHxHEIGHT"),
    (["study", "{h5}"], "not a"),
])
def test_bad_input_exits_2_and_writes_nothing(run, tmp_path, args, message):
    out = tmp_path / "out.png"
    args = [a.format(**run) for a in args]
    if "--out" not in args:
        args += ["--out", str(out)]
    before = sorted(p.name for p in run["folder"].iterdir())
    result = shoal("plot", *args, check=False)
    assert result.returncode == 2, result.stderr
    assert message in result.stderr
    assert not out.exists() and not (run["folder"] / "x.jpg").exists()
    assert sorted(p.name for p in run["folder"].iterdir()) == before
    assert "Traceback" not in result.stderr


def test_study_of_a_sweep_without_a_complete_run(tmp_path):
    import csv
    from test_plot import SWEEP_SUMMARY
    with open(SWEEP_SUMMARY, newline="") as f:
        header = next(csv.reader(f))
    first = header.index("format")
    empty = tmp_path / "summary.csv"  # what shoal sweep writes before any run is complete
    empty.write_text(",".join(header[:first]) + "\nN30_seed1,pending,30,9.0,0.5,0.01" +
                     "," * (first - 6) + "\n")
    for source, message in ((empty, "has no complete run with a polarization yet"),
                            (tmp_path / "none.csv", "none.csv' does not exist")):
        result = shoal("plot", "study", source, "--out", tmp_path / "s.png", check=False)
        assert result.returncode == 2 and message in result.stderr, result.stderr
        assert not (tmp_path / "s.png").exists()


def test_study_of_a_sweep_made_now(tmp_path):
    """shoal sweep's summary.csv as this build writes it (the study of data/sweep-summary.csv)."""
    import shutil
    from test_plot import DATA
    study = tmp_path / "tiny.toml"
    shutil.copy(os.path.join(DATA, "sweep-tiny.toml"), study)
    shoal("sweep", study, "--jobs", 2, "--quiet")
    out = tmp_path / "study.png"
    shoal("plot", "study", tmp_path / "tiny" / "summary.csv", "--out", out)
    assert not_blank(out)
    from shoal import io
    made, kept = (io.read_study(str(p)) for p in (tmp_path / "tiny" / "summary.csv",
                                                  os.path.join(DATA, "sweep-summary.csv")))
    # The sweep's own columns (run, status, the options, steps, wall_s) as committed, in their
    # order, with any option added since among them (names are kept, new ones may join); the
    # summary's keys after them may grow with shoal analyze, P among them.
    fixed = list(kept)[:list(kept).index("wall_s") + 1]
    own = list(made)[:list(made).index("wall_s") + 1]
    assert [c for c in own if c in fixed] == fixed and "polarization_mean_last80" in made
    for key in ("run", "status", "N", "Ia", "In", "If", "seed"):
        np.testing.assert_array_equal(made[key], kept[key])


@pytest.mark.parametrize("fmt", ["png", "pdf", "svg"])
def test_the_same_files_give_the_same_image(run, tmp_path, fmt):
    images = []
    for name in ("a", "b"):
        out = tmp_path / f"{name}.{fmt}"
        shoal("plot", "snapshot", run["h5"], "--analysis", run["analysis"], "--out", out)
        images.append(out.read_bytes())
    assert images[0] == images[1]


def test_quiet_prints_nothing(run, tmp_path):
    result = shoal("plot", "series", run["analysis"], "--out", tmp_path / "s.png", "--quiet")
    assert result.stderr == "" and result.stdout == "" and (tmp_path / "s.png").exists()
    for name in ("h5", "analysis"):
        shutil.copy(run[name], tmp_path)
    result = shoal("xdmf", tmp_path / "school.h5", "--quiet")
    assert result.stderr == "" and result.stdout == "" and (tmp_path / "school.xdmf").exists()


def test_snapshot_and_movie_of_a_file_with_the_layout_alone(run, tmp_path):
    import h5py
    layout = tmp_path / "layout.h5"
    with h5py.File(run["h5"], "r") as f, h5py.File(layout, "w") as g:
        for name in ("x", "y", "theta", "time"):
            g[f"frames/{name}"] = f[f"frames/{name}"][()]
    shoal("plot", "snapshot", layout, "--time", 3, "--out", tmp_path / "s.png")
    assert not_blank(tmp_path / "s.png")
    shoal("movie", layout, "--to", 1, "--size", "320x320", "--out", tmp_path / "m.mp4", "--quiet")
    assert (tmp_path / "m.mp4").stat().st_size > 1000
