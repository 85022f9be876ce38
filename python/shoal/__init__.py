"""shoal's Python side: read its files (shoal.io), draw the paper's figures (shoal.plot) and
movies (shoal.movie), and the compiled core (shoal._core, built into the same package folder:
PYTHONPATH=build/python): shoal.Simulation, shoal.run, shoal.analyze and the analyses on arrays
(shoal.hdbscan, shoal.correlation, shoal.neighbour_distances).

The core is imported on first use, so that shoal.plot and shoal.movie (and their forked workers)
do not start Kokkos."""

__all__ = ["io", "plot", "movie", "Simulation", "run", "analyze", "hdbscan", "correlation",
           "neighbour_distances"]

_core_names = {"Simulation", "run", "analyze", "hdbscan", "correlation", "neighbour_distances"}


def __getattr__(name):
    if name in _core_names:
        from . import _core
        return getattr(_core, name)
    raise AttributeError(f"module 'shoal' has no attribute {name!r}")
