"""The server of `shoal view`: one page and a small API over one run (and its analysis), on
127.0.0.1 only, every request checked against a random token.

What it answers, and nothing else (no path of the request is ever opened as a file):
  /?token=T              the page (shoal/view/static, inlined into one document at start)
  /api/meta?token=T      the run as JSON: frames, times, parameters, palette (API_VERSION)
  /api/frame/K?token=T   frame K as binary (frame_payload), read from the HDF5 file on demand,
                         with the frames after it read ahead; &speed=1 adds each fish's speed
A request without the token gets 403, any other path 404.
"""
from __future__ import annotations

import collections
import concurrent.futures
import http.server
import json
import os
import re
import secrets
import signal
import socket
import struct
import sys
import threading
import urllib.parse
import webbrowser

import h5py
import numpy as np

from .. import framing, io

API_VERSION = 1  # of /api/meta and /api/frame (docs/reference/formats.md)
STATIC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "static")
CACHE_FRAMES = 8   # prepared frames kept (a 10^6-fish frame is about 17 MB)
READ_AHEAD = 2     # frames read after the one asked for, for playback


class PortError(OSError):
    """The port asked for cannot be had (taken, or privileged)."""


class FrameSource:
    """A run's frames, read one at a time from the open files and kept in a small cache; a
    single reader thread reads them (HDF5 reads one at a time anyway), the frames after each
    one asked for ahead of time. ``rows_read`` lists the (dataset, row) pairs read, in order."""

    def __init__(self, run: str, analysis: str | None = None):
        self.trajectory = io.read_trajectory(run)  # times and attributes, no per-fish data
        if self.trajectory.frame_count == 0:
            raise io.ShoalFileError(f"'{run}' has no complete frame")
        self.analysis = io.read_analysis(analysis) if analysis else None
        if self.analysis is not None:
            io.check_pair(self.trajectory, self.analysis)
        self._run = h5py.File(run, "r")
        self._sets = {n: self._run["frames/" + n] for n in ("x", "y", "theta")}
        self._labels = None
        self._analysed = {}
        if self.analysis is not None and self.analysis.has_clusters:
            self._analysis_file = h5py.File(analysis, "r")
            self._labels = self._analysis_file["clusters/labels"]
            self._analysed = {int(i): k for k, i in enumerate(self.analysis.index)}
        self.rows_read: list = []
        self._lock = threading.Lock()
        self._futures: collections.OrderedDict = collections.OrderedDict()
        self._reader = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="shoal-view")

    @property
    def frame_count(self) -> int:
        return self.trajectory.frame_count

    def close(self):
        self._reader.shutdown(wait=True, cancel_futures=True)
        self._run.close()
        if self._labels is not None:
            self._analysis_file.close()

    def meta(self) -> dict:
        from ..colours import CLUSTER_COLORS, NOISE_COLOR, PLAIN_COLOR
        from ..figure import caption
        import matplotlib.colors

        t = self.trajectory
        parameters = {k: v for k, v in t.attrs.items()
                      if k in io.RUN_PARAMETERS and isinstance(v, (int, float, str))}
        parameters.setdefault("N", t.N)
        return {"api_version": API_VERSION, "run": os.path.basename(t.path),
                "analysis": os.path.basename(self.analysis.path) if self.analysis else None,
                "N": t.N, "frames": t.frame_count, "time": [float(v) for v in t.time],
                "clustered_frames": sorted(self._analysed), "parameters": parameters,
                "caption": caption(t.attrs),
                "palette": {"clusters": [matplotlib.colors.to_hex(c) for c in CLUSTER_COLORS],
                            "noise": NOISE_COLOR, "plain": PLAIN_COLOR}}

    def frame(self, k: int) -> dict:
        """Frame k prepared (_prepare), from the cache or read now; the READ_AHEAD frames after
        it are then read in the background."""
        if not 0 <= k < self.frame_count:
            raise IndexError(f"no frame {k}: the run has frames 0 to {self.frame_count - 1}")
        wanted = self._submit(k)
        for ahead in range(k + 1, min(k + 1 + READ_AHEAD, self.frame_count)):
            self._submit(ahead)
        return wanted.result()

    def _submit(self, k: int):
        with self._lock:
            future = self._futures.pop(k, None) or self._reader.submit(self._prepare, k)
            self._futures[k] = future  # the most recently asked for last
            while len(self._futures) > CACHE_FRAMES:
                self._futures.popitem(last=False)
            return future

    def _prepare(self, k: int) -> dict:
        """x, y, theta (float32) of frame k, its labels where clustered, and what the page
        shows with it: the box of the school's body (strays left out, as shoal plot frames it),
        P, the clusters' colours (shoal.colours, as the figures choose them)."""
        x, y, theta = (self._read(n, k) for n in ("x", "y", "theta"))
        held = framing.framed(x, y)
        box = framing.view_of(x[held], y[held])
        header = {"index": k, "time": float(self.trajectory.time[k]), "N": len(x),
                  "strays": int(len(x) - np.count_nonzero(held)), "box": list(box),
                  "spacing": framing.typical_spacing(x[held], y[held], box)}
        p = self.trajectory.polarization
        header["P"] = (float(p[k]) if p is not None else
                       float(np.hypot(np.mean(np.cos(theta)), np.mean(np.sin(theta)))))
        labels = None
        if k in self._analysed:
            from ..colours import cluster_colour_indices

            labels = self._labels[self._analysed[k]].astype(np.int32)
            self.rows_read.append(("clusters/labels", self._analysed[k]))
            clusters, colour = cluster_colour_indices(labels, x, y)
            header["clusters"] = len(clusters)
            header["colours"] = [[int(a), int(b)] for a, b in zip(clusters, colour)]
        return {"header": header, "x": x.astype(np.float32), "y": y.astype(np.float32),
                "theta": theta.astype(np.float32), "label": labels}

    def _read(self, name: str, k: int) -> np.ndarray:
        self.rows_read.append((name, k))
        return self._sets[name][k]

    def speed(self, k: int) -> np.ndarray:
        """Each fish's speed at frame k: its displacement to the next frame (the previous for
        the last) over the time between them; zeros for a run of one frame."""
        if self.frame_count < 2:
            return np.zeros(self.trajectory.N, dtype=np.float32)
        a, b = (k, k + 1) if k + 1 < self.frame_count else (k - 1, k)
        fa, fb = self.frame(a), self.frame(b)
        dt = float(self.trajectory.time[b] - self.trajectory.time[a])
        return (np.hypot(fb["x"] - fa["x"], fb["y"] - fa["y"]) / dt).astype(np.float32)


