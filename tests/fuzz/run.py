"""Run a :class:`~tests.fuzz.generate.Case` and judge how it ended.

In process, :func:`run_in_process` calls ``skelcsp.cli.main`` with file descriptors 1 and 2
sent to files, so what C code prints (PyBullet, OMPL) is caught along with Python's
output. :func:`run_subprocess` runs the real command line. :func:`verdict` says what is
wrong with an outcome, if anything: the rules every command keeps whatever it is given.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from tests.fuzz.generate import Case, materialise

__all__ = ["Outcome", "run_in_process", "run_subprocess", "verdict", "EXIT_CODES", "SLACK"]

#: feasible (or ok), infeasible, bad input, timeout.
EXIT_CODES = {0, 1, 2, 3}
#: How far past its --timeout a command may end in process: the solver asks the backend
#: once more after the limit at most, and a backend call is bounded (docs/limits.md).
SLACK = 5.0
#: The bound for a command without --timeout (validate, compile, render, robot-check, plan).
UNTIMED = 60.0


@dataclass
class Outcome:
    code: int | None       # None: killed at the bound
    out: str
    err: str
    seconds: float


@contextlib.contextmanager
def _captured_fds():
    """fds 1 and 2 into two temporary files for the block; yields a function reading them."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    files = tempfile.TemporaryFile(), tempfile.TemporaryFile()
    os.dup2(files[0].fileno(), 1)
    os.dup2(files[1].fileno(), 2)
    texts: list[str] = []
    try:
        yield texts
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in saved:
            os.close(fd)
        for f in files:
            f.seek(0)
            texts.append(f.read().decode("utf-8", "replace"))
            f.close()


def run_in_process(c: Case, folder: Path) -> Outcome:
    """``skelcsp.cli.main`` on the case, in this process."""
    from skelcsp.cli import main

    argv = materialise(c, folder)
    start = time.monotonic()
    code: int | None
    escaped = ""
    with _captured_fds() as texts:
        old_out, old_err = sys.stdout, sys.stderr
        # Python-level output through the redirected descriptors, not pytest's buffers.
        sys.stdout = open(1, "w", closefd=False, encoding="utf-8", errors="replace")
        sys.stderr = open(2, "w", closefd=False, encoding="utf-8", errors="replace")
        try:
            with contextlib.chdir(folder):
                code = main(argv)
        except SystemExit as exc:   # whatever exits on its own rather than returning
            code = exc.code if isinstance(exc.code, int) else 2
        except BaseException as exc:   # noqa: BLE001 - whatever escapes main is the finding
            import traceback

            code = -1
            escaped = "Traceback (escaped main)\n" + "".join(traceback.format_exception(exc))
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            sys.stdout, sys.stderr = old_out, old_err
    out, err = texts
    return Outcome(code, out, err + escaped, time.monotonic() - start)


def run_subprocess(c: Case, folder: Path, env: dict | None = None) -> Outcome:
    """The command line in a fresh interpreter, killed at its bound."""
    argv = materialise(c, folder)
    bound = bound_of(c) + 60.0   # beyond any start-up: a hang
    start = time.monotonic()
    try:
        proc = subprocess.run([sys.executable, "-m", "skelcsp", *argv], capture_output=True, cwd=folder,
                              timeout=bound, env={**os.environ, **(env or {})})
        code, out, err = proc.returncode, proc.stdout, proc.stderr
    except subprocess.TimeoutExpired as exc:
        code, out, err = None, exc.stdout or b"", exc.stderr or b""
    return Outcome(code, out.decode("utf-8", "replace"), err.decode("utf-8", "replace"),
                   time.monotonic() - start)


def bound_of(c: Case) -> float:
    return c.timeout + SLACK if c.timeout is not None else UNTIMED


def verdict(c: Case, o: Outcome, slack: float = 0.0) -> str | None:
    """What is wrong with the outcome, or None: an exit code of 0-3, no traceback, no
    internal error, and the command ended within its bound (plus ``slack``: start-up)."""
    if o.code is None:
        return f"killed after {o.seconds:.1f} s"
    if "Traceback" in o.err or "Traceback" in o.out:
        return "traceback"
    if "internal error" in o.err:
        return "internal error: " + o.err.split("internal error:", 1)[1].strip().splitlines()[0][:200]
    if o.code not in EXIT_CODES:
        return f"exit code {o.code}"
    if o.seconds > bound_of(c) + slack:
        return f"took {o.seconds:.1f} s, bound {bound_of(c) + slack:.0f} s"
    return None
