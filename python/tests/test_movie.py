"""`shoal movie`: an H.264 movie that ffprobe reads with the frames asked for."""
import json
import subprocess

import numpy as np
import pytest

from conftest import shoal
from shoal import io


def probe(path):
    out = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                          "-show_entries", "stream=codec_name,pix_fmt,width,height,nb_read_frames,"
                          "avg_frame_rate:format=duration", "-of", "json", str(path)],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def test_movie_of_the_analysed_frames(run, tmp_path):
    out = tmp_path / "school.mp4"
    result = shoal("movie", run["h5"], "--analysis", run["analysis"], "--from", 1, "--to", 5,
                   "--every", 2, "--fps", 10, "--size", "480x360", "--out", out)
    a = io.read_analysis(str(run["analysis"]))
    frames = len([t for t in a.time if 1 - 1e-9 <= t <= 5 + 1e-9][::2])
    p = probe(out)
    stream = p["streams"][0]
    assert stream["codec_name"] == "h264" and stream["pix_fmt"] == "yuv420p"
    assert (stream["width"], stream["height"]) == (480, 360)
    assert int(stream["nb_read_frames"]) == frames == 9
    assert stream["avg_frame_rate"] == "10/1"
    assert float(p["format"]["duration"]) == pytest.approx(frames / 10, abs=0.051)
    assert "frames/s" in result.stderr


def test_an_existing_movie_is_kept_unless_overwrite(run, tmp_path):
    """As shoal run and analyze: an existing --out is an error (status 2, the file untouched)
    unless --overwrite, which replaces it."""
    out = tmp_path / "m.mp4"
    out.write_bytes(b"my movie")
    result = shoal("movie", run["h5"], "--size", "160x160", "--every", 8, "--out", out, "--quiet",
                   check=False)
    assert result.returncode == 2
    assert f"output file '{out}' exists; pass --overwrite to replace it" in result.stderr
    assert out.read_bytes() == b"my movie"
    shoal("movie", run["h5"], "--size", "160x160", "--every", 8, "--out", out, "--quiet",
          "--overwrite")
    assert int(probe(out)["streams"][0]["nb_read_frames"]) == 4


def test_movie_of_every_frame(run, tmp_path):
    out = tmp_path / "all.mp4"
    shoal("movie", run["h5"], "--size", "320x320", "--out", out, "--quiet")
    assert int(probe(out)["streams"][0]["nb_read_frames"]) == 25


@pytest.mark.parametrize("args, message", [
    (["{h5}", "--from", "7"], "--from 7 is outside"),
    (["{h5}", "--from", "4", "--to", "2"], "is after --to"),
    (["{h5}", "--out", "{folder}/m.avi"], "must be .mp4"),
    (["{h5}", "--size", "321x320"], "even sizes"),
    (["{analysis}"], "is not a shoal-trajectory file"),
    (["{h5}", "--analysis", "{h5}"], "is not a shoal-analysis file"),
    (["{h5}", "--every", "0"], "--every"),
])
def test_bad_movie_input(run, args, message):
    args = [a.format(**run) for a in args]
    before = sorted(p.name for p in run["folder"].iterdir())
    result = shoal("movie", *args, check=False)
    assert result.returncode == 2, result.stderr
    assert message in result.stderr
    assert sorted(p.name for p in run["folder"].iterdir()) == before


def test_the_view_holds_every_fish_and_arrow(run):
    from shoal import movie, plot
    t, a = io.read_trajectory(str(run["h5"])), io.read_analysis(str(run["analysis"]))
    indices = movie.frames_of(t, a, None, None, 1)
    half, scale = movie.movie_view(t, a, indices)
    reach = 0.0
    for i in indices:
        frame = io.analysis_frame(t, a, i)
        centre = np.array([frame.x.mean(), frame.y.mean()])
        origins, vectors = plot.arrows_of(frame)
        assert len(origins) == 1 + len(a.clusters_of(list(a.index).index(i))["label"])
        tips = np.abs(origins + scale * vectors - centre).max()
        fish = max(np.abs(frame.x - centre[0]).max(), np.abs(frame.y - centre[1]).max())
        assert tips <= half and fish <= half
        reach = max(reach, tips, fish)
    assert half <= 1.1 * reach  # and not much more


def test_a_stray_is_left_out_of_the_movie_s_view(run, tmp_path):
    """One fish moved 10^4 away in every frame: the view is that of the others (at most the
    original's), centred on them, unless all_fish."""
    import shutil

    import h5py

    from shoal import movie
    path = tmp_path / "stray.h5"
    shutil.copy(run["h5"], path)
    t = io.read_trajectory(str(run["h5"]))
    indices = movie.frames_of(t, None, None, None, 1)
    before, _ = movie.movie_view(t, None, indices)
    with h5py.File(path, "r+") as f:
        f["frames/x"][:, 0] = 1e4
    stray = io.read_trajectory(str(path))
    half, _ = movie.movie_view(stray, None, indices)
    assert 0.5 * before < half <= before * (1 + 1e-12)
    frame = stray.frame(indices[-1])
    cx, cy, held = movie.view_centre(frame.x, frame.y)
    assert np.allclose((cx, cy), (frame.x[1:].mean(), frame.y[1:].mean())) and not held[0]
    assert movie.movie_view(stray, None, indices, all_fish=True)[0] > 1e4 - 100
