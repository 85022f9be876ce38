"""The compiled core (shoal._core), loaded on first use, with one message where it is missing."""


class CoreMissing(ImportError):
    """shoal's compiled core does not load: a build without its Python bindings
    (SHOAL_ENABLE_PYTHON_BINDINGS=OFF, or no pybind11 at configure time), or a package folder that
    is not the build's."""


def core():
    """The module shoal._core; CoreMissing, saying what to do, where it does not load."""
    try:
        from . import _core
    except ImportError as e:
        raise CoreMissing(
            f"this needs shoal's compiled core (shoal._core), which does not load here ({e}): "
            "build it (cmake --build build, with pybind11: apt install pybind11-dev; it is off "
            "where SHOAL_ENABLE_PYTHON_BINDINGS=OFF) and put its package folder first on "
            "PYTHONPATH (build/python), or install the package (pip install "
            "--no-build-isolation .)") from e
    return _core
