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


def test_frames_read_in_any_order_and_in_blocks(run, tmp_path, monkeypatch):
    """read_frames and iter_frames give the file's rows, in the order asked, repeats and all,
    over blocks of frames as over one."""
    t = io.read_trajectory(str(run["h5"]))
    with h5py.File(run["h5"], "r") as f:
        x, y, theta = f["frames/x"][()], f["frames/y"][()], f["frames/theta"][()]
    for indices, rows in (([7, 2, 7, 24], [7, 2, 7, 24]), ([3, 5, 9], [3, 5, 9]),
                          (slice(None, None, 6), [0, 6, 12, 18, 24]), (None, range(25)),
                          ([], [])):
        rx, ry, rtheta = t.read_frames(indices)
        rows = list(rows)
        assert rx.shape == (len(rows), 150)
        np.testing.assert_array_equal(rx, x[rows])
        np.testing.assert_array_equal(ry, y[rows])
        np.testing.assert_array_equal(rtheta, theta[rows])
    (only,) = t.read_frames([4], names="theta")
    np.testing.assert_array_equal(only, theta[[4]])
    with pytest.raises(io.ShoalFileError, match="has no frame 25 \\(it has 25\\)"):
        t.read_frames([3, 25])
    with pytest.raises(KeyError, match="'z' is not a frame dataset"):
        t.read_frames(names=("x", "z"))
    monkeypatch.setattr(io, "_BLOCK_VALUES", 3 * 150 * 4)  # blocks of 4 frames
    frames = list(t.iter_frames([24, 1, 2, 3, 4, 5, 0]))
    assert [fr.time for fr in frames] == [float(t.time[i]) for i in (24, 1, 2, 3, 4, 5, 0)]
    for fr, i in zip(frames, (24, 1, 2, 3, 4, 5, 0)):
        np.testing.assert_array_equal(fr.x, x[i])
        np.testing.assert_array_equal(fr.theta, theta[i])
    assert len(list(t.iter_frames())) == 25
    # The complete frames only: a row of x beyond the times is no frame.
    longer = tmp_path / "longer.h5"
    with h5py.File(longer, "w") as g:
        g["frames/x"], g["frames/y"], g["frames/theta"] = x, y, theta
        g["frames/time"] = t.time[:24]
    assert io.read_trajectory(str(longer)).read_frames()[0].shape == (24, 150)


def test_labels_read_in_any_order_and_in_blocks(run, monkeypatch):
    a = io.read_analysis(str(run["analysis"]))
    with h5py.File(run["analysis"], "r") as f:
        labels = f["clusters/labels"][()]
    assert labels.shape == (25, 150) and labels.max() >= 0
    np.testing.assert_array_equal(a.read_labels(), labels)
    np.testing.assert_array_equal(a.read_labels([9, 0, 9]), labels[[9, 0, 9]])
    monkeypatch.setattr(io, "_BLOCK_VALUES", 150 * 3)  # blocks of 3 frames
    got = list(a.iter_labels(range(3, 11)))
    assert len(got) == 8
    np.testing.assert_array_equal(np.array(got), labels[3:11])
    with pytest.raises(io.ShoalFileError, match="has no analysed frame 25"):
        a.read_labels([25])
    bare = io.read_analysis(str(run["bare"]))
    with pytest.raises(io.ShoalFileError, match=r"has no clusters \(analysed with --no-"):
        bare.read_labels()


def test_a_dataset_s_attribute_and_a_file_s_format(run, tmp_path):
    import shutil
    path = tmp_path / "a.analysis.h5"
    shutil.copy(run["analysis"], path)
    with h5py.File(path, "a") as f:
        f["correlation/velocity"].attrs["undefined_reason"] = np.bytes_("one fish")
        f["correlation/velocity"].attrs["bins"] = np.int32(7)
    a = io.read_analysis(str(path))
    assert a.dataset_attribute("correlation/velocity", "undefined_reason") == "one fish"
    assert a.dataset_attribute("correlation/velocity", "bins") == 7
    assert a.dataset_attribute("correlation/velocity", "none", default=-1) == -1
    assert a.dataset_attribute("no/such", "undefined_reason") is None
    gone = io.Analysis(path=str(tmp_path / "gone.h5"), attrs={}, index=np.arange(0),
                       step=np.arange(0), time=np.arange(0), series={})
    assert gone.dataset_attribute("correlation/velocity", "undefined_reason", "none") == "none"

    assert io.file_format(str(run["h5"])) == io.TRAJECTORY_FORMAT
    assert io.file_format(str(path)) == io.ANALYSIS_FORMAT
    init = tmp_path / "init.h5"
    with h5py.File(init, "w") as f:
        f["frames/x"] = np.zeros((1, 3))
    assert io.file_format(str(init)) == ""
    text = tmp_path / "text.h5"
    text.write_text("not HDF5")
    with pytest.raises(io.ShoalFileError, match="is not an HDF5 file"):
        io.file_format(str(text))
    with pytest.raises(io.ShoalFileError, match="does not exist"):
        io.file_format(str(tmp_path / "none.h5"))


