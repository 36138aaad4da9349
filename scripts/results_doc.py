"""RESULTS.md as scripts/results.py sees it: named blocks between markers,
each holding one Markdown table, and the comparison of two tables cell by
cell. Pure: text in, text and differences out.

A block is

    <!-- results:NAME begin KEY=VALUE ... -->
    ... (written by the script: the table, then where it comes from)
    <!-- results:NAME end -->

and its begin marker says what makes it (see results.py's help); the prose
around the markers is never touched.
"""

import os
import re
import shlex

BEGIN = re.compile(r"^<!-- results:([a-z0-9][a-z0-9-]*) begin(.*?)-->\s*$")
END = re.compile(r"^<!-- results:([a-z0-9][a-z0-9-]*) end -->\s*$")


class DocError(Exception):
    """The document is not what the script can read (exit 2)."""


class Block:
    """One named block: its attributes and the lines between its markers."""

    def __init__(self, name, attrs, line, body):
        self.name = name
        self.attrs = attrs
        self.line = line  # 1-based line number of the begin marker
        self.body = body  # the lines between the markers

    def table(self):
        """The block's table as the document has it, or None."""
        rows = []
        for text in self.body:
            if text.startswith("|"):
                rows.append(text)
            elif rows:
                break
        return Table.from_markdown(rows) if rows else None


def parse_attrs(text, where):
    attrs = {}
    for token in shlex.split(text):
        key, sep, value = token.partition("=")
        if not sep or not key or not value:
            raise DocError(f"{where}: '{token}' is not KEY=VALUE")
        if key in attrs:
            raise DocError(f"{where}: '{key}' given twice ('{attrs[key]}', '{value}')")
        attrs[key] = value
    return attrs


def blocks(text, path):
    """The document's blocks in order; a marker without its pair, a name
    used twice or a block inside another is refused, naming the line."""
    found = []
    open_block = None
    for number, line in enumerate(text.split("\n"), start=1):
        begin, end = BEGIN.match(line), END.match(line)
        where = f"{path} line {number}"
        if begin:
            if open_block:
                raise DocError(
                    f"{where}: block '{begin.group(1)}' begins inside block "
                    f"'{open_block.name}' (line {open_block.line})"
                )
            name = begin.group(1)
            if any(b.name == name for b in found):
                raise DocError(f"{where}: a second block named '{name}'")
            open_block = Block(name, parse_attrs(begin.group(2), f"{where}, block '{name}'"), number, [])
        elif end:
            if not open_block or open_block.name != end.group(1):
                raise DocError(f"{where}: end of block '{end.group(1)}', which is not open")
            found.append(open_block)
            open_block = None
        elif line.startswith("<!-- results:"):
            raise DocError(f"{where}: not a results marker: {line}")
        elif open_block:
            open_block.body.append(line)
    if open_block:
        raise DocError(f"{path} line {open_block.line}: block '{open_block.name}' has no end marker")
    return found


def replace_body(text, name, body):
    """The document with block `name`'s lines between its markers replaced."""
    lines = text.split("\n")
    start = next(i for i, line in enumerate(lines) if (m := BEGIN.match(line)) and m.group(1) == name)
    stop = next(i for i in range(start, len(lines)) if (m := END.match(lines[i])) and m.group(1) == name)
    return "\n".join(lines[: start + 1] + body + lines[stop:])


def write_atomically(path, text):
    """Replaces the file whole or not at all: a failure leaves it as it was."""
    folder = os.path.dirname(os.path.abspath(path))
    temporary = os.path.join(folder, f".{os.path.basename(path)}.{os.getpid()}.tmp")
    try:
        with open(temporary, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        if os.path.exists(path):
            os.chmod(temporary, os.stat(path).st_mode & 0o7777)
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)


def split_row(line):
    """A Markdown table row's cells (an escaped `\\|` stays inside its cell)."""
    inner = line.strip()
    inner = inner[1:] if inner.startswith("|") else inner
    inner = inner[:-1] if inner.endswith("|") and not inner.endswith("\\|") else inner
    return [cell.strip() for cell in re.split(r"(?<!\\)\|", inner)]


class Table:
    """A header, rows of cells, how many leading columns name a row, and the
    columns a check leaves out (wall-clock time, which measures the machine)."""

    def __init__(self, header, rows, keys=1, unchecked=()):
        self.header = list(header)
        self.rows = [list(r) for r in rows]
        self.keys = keys
        self.unchecked = set(unchecked)

    @classmethod
    def from_markdown(cls, lines, keys=1, unchecked=()):
        cells = [split_row(line) for line in lines]
        if len(cells) < 2 or not all(re.fullmatch(r":?-+:?", c) for c in cells[1]):
            raise DocError(f"not a Markdown table (no header and --- line): {lines[:2]}")
        return cls(cells[0], cells[2:], keys, unchecked)

    def markdown(self):
        line = lambda cells: "| " + " | ".join(cells) + " |"
        return [line(self.header), line(["---"] * len(self.header))] + [line(r) for r in self.rows]

    def row_name(self, row):
        return ", ".join(f"{h} = {v}" for h, v in zip(self.header[: self.keys], row[: self.keys]))


def differences(name, document, made):
    """Every cell where the document's table differs from the one just made,
    but the columns `made` leaves unchecked: each names the table, the row,
    the column and both values. Rows are matched by their leading key
    columns; the columns must be the same, in the same order."""
    if document is None:
        return [f"{name}: the document has no table in this block"]
    if document.header != made.header:
        return [f"{name}: the columns differ: the document has {document.header}, the binary gives {made.header}"]
    found = []
    mine = {tuple(r[: made.keys]): r for r in document.rows}
    theirs = {tuple(r[: made.keys]): r for r in made.rows}
    for key, row in theirs.items():
        if key not in mine:
            found.append(f"{name}, row {made.row_name(row)}: not in the document")
            continue
        have_row = mine[key] + ["(no cell)"] * (len(row) - len(mine[key]))
        for number, (column, have, value) in enumerate(zip(made.header, have_row, row), start=1):
            if column not in made.unchecked and have != value:
                found.append(
                    f"{name}, row {made.row_name(row)}, column {number} '{column}': "
                    f"the document has '{have}', the binary gives '{value}'"
                )
    for key, row in mine.items():
        if key not in theirs:
            found.append(f"{name}, row {made.row_name(row)}: in the document, not given by the binary")
    return found
