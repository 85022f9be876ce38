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
        with pytest.warns(io.ShoalFileWarning, match="not found"):  # no run.h5 beside it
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


def test_import_shoal_gives_its_modules_on_first_use():
    """`import shoal; shoal.io` works, and loads neither matplotlib nor the core until asked."""
    import subprocess
    import sys
    code = ("import sys, shoal\n"
            "assert set(dir(shoal)) >= {'io', 'plot', 'movie', 'Simulation', 'correlation'}\n"
            "assert shoal.io.read_analysis\n"
            "assert 'matplotlib' not in sys.modules and 'shoal._core' not in sys.modules\n"
            "assert shoal.plot.series and 'matplotlib' in sys.modules\n"
            "assert shoal.io is sys.modules['shoal.io']\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


@pytest.fixture(scope="module")
def from_parent(tmp_path_factory):
    """A run analysed from its parent folder, as `shoal analyze runs/a.h5`."""
    from conftest import shoal as shoal_command
    folder = tmp_path_factory.mktemp("parent")
    (folder / "runs").mkdir()
    shoal_command("run", "--N", 40, "--T", 0.2, "--save-every", 10, "--seed", 6, "--Ia", 4,
                  "--In", 0.3, "--out", "runs/a.h5", "--quiet", cwd=folder)
    shoal_command("analyze", "runs/a.h5", "--quiet", cwd=folder)
    return folder


def test_an_analysis_names_its_run_from_any_folder(from_parent, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # neither the folder it was made in nor the run's
    path = str(from_parent / "runs" / "a.analysis.h5")
    a = io.read_analysis(path)
    assert a.attrs["source"] == "runs/a.h5"
    assert a.attrs["source_absolute"] == str(from_parent / "runs" / "a.h5")
    run = io.read_trajectory(str(from_parent / "runs" / "a.h5"))
    assert a.run_attrs == run.attrs
    assert (a.run_parameter("I_a"), a.run_parameter("I_n"), a.run_parameter("seed")) == (4, 0.3, 6)
    # The run moved away: the analysis's own record still gives them.
    moved = tmp_path / "copy.analysis.h5"
    moved.write_bytes((from_parent / "runs" / "a.analysis.h5").read_bytes())
    assert io.read_analysis(str(moved)).run_parameter("I_a") == 4


def test_an_older_analysis_finds_its_run_or_says_it_cannot(from_parent, tmp_path, monkeypatch):
    """An analysis without /run (before it was recorded) reads the run at its source, from the
    working folder or beside it; where there is none it warns, and run_parameter raises."""
    old = tmp_path / "old.analysis.h5"
    old.write_bytes((from_parent / "runs" / "a.analysis.h5").read_bytes())
    with h5py.File(old, "a") as f:
        del f["run"]
        del f.attrs["source_absolute"]
    monkeypatch.chdir(from_parent)  # where `runs/a.h5` is
    assert io.read_analysis(str(old)).run_parameter("I_a") == 4
    monkeypatch.chdir(tmp_path)
    with pytest.warns(io.ShoalFileWarning, match="its run 'runs/a.h5' is not found"):
        a = io.read_analysis(str(old))
    assert a.run_attrs == {} and "not found" in a.run_problem
    with pytest.raises(io.ShoalFileError, match="does not record its run's parameters"):
        a.run_parameter("I_a")
    assert a.run_parameter("I_a", None) is None  # only when asked for
    assert a.run_parameter("N") == 40  # the analysis's own


def test_run_parameters_by_either_spelling_and_unknown_names_fail(from_parent, tmp_path):
    a = io.read_analysis(str(from_parent / "runs" / "a.analysis.h5"))
    assert a.run_parameter("Ia") == a.run_parameter("I_a") == 4
    assert a.run_parameter("In") == 0.3 and a.run_parameter("If") == a.run_parameter("I_f")
    assert a.run_parameter("save-every") == a.run_parameter("save_every") == 10
    with pytest.raises(KeyError, match=r"'Iq' is not a run parameter.*I_a or Ia"):
        a.run_parameter("Iq")
    t = io.read_trajectory(str(from_parent / "runs" / "a.h5"))
    assert t.run_parameter("Ia") == 4 and t.run_parameter("sort-every") == 0
    # A file with the layout alone records no model parameter: said, not None.
    layout = tmp_path / "layout.h5"
    with h5py.File(from_parent / "runs" / "a.h5", "r") as f, h5py.File(layout, "w") as g:
        for name in ("x", "y", "theta", "time"):
            g[f"frames/{name}"] = f[f"frames/{name}"][()]
    bare = io.read_trajectory(str(layout))
    assert bare.run_parameter("N") == 40  # the frames' width
    with pytest.raises(io.ShoalFileError, match="records no I_a"):
        bare.run_parameter("Ia")
    assert bare.run_parameter("Ia", default=float("nan")) != 0
