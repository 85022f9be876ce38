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
    assert len(list(SCRIPTS.glob("*.py"))) >= 15  # the scripts were found, each one parsed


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


def test_near_field_tabulates_a_study_by_switch_distance(tmp_path):
    """near_field.py on a small sweep of H: a row per (N, H), the N = 100 verdicts, the figure."""
    from conftest import shoal as run_shoal
    (tmp_path / "nf.toml").write_text(
        "name = 'nf'\n[run]\nN = 100\nT = 4\nsave-every = 100\n[analyze]\nfrom = 1\n"
        "[[grid]]\nflow-switch-distance = [0, 0.1]\nseeds = 2\n")
    run_shoal("sweep", tmp_path / "nf.toml", "--jobs", 1, "--threads-per-run", 1, "--quiet")
    out = _script("near_field.py", tmp_path / "nf", "--png", tmp_path / "P-H.png", cwd=tmp_path)
    rows = [line for line in out.splitlines() if line.startswith("| 100 | 9 | 0.5 |")]
    assert [row.split(" | ")[3] for row in rows] == ["0", "0.1"]
    assert all(row.split(" | ")[5] == "2" for row in rows)  # two seeds a row
    assert "- H = 0: P = " in out and "- H = 0.1: P = " in out
    assert (tmp_path / "P-H.png").stat().st_size > 10000
    assert (tmp_path / "nf" / "near_field_runs.csv").exists()  # the trajectories' numbers kept


def test_near_field_tabulates_the_density_without_flow_by_each_definition(tmp_path):
    """near_field.py on a sweep without flow at two N: the three densities a row per N, each the
    mean of its runs' summary values, and their rank correlations with N."""
    import csv
    from conftest import shoal as run_shoal
    (tmp_path / "nm.toml").write_text(
        "name = 'nm'\n[run]\nIf = 0\nT = 4\nsave-every = 100\ninitial-headings = 'aligned'\n"
        "[analyze]\nfrom = 1\n[[grid]]\nN = [60, 240]\nseeds = 2\n")
    run_shoal("sweep", tmp_path / "nm.toml", "--jobs", 1, "--threads-per-run", 1, "--quiet")
    out = _script("near_field.py", tmp_path / "nm", cwd=tmp_path)
    assert "| N | runs | N / hull area | N / (pi R_g^2) | interior Voronoi cells |" in out
    with open(tmp_path / "nm" / "summary.csv", newline="") as f:
        summary = list(csv.DictReader(f))
    for N in (60, 240):
        row = next(line for line in out.splitlines() if line.startswith(f"| {N} | 2 | "))
        cells = row.strip("| ").split(" | ")[2:]
        for cell, key in zip(cells, ("density_mean", "density_gyration_mean",
                                     "density_voronoi_mean")):
            values = [float(r[key]) for r in summary if r["N"] == str(N)]
            assert float(cell.split(" ± ")[0]) == pytest.approx(np.mean(values), abs=0.05), key
    assert out.count("ρ = ") == 3 and "| Spearman with N | 4 |" in out


def test_fmm_tolerance_passes_the_tolerance_whose_runs_match_the_direct_sum(tmp_path):
    """fmm_tolerance.py on a made-up summary: at 1e-8 and at 1e-4 the FMM runs equal the direct
    ones up to differences of either sign (each passes), at 1e-6 they are all 0.05 higher
    (differs), so the loosest that passes with every finer one is 1e-8."""
    import csv
    rng = np.random.default_rng(3)
    rows = []
    for N in (1000, 3000):
        for seed in range(1, 11):
            base = 0.8 + 0.05 * rng.random()
            common = dict(status="complete", N=N, seed=seed, clusters_mean=1.5,
                          dominant_frequency_dPdt=0.07)
            rows.append(dict(run=f"d{N}_{seed}", flow="direct", **{"flow-tol": 1e-10},
                             polarization_mean_last80=base, **common))
            for tol, shift in ((1e-8, 0.0), (1e-6, 0.05), (1e-4, 0.0)):
                noise = 0.001 * (1 if seed % 2 else -1) * rng.random()
                rows.append(dict(run=f"f{N}_{seed}_{tol}", flow="fmm", **{"flow-tol": tol},
                                 polarization_mean_last80=base + shift + noise,
                                 **dict(common, clusters_mean=1.5 + noise,
                                        dominant_frequency_dPdt=0.07 + noise)))
    with open(tmp_path / "summary.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    out = _script("fmm_tolerance.py", tmp_path / "summary.csv", cwd=tmp_path)
    verdicts = {tuple(line.split(" | ")[:3]): line.rstrip(" |").rsplit(" | ", 1)[1]
                for line in out.splitlines() if line.startswith("| 1000 | ") or line.startswith("| 3000 | ")}
    for N in ("| 1000", "| 3000"):
        assert verdicts[(N, "1e-06", "P")] == "differs"
        assert verdicts[(N, "0.0001", "P")] == verdicts[(N, "1e-08", "P")] == "same"
    assert ("The loosest tolerance indistinguishable from the direct sum at every N (1000, 3000): "
            "1e-08; with a margin of 100: 1e-10") in out
