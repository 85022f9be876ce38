"""The fenced blocks of a page, and what a shown output means: the page's text is matched by its
shape, its numbers standing for any numbers (timings, estimates, values that move with the
platform), "..." for anything."""
import re

_fence = re.compile(r"^(`{3,})\s*\{?([\w-]*)\}?(?:\s.*)?$")  # ```sh, ```{shoal-cli} run
NUMBER = r"-?(?:\d[\d,]*(?:\.\d+)?|\.\d+)(?:e[-+]?\d+)?"


def blocks(text):
    """[(language, body, line)] of the page's fenced blocks, in order."""
    out, lines, i = [], text.split("\n"), 0
    while i < len(lines):
        m = _fence.match(lines[i])
        if not m:
            i += 1
            continue
        fence, language, start = m.group(1), m.group(2), i + 1
        i += 1
        body = []
        while i < len(lines) and lines[i].strip() != fence:
            body.append(lines[i])
            i += 1
        out.append((language, "\n".join(body), start))
        i += 1
    return out


def runnable(text, language):
    """[(code, expected or None, line)]: each block of the language with the text block that
    follows it, if one does, as what it prints."""
    found = blocks(text)
    lines = text.split("\n")
    out = []
    for k, (lang, body, line) in enumerate(found):
        if lang != language or _skipped(lines, line - 1):
            continue
        expected = None
        if k + 1 < len(found) and found[k + 1][0] == "text" and \
                _leads_on(lines[line + len(body.split("\n")):found[k + 1][2] - 1]):
            expected = found[k + 1][1]
        out.append((body, expected, line))
    return out


def _leads_on(between):
    """Whether a text block is what the block before it prints: nothing between them but blank
    lines, or a short sentence that ends with a colon ("... at the end it says what it did:")."""
    prose = [l for l in between if l.strip() and not l.strip().startswith("```")]
    return not prose or (len(prose) <= 3 and prose[-1].rstrip().endswith(":"))


def _skipped(lines, fence):
    """A block right under `<!-- docs-test: skip (why) -->` is shown, not run (the set-up, which
    CI runs itself)."""
    k = fence - 1
    while k >= 0 and not lines[k].strip():
        k -= 1
    return k >= 0 and lines[k].strip().startswith("<!-- docs-test: skip")


def shape(line):
    """A regular expression for a line as the page shows it."""
    pattern, pos = "", 0
    for m in re.finditer(r"\.\.\.|" + NUMBER + r"|\s+", line.strip()):
        pattern += re.escape(line.strip()[pos:m.start()])
        token = m.group(0)
        if token == "...":
            pattern += ".*"
        elif token.isspace():
            pattern += r"\s+"
        else:
            pattern += "(?:" + NUMBER + "|nan|null|None)"
        pos = m.end()
    return pattern + re.escape(line.strip()[pos:])


def unmatched(expected, output):
    """The expected lines that the output does not show, in the page's order (each expected line
    is looked for after the output line that matched the one before)."""
    got = [l.strip() for l in re.split(r"[\r\n]+", output) if l.strip()]
    missing, at = [], 0
    for line in expected.split("\n"):
        if not line.strip() or line.strip() == "...":
            continue
        pattern = re.compile(shape(line))
        for k in range(at, len(got)):
            if pattern.fullmatch(got[k]):
                at = k + 1
                break
        else:
            missing.append(line.strip())
    return missing
