"""Every command the README's quick start and the tutorials show is run here, in a scratch folder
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


@pytest.mark.parametrize("page", PAGES)
def test_page_runs_as_it_shows(page, tmp_path, build_dir):
    text = (SOURCE / page).read_text()
    work = scratch_folder(tmp_path, build_dir)
    env = environment(build_dir)
    shell = pages.runnable(text, "sh")
    python = pages.runnable(text, "python")
    assert shell or python, f"{page} shows no command"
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
