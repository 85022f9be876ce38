"""The docs' tests: the build folder ($SHOAL_BUILD, else build/ beside docs/) holds the shoal
executable and the Python package they run."""
import os
import pathlib

import pytest

SOURCE = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def build_dir():
    build = pathlib.Path(os.environ.get("SHOAL_BUILD", SOURCE / "build")).resolve()
    if not (build / "shoal").is_file():
        pytest.fail(f"no shoal in {build}: build it first (cmake --build --preset default), "
                    "or set SHOAL_BUILD")
    return build