def test_stem_and_the_single_frame_readers(run):
    """One rule for the name of a file made from another (stem), and frame/labels say what is
    missing as read_frames/read_labels do."""
    assert io.stem("runs/a.analysis.h5") == "runs/a" and io.stem("runs/a.h5") == "runs/a"
    assert io.stem("study/summary.csv") == "study/summary" and io.stem("a.txt") == "a.txt"
    t = io.read_trajectory(str(run["h5"]))
    with pytest.raises(io.ShoalFileError, match="has no frame 25 \\(it has 25\\)"):
        t.frame(25)
    with pytest.raises(io.ShoalFileError, match="has no frame -1 \\(it has 25\\)"):
        t.frame(-1)
    bare = io.read_analysis(str(run["bare"]))
    with pytest.raises(io.ShoalFileError, match=r"has no clusters \(analysed with --no-"):
        bare.labels(0)


def test_an_imported_trajectory_names_each_fish_by_its_trackers_id(tmp_path):
    """shoal import orders a tracker's fish by their numbers and records their ids: fish k of
    the file is the tracker's fish fish_ids[k]; a simulated run has none."""
    from conftest import shoal
    rows = ["frame,id,x,y"] + [f"{k},{i},{i},{k}" for k in range(3) for i in (12, 2, 0, 10, 1)]
    (tmp_path / "tracks.csv").write_text("\n".join(rows) + "\n")
    shoal("import", tmp_path / "tracks.csv", "--out", tmp_path / "tracks.h5", "--quiet")
    run = io.read_trajectory(str(tmp_path / "tracks.h5"))
    assert run.fish_ids == ("0", "1", "2", "10", "12")
    np.testing.assert_array_equal(run.frame(0).x, [0, 1, 2, 10, 12])
    # Its analysis carries the ids through.
    shoal("analyze", tmp_path / "tracks.h5", "--quiet", "--no-clusters", "--no-correlation")
    assert io.read_analysis(str(tmp_path / "tracks.analysis.h5")).fish_ids == run.fish_ids
    shoal("run", "--N", 5, "--T", 0.1, "--out", tmp_path / "run.h5", "--quiet")
    assert io.read_trajectory(str(tmp_path / "run.h5")).fish_ids is None
    shoal("analyze", tmp_path / "run.h5", "--quiet", "--no-clusters", "--no-correlation")
    assert io.read_analysis(str(tmp_path / "run.analysis.h5")).fish_ids is None


def test_readers_give_pandas_tables(run, tmp_path):
    """The per-frame series, the clusters' table and a study's summary as long tables, the
    arrays' values as they are; a trajectory as the long table frame, time, id, x, y, theta."""
    a = io.read_analysis(str(run["analysis"]))
    series = a.series_frame()
    assert len(series) == len(a.index) == 25
    assert list(series.columns[:3]) == ["frame", "step", "time"]
    np.testing.assert_array_equal(series["frame"], a.index)
    np.testing.assert_array_equal(series["time"], a.time)
    for name in ("polarization", "nnd", "xi", "cluster_count", "hull_area"):
        np.testing.assert_array_equal(series[name], a.series[name])
    # dPdt is on the spectrum's grid: a column only where that grid is every analysed frame.
    assert ("dPdt" in series) == (len(a.series["dPdt"]) == len(a.index))
    clusters = a.clusters_frame()
    assert len(clusters) == a.offsets[-1] > 25
    for name, column in a.table.items():
        np.testing.assert_array_equal(clusters[name], column)
    k = 7  # the rows of analysed frame k are its clusters_of
    rows = clusters[clusters["frame"] == k]
    np.testing.assert_array_equal(rows["size"], a.clusters_of(k)["size"])
    assert (rows["time"] == a.time[k]).all() and (rows["trajectory_frame"] == a.index[k]).all()
    with pytest.raises(io.ShoalFileError, match="has no clusters"):
        io.read_analysis(str(run["bare"])).clusters_frame()

    t = io.read_trajectory(str(run["h5"]))
    table = t.to_dataframe([3, 5])
    assert list(table.columns) == ["frame", "time", "id", "x", "y", "theta"]
    assert len(table) == 2 * 150 and table["id"].tolist()[:3] == [0, 1, 2]
    np.testing.assert_array_equal(table["x"][150:], t.frame(5).x)
    assert (table["time"][150:] == t.time[5]).all() and (table["frame"][150:] == 5).all()

    path = tmp_path / "summary.csv"
    path.write_text("run,status,N,Ia,seed,polarization_mean_last80\n"
                    "runs/a,complete,100,9,1,0.9\nruns/b,partial,100,4,1,\n")
    study = io.read_study_frame(str(path))
    assert list(study.columns) == ["run", "status", "N", "Ia", "seed", "polarization_mean_last80"]
    assert study["status"].tolist() == ["complete", "partial"] and study["Ia"].tolist() == [9, 4]
    assert study["polarization_mean_last80"].isna().tolist() == [False, True]


def test_an_imported_trajectory_s_table_has_the_trackers_ids(tmp_path):
    from conftest import shoal
    rows = ["frame,id,x,y"] + [f"{k},{i},{i},{k}" for k in range(3) for i in (12, 2, 0, 10, 1)]
    (tmp_path / "tracks.csv").write_text("\n".join(rows) + "\n")
    shoal("import", tmp_path / "tracks.csv", "--out", tmp_path / "tracks.h5", "--quiet")
    table = io.read_trajectory(str(tmp_path / "tracks.h5")).to_dataframe()
    assert table["id"].tolist()[:5] == [0, 1, 2, 10, 12]
    np.testing.assert_array_equal(table["x"][:5], [0, 1, 2, 10, 12])
