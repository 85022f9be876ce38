"""Read shoal's files into numpy arrays, read-only: a trajectory (``shoal run``), an analysis
file (``shoal analyze``) and a study's summary (``shoal sweep``). The layouts: docs/reference/formats.md.

Every reader checks the file's ``format`` attribute and raises :class:`ShoalFileError`, whose
message names the file and the problem, on a missing, foreign or malformed file. The per-fish
data (positions and headings, cluster labels) are read on demand: one frame
(Trajectory.frame, Analysis.labels), chosen frames in one read (read_frames, read_labels), or
every frame in blocks (iter_frames, iter_labels), so that scripts need no h5py of their own.
Where a table is the natural form they also give pandas DataFrames, long tables for pandas,
seaborn or R: Analysis.series_frame, Analysis.clusters_frame, read_study_frame and
Trajectory.to_dataframe (pandas is imported by these alone).
"""
from __future__ import annotations

import csv
import math
import os
import warnings
from dataclasses import dataclass, field

import h5py
import numpy as np

TRAJECTORY_FORMAT = "shoal-trajectory"
ANALYSIS_FORMAT = "shoal-analysis"


class ShoalFileError(ValueError):
    """A file that is missing, not of the expected kind, or malformed."""


class ShoalFileWarning(UserWarning):
    """A file that reads, with less than it might: an analysis whose run cannot be found."""


# The run's parameters by their trajectory attributes' names (what run_parameter returns them
# under). The options, config keys and summary.csv columns spell some of them otherwise: Ia for
# I_a, save-every or save_every; both spellings are accepted.
RUN_PARAMETERS = ("N", "I_a", "I_n", "I_f", "gamma", "dt", "seed", "T", "save_every",
                  "checkpoint_every", "flow", "flow_tol", "delaunay", "sort_every", "seed_origin",
                  "shoal_version", "init_file", "init_frame", "init_step", "init_time",
                  "init_seed", "flow_switch_distance", "initial_headings")
_OPTION_SPELLINGS = {"Ia": "I_a", "In": "I_n", "If": "I_f"}


# The suffixes of shoal's files: an analysis, a trajectory, a study's summary.
SUFFIXES = (".analysis.h5", ".h5", ".csv")


def stem(path: str) -> str:
    """A path less the first of SUFFIXES that ends it (``runs/a`` for ``runs/a.analysis.h5`` and
    ``runs/a.h5``), or the path as it is: where shoal names the files it makes of one."""
    for suffix in SUFFIXES:
        if path.endswith(suffix):
            return path[: -len(suffix)]
    return path


def _parameter_key(name: str) -> str:
    """A parameter's attribute name from either spelling: Ia -> I_a, save-every -> save_every."""
    return _OPTION_SPELLINGS.get(name, name.replace("-", "_"))


_REQUIRED = object()  # run_parameter's default: none, raise


def _run_parameter(name: str, recorded: dict, where: str, problem: str | None, default):
    """The parameter `name` (either spelling) of the attributes `recorded`; KeyError for a name
    that is no parameter, ShoalFileError (with `problem`, why nothing was recorded, where given)
    for one the run did not record, unless there is a default."""
    key = _parameter_key(name)
    if key in recorded:
        return recorded[key]
    if key not in RUN_PARAMETERS:
        options = {a: o for o, a in _OPTION_SPELLINGS.items()}
        known = ", ".join(f"{k} or {options[k]}" if k in options else k for k in RUN_PARAMETERS)
        raise KeyError(f"{name!r} is not a run parameter; the parameters: {known} (with - or _ "
                       f"alike: save-every, save_every)")
    if default is not _REQUIRED:
        return default
    raise ShoalFileError(problem or f"the run of {where} records no {key}")


def _value(v):
    """An HDF5 attribute as a plain Python value (h5py gives bytes or str for strings)."""
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    if isinstance(v, np.ndarray):
        if v.dtype.kind in "SO":
            return [_value(x) for x in v.tolist()]
        return v
    if isinstance(v, np.generic):
        return v.item()
    return v


