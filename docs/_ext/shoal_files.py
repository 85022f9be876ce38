"""The datasets of shoal's files as the built shoal writes them: ``{shoal-datasets} trajectory``
(or ``analysis``) makes a small run and its analysis (with a turn) in a scratch folder, once per
build, and lists every dataset with its type, its shape and its own `units` and `description`
attributes. A dataset without them is an error of the docs build."""
import os
import subprocess
import tempfile

import h5py
from docutils import nodes
from docutils.parsers.rst import Directive

from shoal_cli import _table, executable

_made = {}


def files(srcdir):
    if "dir" not in _made:
        work = tempfile.mkdtemp(prefix="shoal-docs-files-")
        exe = executable(srcdir)
        env = dict(os.environ, OMP_PROC_BIND="false")
        for args in (["run", "--N", "60", "--T", "0.4", "--save-every", "10", "--out", "run.h5"],
                     ["analyze", "run.h5", "--turn", "0:0.4"]):
            done = subprocess.run([exe, *args, "--quiet"], cwd=work, capture_output=True,
                                  text=True, env=env, timeout=300)
            if done.returncode != 0:
                raise RuntimeError(f"shoal {' '.join(args)}: {done.stderr.strip()}")
        _made["dir"] = work
    return {"trajectory": os.path.join(_made["dir"], "run.h5"),
            "analysis": os.path.join(_made["dir"], "run.analysis.h5")}


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


class ShoalDatasets(Directive):
    required_arguments = 1

    def run(self):
        env = self.state.document.settings.env
        kind = self.arguments[0]
        try:
            path = files(env.srcdir)[kind]
        except (KeyError, RuntimeError, OSError, subprocess.SubprocessError) as error:
            raise self.error(f"shoal-datasets {kind}: {error}")
        rows, bare = [], []
        with h5py.File(path, "r") as f:
            def visit(name, obj):
                if not isinstance(obj, h5py.Dataset):
                    return
                units, description = obj.attrs.get("units"), obj.attrs.get("description")
                if units is None or description is None:
                    bare.append(name)
                shape = " × ".join(str(n) for n in obj.shape) or "scalar"
                rows.append(["/" + name, f"{obj.dtype}", shape, _text(units or ""),
                             _text(description or "")])
            f.visititems(visit)
        if bare:
            raise self.error(f"shoal-datasets {kind}: no units or description: {', '.join(bare)}")
        note = nodes.paragraph(text=f"Every dataset of {'an' if kind[0] in 'aeiou' else 'a'} "
                                    f"{kind} file, with its own attributes, as the built shoal "
                                    "writes them; the shapes are those of a run of 60 fish and 5 "
                                    "frames (T = 0.4), analysed with a turn over every frame.")
        return [note, _table(["dataset", "type", "shape", "units", "description"], rows,
                             [26, 8, 10, 14, 42])]


def setup(app):
    app.add_directive("shoal-datasets", ShoalDatasets)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
