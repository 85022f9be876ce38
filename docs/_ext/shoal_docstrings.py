"""The compiled core's docstrings (pybind11, python/src/module.cpp) are plain text, not
reStructuredText: |P| and from_ would read as a substitution and a link. They are escaped here so
that autodoc shows them as written."""
import re


def escape(app, what, name, obj, options, lines):
    if not name.startswith("shoal._core"):
        return
    for k, line in enumerate(lines):
        line = line.replace("\\", "\\\\").replace("|", "\\|").replace("*", "\\*")
        lines[k] = re.sub(r"(\w)_(?=\W|$)", r"\1\\_", line)


def setup(app):
    app.connect("autodoc-process-docstring", escape)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