def _open(path: str, expected_format: str, layout: str | None = None) -> h5py.File:
    """The file, if its format attribute is expected_format (or, where it has none, if it holds
    the dataset `layout`: any file with a trajectory's layout is read as one)."""
    if not os.path.exists(path):
        raise ShoalFileError(f"'{path}' does not exist")
    try:
        f = h5py.File(path, "r")
    except OSError:
        raise ShoalFileError(f"'{path}' is not an HDF5 file") from None
    kind = _value(f.attrs.get("format", ""))
    if not kind and layout is not None and layout in f:
        return f
    if kind != expected_format:
        f.close()
        found = f"format '{kind}'" if kind else "no format attribute"
        raise ShoalFileError(f"'{path}' is not a {expected_format} file ({found})")
    return f


def file_format(path: str) -> str:
    """The ``format`` attribute of an HDF5 file: TRAJECTORY_FORMAT, ANALYSIS_FORMAT, another
    program's, or "" where it has none (an --init file, a file with the layout alone).
    ShoalFileError where the file does not exist or is not HDF5."""
    if not os.path.exists(path):
        raise ShoalFileError(f"'{path}' does not exist")
    try:
        with h5py.File(path, "r") as f:
            return str(_value(f.attrs.get("format", "")))
    except OSError:
        raise ShoalFileError(f"'{path}' is not an HDF5 file") from None


# Rows read at once by the iterators: about 2 x 10^7 values (160 MB of doubles) whatever N.
_BLOCK_VALUES = 20_000_000


def _rows(indices, count: int, path: str, what: str) -> np.ndarray:
    """The row numbers `indices` select among `count` (None: all; a slice; ints in any order,
    repeats allowed), ShoalFileError for one outside 0..count-1."""
    if indices is None:
        return np.arange(count)
    if isinstance(indices, slice):
        return np.arange(count)[indices]
    rows = np.asarray(indices, dtype=np.int64).reshape(-1)
    bad = rows[(rows < 0) | (rows >= count)]
    if len(bad):
        raise ShoalFileError(f"'{path}' has no {what} {int(bad[0])} (it has {count})")
    return rows


def _read_rows(dataset: h5py.Dataset, rows: np.ndarray) -> np.ndarray:
    """dataset[rows] for rows in any order (h5py reads increasing rows only): a slice where the
    distinct rows are evenly spaced, else a list."""
    if len(rows) == 0:
        return np.empty((0,) + dataset.shape[1:], dtype=dataset.dtype)
    distinct, inverse = np.unique(rows, return_inverse=True)
    steps = np.diff(distinct)
    if len(steps) == 0 or np.all(steps == steps[0]):
        step = int(steps[0]) if len(steps) else 1
        data = dataset[int(distinct[0]):int(distinct[-1]) + 1:step]
    else:
        data = dataset[distinct.tolist()]
    return data if np.array_equal(distinct, rows) else data[inverse]


