"""shoal.io reads the files as their layouts say."""
import h5py
import numpy as np
import pytest

from shoal import io


def test_trajectory_is_the_file(run):
    t = io.read_trajectory(str(run["h5"]))
    with h5py.File(run["h5"], "r") as f:
        assert t.frame_count == f["frames/time"].shape[0] == 25
        np.testing.assert_array_equal(t.time, f["frames/time"][()])
        np.testing.assert_array_equal(t.polarization, f["frames/polarization"][()])
        frame = t.frame(7)
        np.testing.assert_array_equal(frame.x, f["frames/x"][7])
        np.testing.assert_array_equal(frame.theta, f["frames/theta"][7])
    assert t.N == 150 and t.attrs["format"] == "shoal-trajectory"
    assert t.index_at(1.5) == 6
    with pytest.raises(io.ShoalFileError, match="not a time"):
        t.index_at(6.2)  # past the last frame (6) by more than half a spacing


def test_analysis_is_the_file(run):
    a = io.read_analysis(str(run["analysis"]))
    with h5py.File(run["analysis"], "r") as f:
        np.testing.assert_array_equal(a.series["polarization"], f["series/polarization"][()])
        np.testing.assert_array_equal(a.labels(3), f["clusters/labels"][3])
        rows = slice(f["clusters/offsets"][3], f["clusters/offsets"][4])
        np.testing.assert_array_equal(a.clusters_of(3)["size"], f["clusters/table/size"][rows])
    assert a.turn is not None and a.correlation is not None and a.has_clusters
    assert a.run_parameter("I_a") == 9  # from the trajectory beside it
    bare = io.read_analysis(str(run["bare"]))
    assert bare.turn is None and bare.correlation is None and not bare.has_clusters


def test_string_attributes_read_alike(tmp_path):
    """Fixed-length (bytes in h5py) and variable-length (str) strings both read as str."""
    for kind in ("fixed", "variable"):
        path = tmp_path / f"{kind}.h5"
        with h5py.File(path, "w") as f:
            value = np.bytes_(io.ANALYSIS_FORMAT) if kind == "fixed" else io.ANALYSIS_FORMAT
            f.attrs["format"] = value
            f.attrs["source"] = np.bytes_("run.h5") if kind == "fixed" else "run.h5"
            for name in ("index", "step", "time"):
                f[f"frames/{name}"] = np.arange(3)
            f["series/polarization"] = np.zeros(3)
        a = io.read_analysis(str(path))
        assert a.attrs["format"] == io.ANALYSIS_FORMAT and a.attrs["source"] == "run.h5"


def test_foreign_and_missing_files(run, tmp_path):
    with pytest.raises(io.ShoalFileError, match="does not exist"):
        io.read_trajectory(str(tmp_path / "none.h5"))
    with pytest.raises(io.ShoalFileError, match="not a shoal-trajectory"):
        io.read_trajectory(str(run["analysis"]))
    text = tmp_path / "text.h5"
    text.write_text("not HDF5")
    with pytest.raises(io.ShoalFileError, match="not an HDF5 file"):
        io.read_analysis(str(text))


def test_study_summary(tmp_path):
    path = tmp_path / "summary.csv"
    path.write_text("run,status,N,Ia,seed,polarization_mean_last80\n"
                    "runs/a,complete,100,9,1,0.9\nruns/b,partial,100,4,1,\n")
    s = io.read_study(str(path))
    np.testing.assert_array_equal(s["N"], [100, 100])
    assert s["status"].tolist() == ["complete", "partial"]
    assert s["polarization_mean_last80"][0] == 0.9 and np.isnan(s["polarization_mean_last80"][1])
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(io.ShoalFileError, match="not a study summary"):
        io.read_study(str(bad))


def test_any_file_with_the_layout_reads_as_a_trajectory(run, tmp_path):
    """As shoal analyze: /frames/x, y, theta and /frames/step with dt, no other attribute."""
    import h5py
    t = io.read_trajectory(str(run["h5"]))
    layout = tmp_path / "layout.h5"
    with h5py.File(run["h5"], "r") as f, h5py.File(layout, "w") as g:
        for name in ("x", "y", "theta", "step"):
            g[f"frames/{name}"] = f[f"frames/{name}"][:t.frame_count]
        g.attrs["dt"] = f.attrs["dt"]
    read = io.read_trajectory(str(layout))
    assert read.N == t.N == 150 and read.frame_count == t.frame_count and read.polarization is None
    np.testing.assert_allclose(read.time, t.time, rtol=1e-12)
    np.testing.assert_array_equal(read.frame(3).x, t.frame(3).x)
    with h5py.File(layout, "a") as g:
        del g["frames/step"]
    with pytest.raises(io.ShoalFileError, match=r"lacks /frames/time \(or /frames/step"):
        io.read_trajectory(str(layout))
