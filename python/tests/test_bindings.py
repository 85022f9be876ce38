"""shoal._core, the compiled bindings: a Python run is the command's, bit for bit; the numpy arrays
are the simulation's memory; the analyses on arrays are shoal analyze's; every bad argument
raises with the command line's message."""
import functools
import json
import math
import operator
import os
import signal
import subprocess
import threading

import h5py
import numpy as np
import pytest

import shoal

# A build without the bindings has no module: nothing to test here.
if os.environ.get("SHOAL_PYTHON_BINDINGS") == "OFF":
    pytest.skip("built with SHOAL_ENABLE_PYTHON_BINDINGS=OFF", allow_module_level=True)
from conftest import shoal as shoal_command


def h5diff(a, b):
    result = subprocess.run(["h5diff", str(a), str(b)], capture_output=True, text=True)
    return result.returncode, result.stdout + result.stderr


@pytest.fixture(scope="module")
def command_run(tmp_path_factory):
    """60 fish to T = 0.5 by the command, a frame every 10 steps."""
    folder = tmp_path_factory.mktemp("bindings")
    h5 = folder / "command.h5"
    shoal_command("run", "--N", 60, "--T", 0.5, "--save-every", 10, "--seed", 4, "--out", h5,
                  "--quiet")
    return h5


def test_run_is_the_command_bit_for_bit(command_run, tmp_path):
    out = tmp_path / "python.h5"
    summary = shoal.run(N=60, T=0.5, save_every=10, seed=4, out=str(out), quiet=True)
    code, text = h5diff(command_run, out)
    assert code == 0, text
    assert summary["status"] == 0 and summary["steps"] == 50 and summary["frames"] == 6
    assert summary["path"] == str(out) and summary["N"] == 60 and summary["flow"] == "direct"
    with h5py.File(out, "r") as f:
        p = f["frames/polarization"][()]
    assert summary["mean_polarization"] == pytest.approx(p.mean(), rel=1e-13)  # every frame
    # The analysis's P, over the last 80 % of the frames (4 of 6), under the analysis's name.
    assert summary["polarization_mean_last80"] == pytest.approx(p[2:].mean(), rel=1e-13)
    assert summary["polarization_std_last80"] == pytest.approx(p[2:].std(), rel=1e-12)
    analysed = shoal.analyze(out, quiet=True, clusters=False, correlation=False)
    assert summary["polarization_mean_last80"] == pytest.approx(
        analysed["polarization_mean_last80"], rel=1e-12)
    assert summary["time"] == 0.5
    # A config file as --config reads it, keywords winning; os.PathLike paths.
    config = tmp_path / "run.toml"
    config.write_text("[run]\nN = 60\nT = 0.3\nsave-every = 10\nseed = 4\n")
    again = shoal.run(config=config, T=0.5, out=tmp_path / "config.h5", quiet=True)
    assert again["steps"] == 50
    assert h5diff(command_run, tmp_path / "config.h5")[0] == 0


def test_the_attribute_spellings_are_keywords_too(command_run, tmp_path):
    # I_a, I_n, I_f (the files' attributes) name Ia, In, If, as on the command line.
    out = tmp_path / "aliases.h5"
    shoal.run(N=60, T=0.5, save_every=10, seed=4, I_a=9.0, I_n=0.5, I_f=0.01, out=out, quiet=True)
    assert h5diff(command_run, out)[0] == 0
    sim = shoal.Simulation(N=60, seed=4, I_a=3.0)
    with h5py.File(out, "r") as f:
        assert f.attrs["I_a"] == 9.0
    assert shoal.Simulation(N=60, seed=4, Ia=3.0).x.tolist() == sim.x.tolist()
    with pytest.raises(ValueError, match="--I_a must be at least 0"):
        shoal.run(I_a=-1, out=tmp_path / "bad.h5")
    with pytest.raises(ValueError, match="given twice"):
        shoal.run(Ia=1, I_a=2, out=tmp_path / "bad.h5")


