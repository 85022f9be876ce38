"""The performance page's tables, made from the benchmark results the repository keeps:
``{shoal-benchmarks} NAME`` renders perf/tables.py's table NAME from the newest folder of
perf/results/ (DATE_COMMIT_MACHINE, as perf/run-benchmarks.sh writes them) that holds the table's
file, with a line that names
the machine, the compiler, the flags, the threads, the commit and the command that remakes it. A
missing folder, file or table is an error of the docs build, which names the file and the command
that makes it."""
import os
import sys

from docutils import nodes
from docutils.parsers.rst import Directive
from docutils.statemachine import StringList


def _tables(srcdir):
    perf = os.path.abspath(os.path.join(srcdir, "..", "perf"))
    if perf not in sys.path:
        sys.path.insert(0, perf)
    import tables  # perf/tables.py: one place for the tables, for the script and the page
    return tables


class ShoalBenchmarks(Directive):
    required_arguments = 1

    def run(self):
        env = self.state.document.settings.env
        tables = _tables(env.srcdir)
        name = self.arguments[0]
        if name not in tables.TABLES:
            raise self.error(f"shoal-benchmarks: no table {name!r} (perf/tables.py has "
                             f"{', '.join(tables.TABLES)})")
        table, part = tables.TABLES[name]
        try:
            folder = tables.newest(part=part)
            env.note_dependency(os.path.join(folder, f"{part}.json"))
            text = tables.describe(folder, part) + "\n\n" + tables.markdown(*table(folder))
        except (OSError, ValueError, KeyError) as error:
            raise self.error(f"shoal-benchmarks {name}: {error}")
        node = nodes.container()
        self.state.nested_parse(StringList(text.splitlines(), source=f"perf/results ({name})"),
                                self.content_offset, node)
        return node.children


def setup(app):
    app.add_directive("shoal-benchmarks", ShoalBenchmarks)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
