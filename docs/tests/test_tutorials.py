"""Every command the README's quick start, the tutorials and the guides show is run here, in a scratch folder
that holds a link to the build (so `build/shoal`, `build/python` work as from the repository) and
a copy of studies/, and what a page shows that it prints must be in its output, line by line, in
order, by shape (pages.py): a page that shows a command that fails, or an output that the command
no longer prints, fails."""
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))
import pages  # noqa: E402

SOURCE = pathlib.Path(__file__).resolve().parents[2]
PAGES = sorted(str(p.relative_to(SOURCE))
                               for p in (SOURCE / "docs" / "tutorials").glob("*.md")
                               if p.name != "index.md")

# The guides' and the reference's examples start from files a reader has by then: the set-up's
# run (shoal-run.h5, made by its very command), a run of their own (school.h5), a config file
# (run.toml), a tracker's CSV (tracks.csv). Made here first, then the page's commands run.
TRACKS = """/usr/bin/python3 - <<'PY'
import math, random
random.seed(1)
with open("tracks.csv", "w") as f:
    f.write("frame,id,x,y\\n")
    for frame in range(40):
        for fish in range(30):
            x = 60 * (fish % 6) + 12 * frame + random.gauss(0, 2)
            y = 60 * (fish // 6) + 20 * math.sin(0.2 * frame) + random.gauss(0, 2)
            f.write(f"{frame},{fish},{x:.1f},{y:.1f}\\n")
PY"""
SETUP_RUN = "build/shoal run --overwrite --quiet"
SCHOOL = "build/shoal run --N 500 --T 10 --save-every 50 --out school.h5 --quiet"
GUIDES = {
    "docs/guide/running.md": "printf 'N = 200\\nT = 1\\nout = \"from-config.h5\"\\n' > run.toml",
    "docs/guide/analyze.md": f"{SETUP_RUN} && {SCHOOL}",
    "docs/guide/sweep.md": "true",
    "docs/guide/figures.md": SETUP_RUN,
    "docs/guide/python.md": f"{SETUP_RUN} && build/shoal analyze shoal-run.h5 --quiet",
    "docs/guide/import.md": TRACKS,
    "docs/reference/cli/run.md": "printf 'N = 200\\nT = 1\\nout = \"from-config.h5\"\\n' > run.toml",
    "docs/reference/cli/analyze.md": f"{SETUP_RUN} && {SCHOOL}",
    "docs/reference/cli/sweep.md": "true",
    "docs/reference/cli/plot.md": f"{SETUP_RUN} && {SCHOOL} && build/shoal analyze shoal-run.h5 --quiet"
                                  " && build/shoal analyze school.h5 --quiet"
                                  " && build/shoal sweep studies/quick.toml --quiet",
    "docs/reference/cli/movie.md": f"{SETUP_RUN} && build/shoal analyze shoal-run.h5 --quiet",
    "docs/reference/cli/import.md": TRACKS,
    "docs/reference/cli/xdmf.md": f"{SETUP_RUN} && build/shoal analyze shoal-run.h5 --quiet",
}


def scratch_folder(tmp_path, build_dir):
    (tmp_path / "build").symlink_to(build_dir)
    shutil.copytree(SOURCE / "studies", tmp_path / "studies",
                    ignore=shutil.ignore_patterns("*/"), dirs_exist_ok=True)
    for entry in list((tmp_path / "studies").iterdir()):
        if entry.is_dir():
            shutil.rmtree(entry)
    return tmp_path


def environment(build_dir):
    env = dict(os.environ)
    env.update(PYTHONPATH=str(build_dir / "python"), MPLBACKEND="Agg", OMP_PROC_BIND="false",
               PYTHONDONTWRITEBYTECODE="1")
    env.pop("SHOAL_EXECUTABLE", None)
    return env


def check(page, line, code, expected, done):
    output = done.stdout
    assert done.returncode == 0, (f"{page}:{line}: exit status {done.returncode}\n"
                                  f"{code}\n--- output:\n{output[-3000:]}")
    if expected is not None:
        missing = pages.unmatched(expected, output)
        assert not missing, (f"{page}:{line}: the page shows lines that the command does not "
                             f"print:\n" + "\n".join(missing) + f"\n--- output:\n{output[-3000:]}")



def pages_with_commands():
    """Every page that shows a command: the tutorials, the guides, and any other page of the
    site, so that a command added to any page is run unless it is marked as shown only."""
    found = set(PAGES) | set(GUIDES)
    for path in (SOURCE / "docs").rglob("*.md"):
        rel = str(path.relative_to(SOURCE))
        if rel.startswith(("docs/_generated/", "docs/tests/")):
            continue
        text = path.read_text()
        if pages.runnable(text, "sh") or pages.runnable(text, "python"):
            found.add(rel)
    return sorted(found)


@pytest.mark.parametrize("page", pages_with_commands())
def test_page_runs_as_it_shows(page, tmp_path, build_dir):
    text = (SOURCE / page).read_text()
    work = scratch_folder(tmp_path, build_dir)
    env = environment(build_dir)
    if GUIDES.get(page):
        done = subprocess.run(["bash", "-euo", "pipefail", "-c", GUIDES[page]], cwd=work, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              timeout=600)
        assert done.returncode == 0, f"{page}: its files: {done.stdout[-2000:]}"
    shell = pages.runnable(text, "sh")
    python = pages.runnable(text, "python")
    assert shell or python or page not in PAGES, f"{page} shows no command"
    for code, expected, line in shell:
        done = subprocess.run(["bash", "-euo", "pipefail", "-c", code], cwd=work, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              timeout=600)
        check(page, line, code, expected, done)
    # A page's Python blocks run in one session, in order; each block's output is split off
    # by a marker line so that it is checked against the text shown under that block.
    if python:
        marker = "@@shoal-docs-block@@"
        driver = "\n".join(
            f"exec(compile({code!r}, {f'{page}:{line}'!r}, 'exec'))\nprint({marker!r}, flush=True)"
            for code, _, line in python)
        done = subprocess.run(["/usr/bin/python3", "-c", driver], cwd=work, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              timeout=600)
        outputs = done.stdout.split(marker)
        for k, (code, expected, line) in enumerate(python):
            part = subprocess.CompletedProcess([], done.returncode if k >= len(outputs) - 1 else 0,
                                               outputs[k] if k < len(outputs) else "")
            check(page, line, code, expected, part)


def test_shapes():
    # The matcher itself: numbers stand for numbers, the rest must be as shown, in order.
    assert not pages.unmatched("took 0.21 s; P 0.87", "took 12.5 s; P 0.9")
    assert pages.unmatched("took 0.21 s; P 0.87", "took 12.5 s; Q 0.9")
    assert pages.unmatched("a 1\nb 2", "b 2\na 1") == ["b 2"]
    assert not pages.unmatched("x ... y", "x anything here y")