def frame_payload(frame: dict, speed: np.ndarray | None = None) -> bytes:
    """A frame as sent: a little-endian uint32 L, L bytes of JSON (the header; ``arrays``
    names the arrays that follow, in order, N values each: x, y, theta and speed as float32,
    label as int32), space-padded to a multiple of 4 bytes, then the arrays."""
    header = dict(frame["header"])
    arrays = [("x", frame["x"]), ("y", frame["y"]), ("theta", frame["theta"])]
    if speed is not None:
        arrays.append(("speed", speed))
    if frame["label"] is not None:
        arrays.append(("label", frame["label"]))
    header["arrays"] = [name for name, _ in arrays]
    text = json.dumps(header, allow_nan=False).encode()
    text += b" " * (-len(text) % 4)
    return b"".join([struct.pack("<I", len(text)), text] +
                    [np.ascontiguousarray(a, dtype=a.dtype.newbyteorder("<")).tobytes()
                     for _, a in arrays])


def page() -> bytes:
    """The page: static/index.html with its style sheet and script inlined, so that the page
    is one response and nothing but the API needs a path."""
    def read(name):
        with open(os.path.join(STATIC, name), encoding="utf-8") as f:
            return f.read()

    html = read("index.html")
    html = html.replace("/*VIEWER_CSS*/", read("viewer.css"))
    return html.replace("/*VIEWER_JS*/", read("viewer.js")).encode()


def error_page(status: int, message: str) -> bytes:
    from html import escape

    return (f"<!doctype html><html><head><meta charset='utf-8'><title>shoal view: {status}"
            f"</title></head><body style='font-family:sans-serif'><h1>shoal view: {status}</h1>"
            f"<p id='error'>{escape(message)}</p></body></html>").encode()


FORBIDDEN = ("this address needs the token that shoal view printed with it "
             "(http://127.0.0.1:PORT/?token=...)")


