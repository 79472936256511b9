"""Task plan skeletons: a YAML list of ground actions, or Fast Downward's plan text.

Plan text is what ``sas_plan`` holds: one ``(action arg ...)`` a line, ``;`` comments.
YAML takes a list (optionally under ``skeleton:``) whose items are ``"(action arg ...)"``,
``"Action(arg, ...)"`` or ``{action: Action, args: [arg, ...]}``. Names are matched to the
domain and scene case-insensitively, since Fast Downward lowercases them.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from skelcsp.schemas.errors import InputError, Diagnostic, did_you_mean, shown
from skelcsp.schemas.limits import MAX_STEPS
from skelcsp.schemas._yaml import load_yaml, read_text

__all__ = ["Step", "Skeleton", "load_skeleton", "parse_plan_text"]


@dataclass(frozen=True)
class Step:
    """One ground action of a skeleton, with where it was written."""

    action: str
    args: tuple[str, ...]
    file: str
    line: int | None
    column: int | None = None

    def __str__(self) -> str:
        return f"({self.action} {' '.join(self.args)})"

    def problem(self, field: str, message: str, hint: str = "") -> Diagnostic:
        return Diagnostic(self.file, self.line, self.column, field, message, hint)


@dataclass(frozen=True)
class Skeleton:
    steps: tuple[Step, ...]
    file: str


_PAREN = re.compile(r"^\(\s*([^()\s]+)((?:\s+[^()\s]+)*)\s*\)$")
# No lazy group between optional spaces: on a long run of spaces that backtracks
# quadratically. The arguments are stripped after the match.
_CALL = re.compile(r"^([A-Za-z_][\w-]*)\s*\((.*)\)$", re.DOTALL)
_NAME = re.compile(r"^[A-Za-z_][\w.-]*$")


def _parse_step(text: str, file: str, line: int | None, column: int | None, field: str) -> Step:
    text = text.strip()
    m = _PAREN.match(text)
    if m:
        action, args = m.group(1), tuple(m.group(2).split())
    else:
        m = _CALL.match(text)
        if not m:
            raise InputError([Diagnostic(file, line, column, field,
                                      f"cannot read action {shown(text)}",
                                      "write '(action arg ...)' or 'Action(arg, ...)'")])
        action = m.group(1)
        args = tuple(a.strip() for a in m.group(2).split(",")) if m.group(2).strip() else ()
    bad = [a for a in (action, *args) if not _NAME.fullmatch(a)]
    if bad:
        raise InputError([Diagnostic(file, line, column, field, f"bad name {shown(bad[0])} in {shown(text)}")])
    return Step(action, args, file, line, column)


def _too_long(file: str, line: int | None, column: int | None) -> InputError:
    return InputError([Diagnostic(file, line, column, f"step {MAX_STEPS + 1}",
                                  f"a skeleton may have at most {MAX_STEPS} actions", "see docs/limits.md")])


def parse_plan_text(text: str, file: str = "<plan>") -> Skeleton:
    """Fast Downward plan text: ``(a b c)`` per line, ``;`` starts a comment."""
    steps, problems = [], []
    count = 0
    for number, raw in enumerate(text.splitlines(), start=1):
        body = raw.split(";", 1)[0].strip()
        if not body:
            continue
        count += 1
        column = raw.index(body[0]) + 1
        if count > MAX_STEPS:
            raise _too_long(file, number, column)
        try:
            steps.append(_parse_step(body, file, number, column, f"step {count}"))
        except InputError as exc:
            problems += exc.problems
    if problems:
        raise InputError(problems)
    if not steps:
        raise InputError([Diagnostic(file, None, None, "", "the skeleton has no actions")])
    return Skeleton(tuple(steps), file)


def load_skeleton(path: str | Path, text: str | None = None) -> Skeleton:
    """Read a skeleton file; ``.yaml``/``.yml`` is YAML, anything else plan text."""
    file = str(path)
    if not file.endswith((".yaml", ".yml")):
        return parse_plan_text(read_text(path) if text is None else text, file)
    located = load_yaml(path, text)
    data, prefix = located.data, ()
    if isinstance(data, dict):
        unknown = [k for k in data if k != "skeleton"]
        if unknown:
            raise InputError([located.problem((k,), f"unknown key {shown(k)}", did_you_mean(k, ["skeleton"]))
                              for k in unknown])
        data, prefix = data.get("skeleton"), ("skeleton",)
    if not isinstance(data, list) or not data:
        raise InputError([located.problem(prefix, "expected a non-empty list of actions")])
    if len(data) > MAX_STEPS:
        raise _too_long(file, *(located.where(prefix + (MAX_STEPS,)) or (None, None)))
    steps, problems = [], []
    for i, item in enumerate(data):
        loc = prefix + (i,)
        line, col = located.where(loc) or (None, None)
        field = located.problem(loc, "").field
        try:
            if isinstance(item, str):
                steps.append(_parse_step(item, file, line, col, field))
            elif isinstance(item, dict):
                extra = [k for k in item if k not in ("action", "args")]
                if extra:
                    problems += [located.problem(loc + (k,), f"unknown key {shown(k)}", did_you_mean(k, ["action", "args"]))
                                 for k in extra]
                    continue
                if not isinstance(item.get("action"), str):
                    problems.append(located.problem(loc + ("action",), "expected the action's name"))
                    continue
                args = item.get("args", [])
                if not isinstance(args, list) or not all(isinstance(a, (str, int)) for a in args):
                    problems.append(located.problem(loc + ("args",), "expected a list of names"))
                    continue
                steps.append(_parse_step(f"({item['action']} {' '.join(map(str, args))})", file, line, col, field))
            else:
                problems.append(located.problem(loc, "expected an action: '(action arg ...)' or {action, args}"))
        except InputError as exc:
            problems += exc.problems
    if problems:
        raise InputError(problems)
    return Skeleton(tuple(steps), file)
