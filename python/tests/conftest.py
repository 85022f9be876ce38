"""Fixtures: small real runs and analyses made by the shoal executable (SHOAL_EXECUTABLE, set
by ctest), once per session."""
import os
import subprocess

import pytest

SHOAL = os.environ.get("SHOAL_EXECUTABLE", os.path.join(os.path.dirname(__file__), "..", "..",
                                                        "build", "shoal"))


def shoal(*args, check=True, cwd=None):
    """Runs `shoal ARGS...`; returns the CompletedProcess (text)."""
    env = dict(os.environ, OMP_PROC_BIND="false", OMP_NUM_THREADS=os.environ.get(
        "OMP_NUM_THREADS", "2"), MPLBACKEND="Agg")
    result = subprocess.run([SHOAL, *map(str, args)], capture_output=True, text=True, env=env,
                            cwd=cwd)
    if check and result.returncode != 0:
        raise AssertionError(f"shoal {' '.join(map(str, args))} exited {result.returncode}:\n"
                             f"{result.stderr}")
    return result


@pytest.fixture(scope="session")
def run(tmp_path_factory):
    """A run of 150 fish to T = 6, 25 frames, its full analysis (clusters, C(r), a turn) and an
    analysis without clusters or C(r) of every other frame."""
    folder = tmp_path_factory.mktemp("run")
    h5 = folder / "school.h5"
    shoal("run", "--N", 150, "--T", 6, "--save-every", 25, "--seed", 3, "--out", h5, "--quiet")
    shoal("analyze", h5, "--quiet", "--turn", "1:5")
    shoal("analyze", h5, "--quiet", "--no-clusters", "--no-correlation", "--every", 2,
          "--out", folder / "bare.analysis.h5", "--json", folder / "bare.summary.json")
    return {"h5": h5, "analysis": folder / "school.analysis.h5",
            "bare": folder / "bare.analysis.h5", "folder": folder}
