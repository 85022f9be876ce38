"""shoal.analyze: ``shoal analyze`` on a trajectory file, on frames x fish arrays, or on a pandas
long table, through the compiled core (shoal._core) in every case.

Arrays and tables are made into frames as ``shoal import`` makes a tracker's CSV into a file
(lost fish, NaN, interpolated inside a track or their frames dropped at its ends; headings from
the velocity where none is given), and analysed in memory: the summary is the one that
``shoal.analyze(path)`` gives of the file that ``shoal import`` makes of the same fish, and no
file is written unless ``out`` (the analysis file, its summary beside it) or ``json`` asks.
pandas is imported only by the caller's own table: this module needs numpy alone."""
from __future__ import annotations

import numpy as np

from ._native import core

# The long table's columns (theta optional).
TABLE_COLUMNS = ("frame", "time", "id", "x", "y")


def analyze(path=None, *, x=None, y=None, theta=None, time=None, **options):
    """``shoal analyze`` with its options as keyword arguments (``from_``, ``every``,
    ``clusters=False``, ``out``, ``json``, ``quiet``, ...); returns the summary as a dict.

    - ``analyze(path)``: the trajectory file, as the command (writes RUN.analysis.h5 and
      RUN.summary.json unless ``out`` and ``json`` name others).
    - ``analyze(x=X, y=Y, theta=TH, time=t)``: F x N arrays of positions (NaN: lost) and
      headings (optional; NaN or absent: from the velocity) and the F frames' increasing times;
      fish i is column i.
    - ``analyze(df)``: a pandas DataFrame with the columns ``frame`` (integers), ``time``, ``id``,
      ``x``, ``y`` and optionally ``theta``, one row per fish and frame in any order (a missing
      row or NaN x, y: lost); the fish in the order of their ids (by number where every id is an
      integer), as ``shoal import`` orders them.

    Bad input raises ValueError naming the problem (shapes that differ, a missing column,
    non-finite times, ...)."""
    _core = core()
    arrays = any(a is not None for a in (x, y, theta, time))
    if path is None and not arrays:
        raise TypeError("shoal.analyze needs a trajectory path, a DataFrame, or x=, y=, time=")
    if path is not None and arrays:
        raise TypeError("shoal.analyze takes a path or a DataFrame, or x=, y=, time=: not both")
    if arrays:
        missing = [name for name, a in (("x", x), ("y", y), ("time", time)) if a is None]
        if missing:
            raise ValueError(f"shoal.analyze on arrays needs x, y and time (missing: "
                             f"{', '.join(missing)})")
        return _core._analyze_arrays(x, y, theta, time, **options)
    if _is_table(path):
        return _analyze_table(path, options)
    return _core.analyze(path, **options)


def _is_table(value) -> bool:
    # A DataFrame without importing pandas (a path never has columns).
    return hasattr(value, "columns") and hasattr(value, "to_numpy")


def _analyze_table(table, options):
    _core = core()
    columns = [str(c) for c in table.columns]
    missing = [c for c in TABLE_COLUMNS if c not in columns]
    if missing:
        raise ValueError(f"the table has no column {', '.join(repr(c) for c in missing)} (it "
                         f"needs {', '.join(TABLE_COLUMNS)} and may have theta; it has "
                         f"{', '.join(repr(c) for c in columns) or 'none'})")
    frame = table["frame"].to_numpy()
    if frame.dtype.kind not in "iu":
        as_float = np.asarray(frame, dtype=float)
        if not (np.all(np.isfinite(as_float)) and np.all(as_float == np.round(as_float))):
            raise ValueError("the column 'frame' must hold integers (frame numbers)")
        frame = as_float.astype(np.int64)
    ids = [_id_text(v) for v in table["id"].to_numpy()]
    theta = table["theta"].to_numpy(dtype=float) if "theta" in columns else None
    try:
        time = table["time"].to_numpy(dtype=float)
        x, y = table["x"].to_numpy(dtype=float), table["y"].to_numpy(dtype=float)
    except (TypeError, ValueError) as e:
        raise ValueError(f"the columns time, x and y must hold numbers ({e})") from None
    return _core._analyze_rows(frame.astype(np.int64), time, ids, x, y, theta, **options)


def _id_text(value) -> str:
    # An integer id as its digits (3, np.int64(3) and 3.0 alike), so that ids order by number as
    # the CSV's do; any other as its text.
    if isinstance(value, (float, np.floating)) and float(value).is_integer():
        return str(int(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return str(value)
