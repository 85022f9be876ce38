"""The paper's scripts (scripts/paper) read shoal's files through shoal.io, and run on a small
run as their headers say."""
import ast
import os
import pathlib
import subprocess
import sys

import h5py
import numpy as np
import pytest

import shoal

SCRIPTS = pathlib.Path(__file__).resolve().parents[2] / "scripts" / "paper"


def test_the_scripts_read_through_shoal_io():
    """No script opens an HDF5 file with h5py but to write one (initial_state.py's --init file)."""
    readers = []
    for path in sorted(SCRIPTS.glob("*.py")):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr == "File"):
                modes = [a.value for a in node.args[1:2] if isinstance(a, ast.Constant)]
                if modes != ["w"]:
                    readers.append(f"{path.name}:{node.lineno}")
    assert readers == []
    assert len(list(SCRIPTS.glob("*.py"))) == 13


def _script(name, *args, cwd):
    env = dict(os.environ, MPLBACKEND="Agg",
               PYTHONPATH=os.path.dirname(os.path.dirname(os.path.abspath(shoal.__file__))))
    result = subprocess.run([sys.executable, str(SCRIPTS / name), *map(str, args)],
                            capture_output=True, text=True, env=env, cwd=cwd)
    assert result.returncode == 0, f"{name}: {result.stderr}"
    return result.stdout


def test_the_scripts_run_on_a_run(run, tmp_path):
    h5, analysis, folder = run["h5"], run["analysis"], run["folder"]
    t = shoal.io.read_trajectory(str(h5))
    out = _script("merges.py", analysis, cwd=tmp_path)
    assert "N = 150, 25 frames analysed, t = 0-6 (every 0.25)" in out
    out = _script("mills.py", h5, analysis, cwd=tmp_path)  # the analysis: left out, silently
    x, y, theta = t.read_frames()
    sys.path.insert(0, str(SCRIPTS))
    try:
        import mills
        p, m = mills.orders(x, y, theta)
    finally:
        sys.path.remove(str(SCRIPTS))
    np.testing.assert_allclose(p, t.polarization, rtol=1e-6, atol=1e-6)
    assert out.count(str(h5)) == 1 and f"P {p[len(p) // 5:].mean():.3f}" in out
    out = _script("summaries.py", folder / "school.summary.json", cwd=tmp_path)
    assert out.startswith("N 150 I_a 9 I_n 0.5 I_f 0.01: 1 runs")
    out = _script("ejections.py", "--threshold", 0.5, h5, cwd=tmp_path)
    assert "| 150 | 0.01 | 0.01 | 1 | 900 |" in out  # N, I_f, dt, runs, fish-time units (150 x 6)
    out = _script("cluster_xi.py", "--from", 0, f"a={analysis}", cwd=tmp_path)
    assert "| a |" in out
    _script("snapshots.py", h5, analysis, "1,6", tmp_path / "snapshots.png", cwd=tmp_path)
    assert (tmp_path / "snapshots.png").stat().st_size > 0
    _script("initial_state.py", "--N", 20, "--seed", 2, "--headings", "aligned",
            tmp_path / "init.h5", cwd=tmp_path)
    with h5py.File(tmp_path / "init.h5", "r") as f:
        assert f["frames/x"].shape == (1, 20) and not f["frames/theta"][()].any()


def test_the_scripts_that_need_scipy_run_on_a_run(run, tmp_path):
    pytest.importorskip("scipy")  # not among scripts/setup.sh's packages
    h5 = run["h5"]
    _script("find_turns.py", "--from", 0, "--half-width", 0.5, "--angle", 5, h5, cwd=tmp_path)
    out = _script("correlation_readings.py", "--from", 0, "--every", 4, "--min-p", 0,
                  "--csv", tmp_path / "readings.csv", h5, cwd=tmp_path)
    assert f"{h5} 150 9 0.5 0.01 3 " in out  # N, I_a, I_n, I_f, seed
    out = _script("xi_fit.py", f"run={tmp_path / 'readings.csv'}", cwd=tmp_path)
    assert "| run | 150 |" in out