def test_simulation_steps_as_the_command(command_run):
    sim = shoal.Simulation(N=60, seed=4)
    assert sim.step_count == 0 and sim.time == 0.0 and sim.N == 60 and sim.flow == "direct"
    with h5py.File(command_run, "r") as f:
        np.testing.assert_array_equal(sim.x, f["frames/x"][0])
        sim.step(50)
        assert sim.step_count == 50 and sim.time == 0.5
        np.testing.assert_array_equal(sim.x, f["frames/x"][-1])
        np.testing.assert_array_equal(sim.y, f["frames/y"][-1])
        np.testing.assert_array_equal(sim.theta, f["frames/theta"][-1])
        assert sim.P == f["frames/polarization"][-1]
    # The Serial backend: the same numbers (the noise is keyed on seed, step and swimmer).
    serial = shoal.Simulation(N=60, seed=4, backend="serial", delaunay="rebuild")
    serial.step(50)
    np.testing.assert_array_equal(serial.x, sim.x)


def test_arrays_are_the_simulations_memory():
    sim = shoal.Simulation(N=40, seed=2)
    x, theta = sim.x, sim.theta
    before = x.copy()
    assert not x.flags.writeable and not x.flags.owndata
    assert x.ctypes.data == sim.x.ctypes.data  # the same memory at every access
    sim.step(5)
    assert not np.array_equal(x, before)  # the step moved what the old array shows
    np.testing.assert_array_equal(x, sim.x)
    np.testing.assert_array_equal(theta, sim.theta)
    with pytest.raises(ValueError):
        x[0] = 1.0
    del sim  # the arrays keep the simulation alive
    assert np.isfinite(x).all() and x.shape == (40,)


def test_write_and_restart(tmp_path):
    sim = shoal.Simulation(N=50, seed=9, If=0.02)
    sim.step(20)
    path = tmp_path / "state.h5"
    sim.write(path, save_every=10)
    again = shoal.Simulation.restart(path)
    assert again.step_count == 20 and again.N == 50
    np.testing.assert_array_equal(again.x, sim.x)
    sim.step(30)
    again.step(30)
    np.testing.assert_array_equal(again.x, sim.x)
    np.testing.assert_array_equal(again.theta, sim.theta)
    # The command continues the written file to the same state.
    shoal_command("run", "--restart", path, "--T", 0.5, "--quiet")
    with h5py.File(path, "r") as f:
        assert f["frames/step"][()].tolist() == [20, 30, 40, 50]
        np.testing.assert_array_equal(f["frames/x"][-1], sim.x)
    with pytest.raises(ValueError, match="exists; pass overwrite=True"):
        sim.write(path)


def test_flow_switch_and_initial_headings_as_the_command(tmp_path):
    h5 = tmp_path / "command.h5"
    shoal_command("run", "--N", 60, "--T", 0.3, "--save-every", 10, "--seed", 4, "--If", 0.05,
                  "--flow-switch-distance", 0.1, "--initial-headings", "aligned", "--out", h5,
                  "--quiet")
    sim = shoal.Simulation(N=60, seed=4, If=0.05, flow_switch_distance=0.1,
                           initial_headings="aligned")
    assert (sim.theta == 0).all()
    sim.step(30)
    with h5py.File(h5, "r") as f:
        assert f.attrs["flow_switch_distance"] == 0.1
        assert f.attrs["initial_headings"] == "aligned"
        np.testing.assert_array_equal(sim.x, f["frames/x"][-1])
        np.testing.assert_array_equal(sim.theta, f["frames/theta"][-1])
    # Written and restarted, the Simulation keeps its H (and the command goes on with it).
    path = tmp_path / "state.h5"
    sim.write(path)
    with h5py.File(path, "r") as f:
        assert f.attrs["flow_switch_distance"] == 0.1
        assert f.attrs["initial_headings"] == "aligned"
    again = shoal.Simulation.restart(path)
    sim.step(10)
    again.step(10)
    np.testing.assert_array_equal(again.x, sim.x)
    out = tmp_path / "python.h5"
    shoal.run(N=60, T=0.3, save_every=10, seed=4, If=0.05, flow_switch_distance=0.1,
              initial_headings="aligned", out=str(out), quiet=True)
    assert h5diff(h5, out)[0] == 0
    assert shoal.io.read_trajectory(out).run_parameter("flow_switch_distance") == 0.1


