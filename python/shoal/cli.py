"""`shoal plot`, `shoal movie` and `shoal view` (the C++ `shoal` runs `python3 -m shoal ...` on
this package).

Bad input (a missing or foreign file, an unknown kind, a time outside the run, an analysis a
figure needs but lacks, an option the kind does not take) exits with status 2 and a message
naming the problem, and writes nothing; outputs are written under a temporary name and renamed
into place. An output that cannot be written (a full disk) exits with status 1 and the system's
reason, naming the file; nothing is left under its name.
"""
from __future__ import annotations

import argparse
import os
import sys

from ._native import CoreMissing
from .io import stem

KINDS = ("snapshot", "series", "clusters", "correlation", "turn", "study")
FORMATS = ("png", "pdf", "svg")
# The options each kind takes beyond --out, --size, --dpi and --quiet.
KIND_OPTIONS = {"snapshot": {"analysis", "time", "max_markers", "all_fish"}, "series": set(),
                "clusters": {"labels"}, "correlation": {"times"}, "turn": set(),
                "study": set()}

ALL_FISH = ("frame every fish, strays included (default: leave out the fish farther from the "
            "school's median than 3 times the distance that holds all but 1 %% of them, or all "
            "but 2; the title says how many)")


class UsageError(Exception):
    """Bad input: exit status 2."""


