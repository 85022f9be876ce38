"""The figures of the first tutorial, made by the docs' build from the tutorial's own commands: its
shell blocks run in a scratch folder (as docs/tests/test_tutorials.py runs them), and the figures
they write are copied into docs/_generated/first-school/, which the page shows. So the page shows
what its commands make with the shoal that is built."""
import os
import shutil
import subprocess
import sys
import tempfile

from sphinx.errors import ExtensionError

PAGE = "tutorials/first-school.md"
FIGURES = ("snapshot.png", "series.png", "correlation.png")


def make(app):
    sys.path.insert(0, os.path.join(app.srcdir, "tests"))
    import pages  # docs/tests/pages.py: the blocks of a page
    from shoal_cli import executable

    build = os.path.dirname(os.path.abspath(executable(app.srcdir)))
    out = os.path.join(app.srcdir, "_generated", "first-school")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(app.srcdir, PAGE)) as f:
        blocks = pages.runnable(f.read(), "sh")
    with tempfile.TemporaryDirectory(prefix="shoal-docs-tutorial-") as work:
        os.symlink(build, os.path.join(work, "build"))
        env = dict(os.environ, MPLBACKEND="Agg", OMP_PROC_BIND="false",
                   PYTHONPATH=os.path.join(build, "python"))
        for code, _, line in blocks:
            done = subprocess.run(["bash", "-euo", "pipefail", "-c", code], cwd=work, env=env,
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                  timeout=600)
            if done.returncode != 0:
                raise ExtensionError(f"{PAGE}:{line}: exit status {done.returncode}: "
                                     f"{done.stdout[-2000:]}")
        for name in FIGURES:
            shutil.copyfile(os.path.join(work, name), os.path.join(out, name))


def setup(app):
    app.connect("builder-inited", make)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