def test_ctrl_c_stops_a_long_step_cleanly():
    sim = shoal.Simulation(N=30, seed=1)
    # Python's own Ctrl-C handler, as at an interactive prompt: a process started with SIGINT
    # ignored (a script's background job, as CI's shell may be) has none, and the signal would
    # never arrive.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.step(10**6)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    done = sim.step_count
    assert 0 < done < 10**6
    assert np.isfinite(sim.x).all() and sim.time == pytest.approx(done * 0.01)
    sim.step(2)  # and it goes on
    assert sim.step_count == done + 2


@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    """120 fish without the flow (v = p, so that C(r) is a function of the frame alone), analysed
    by the command."""
    folder = tmp_path_factory.mktemp("analysed")
    h5 = folder / "school.h5"
    shoal_command("run", "--N", 120, "--T", 2, "--save-every", 50, "--If", 0, "--seed", 5,
                  "--out", h5, "--quiet")
    shoal_command("analyze", h5, "--quiet")
    return h5


def test_analyze_is_the_command(analysed, tmp_path):
    out, summary_path = tmp_path / "python.analysis.h5", tmp_path / "python.summary.json"
    summary = shoal.analyze(analysed, out=str(out), json=str(summary_path), quiet=True)
    # Every dataset and attribute alike, but the attribute that names the file itself.
    with h5py.File(analysed.with_suffix(".analysis.h5"), "r") as a, h5py.File(out, "r") as b:
        names = []
        a.visit(names.append)
        other = []
        b.visit(other.append)
        assert names == other and len(names) > 20
        for name in ["/", *names]:
            keys = set(a[name].attrs) - {"analysis_file"}
            assert keys == set(b[name].attrs) - {"analysis_file"}
            for k in keys:
                np.testing.assert_array_equal(a[name].attrs[k], b[name].attrs[k])
            if isinstance(a[name], h5py.Dataset):
                np.testing.assert_array_equal(a[name][()], b[name][()], err_msg=name)
        assert b.attrs["analysis_file"] == str(out)
    with open(analysed.with_suffix(".summary.json")) as f:
        command = json.load(f)
    assert summary.keys() == command.keys()
    differ = [k for k in summary if k not in ("source", "analysis_file") and summary[k] != command[k]
              and not (summary[k] != summary[k])]  # NaN is not itself
    assert differ == []
    bare = shoal.analyze(analysed, out=str(tmp_path / "b.h5"), json=str(tmp_path / "b.json"),
                         from_=1, clusters=False, correlation=False, quiet=True)
    assert bare["frames_analysed"] == 3  # t = 1, 1.5, 2