class WriteError(Exception):
    """An output could not be written (a full disk, a quota): exit status 1."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: status 2, our prefix
        raise UsageError(f"{self.prog}: {message}")


def _size(text: str):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
        if w < 16 or h < 16 or w > 20000 or h > 20000:
            raise ValueError
        return w, h
    except ValueError:
        raise argparse.ArgumentTypeError(f"--size must be WIDTHxHEIGHT in pixels, 16 to 20000 "
                                         f"(got '{text}')") from None


def _positive_int(text: str):
    try:
        v = int(text)
        if v < 1:
            raise ValueError
        return v
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1 (got '{text}')") from None


def _times(text: str):
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be times separated by commas (got '{text}')") \
            from None


def plot_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="shoal plot", description="the paper's figures from shoal's files")
    p.add_argument("kind", help="one of " + ", ".join(KINDS))
    p.add_argument("files", nargs="+", metavar="FILE",
                   help="snapshot: RUN.h5; series, correlation, turn: A.h5; clusters: A.h5...; "
                        "study: SUMMARY.csv")
    p.add_argument("--out", help="figure to write, .png, .pdf or .svg (default: beside the "
                                 "first file, FILE.KIND.png)")
    p.add_argument("--size", type=_size, help="WIDTHxHEIGHT in pixels (default: the kind's)")
    p.add_argument("--dpi", type=_positive_int, default=100, help="pixels per inch (default 100)")
    p.add_argument("--analysis", help="snapshot: the run's analysis (clusters, <v>)")
    p.add_argument("--time", type=float, help="snapshot: the frame's time (default: the last)")
    p.add_argument("--max-markers", type=_positive_int, default=20000,
                   help="snapshot: beyond this many fish draw a density image (default 20000)")
    p.add_argument("--all-fish", action="store_true", help="snapshot: " + ALL_FISH)
    p.add_argument("--times", type=_times, help="correlation: frames of C(r), t1,t2,...")
    p.add_argument("--labels", help="clusters: legend entries, one per file, comma-separated")
    p.add_argument("--quiet", action="store_true", help="nothing but errors")
    return p


def _atomic_save(write, out: str):
    directory = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(directory):
        raise UsageError(f"cannot write '{out}': no directory '{directory}'")
    temporary = os.path.join(directory, f".{os.path.basename(out)}.tmp{os.getpid()}")
    try:
        write(temporary)
        os.replace(temporary, out)
    except OSError as e:  # the system's own words: "No space left on device"
        raise WriteError(f"cannot write '{out}': {e.strerror or e}") from e
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)


def save_figure(figure, path: str, fmt: str, dpi: int):
    """savefig, the same bytes for the same figure: no creation date in PDF and SVG, and SVG's
    ids from a fixed salt rather than a random one."""
    import matplotlib

    metadata = {"pdf": {"CreationDate": None}, "svg": {"Date": None}}.get(fmt)
    with matplotlib.rc_context({"svg.hashsalt": "shoal"}):
        figure.savefig(path, format=fmt, dpi=dpi, metadata=metadata)


def plot_main(argv) -> int:
    args = plot_parser().parse_args(argv)
    if args.kind not in KINDS:
        raise UsageError(f"unknown kind '{args.kind}': one of {', '.join(KINDS)}")
    defaults = vars(plot_parser().parse_args([args.kind, "x"]))
    for name, value in vars(args).items():
        if name in ("kind", "files", "out", "size", "dpi", "quiet") or value == defaults[name]:
            continue
        if name not in KIND_OPTIONS[args.kind]:
            raise UsageError(f"--{name.replace('_', '-')} does not apply to '{args.kind}'")
    if args.kind != "clusters" and len(args.files) != 1:
        raise UsageError(f"'{args.kind}' takes one file (got {len(args.files)})")
    out = args.out or f"{stem(args.files[0])}.{args.kind}.png"
    fmt = os.path.splitext(out)[1].lstrip(".").lower()
    if fmt not in FORMATS:
        raise UsageError(f"--out '{out}': the format must be .png, .pdf or .svg")
    labels = args.labels.split(",") if args.labels else None
    if labels and len(labels) != len(args.files):
        raise UsageError(f"--labels gives {len(labels)} entries for {len(args.files)} files")

    from . import plot  # matplotlib only once the arguments are good

    draw = getattr(plot, args.kind)
    if args.kind == "snapshot":
        figure = draw(args.files[0], analysis=args.analysis, time=args.time,
                      max_markers=args.max_markers, all_fish=args.all_fish).figure
    elif args.kind == "clusters":
        figure = draw(args.files, labels=labels)
    elif args.kind == "correlation":
        figure = draw(args.files[0], times=args.times)
    else:
        figure = draw(args.files[0])
    if args.size:
        figure.set_size_inches(args.size[0] / args.dpi, args.size[1] / args.dpi)
    _atomic_save(lambda path: save_figure(figure, path, fmt, args.dpi), out)
    if not args.quiet:
        print(f"shoal: wrote '{out}'", file=sys.stderr)
    return 0


def movie_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="shoal movie", description="the snapshot figure, frame after frame, as an "
                                                 "H.264 movie (ffmpeg)")
    p.add_argument("run", metavar="RUN.h5", help="trajectory file (shoal run, shoal import)")
    p.add_argument("--analysis", help="the run's analysis: clusters and <v> (the movie then "
                                      "shows the analysed frames)")
    p.add_argument("--from", dest="t0", type=float, help="first time (default: the first frame)")
    p.add_argument("--to", dest="t1", type=float, help="last time (default: the last frame)")
    p.add_argument("--every", type=_positive_int, default=1, help="every K-th frame (default 1)")
    p.add_argument("--fps", type=_positive_int, default=30, help="frames per second (default 30)")
    p.add_argument("--out", help="movie to write, .mp4 (default: RUN.mp4)")
    p.add_argument("--size", type=_size, default=(960, 960),
                   help="WIDTHxHEIGHT in pixels, even (default 960x960)")
    p.add_argument("--jobs", type=_positive_int, default=None,
                   help="frames rendered at once (default: the cores this process may use)")
    p.add_argument("--max-markers", type=_positive_int, default=20000,
                   help="beyond this many fish draw a density image (default 20000)")
    p.add_argument("--all-fish", action="store_true", help=ALL_FISH)
    p.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def movie_main(argv) -> int:
    args = movie_parser().parse_args(argv)
    out = args.out or f"{stem(args.run)}.mp4"
    if os.path.splitext(out)[1].lower() != ".mp4":
        raise UsageError(f"--out '{out}': the movie must be .mp4")
    if args.size[0] % 2 or args.size[1] % 2:
        raise UsageError(f"--size {args.size[0]}x{args.size[1]}: H.264 in yuv420p needs even sizes")
    if os.path.exists(out) and not args.overwrite:  # as shoal run and analyze
        raise UsageError(f"output file '{out}' exists; pass --overwrite to replace it")
    from . import movie

    movie.make(args.run, out, analysis=args.analysis, t0=args.t0, t1=args.t1, every=args.every,
               fps=args.fps, size=args.size, jobs=args.jobs, max_markers=args.max_markers,
               all_fish=args.all_fish, progress=not args.quiet, save=_atomic_save)
    return 0


def _port(text: str):
    try:
        v = int(text)
        if not 0 <= v <= 65535:
            raise ValueError
        return v
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a port number, 0 to 65535 (got '{text}')") \
            from None


def view_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="shoal view", description="the run in a web browser, served from this "
                                                "machine (127.0.0.1 only) until Ctrl-C")
    p.add_argument("run", metavar="RUN.h5", help="trajectory file (shoal run, shoal import)")
    p.add_argument("--analysis", help="the run's analysis: the fish coloured by cluster")
    p.add_argument("--port", type=_port, default=0,
                   help="the port on 127.0.0.1 (default: a free one, chosen at random)")
    p.add_argument("--no-browser", action="store_true",
                   help="print the address only (default: also open it in a browser, where "
                        "this machine has a display)")
    return p


def view_main(argv) -> int:
    args = view_parser().parse_args(argv)
    from .view import server

    try:
        return server.serve(args.run, args.analysis, port=args.port,
                            open_browser=not args.no_browser)
    except server.PortError as e:
        raise UsageError(str(e)) from None


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    from .io import ShoalFileError

    try:
        if argv[:1] == ["plot"]:
            return plot_main(argv[1:])
        if argv[:1] == ["movie"]:
            return movie_main(argv[1:])
        if argv[:1] == ["view"]:
            return view_main(argv[1:])
        raise UsageError("usage: python3 -m shoal plot|movie|view ... (see shoal plot --help)")
    except (UsageError, ShoalFileError) as e:
        print(f"shoal: error: {e}", file=sys.stderr)
        return 2
    except (WriteError, CoreMissing) as e:
        print(f"shoal: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130
