"""The command-line reference, from the commands themselves: ``{shoal-cli} run`` runs the built
``shoal run --help`` (made from the options model, or argparse's for plot and movie) and lays it
out as every command's page does: Syntax, Description, Options (with each default), Notes. A
command that fails, or an option without a help line, is an error of the docs build.

The executable is $SHOAL_EXECUTABLE, else build/shoal beside docs/."""
import os
import re
import subprocess

from docutils import nodes
from docutils.parsers.rst import Directive
from sphinx.util import logging

logger = logging.getLogger(__name__)


def executable(srcdir):
    return os.environ.get("SHOAL_EXECUTABLE") or os.path.join(srcdir, "..", "build", "shoal")


def help_text(srcdir, command):
    exe = executable(srcdir)
    if not os.access(exe, os.X_OK):
        raise RuntimeError(f"shoal_cli: no shoal at {exe!r}: build it first, or set SHOAL_EXECUTABLE")
    env = dict(os.environ, COLUMNS="100")
    done = subprocess.run([exe, command, "--help"], capture_output=True, text=True, env=env,
                          timeout=120)
    if done.returncode != 0:
        raise RuntimeError(f"shoal_cli: '{exe} {command} --help' exited {done.returncode}: "
                           f"{done.stderr.strip()}")
    return done.stdout


_heading = re.compile(r"^\S.*:$")          # "Options (...):", "positional arguments:", "options:"
_entry = re.compile(r"^  (\S.*?)(?:\s{2,}(\S.*))?$")
_default_cpp = re.compile(r";\s*default (.*)$")
_default_argparse = re.compile(r"\s*\(default:? (.*?)\)\s*$")


def parse(text):
    """Usage, description paragraphs, option rows (name, argument, help, default), notes."""
    lines = text.rstrip("\n").split("\n")
    usage, description, options, notes = [], [], [], []
    i = 0
    while i < len(lines) and not lines[i].strip():
        i += 1
    # The usage: its first line and the lines indented under it (argparse wraps it).
    usage.append(re.sub(r"^[Uu]sage:\s*", "", lines[i]))
    i += 1
    while i < len(lines) and lines[i].startswith(" ") and lines[i].strip():
        usage.append(lines[i].strip())
        i += 1
    section = "description"
    for line in lines[i:]:
        if _heading.match(line) and not line.startswith(" "):
            section = "options"
            continue
        if section == "options":
            if not line.strip():
                section = "after"
                continue
            indent = len(line) - len(line.lstrip())
            m = _entry.match(line)
            if indent == 2 and m:
                options.append([m.group(1), m.group(2) or ""])
            elif options:
                options[-1][1] = (options[-1][1] + " " + line.strip()).strip()
            continue
        if section == "after" and _heading.match(line):
            section = "options"
            continue
        target = description if section == "description" else notes
        target.append(line.strip())
    rows = []
    for name, help_ in options:
        # "-h, --help", "--out FILE", "--kokkos-threads=INT"
        flag, _, argument = name.replace(", ", ",").partition(" ")
        flag = flag.replace(",", ", ")
        if "=" in flag and not argument:
            flag, _, argument = flag.partition("=")
            flag += "="
        default = ""
        for pattern in (_default_cpp, _default_argparse):
            m = pattern.search(help_)
            if m:
                default, help_ = m.group(1), help_[:m.start()]
                break
        also = re.search(r";\s*(also .*)$", default)
        if also:  # "9; also --I_a": the other spelling goes with the option, not its default
            default, flag = default[:also.start()], f"{flag} ({also.group(1)})"
        rows.append((flag, argument, help_.strip(), default))
    return " ".join(usage), _paragraphs(description), rows, _paragraphs(notes)


def _paragraphs(lines):
    out, current = [], []
    for line in lines + [""]:
        if line:
            current.append(line)
        elif current:
            out.append(" ".join(current))
            current = []
    return out


def _literal_text(text):
    """A paragraph whose `...` spans are code, as the help writes them."""
    para = nodes.paragraph()
    for k, piece in enumerate(re.split(r"`([^`]*)`", text)):
        if piece:
            para += nodes.literal(piece, piece) if k % 2 else nodes.Text(piece)
    return para


def _table(header, rows, widths):
    table = nodes.table(classes=["shoal-cli-options"])
    group = nodes.tgroup(cols=len(header))
    table += group
    for w in widths:
        group += nodes.colspec(colwidth=w)
    head = nodes.thead()
    group += head
    body = nodes.tbody()
    group += body
    for target, cells in ((head, [header]), (body, rows)):
        for cells_of_row in cells:
            row = nodes.row()
            for k, cell in enumerate(cells_of_row):
                entry = nodes.entry()
                if k == 0 and target is body:
                    entry += nodes.paragraph("", "", nodes.literal(cell, cell))
                else:
                    entry += _literal_text(cell)
                row += entry
            target += row
    return table


class ShoalCli(Directive):
    required_arguments = 1
    has_content = False

    def run(self):
        env = self.state.document.settings.env
        command = self.arguments[0]
        try:
            text = help_text(env.srcdir, command)
        except (RuntimeError, OSError, subprocess.SubprocessError) as error:
            raise self.error(str(error))
        usage, description, rows, notes = parse(text)
        if not rows:
            raise self.error(f"shoal_cli: 'shoal {command} --help' lists no option")
        for flag, argument, help_, default in rows:
            if not help_:
                logger.warning(f"shoal {command}: option {flag} has no help line",
                               location=(env.docname, self.lineno))
        out = [nodes.rubric(text="Syntax")]
        out.append(nodes.literal_block(usage, usage, language="text"))
        out.append(nodes.rubric(text="Description"))
        out += [_literal_text(p) for p in description]
        out.append(nodes.rubric(text="Options"))
        out.append(_table(["option", "argument", "what", "default"],
                          [list(r) for r in rows], [22, 16, 50, 22]))
        if notes:
            out.append(nodes.rubric(text="Notes"))
            out += [_literal_text(p) for p in notes]
        out.append(nodes.paragraph(text=f"(Generated from shoal {command} --help.)"))
        return out


def setup(app):
    app.add_directive("shoal-cli", ShoalCli)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