def test_analyses_on_arrays_are_the_commands(analysed):
    with h5py.File(analysed, "r") as run, \
            h5py.File(analysed.with_suffix(".analysis.h5"), "r") as a:
        for f in range(run["frames/x"].shape[0]):
            x, y, theta = run["frames/x"][f], run["frames/y"][f], run["frames/theta"][f]
            labels = shoal.hdbscan(x, y)
            np.testing.assert_array_equal(labels, a["clusters/labels"][f])
            d = shoal.neighbour_distances(x, y)
            assert (d["nnd"], d["vnd"], d["second_shell"]) == (
                a["series/nnd"][f], a["series/vnd"][f], a["series/vnd_second_shell"][f])
            assert d["vnd_second_shell"] == d["second_shell"]  # the files' name too
            np.testing.assert_array_equal(d["vnd_second_shell_per_fish"], d["second_shell_per_fish"])
            assert d["nnd_per_fish"].mean() == pytest.approx(d["nnd"], rel=1e-14)
            # C(r) of the velocity fluctuations, v = p, about the mean (summed in order, as the
            # command does), out to the group length and one bin.
            vx, vy = [math.cos(t) for t in theta], [math.sin(t) for t in theta]
            mx = functools.reduce(operator.add, vx) / len(vx)
            my = functools.reduce(operator.add, vy) / len(vy)
            c = shoal.correlation(x, y, np.array(vx) - mx, np.array(vy) - my, bin_width=0.5,
                                  max_r=a["series/group_length"][f] + 0.5, subtract_mean=False)
            row = a["correlation/velocity"][f][:len(c["c"])]
            np.testing.assert_array_equal(c["c"], row)
            np.testing.assert_array_equal(c["r"], a["correlation/r"][:len(c["r"])])
            assert c["zero_crossing"] == a["series/xi"][f]
            assert len(c["c"]) > 4
            # Given the velocities themselves, the same: the mean is subtracted by default.
            v = shoal.correlation(x, y, vx, vy, max_r=a["series/group_length"][f] + 0.5)
            np.testing.assert_allclose(v["c"], row, rtol=1e-12, atol=1e-14)
            assert v["xi"] == v["zero_crossing"] == pytest.approx(a["series/xi"][f], rel=1e-12)
            assert "xi_speed" not in v  # the analysis's xi_speed is of the speed, a scalar


def test_correlation_of_a_scalar_field_has_the_analysis_names():
    rng = np.random.default_rng(1)
    x, y = rng.uniform(0, 10, 200), rng.uniform(0, 10, 200)
    s = np.sin(x / 3) + 2.0  # a smooth field about a mean near 2
    c = shoal.correlation(x, y, s, max_r=10)
    mean = functools.reduce(operator.add, s.tolist()) / len(s)  # in order, as the core sums
    d = shoal.correlation(x, y, s - mean, max_r=10, subtract_mean=False)
    np.testing.assert_array_equal(c["c"], d["c"])
    assert c["xi_speed"] == c["exponential_length"] and math.isfinite(c["xi_speed"])
    assert c["xi"] == c["zero_crossing"] and c["xi_reason"] == ""


def test_correlation_of_too_few_fish_has_no_xi_as_the_analysis():
    # Two fish: the one pair's fluctuations are opposite (C = -1), and the interpolation from
    # C(0) = 1 crosses at half the bin's centre whatever the fish do: the analysis writes NaN.
    c = shoal.correlation(np.array([0.0, 0.3]), np.array([0.0, 0.0]), np.array([1.0, 0.2]),
                          np.array([0.0, 0.1]), max_r=2)
    assert c["zero_crossing"] == pytest.approx(0.125)
    assert math.isnan(c["xi"]) and "pairs" in c["xi_reason"]


# Each bad argument: the exception, and the command's arguments that give the same message.
BAD_RUNS = [
    (dict(N=0), ["--N", "0"]),
    (dict(Ia=-1), ["--Ia", "-1"]),
    (dict(dt=1000), ["--dt", "1000"]),
    (dict(seed=-1), ["--seed", "-1"]),
    (dict(T=0.016), ["--T", "0.016"]),
    (dict(flow="fast"), ["--flow", "fast"]),
    (dict(save_every=0), ["--save-every", "0"]),
    (dict(n=10), ["--n", "10"]),
    (dict(Ia=float("nan")), ["--Ia", "nan"]),
    (dict(out="nodir/a.h5"), ["--out", "nodir/a.h5"]),
]


