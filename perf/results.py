"""The results of perf/'s scripts (thread-scaling, movie-rate, sweep-overhead, sweep-cost) as a small
JSON file beside Google Benchmark's: {"format": "shoal-perf-results", "format_version": 1,
"context": {...}, "records": [{...}, ...]} (docs/reference/formats.md), the context with the
keys that Google Benchmark's has (date, host_name, cpu, num_cpus, compiler, cxx_flags, kokkos,
openmp_threads) and run-benchmarks.sh's (commit, machine, command), so that perf/tables.py names
what made a script's figures as it does a benchmark's. Written whole or not at all.

A script writes its file where the environment's SHOAL_RESULT names one (run-benchmarks.sh sets it,
and SHOAL_RESULT_COMMAND, the command that remakes the file); without it, nothing is written.
"""
import datetime
import json
import os
import re
import socket
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))
FORMAT, FORMAT_VERSION = "shoal-perf-results", 1


def _run(*command):
    try:
        return subprocess.run(command, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def commit():
    """The short commit, with "+changes" where the work tree differs from it (as run-benchmarks.sh)."""
    head = _run("git", "-C", HERE, "rev-parse", "--short", "HEAD") or "unknown"
    dirty = subprocess.run(["git", "-C", HERE, "diff", "--quiet", "HEAD"],
                           capture_output=True).returncode != 0
    return head + ("+changes" if dirty and head != "unknown" else "")


def _cmake_cache(build):
    cache = {}
    try:
        with open(os.path.join(build, "CMakeCache.txt")) as f:
            for line in f:
                m = re.match(r"([A-Za-z_]+):[A-Z]+=(.*)$", line.rstrip("\n"))
                if m:
                    cache[m.group(1)] = m.group(2)
    except OSError:
        pass
    return cache


def _cpu():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return ""


def context(build, threads, command):
    """What made a script's figures: the build's compiler and flags (its CMakeCache.txt, as
    shoal_bench's context has them), shoal's and Kokkos's versions, the machine and the command."""
    cache = _cmake_cache(build)
    config = cache.get("CMAKE_BUILD_TYPE", "")
    flags = " ".join(f for f in (cache.get("CMAKE_CXX_FLAGS", ""),
                                 cache.get(f"CMAKE_CXX_FLAGS_{config.upper()}", ""),
                                 "-march=native" if cache.get("SHOAL_NATIVE") == "ON" else "") if f)
    compiler = _run(cache.get("CMAKE_CXX_COMPILER", "c++"), "-dumpfullversion")
    kind = _run(cache.get("CMAKE_CXX_COMPILER", "c++"), "--version").split("\n")[0]
    name = "Clang" if "clang" in kind.lower() else "GCC" if compiler else ""
    version = _run(os.path.join(build, "shoal"), "--version")  # shoal 0.1.0, Kokkos 3.4.1 (...), MPI
    kokkos = re.search(r"Kokkos [^,(]*(\([^)]*\))?", version)
    return {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "host_name": socket.gethostname(), "cpu": _cpu(), "num_cpus": os.cpu_count(),
            "compiler": f"{name} {compiler}".strip(), "cxx_flags": f"{config}: {flags}" if config else "",
            "kokkos": kokkos.group(0) if kokkos else "", "shoal": version.split(",")[0].split()[-1]
            if version else "", "openmp_threads": str(threads), "commit": commit(),
            "machine": os.environ.get("SHOAL_MACHINE", socket.gethostname().split(".")[0]),
            "command": command,
            "load_avg": [float(x) for x in open("/proc/loadavg").read().split()[:3]]}


def write(path, context, records):
    """The file whole or not at all: written beside its name, then renamed."""
    if not records:
        raise ValueError(f"{path}: no records to write")
    part = path + ".part"
    with open(part, "w") as f:
        json.dump({"format": FORMAT, "format_version": FORMAT_VERSION, "context": context,
                   "records": records}, f, indent=1)
        f.write("\n")
    os.replace(part, path)


def write_from_environment(build, threads, records, command):
    """Where SHOAL_RESULT names a file: the records there, with this machine's context and the
    command that remakes them (SHOAL_RESULT_COMMAND where set, else COMMAND)."""
    path = os.environ.get("SHOAL_RESULT")
    if path:
        write(path, context(build, threads, os.environ.get("SHOAL_RESULT_COMMAND") or command), records)
