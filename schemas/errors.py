"""Errors a user can cause, and how they are told.

Every mistake in user input becomes a :class:`Diagnostic` (file, line, column, field, what
was expected, and a suggestion). Problems of one file are collected and raised together
as one :class:`InputError`; the CLI prints them and exits with code 2.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Iterable

__all__ = ["SkelcspError", "InputError", "PluginError", "Diagnostic", "did_you_mean"]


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
        where = self.file
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        text = f"{where}: {self.field + ': ' if self.field else ''}{self.message}"
        if self.hint:
            text += f" ({self.hint})"
        return text


class InputError(SkelcspError):
    """Bad user input: one or more problems, all reported together."""

    def __init__(self, problems: Iterable[Diagnostic]):
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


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