@pytest.mark.parametrize("keywords,args", BAD_RUNS)
def test_bad_run_arguments_raise_the_command_lines_message(keywords, args, tmp_path):
    with pytest.raises(ValueError) as error:
        shoal.run(quiet=True, **keywords)
    result = shoal_command("run", *args, "--quiet", check=False, cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip() == f"shoal: error: {error.value}"


def test_bad_arguments_raise(analysed, tmp_path):
    with pytest.raises(TypeError, match="--N must be an integer"):
        shoal.Simulation(N="100")
    with pytest.raises(TypeError, match="--N must be an integer"):
        shoal.Simulation(N=10.0)
    with pytest.raises(TypeError, match="--Ia must be a number"):
        shoal.Simulation(Ia="9")
    with pytest.raises(TypeError, match="--overwrite must be true or false"):
        shoal.run(overwrite=1)
    with pytest.raises(TypeError, match="--flow must be a string"):
        shoal.Simulation(flow=1)
    with pytest.raises(ValueError, match=r"--seed must be from 0 to 9223372036854775807"):
        shoal.Simulation(seed=2**70)
    # A Simulation steps as asked: no end time, and the message says how to step instead.
    with pytest.raises(ValueError, match=r"shoal.Simulation takes no T .*sim.step\(500\) for "
                                         r"T = 5 at dt = 0.01"):
        shoal.Simulation(T=5)
    with pytest.raises(ValueError, match=r"sim.step\(250\) for T = 5 at dt = 0.02"):
        shoal.Simulation(dt=0.02, T=5)
    with pytest.raises(ValueError, match=r"takes no save_every .*sim.write\(path"):
        shoal.Simulation(save_every=10)
    with pytest.raises(ValueError, match="unknown option --n; did you mean --N"):
        shoal.Simulation(n=10)  # no option of either: the command line's message
    with pytest.raises(ValueError, match=r"--gamma must be in \[0, 1\] \(got 2\)"):
        shoal.Simulation(gamma=2)
    with pytest.raises(ValueError, match="--backend must be one of"):
        shoal.Simulation(backend="gpu")
    existing = tmp_path / "a.h5"
    existing.write_bytes(b"")
    with pytest.raises(ValueError, match="exists; pass --overwrite"):
        shoal.run(out=str(existing), quiet=True)
    with pytest.raises(ValueError, match="does not exist"):
        shoal.Simulation.restart(str(tmp_path / "missing.h5"))
    sim = shoal.Simulation(N=10)
    with pytest.raises(ValueError, match="at least 0"):
        sim.step(-1)
    with pytest.raises(TypeError):
        sim.step("1")
    # analyze: the command's checks and messages.
    with pytest.raises(ValueError, match="--every must be at least 1"):
        shoal.analyze(analysed, every=0)
    with pytest.raises(ValueError, match=r"--min-cluster-size must be from 2 to 2147483647 \(got 1\)"):
        shoal.analyze(analysed, min_cluster_size=1)
    with pytest.raises(ValueError, match="unknown option --bogus"):
        shoal.analyze(analysed, bogus=1)
    with pytest.raises(ValueError, match="does not exist|cannot"):
        shoal.analyze(tmp_path / "missing.h5")
    with pytest.raises(ValueError, match="exist"):
        shoal.analyze(analysed)  # its outputs exist: --overwrite, as the command says
    # The analyses on arrays.
    x = np.arange(10.0)
    with pytest.raises(ValueError, match="differ in length"):
        shoal.hdbscan(x, x[:-1])
    with pytest.raises(ValueError, match=r"--min-cluster-size must be from 2 to 2147483647 \(got 1\)"):
        shoal.hdbscan(x, x, min_cluster_size=1)
    with pytest.raises(TypeError, match="one-dimensional"):
        shoal.hdbscan(np.zeros((2, 2)), x)
    with pytest.raises(ValueError, match="positive"):
        shoal.correlation(x, x, x, bin_width=0, max_r=1)
    with pytest.raises(ValueError):
        shoal.neighbour_distances(np.zeros(3), np.zeros(3))  # coincident points
