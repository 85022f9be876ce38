"""shoal's Python side: read its files (shoal.io), draw the paper's figures (shoal.plot) and
movies (shoal.movie). The core's compiled bindings will live in this package too, beside these
pure-Python modules (the build puts the package into build/python: PYTHONPATH=build/python)."""

__all__ = ["io", "plot", "movie"]
