"""Errors a user can cause, and how they are told.

Every mistake in user input becomes a :class:`Diagnostic` (file, line, column, field, what
was expected, and a suggestion). Problems of one file are collected and raised together
as one :class:`InputError`; the CLI prints them and exits with code 2.
"""

from __future__ import annotations

import difflib
import unicodedata
from dataclasses import dataclass
from typing import Any, Iterable

__all__ = ["SkelcspError", "InputError", "PluginError", "Diagnostic", "did_you_mean", "printable", "shown"]


class SkelcspError(Exception):
    """Base of skelcsp's own errors."""


@dataclass(frozen=True)
class Diagnostic:
    """One thing wrong with one input file."""

    file: str
    line: int | None
    column: int | None
    field: str
    message: str
    hint: str = ""

    def __str__(self) -> str:
        # One line whatever the input holds: a key or file name with a newline or an
        # escape sequence in it must not forge another line of the report.
        where = printable(self.file, 200)
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        field = printable(self.field, 120)
        text = f"{where}: {field + ': ' if field else ''}{printable(self.message, 400)}"
        if self.hint:
            text += f" ({printable(self.hint, 200)})"
        return text


def printable(text: str, limit: int | None = None) -> str:
    """``text`` with control and other unprintable characters escaped (``\\n``,
    ``\\x1b``), cut to ``limit`` characters with ``...``."""
    text = "".join(c if c == " " or not unicodedata.category(c).startswith(("C", "Z"))
                   else repr(c)[1:-1] for c in str(text))
    if limit is not None and len(text) > limit:
        text = text[:limit - 3] + "..."
    return text


def shown(value: Any, limit: int = 60) -> str:
    """``repr(value)`` for a message, cut to ``limit`` characters."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


class InputError(SkelcspError):
    """Bad user input: one or more problems, all reported together."""

    def __init__(self, problems: Iterable[Diagnostic]):
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))

    def report(self, limit: int | None = None) -> list[str]:
        """The lines a user is shown: how many problems, then each one indented (at most
        ``limit`` of them, then how many more)."""
        n = len(self.problems)
        shown = self.problems if limit is None else self.problems[:limit]
        lines = [f"{n} problem{'s' if n != 1 else ''} in the input:", *(f"  {p}" for p in shown)]
        if len(shown) < n:
            lines.append(f"  ... and {n - len(shown)} more")
        return lines


class PluginError(SkelcspError):
    """A plugin is unknown, missing an optional dependency, or failed to load."""


def did_you_mean(name: str, choices: Iterable[str]) -> str:
    """``"did you mean 'x'?"`` for the closest choice, or a list of the choices.

    >>> did_you_mean("tabel02", ["table01", "table02"])
    "did you mean 'table02'?"
    """
    choices = sorted(set(map(str, choices)))
    lowered = {c.lower(): c for c in choices}
    close = difflib.get_close_matches(str(name).lower(), list(lowered), n=1, cutoff=0.6)
    if close:
        return f"did you mean {lowered[close[0]]!r}?"
    if not choices:
        return "none are defined"
    shown = ", ".join(repr(c) for c in choices[:12])
    return f"expected one of {shown}{', ...' if len(choices) > 12 else ''}"