def _blocks(rows: np.ndarray, per_row: int):
    """rows in consecutive blocks of about _BLOCK_VALUES values (per_row values a row)."""
    size = max(1, _BLOCK_VALUES // max(per_row, 1))
    for start in range(0, len(rows), size):
        yield rows[start:start + size]


def _attrs(obj) -> dict:
    return {k: _value(v) for k, v in obj.attrs.items()}


def _row_stored(dataset: h5py.Dataset, row: int) -> bool:
    """Whether the chunks holding `row` are in the chunk index (a killed append may leave a last
    row out of it: such a frame is not complete). Mirrors src/io/trajectory_layout.cpp's row_stored."""
    chunks = dataset.chunks
    if chunks is None:
        return True
    offset = [row - row % chunks[0]] + [0] * (dataset.ndim - 1)
    columns = range(0, dataset.shape[1], chunks[1]) if dataset.ndim == 2 else [0]
    for column in columns:
        if dataset.ndim == 2:
            offset[1] = column
        info = dataset.id.get_chunk_info_by_coord(tuple(offset))
        if info.byte_offset is None:
            return False
    return True


@dataclass(frozen=True)
class Frame:
    """One state of the school: positions and headings (N each), and what an analysis adds.

    ``labels``: the HDBSCAN cluster of each fish (-1: noise); ``velocity``: the school's mean
    velocity <v> = mean of p + U; ``clusters``: per cluster (one row each) its ``label``,
    ``size``, ``speed`` and ``heading`` (the angle of its mean velocity)."""

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    time: float = math.nan
    labels: np.ndarray | None = None
    velocity: tuple[float, float] | None = None
    clusters: dict | None = None


@dataclass(frozen=True)
class Trajectory:
    """A trajectory's root attributes and per-frame series; frames are read on demand."""

    path: str
    attrs: dict
    step: np.ndarray | None
    time: np.ndarray
    polarization: np.ndarray | None
    fish: int = 0  # N, from /frames/x (a file with the layout alone has no attribute N)
    # Each fish's id where the frames came from (shoal import's /fish/id: a tracker's ids);
    # None for a simulated run, whose fish are 0 ... N-1.
    fish_ids: tuple | None = None

    @property
    def N(self) -> int:
        return self.fish

    @property
    def frame_count(self) -> int:
        return len(self.time)

    def run_parameter(self, name: str, default=_REQUIRED):
        """A parameter of the run, by its attribute's name (``I_a``) or its option's (``Ia``).
        KeyError for a name that is no parameter; ShoalFileError where the file does not have it
        (a file with the layout alone), unless a default is given."""
        recorded = dict(self.attrs)
        recorded.setdefault("N", self.fish)
        return _run_parameter(name, recorded, f"'{self.path}'", None, default)

    def index_at(self, t: float) -> int:
        """The frame at time t (the nearest, within half a frame spacing)."""
        return _index_at(self.time, t, self.path, "frames")

    def frame(self, index: int) -> Frame:
        """Frame `index` (ShoalFileError for one the file does not have)."""
        (x,), (y,), (theta,) = self.read_frames([index])
        return Frame(x=x, y=y, theta=theta, time=float(self.time[index]))

    def read_frames(self, indices=None, names=("x", "y", "theta")) -> tuple:
        """The datasets `names` (of x, y, theta) of the frames `indices`, in one read: a tuple of
        arrays (frames x N), in the order of names. indices: None (every complete frame), a
        slice, or frame numbers in any order (repeats allowed); ShoalFileError for a frame the
        file does not have."""
        rows = _rows(indices, self.frame_count, self.path, "frame")
        names = _frame_names(names)
        with h5py.File(self.path, "r") as f:
            return tuple(_read_rows(f["frames/" + n], rows) for n in names)

    def iter_frames(self, indices=None):
        """The Frames `indices` (as read_frames), one after the other, read in blocks of frames
        (about 2 x 10^7 values at a time) from the file opened once: every frame of a large run
        without holding them all."""
        rows = _rows(indices, self.frame_count, self.path, "frame")
        with h5py.File(self.path, "r") as f:
            sets = [f["frames/" + n] for n in ("x", "y", "theta")]
            for block in _blocks(rows, 3 * self.fish):
                x, y, theta = (_read_rows(d, block) for d in sets)
                for j, index in enumerate(block):
                    yield Frame(x=x[j], y=y[j], theta=theta[j], time=float(self.time[index]))


    def to_dataframe(self, indices=None):
        """The frames `indices` (as read_frames; None: every complete frame) as a pandas long
        table, one row per frame and fish, frame by frame: ``frame`` (the file's frame number),
        ``time``, ``id`` (the fish's id where the file records one, as an integer where every id
        is one, else 0 ... N-1), ``x``, ``y``, ``theta``: the table that shoal.analyze(table)
        takes and ``shoal import`` reads from a CSV. Needs pandas (imported here)."""
        import pandas as pd
        rows = _rows(indices, self.frame_count, self.path, "frame")
        x, y, theta = self.read_frames(rows)
        ids = np.arange(self.fish) if self.fish_ids is None else _ids_column(self.fish_ids)
        frames, fish = len(rows), self.fish
        return pd.DataFrame({"frame": np.repeat(rows, fish),
                             "time": np.repeat(self.time[rows], fish), "id": np.tile(ids, frames),
                             "x": x.ravel(), "y": y.ravel(), "theta": theta.ravel()})


def _fish_ids(f: h5py.File) -> tuple | None:
    """The ids of the fish where the frames came from (``/fish/id``: shoal import's record of a
    tracker's ids, which its analyses carry), as text; None for a simulated run."""
    ids = f.get("fish/id")
    return None if ids is None else tuple(
        v.decode() if isinstance(v, bytes) else str(v) for v in ids[()])


def _ids_column(ids) -> np.ndarray:
    # Integers where every id is one (a tracker's 0 ... 299), else the ids' text.
    try:
        numbers = [int(v) for v in ids]
    except ValueError:
        return np.array(ids, dtype=object)
    return np.array(numbers) if all(str(n) == v for n, v in zip(numbers, ids)) else \
        np.array(ids, dtype=object)


def _frame_names(names) -> tuple:
    names = (names,) if isinstance(names, str) else tuple(names)
    unknown = [n for n in names if n not in ("x", "y", "theta")]
    if unknown:
        raise KeyError(f"{unknown[0]!r} is not a frame dataset (x, y or theta)")
    return names


def _index_at(times: np.ndarray, t: float, path: str, what: str) -> int:
    if len(times) == 0:
        raise ShoalFileError(f"'{path}' has no {what}")
    spacing = np.min(np.diff(times)) if len(times) > 1 else 0.0
    i = int(np.argmin(np.abs(times - t)))
    if not math.isfinite(t) or abs(times[i] - t) > 0.5 * spacing + 1e-9 * max(1.0, abs(t)):
        raise ShoalFileError(f"time {t:g} is not a time of the {what} of '{path}' "
                             f"(they run from {times[0]:g} to {times[-1]:g}, every {spacing:g})")
    return i


def read_trajectory(path: str) -> Trajectory:
    """The root attributes, /frames/step, /frames/time and /frames/polarization of the complete
    frames of a trajectory (a killed run's incomplete last frame is left out). Like shoal
    analyze, it reads any file with the layout: /frames/x, /frames/y, /frames/theta (F x N) and
    the times, /frames/time or /frames/step with the attribute dt; step and polarization are
    None where the file lacks them."""
    with _open(path, TRAJECTORY_FORMAT, layout="frames/x") as f:
        frames = f.get("frames")
        missing = [n for n in ("x", "y", "theta") if frames is None or n not in frames]
        has_time = frames is not None and ("time" in frames or ("step" in frames and "dt" in f.attrs))
        if missing or not has_time:
            what = ", ".join(f"/frames/{n}" for n in missing) + (", " if missing and not has_time else "")
            what += "" if has_time else "/frames/time (or /frames/step and the attribute dt)"
            raise ShoalFileError(f"'{path}' lacks {what}")
        names = [n for n in ("step", "time", "x", "y", "theta", "polarization") if n in frames]
        sets = {n: frames[n] for n in names}
        count = min(d.shape[0] for d in sets.values())
        while count > 0 and not all(_row_stored(d, count - 1) for d in sets.values()):
            count -= 1
        step = sets["step"][:count] if "step" in sets else None
        time = (sets["time"][:count] if "time" in sets
                else step * float(_value(f.attrs["dt"])))
        polarization = sets["polarization"][:count] if "polarization" in sets else None
        return Trajectory(path=path, attrs=_attrs(f), step=step, time=time,
                          polarization=polarization, fish=int(sets["x"].shape[1]),
                          fish_ids=_fish_ids(f))


@dataclass(frozen=True)
class Analysis:
    """An analysis file: its root attributes (every option and summary value) and datasets.

    ``series``: name -> array over the analysed frames (``/series/...``); ``table``: name ->
    array over the cluster table's rows (``/clusters/table/...``); ``correlation`` (``r``,
    ``velocity``, ``speed``) and ``turn`` are None where the analysis skipped them.
    ``run_attrs``: the analysed run's root attributes, as the analysis recorded them (``/run``)
    or, for an analysis from before it did, as its trajectory has them; empty where neither was
    found, and then ``run_problem`` says why."""

    path: str
    attrs: dict
    index: np.ndarray
    step: np.ndarray
    time: np.ndarray
    series: dict
    offsets: np.ndarray | None = None
    table: dict | None = None
    count_distribution: np.ndarray | None = None
    size_distribution: np.ndarray | None = None
    correlation: dict | None = None
    turn: dict | None = None
    run_attrs: dict = field(default_factory=dict)
    run_problem: str | None = None
    # The tracker's id of each fish of an imported trajectory's analysis (``/fish/id``); None
    # for a simulated run's.
    fish_ids: tuple | None = None

    @property
    def N(self) -> int:
        return int(self.attrs["N"])

    @property
    def has_clusters(self) -> bool:
        return self.table is not None

    def frame_at(self, t: float) -> int:
        """The analysed frame at time t."""
        return _index_at(self.time, t, self.path, "analysed frames")

    def labels(self, k: int) -> np.ndarray:
        """The cluster labels of analysed frame k (N, -1 for noise)."""
        return self.read_labels([k])[0]

    def _labelled(self):
        if not self.has_clusters:
            raise ShoalFileError(f"'{self.path}' has no clusters (analysed with --no-clusters)")

    def read_labels(self, ks=None) -> np.ndarray:
        """The cluster labels of the analysed frames ks (None: all; a slice; indices into
        ``index`` in any order), in one read: (frames x N), -1 for noise. ShoalFileError where
        the analysis has no clusters or no frame k."""
        self._labelled()
        rows = _rows(ks, len(self.index), self.path, "analysed frame")
        with h5py.File(self.path, "r") as f:
            return _read_rows(f["clusters/labels"], rows)

    def iter_labels(self, ks=None):
        """The labels of the analysed frames ks (as read_labels), one frame after the other,
        read in blocks from the file opened once."""
        self._labelled()
        rows = _rows(ks, len(self.index), self.path, "analysed frame")
        with h5py.File(self.path, "r") as f:
            labels = f["clusters/labels"]
            for block in _blocks(rows, labels.shape[1] if labels.ndim == 2 else 1):
                yield from _read_rows(labels, block)

    def dataset_attribute(self, dataset: str, name: str, default=None):
        """The attribute `name` of the analysis file's dataset (``correlation/velocity``'s
        ``undefined_reason``), as a plain value; default where the dataset, the attribute or the
        file is not there (an Analysis made in memory)."""
        try:
            with h5py.File(self.path, "r") as f:
                value = f[dataset].attrs.get(name) if dataset in f else None
        except OSError:
            return default
        return default if value is None else _value(value)

    def clusters_of(self, k: int) -> dict:
        """The cluster table's rows of analysed frame k."""
        rows = slice(int(self.offsets[k]), int(self.offsets[k + 1]))
        return {name: column[rows] for name, column in self.table.items()}

    def series_frame(self):
        """The per-frame series as a pandas table, one row per analysed frame: ``frame`` (the
        trajectory's frame, ``index``), ``step``, ``time``, then every series of ``series`` in
        order of their names (``dPdt`` only where its spectrum's grid is every analysed frame; it is
        on that grid, frames_in_spectrum long). Needs pandas (imported here)."""
        import pandas as pd
        columns = {"frame": self.index, "step": self.step, "time": self.time}
        columns.update((n, v) for n, v in self.series.items() if len(v) == len(self.index))
        return pd.DataFrame(columns)

    def clusters_frame(self):
        """The clusters' table as a pandas table, one row per cluster and analysed frame, with
        that frame's ``time`` and trajectory frame (``trajectory_frame``) beside the table's
        columns (``frame``: the analysed frame, a row of series_frame). ShoalFileError where the
        analysis has no clusters. Needs pandas (imported here)."""
        import pandas as pd
        self._labelled()
        table = pd.DataFrame(self.table)
        rows = table["frame"].to_numpy()
        table.insert(1, "trajectory_frame", self.index[rows])
        table.insert(2, "time", self.time[rows])
        return table

    def run_parameter(self, name: str, default=_REQUIRED):
        """A parameter of the analysed run (``run_attrs``; N also from the analysis), by its
        attribute's name (``I_a``, ``save_every``) or its option's (``Ia``, ``save-every``).

        KeyError, naming the parameters, for a name that is none; ShoalFileError where the run's
        record was not found (``run_problem``) or lacks the parameter (a file with the layout
        alone has no model parameters), unless a default is given."""
        recorded = dict(self.run_attrs)
        if "N" in self.attrs:
            recorded.setdefault("N", self.attrs["N"])
        return _run_parameter(name, recorded, f"'{self.path}'", self.run_problem, default)


def _group(f: h5py.File, name: str) -> dict | None:
    if name not in f:
        return None
    return {k: v[()] for k, v in f[name].items() if isinstance(v, h5py.Dataset)}


def _find_run(path: str, attrs: dict) -> tuple[dict, str | None]:
    """An older analysis's run attributes, from its trajectory: at ``source_absolute``, at
    ``source`` from the working folder (the folder shoal analyze ran in, as often as not) or
    from the analysis file's. Returns them, or {} and why not."""
    source = attrs.get("source")
    if not isinstance(source, str) or not source:
        return {}, (f"'{path}' records neither its run's parameters nor its run (no source "
                    f"attribute)")
    tried = []
    for candidate in (attrs.get("source_absolute"), source,
                      os.path.join(os.path.dirname(path), source)):
        if not isinstance(candidate, str) or not candidate or candidate in tried:
            continue
        tried.append(candidate)
        if os.path.exists(candidate):
            try:
                with _open(candidate, TRAJECTORY_FORMAT, layout="frames/x") as f:
                    return _attrs(f), None
            except ShoalFileError:
                pass
    return {}, (f"'{path}' does not record its run's parameters (an analysis from before "
                f"shoal analyze recorded them under /run; analyse the run again to record them) "
                f"and its run '{source}' is not found (looked for "
                f"{', '.join(repr(t) for t in tried)})")


def read_analysis(path: str) -> Analysis:
    """Everything of an analysis file but the per-fish cluster labels (read per frame with
    Analysis.labels). The analysed run's attributes (``run_attrs``) are the analysis's record of
    them (``/run``); an analysis from before that record reads them from its trajectory (the
    ``source`` attribute, from the working folder or beside the analysis file), and warns
    (ShoalFileWarning) where it cannot find it."""
    with _open(path, ANALYSIS_FORMAT) as f:
        try:
            attrs = _attrs(f)
            recorded = f.get("run")
            run_attrs = _attrs(recorded) if isinstance(recorded, h5py.Group) else None
            series = _group(f, "series")
            if series is None:
                raise KeyError("/series")
            clusters = "clusters/table" in f
            correlation = _group(f, "correlation")
            analysis = dict(
                path=path, attrs=attrs, index=f["frames/index"][()], step=f["frames/step"][()],
                time=f["frames/time"][()], series=series, correlation=correlation,
                turn=_group(f, "turn"), fish_ids=_fish_ids(f))
            if clusters:
                analysis.update(offsets=f["clusters/offsets"][()], table=_group(f, "clusters/table"),
                                count_distribution=f["clusters/count_distribution"][()],
                                size_distribution=f["clusters/size_distribution"][()])
        except KeyError as e:
            raise ShoalFileError(f"'{path}' lacks {e}") from None
    problem = None
    if run_attrs is None:
        run_attrs, problem = _find_run(path, attrs)
        if problem:
            warnings.warn(problem, ShoalFileWarning, stacklevel=2)
    return Analysis(**analysis, run_attrs=run_attrs, run_problem=problem)


def analysis_frame(trajectory: Trajectory, analysis: Analysis | None, index: int) -> Frame:
    """Trajectory frame `index` with, where the analysis covers it, its clusters and <v>."""
    frame = trajectory.frame(index)
    if analysis is None:
        return frame
    hits = np.nonzero(analysis.index == index)[0]
    if len(hits) == 0:
        return frame
    k = int(hits[0])
    s = analysis.series
    return Frame(x=frame.x, y=frame.y, theta=frame.theta, time=frame.time,
                 labels=analysis.labels(k) if analysis.has_clusters else None,
                 velocity=(float(s["mean_velocity_x"][k]), float(s["mean_velocity_y"][k])),
                 clusters=analysis.clusters_of(k) if analysis.has_clusters else None)


def check_pair(trajectory: Trajectory, analysis: Analysis) -> None:
    """Raises ShoalFileError where the analysis is not of this trajectory."""
    if analysis.N != trajectory.N:
        raise ShoalFileError(f"'{analysis.path}' analyses {analysis.N} fish, "
                             f"'{trajectory.path}' has {trajectory.N}")
    if len(analysis.index) and (analysis.index.max() >= trajectory.frame_count or
                                not np.allclose(trajectory.time[analysis.index], analysis.time)):
        raise ShoalFileError(f"'{analysis.path}' analyses frames that '{trajectory.path}' "
                             f"does not have at those times: not its analysis")


def read_study(path: str) -> dict:
    """A study's summary.csv: column -> array (float where every value is a number or empty,
    else str). Needs the columns ``run`` and ``status``."""
    if not os.path.exists(path):
        raise ShoalFileError(f"'{path}' does not exist")
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    except (UnicodeDecodeError, csv.Error) as e:
        raise ShoalFileError(f"'{path}' is not a CSV file ({e})") from None
    if not rows or "run" not in rows[0] or "status" not in rows[0]:
        raise ShoalFileError(f"'{path}' is not a study summary (no rows with columns run, status)")
    table = {}
    for name in rows[0]:
        values = [r[name] if r[name] is not None else "" for r in rows]
        try:
            table[name] = np.array([float(v) if v.strip() else math.nan for v in values])
        except ValueError:
            table[name] = np.array(values)
    return table


def read_study_frame(path: str):
    """A study's summary.csv as a pandas table: read_study's columns, in the file's order, one
    row per run. Needs pandas (imported here)."""
    import pandas as pd
    return pd.DataFrame(read_study(path))
