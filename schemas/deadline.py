"""One wall-clock limit for a whole command: reading, sampling, starting the backend, solving.

The command line opens a limit when a command starts (``--timeout``)::

    with deadline.limit(5.0):
        compiled = compile_skeleton(...)     # deadline.check() while loading and sampling
        result = check(compiled, backend)    # the search gets what is left

Long stages call :func:`check`, which raises :class:`DeadlineExceeded` once the limit has
passed, naming the stage; the solver takes :func:`remaining` as its own timeout, so a
search that runs out returns a ``timeout`` verdict. Without an open limit :func:`check`
does nothing: library calls keep their own ``SolverOptions.timeout``.

This is the only wall-clock budget in skelcsp; samplers and planners count theirs.
"""

from __future__ import annotations

import contextlib
import contextvars
import time
from dataclasses import dataclass
from typing import Iterator

from skelcsp.schemas.errors import SkelcspError

__all__ = ["DeadlineExceeded", "limit", "check", "remaining", "elapsed", "seconds"]


@dataclass(frozen=True)
class _Limit:
    seconds: float
    start: float   # time.monotonic() when the command started

    @property
    def end(self) -> float:
        return self.start + self.seconds


_current: contextvars.ContextVar[_Limit | None] = contextvars.ContextVar("skelcsp_deadline", default=None)


class DeadlineExceeded(SkelcspError):
    """The command's time limit passed during ``activity``."""

    def __init__(self, activity: str, seconds: float, elapsed: float):
        self.activity, self.seconds, self.elapsed = activity, seconds, elapsed
        super().__init__(f"the {seconds:g} s time limit ran out while {activity} "
                         f"({elapsed:.2f} s after the command started)")


@contextlib.contextmanager
def limit(seconds: float | None, *, start: float | None = None) -> Iterator[None]:
    """Within the block, :func:`check` raises once ``seconds`` have passed since ``start``
    (a ``time.monotonic()`` value; default now). ``None`` sets no limit."""
    if seconds is None:
        yield
        return
    token = _current.set(_Limit(float(seconds), time.monotonic() if start is None else start))
    try:
        yield
    finally:
        _current.reset(token)


def check(activity: str) -> None:
    """Raise :class:`DeadlineExceeded` if the open limit has passed; ``activity`` says
    what was being done ("sampling domains")."""
    current = _current.get()
    if current is not None:
        now = time.monotonic()
        if now > current.end:
            raise DeadlineExceeded(activity, current.seconds, now - current.start)


def remaining() -> float | None:
    """Seconds left of the open limit (at least 0), or None without one."""
    current = _current.get()
    return None if current is None else max(0.0, current.end - time.monotonic())


def elapsed() -> float | None:
    """Seconds since the open limit's start, or None without one."""
    current = _current.get()
    return None if current is None else time.monotonic() - current.start


def seconds() -> float | None:
    """The open limit's length, or None without one."""
    current = _current.get()
    return None if current is None else current.seconds
