"""shoal's Python side: read its files (shoal.io), draw the paper's figures (shoal.plot, with
what they share in shoal.figure, shoal.colours, shoal.framing and shoal.school) and movies
(shoal.movie), and the compiled core (shoal._core, built into the same package folder:
PYTHONPATH=build/python, or pip install . into an environment): shoal.Simulation, shoal.run,
shoal.analyze (of a file, of arrays or of a pandas table: shoal.analyses) and the analyses on
arrays (shoal.hdbscan, shoal.correlation,
shoal.neighbour_distances).

Each is imported on first use (``shoal.io`` after a bare ``import shoal`` works): ``import shoal``
loads neither matplotlib nor the core, so that shoal.plot and shoal.movie (and their forked
workers) do not start Kokkos, and shoal.io does not load matplotlib."""
import importlib as _importlib

__all__ = ["io", "plot", "movie", "figure", "colours", "framing", "school", "analyses",
           "Simulation", "run",
           "analyze", "hdbscan", "correlation", "neighbour_distances"]

_submodules = {"io", "plot", "movie", "cli", "figure", "colours", "framing", "school", "analyses"}
_core_names = {"Simulation", "run", "analyze", "hdbscan", "correlation", "neighbour_distances"}


def __getattr__(name):
    if name in _submodules:
        return _importlib.import_module(f".{name}", __name__)  # also binds it on the package
    if name == "analyze":  # a path as the command, or arrays, or a table (shoal.analyses)
        from .analyses import analyze
        return analyze
    if name in _core_names:
        from ._native import core
        return getattr(core(), name)
    raise AttributeError(f"module 'shoal' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
