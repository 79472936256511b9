"""One memo of backend verdicts.

A backend's answer depends only on the hook, its resolved arguments and the world
(:class:`~skelcsp.backends.protocol.Backend` promises that), so no question is asked twice:
not while backtracking, and not across the many checks of the TAMP loop.
"""

from __future__ import annotations

import time
from collections import Counter
from collections.abc import Callable, Iterator

from skelcsp.backends.protocol import Verdict, World

__all__ = ["VerdictMemo"]


class VerdictMemo:
    """Backend verdicts remembered on (hook, arguments, world), with the counts the stats report.

    ``VerdictMemo(backend)`` asks ``backend``. A memo made by :meth:`child` asks its parent
    instead: the child's counts and verdicts are those of one search, while each question
    still reaches the backend once for the parent's whole life (the loop's memo; its
    :attr:`hits` are the questions answered from an earlier check).

    Keeping the first answer also keeps checks consistent with each other when a hook is
    randomised (IK restarts, sampling-based path planning), and keeps what proved it: a
    path verdict's path, a hand-pose verdict's configuration, read after the search
    (:meth:`peek`) without planning anything again.
    """

    def __init__(self, backend):
        self.backend = backend
        self._parent: VerdictMemo | None = None
        self._verdicts: dict[tuple, Verdict] = {}
        #: kind ("pose" | "path") -> questions this memo passed on (to the backend or its parent)
        self.calls: Counter = Counter()
        #: questions answered from this memo
        self.hits = 0
        #: kind -> seconds spent waiting for answers it passed on
        self.seconds: Counter = Counter()
        #: called as ``listener(kind, hook)`` before each question this memo passes on
        #: (progress displays); None: nobody listens
        self.listener: Callable[[str, str], None] | None = None

    def child(self) -> "VerdictMemo":
        """A memo for one search that asks this one what it has not seen."""
        memo = VerdictMemo(self.backend)
        memo._parent = self
        return memo

    def ask(self, kind: str, hook: str, arguments: dict, world: World) -> Verdict:
        """The verdict of ``backend.<hook>(world, **arguments)``; ``kind`` only sorts the counts."""
        key = (hook, tuple(sorted(arguments.items())), world)
        found = self._verdicts.get(key)
        if found is not None:
            self.hits += 1
            return found
        if self.listener is not None:
            self.listener(kind, hook)
        start = time.perf_counter()
        if self._parent is not None:
            verdict = self._parent.ask(kind, hook, arguments, world)
        else:
            verdict = getattr(self.backend, hook)(world, **arguments)
        self.seconds[kind] += time.perf_counter() - start
        self.calls[kind] += 1
        if not isinstance(verdict, Verdict):
            raise TypeError(f"backend {getattr(self.backend, 'name', self.backend)!r} hook {hook} "
                            f"returned {type(verdict).__name__}, not a Verdict")
        self._verdicts[key] = verdict
        return verdict

    def peek(self, hook: str, arguments: dict, world: World) -> Verdict | None:
        """The verdict remembered for ``backend.<hook>(world, **arguments)``, or None if it
        was never asked; asks nobody and counts nothing."""
        key = (hook, tuple(sorted(arguments.items())), world)
        found = self._verdicts.get(key)
        if found is None and self._parent is not None:
            return self._parent.peek(hook, arguments, world)
        return found

    def failures(self, hook: str) -> Iterator[tuple[dict, Verdict]]:
        """The arguments and verdict of every question to ``hook`` that failed, in asking order."""
        for (asked, arguments, _world), verdict in self._verdicts.items():
            if asked == hook and not verdict.holds:
                yield dict(arguments), verdict
