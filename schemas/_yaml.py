"""YAML loading that remembers where every value came from.

PyYAML's composed nodes carry start marks; we walk them once and build plain Python data
plus a table ``path -> (line, column)``. Pydantic errors carry a ``loc`` path, so each one
can be told as ``key.path at file:line:column`` (the way dagster reports config errors).

Reading is bounded by :mod:`skelcsp.schemas.limits`: a regular file of at most
``MAX_FILE_BYTES``, nesting checked on the event stream before anything is composed, and
at most ``MAX_VALUES`` values however often an alias repeats its anchor.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import stat
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from skelcsp.schemas import deadline
from skelcsp.schemas.errors import InputError, Diagnostic, shown
from skelcsp.schemas.limits import MAX_DEPTH, MAX_FILE_BYTES, MAX_VALUES

Loc = tuple[Any, ...]


@dataclass
class Located:
    """Plain YAML data plus the line and column of every key and item."""

    data: Any
    file: str
    marks: dict[Loc, tuple[int, int]] = field(default_factory=dict)

    def where(self, loc: Loc) -> tuple[int, int] | None:
        # Fall back to the nearest enclosing element that has a mark.
        loc = tuple(loc)
        while loc:
            if loc in self.marks:
                return self.marks[loc]
            loc = loc[:-1]
        return self.marks.get((), None)

    def problem(self, loc: Loc, message: str, hint: str = "") -> Diagnostic:
        line_col = self.where(loc)
        line, col = line_col if line_col else (None, None)
        return Diagnostic(self.file, line, col, _dotted(loc), message, hint)


def _dotted(loc: Loc) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


# libyaml composes 30x faster than the pure-Python parser and keeps the same marks.
_Base = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _UniqueKeyLoader(_Base):
    pass


# YAML 1.1 reads `on`, `off`, `yes`, `no` as booleans, so `on: table01` would become
# `True: table01`. Keep YAML 1.2's booleans only (true/false).
_UniqueKeyLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_UniqueKeyLoader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF"))


class _Walk:
    """Plain data and marks from a composed node tree, within :data:`MAX_VALUES`.

    An alias is the very node it names, so a tree of aliases is walked once per use: this
    is where a file of a few hundred bytes can expand to billions of values, and where
    an alias inside the node it names (``a: &x [*x]``) would never end.
    """

    def __init__(self, loader, file: str):
        self.loader, self.file = loader, file
        self.marks: dict[Loc, tuple[int, int]] = {}
        self.problems: list[Diagnostic] = []
        self.values = 0
        self.open: set[int] = set()   # ids of the nodes being walked: an alias loop

    def at(self, node: yaml.Node, loc: Loc, message: str, hint: str = "") -> InputError:
        mark = node.start_mark
        return InputError([Diagnostic(self.file, mark.line + 1, mark.column + 1, _dotted(loc), message, hint)])

    def walk(self, node: yaml.Node, loc: Loc):
        self.values += 1
        if self.values > MAX_VALUES:
            raise self.at(node, loc, f"the file holds more than {MAX_VALUES} values",
                          "an alias (*name) repeats everything its anchor (&name) holds; "
                          "see docs/limits.md")
        self.marks[loc] = (node.start_mark.line + 1, node.start_mark.column + 1)
        if isinstance(node, yaml.ScalarNode):
            return self.scalar(node, loc)
        if id(node) in self.open:
            raise self.at(node, loc, "this alias is inside the anchor it names, so it never ends",
                          "an alias (*name) may only repeat a finished anchor (&name)")
        self.open.add(id(node))
        try:
            if isinstance(node, yaml.SequenceNode):
                return [self.walk(item, loc + (i,)) for i, item in enumerate(node.value)]
            return self.mapping(node, loc)
        finally:
            self.open.discard(id(node))

    def mapping(self, node: yaml.MappingNode, loc: Loc) -> dict:
        out = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise self.at(key_node, loc, "a key must be a name or a number, not a list or mapping")
            key = self.scalar(key_node, loc)
            if not isinstance(key, (str, int, float)) or isinstance(key, bool):
                key = str(key)
            if key in out:
                self.problems.append(Diagnostic(
                    self.file, key_node.start_mark.line + 1, key_node.start_mark.column + 1,
                    _dotted(loc + (key,)), f"duplicate key {shown(key)}", "each key may appear once"))
                continue
            sub = loc + (key,)
            out[key] = self.walk(value_node, sub)
            # Point errors about a key at the key itself, not at its value.
            self.marks[sub] = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
        return out

    def scalar(self, node: yaml.ScalarNode, loc: Loc):
        try:
            return self.loader.construct_object(node, deep=True)
        except (ValueError, OverflowError, yaml.YAMLError) as exc:
            # A timestamp may name a 30th of February; int() refuses too many digits.
            why = getattr(exc, "problem", None) or str(exc)
            if node.tag.endswith(":int") and len(node.value) > sys.get_int_max_str_digits():
                why = f"an integer may have at most {sys.get_int_max_str_digits()} digits"
            raise self.at(node, loc, f"cannot read the value {shown(node.value)}: {why}") from None


@contextlib.contextmanager
def _loader(text: str):
    loader = _UniqueKeyLoader(text)
    try:
        yield loader
    finally:
        loader.dispose()


def _too_deep(file: str, line: int | None, column: int | None) -> Diagnostic:
    return Diagnostic(file, line, column, "", f"lists and mappings nest more than {MAX_DEPTH} deep",
                      "see docs/limits.md")


def _check_nesting(loader, file: str) -> None:
    """Refuse nesting deeper than :data:`MAX_DEPTH`, reading events only: libyaml's
    composer recurses in C and crashes the interpreter some 100,000 levels down."""
    depth = 0
    while loader.check_event():
        event = loader.get_event()
        if isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
            depth += 1
            if depth > MAX_DEPTH:
                mark = event.start_mark
                raise InputError([_too_deep(file, mark.line + 1, mark.column + 1)])
        elif isinstance(event, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
            depth -= 1


def read_text(path: str | Path, limit: int = MAX_FILE_BYTES) -> str:
    """A user's file as text, at most ``limit`` bytes; a missing, unreadable, special (a
    folder, FIFO or device) or oversized file is an :class:`InputError`."""
    file = str(path)

    def fail(message: str, hint: str = "") -> InputError:
        return InputError([Diagnostic(file, None, None, "", message, hint)])

    try:
        # Non-blocking, so that opening a FIFO without a writer returns (to be refused).
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise fail("file not found") from None
    except OSError as exc:
        raise fail(*_os_problem(exc)) from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise fail("is a folder, not a file")
        if not stat.S_ISREG(info.st_mode):
            raise fail("is not a regular file (a device, FIFO or socket)", "give a file")
        # Read one byte past the limit: a file's reported size may be wrong (/proc).
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(fd, limit + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise fail(*_os_problem(exc)) from None
    finally:
        os.close(fd)
    if size > limit:
        raise fail(f"file larger than {limit // 1024} KiB", "see docs/limits.md")
    data = b"".join(chunks)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise fail(f"not UTF-8 text (byte {data[exc.start]:#04x} at offset {exc.start})") from None


def _os_problem(exc: OSError) -> tuple[str, str]:
    hints = {errno.ELOOP: "a symbolic link leads back to itself",
             errno.ENAMETOOLONG: "a file name may have at most 255 bytes",
             errno.EACCES: "check the file's permissions"}
    return f"cannot read file: {(exc.strerror or str(exc)).lower()}", hints.get(exc.errno, "")


def load_yaml(path: str | Path, text: str | None = None) -> Located:
    """Parse one YAML file; a syntax error, duplicate key or a file beyond the limits of
    :mod:`skelcsp.schemas.limits` raises :class:`InputError`."""
    file = str(path)
    deadline.check(f"reading {file}")
    if text is None:
        text = read_text(path)
    elif len(text) > MAX_FILE_BYTES:
        raise InputError([Diagnostic(file, None, None, "", f"text longer than {MAX_FILE_BYTES // 1024} KiB",
                                     "see docs/limits.md")])
    try:
        with _loader(text) as loader:
            _check_nesting(loader, file)
        with _loader(text) as loader:
            node = loader.get_single_node()
            if node is None:
                return Located(None, file, {(): (1, 1)})
            walk = _Walk(loader, file)
            data = walk.walk(node, ())
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (None, None)
        if "maximum nesting depth" in str(exc.problem):
            # PyYAML 6.0.4's libyaml (not 6.0.3's) stops flow nesting 1,000 deep while
            # scanning ahead, before the events reach the depth _check_nesting counts:
            # the same limit, hit first.
            raise InputError([_too_deep(file, line, col)]) from None
        raise InputError([Diagnostic(file, line, col, "", f"YAML syntax error: {exc.problem or exc}")]) from None
    except yaml.reader.ReaderError as exc:   # a character YAML does not allow, such as NUL
        line = text.count("\n", 0, exc.position) + 1
        column = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        char = exc.character if isinstance(exc.character, str) else chr(exc.character)
        raise InputError([Diagnostic(file, line, column, "", f"character {char!r} is not allowed in YAML",
                                     "remove control characters")]) from None
    except yaml.YAMLError as exc:
        raise InputError([Diagnostic(file, None, None, "", f"YAML error: {exc}")]) from None
    if walk.problems:
        raise InputError(walk.problems)
    return Located(data, file, walk.marks)
