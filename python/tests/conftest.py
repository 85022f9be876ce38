"""Fixtures: small real runs and analyses made by the shoal executable (SHOAL_EXECUTABLE, set
by ctest), once per session.

SHOAL_TEST_PACKAGE=installed tests the package installed into this interpreter's environment (pip
install .) and that environment's `shoal` command instead of the build tree (`tree`, the
default: ctest's PYTHONPATH=build/python and build/shoal)."""
import os
import subprocess
import sysconfig

import pytest

from shoal._native import CoreMissing

PACKAGE = os.environ.get("SHOAL_TEST_PACKAGE", "tree")
if PACKAGE not in ("tree", "installed"):
    raise RuntimeError(f"SHOAL_TEST_PACKAGE must be 'tree' or 'installed' (got '{PACKAGE}')")
if PACKAGE == "installed":
    import shoal as _shoal
    _site = {os.path.realpath(sysconfig.get_path(k)) for k in ("purelib", "platlib")}
    _found = os.path.dirname(os.path.dirname(os.path.realpath(_shoal.__file__)))
    if _found not in _site:
        raise RuntimeError(f"SHOAL_TEST_PACKAGE=installed, but shoal is imported from {_found}, "
                           f"not from this environment's site-packages ({', '.join(_site)})")
    SHOAL = os.path.join(sysconfig.get_path("scripts"), "shoal")
else:
    SHOAL = os.environ.get("SHOAL_EXECUTABLE", os.path.join(os.path.dirname(__file__), "..",
                                                            "..", "build", "shoal"))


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


# A build without the Python bindings (ctest's SHOAL_PYTHON_BINDINGS=OFF, from the build's
# option) has no compiled core: a test that needs it, in this process or through a command, is
# skipped and says why. Anywhere else a core that does not load fails the test.
BINDINGS_OFF = os.environ.get("SHOAL_PYTHON_BINDINGS") == "OFF"
CORE_MISSING = "needs shoal's compiled core (shoal._core), which does not load"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if BINDINGS_OFF and report.failed and call.excinfo is not None and (
            call.excinfo.errisinstance(CoreMissing) or CORE_MISSING in str(call.excinfo.value)):
        report.outcome = "skipped"
        report.longrepr = (str(item.path), item.location[1] or 0,
                           "Skipped: built without the Python bindings "
                           "(SHOAL_ENABLE_PYTHON_BINDINGS=OFF)")
