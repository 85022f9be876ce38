"""Links from pages to the reproduction's data files (docs/paper/...: tables, figures, readings),
which the site carries as files, not pages: each such link resolves to the copy of the file in
the site's _paper/ folder, and a link to a file that is not there stays an error."""
import os
import shutil

from docutils import nodes


def _paper_root(app):
    return os.path.join(app.srcdir, "paper")


def copy_paper(app, exception):
    if exception is None and app.builder.format == "html":
        shutil.copytree(_paper_root(app), os.path.join(app.outdir, "_paper"), dirs_exist_ok=True)


def resolve(app, env, node, contnode):
    target = node.get("reftarget", "")
    if node.get("refdomain") not in ("", None) and node.get("reftype") != "myst":
        return None
    # The target as written, relative to the page that links it.
    page_dir = os.path.dirname(env.doc2path(node["refdoc"], base=False))
    path = os.path.normpath(os.path.join(page_dir, target))
    if not path.startswith("paper" + os.sep) or not os.path.isfile(os.path.join(app.srcdir, path)):
        return None
    uri = app.builder.get_relative_uri(node["refdoc"], "index").rsplit("/", 1)
    prefix = uri[0] + "/" if len(uri) == 2 else ""
    ref = nodes.reference("", "", internal=False, refuri=prefix + "_paper/" + path[len("paper/"):])
    ref.append(contnode)
    return ref


def setup(app):
    app.connect("missing-reference", resolve)
    app.connect("build-finished", copy_paper)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
