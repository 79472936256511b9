"""YAML loading that remembers where every value came from.

PyYAML's composed nodes carry start marks; we walk them once and build plain Python data
plus a table ``path -> (line, column)``. Pydantic errors carry a ``loc`` path, so each one
can be told as ``key.path at file:line:column`` (the way dagster reports config errors).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import re

import yaml

from skelcsp.schemas.errors import InputError, Diagnostic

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


def _walk(node: yaml.Node, loc: Loc, marks: dict, loader: yaml.SafeLoader, file: str, problems: list):
    marks[loc] = (node.start_mark.line + 1, node.start_mark.column + 1)
    if isinstance(node, yaml.MappingNode):
        out = {}
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True)
            if not isinstance(key, (str, int, float)) or isinstance(key, bool):
                key = str(key)
            if key in out:
                problems.append(
                    Diagnostic(file, key_node.start_mark.line + 1, key_node.start_mark.column + 1,
                            _dotted(loc + (key,)), f"duplicate key {key!r}", "each key may appear once")
                )
                continue
            sub = loc + (key,)
            out[key] = _walk(value_node, sub, marks, loader, file, problems)
            # Point errors about a key at the key itself, not at its value.
            marks[sub] = (key_node.start_mark.line + 1, key_node.start_mark.column + 1)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_walk(item, loc + (i,), marks, loader, file, problems) for i, item in enumerate(node.value)]
    return loader.construct_object(node, deep=True)


def read_text(path: str | Path) -> str:
    """A user's file as text; a missing or unreadable file is an :class:`InputError`."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError([Diagnostic(str(path), None, None, "", "file not found")]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError([Diagnostic(str(path), None, None, "", f"cannot read file: {exc}")]) from None


def load_yaml(path: str | Path, text: str | None = None) -> Located:
    """Parse one YAML file; a syntax error or duplicate key raises :class:`InputError`."""
    file = str(path)
    if text is None:
        text = read_text(path)
    loader = _UniqueKeyLoader(text)
    problems: list[Diagnostic] = []
    try:
        node = loader.get_single_node()
        if node is None:
            return Located(None, file, {(): (1, 1)})
        marks: dict = {}
        data = _walk(node, (), marks, loader, file, problems)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (None, None)
        raise InputError([Diagnostic(file, line, col, "", f"YAML syntax error: {exc.problem or exc}")]) from None
    except yaml.YAMLError as exc:
        raise InputError([Diagnostic(file, None, None, "", f"YAML error: {exc}")]) from None
    finally:
        loader.dispose()
    if problems:
        raise InputError(problems)
    return Located(data, file, marks)
