"""A progress line on stderr for checks that take a while.

Only on a terminal, only after :data:`DELAY` seconds (a quick check prints nothing), and
erased when the check ends, so the verdict below it reads as if it had never been there.
tqdm does the terminal work: the delay, the rate limit, the width, the erasing.
"""

from __future__ import annotations

import contextlib
import sys

__all__ = ["progress_line", "DELAY"]

#: Seconds a check runs before its progress line appears.
DELAY = 2.0


def _describe(p) -> str:
    where = f"binding {p.binding}" if p.binding is not None else "preprocessing"
    return (f"checking: {p.seconds:.0f} s, {p.nodes} nodes, {p.backtracks} backtracks, "
            f"{p.pose_checks} pose + {p.path_checks} path checks, {where} ({p.asking})")


@contextlib.contextmanager
def progress_line(quiet: bool = False, stream=None, *, delay: float = DELAY, interval: float = 0.25):
    """A callback for :func:`skelcsp.compiler.check`'s ``progress`` that keeps one line
    up to date on ``stream`` (default stderr) once ``delay`` seconds have passed, redrawn
    at most every ``interval`` seconds; None when ``quiet`` or when the stream is not a
    terminal."""
    stream = stream if stream is not None else sys.stderr
    if quiet or not stream.isatty():
        yield None
        return
    from tqdm import tqdm

    bar = tqdm(file=stream, delay=delay, mininterval=interval, leave=False, bar_format="{desc}",
               dynamic_ncols=True)

    def show(p) -> None:
        bar.set_description_str(_describe(p), refresh=False)
        bar.update(0)  # tqdm redraws when the rate limit and the delay allow

    try:
        yield show
    finally:
        bar.close()