class _Handler(http.server.BaseHTTPRequestHandler):
    server_version = "shoal-view"
    sys_version = ""

    def log_message(self, *args):  # quiet: the terminal shows the address and errors only
        pass

    def _send(self, status: int, body: bytes, kind: str, extra=()):
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("Referrer-Policy", "no-referrer")  # the token is in the address
        self.send_header("X-Content-Type-Options", "nosniff")
        for name, value in extra:
            self.send_header(name, value)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status: int, value):
        self._send(status, json.dumps(value).encode(), "application/json")

    def do_HEAD(self):
        self.do_GET()

    def do_GET(self):
        url = urllib.parse.urlsplit(self.path)
        query = urllib.parse.parse_qs(url.query)
        token = query.get("token", [""])[0].encode("utf-8", "replace")
        if not secrets.compare_digest(token, self.server.token.encode()):
            self._send(403, error_page(403, FORBIDDEN), "text/html; charset=utf-8")
            return
        # Routes are matched on the raw path, never decoded or joined to a folder.
        source = self.server.source
        try:
            if url.path == "/":
                self._send(200, self.server.page, "text/html; charset=utf-8",
                           [("Content-Security-Policy",
                             "default-src 'none'; script-src 'unsafe-inline'; style-src "
                             "'unsafe-inline'; connect-src 'self'; img-src 'self' data:")])
            elif url.path == "/api/meta":
                self._json(200, self.server.meta)
            elif match := re.fullmatch(r"/api/frame/([0-9]{1,12})", url.path):
                k = int(match.group(1))
                frame = source.frame(k)
                speed = source.speed(k) if query.get("speed", ["0"])[0] == "1" else None
                self._send(200, frame_payload(frame, speed), "application/octet-stream")
            else:
                self._send(404, error_page(404, f"shoal view serves no '{url.path}'"),
                           "text/html; charset=utf-8")
        except IndexError as e:
            self._json(404, {"error": str(e)})
        except (OSError, ValueError, KeyError) as e:  # an unreadable frame: say so on the page
            self._json(500, {"error": f"cannot read frame from '{source.trajectory.path}': {e}"})


class ViewServer(http.server.ThreadingHTTPServer):
    daemon_threads = True
    allow_reuse_address = False

    def __init__(self, source: FrameSource, port: int = 0, token: str | None = None):
        self.source = source
        self.token = token or secrets.token_urlsafe(18)
        self.page = page()
        self.meta = source.meta()
        super().__init__(("127.0.0.1", port), _Handler)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.server_port}/?token={self.token}"


def _has_display() -> bool:
    """Whether webbrowser would open a window (not a text browser in this terminal)."""
    if sys.platform != "linux":
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or
                os.environ.get("BROWSER"))


def serve(run: str, analysis: str | None = None, *, port: int = 0, open_browser: bool = True,
          out=sys.stdout) -> int:
    """Serves the run until Ctrl-C (or SIGTERM); returns 0. ShoalFileError for a bad file,
    PortError for a port that cannot be had."""
    source = FrameSource(run, analysis)
    try:
        server = ViewServer(source, port)
    except OSError as e:
        source.close()
        raise PortError(f"cannot serve on 127.0.0.1:{port}: {e.strerror or e}") from None
    except BaseException:
        source.close()
        raise
    port = server.server_port
    host = socket.gethostname()
    print(f"shoal view: serving '{run}'" + (f" with '{analysis}'" if analysis else "") +
          f" at\n  {server.url}\n"
          f"From another machine (a laptop): run ssh -N -L {port}:127.0.0.1:{port} {host} there,"
          f"\n  then open the same address. Ctrl-C stops.",
          file=out, flush=True)
    if open_browser:
        if _has_display():
            threading.Thread(target=webbrowser.open, args=(server.url,), daemon=True).start()
        else:
            print("shoal view: no display here: open the address in a browser", file=out,
                  flush=True)

    def stop(signum, frame):
        raise KeyboardInterrupt

    # Ctrl-C stops even where this process was started with SIGINT ignored (a script's background
    # job), where Python installs no handler of its own.
    previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        server.server_close()
        source.close()
    print("shoal view: stopped", file=out, flush=True)
    return 0
