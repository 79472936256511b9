"""The ``skelcsp`` command: one module per command group, each with ``register(sub)``.

Exit codes: 0 feasible (or success), 1 infeasible, 2 bad input, 3 timeout, 70 an internal
error (a bug of skelcsp's), 74 a read or write the system refused (a full disk), 130
interrupted (Ctrl-C), 143 terminated (SIGTERM). Whatever
the input, the command ends with one of them and a message, never a traceback; set
``SKELCSP_DEBUG=1`` to see the traceback of an internal error. Command modules import
their heavy dependencies lazily, so ``skelcsp --help`` starts fast.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import gc
import importlib
import os
import signal
import sys
import threading
import time
import traceback

from skelcsp.cli._common import (EXIT_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_IO, EXIT_TERMINATED,
                                 EXIT_TIMEOUT)
from skelcsp.schemas import deadline
from skelcsp.schemas.errors import InputError, PluginError, SkelcspError, printable

__all__ = ["main", "run"]

_COMMAND_MODULES = ["skelcsp.cli.check", "skelcsp.cli.files", "skelcsp.cli.plugins", "skelcsp.cli.render",
                    "skelcsp.cli.plan", "skelcsp.cli.bench", "skelcsp.cli.batch"]
#: Which module registers each command: running one imports only its module (rendering
#: and the bench import modules of their own that ``check`` has no use for).
_COMMANDS = {"check": "skelcsp.cli.check", "verify": "skelcsp.cli.check", "compile": "skelcsp.cli.check",
             "validate": "skelcsp.cli.files", "schema": "skelcsp.cli.files", "backends": "skelcsp.cli.plugins",
             "robots": "skelcsp.cli.plugins", "robot-check": "skelcsp.cli.plugins", "render": "skelcsp.cli.render",
             "plan": "skelcsp.cli.plan", "bench": "skelcsp.cli.bench", "batch": "skelcsp.cli.batch"}

ISSUES = "the skelcsp issue tracker"
#: Problems printed of one report; a file with thousands of bad keys is told by its first.
SHOWN_PROBLEMS = 50


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that every ``finally`` and every handler that stops
    child processes on KeyboardInterrupt (bench's workers) runs."""


def _parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The parser; given the arguments, with only the command they name when they name
    one first (``--help`` and mistakes get every command)."""
    parser = argparse.ArgumentParser(
        prog="skelcsp", description="Check the motion feasibility of task plan skeletons.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    first = argv[0] if argv else None
    for module in [_COMMANDS[first]] if first in _COMMANDS else _COMMAND_MODULES:
        importlib.import_module(module).register(sub)
    return parser


@contextlib.contextmanager
def _sigterm_raises():
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def terminate(signum, frame):
        raise _Terminated()

    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: list[str] | None = None) -> int:
    """Run the ``skelcsp`` command line; returns the exit code."""
    return _command(argv, ends_process=False)


def run() -> None:
    """The ``skelcsp`` program (the console script, ``python -m skelcsp``): the command of
    the process's arguments, then exit with its code."""
    # One BLAS thread unless the user set any of the variables; before numpy is imported.
    # OpenBLAS starts a thread per further core at import, and they spin for some 0.1 s
    # of CPU waiting for work that skelcsp's matrices (6x6 IK steps) never give them;
    # with two processes at once on two cores they slow each other down
    # (docs/evaluation.md). Spelled out, not imported from
    # skelcsp.batch.worker.BLAS_THREAD_VARIABLES: importing that imports numpy.
    blas = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
    if not any(var in os.environ for var in blas):
        os.environ.update(dict.fromkeys(blas, "1"))
    _exit(_command(None, ends_process=True))


def _exit(code: int) -> None:
    """End the process with ``code``: the atexit handlers run and the output is flushed,
    as at any exit, but the interpreter's teardown is skipped when nothing needs it.

    The teardown frees every object of every imported module one at a time (numpy,
    pydantic's validators, the command's modules): some 20 ms of the built-in example's
    half second, for memory the system takes back with the process anyway. Another
    thread would be joined by a normal exit, so with one running the exit is normal.
    """
    if threading.active_count() > 1:
        sys.exit(code)
    # The interpreter's own first exit step (atexit has no public name for it): logging's
    # flush, multiprocessing's joining of children, whatever a library registered.
    atexit._run_exitfuncs()
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except BrokenPipeError:   # a closed pipe: the interpreter's exit tells it as it always has
        sys.exit(code)
    except OSError as exc:   # the output's last block did not fit (a full disk)
        _tell_io_error(exc, "writing the output")
        os._exit(EXIT_IO)
    os._exit(code)


def _discard_stdout() -> None:
    """Point stdout at devnull: what it holds cannot be written, and the exit's flush must
    not fail a second time."""
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


def _tell_io_error(exc: OSError, doing: str | None = None) -> None:
    what = " ".join(filter(None, ["skelcsp: input/output error", doing, f"({exc.filename})" if exc.filename else ""]))
    try:
        print(f"{what}: {exc.strerror or exc}", file=sys.stderr, flush=True)
    except OSError:   # stderr refused too: the exit code is all that is left to tell it
        pass


def _command(argv: list[str] | None, ends_process: bool) -> int:
    started = time.monotonic()
    argv = sys.argv[1:] if argv is None else list(argv)
    # Nearly all that building the parser allocates (it imports the command's modules:
    # some 40,000 objects, modules, classes, functions, pydantic validators) lives as
    # long as the process, so a collection that walks it finds nothing: a dozen while
    # importing, and full ones later in the search, some 20 ms each. So the collector is
    # off while importing, and those objects are frozen out of it for the command, then
    # unfrozen, so that a process running many commands (the fuzzer's workers, the
    # tests) collects as before. A caller that freezes objects of its own keeps its way.
    # A process that ends with the command keeps them frozen: the interpreter's
    # collections at exit would walk them all (some 70 ms) for the few cycles among
    # them, whose memory goes back to the system with the process.
    ours = gc.get_freeze_count() == 0
    enabled = gc.isenabled()
    if ours:
        gc.disable()
    try:
        parser = _parser(argv)
    finally:
        if ours and enabled:
            gc.enable()
    if not ours:
        return _main(parser, argv, started)
    gc.freeze()
    try:
        return _main(parser, argv, started)
    finally:
        if not ends_process:
            gc.unfreeze()


def _main(parser: argparse.ArgumentParser, argv: list[str], started: float) -> int:
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:   # a usage error (2, told by argparse) or --help (0)
        return exc.code if isinstance(exc.code, int) else EXIT_INPUT
    # --timeout of check, verify and render covers the whole command from here.
    seconds = getattr(args, "timeout", None) if getattr(args, "timeout_covers_command", False) else None
    try:
        with _sigterm_raises(), deadline.limit(seconds, start=started):
            return args.run(args)
    except BrokenPipeError:
        # `skelcsp ... | head` closed the pipe: not an error of ours.
        _discard_stdout()
        return 0
    except InputError as exc:
        print("skelcsp: " + "\n".join(exc.report(SHOWN_PROBLEMS)), file=sys.stderr)
        return EXIT_INPUT
    except deadline.DeadlineExceeded as exc:
        print(f"skelcsp: timeout: {printable(exc)}", file=sys.stderr)
        return EXIT_TIMEOUT
    except (PluginError, SkelcspError) as exc:
        print(f"skelcsp: {printable(exc)}", file=sys.stderr)
        return EXIT_INPUT
    except _Terminated:
        print("skelcsp: terminated", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print("skelcsp: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:   # the system's refusal, not a bug: input files are read as InputError
        _tell_io_error(exc)
        try:
            sys.stdout.flush()
        except OSError:
            _discard_stdout()
        return EXIT_IO
    except Exception as exc:   # a bug of ours, whatever the input: say so in one line
        if os.environ.get("SKELCSP_DEBUG"):
            traceback.print_exc()
        print(f"skelcsp: internal error: {type(exc).__name__}: {printable(exc, 300)} (please report it "
              f"with the command line at {ISSUES}; SKELCSP_DEBUG=1 shows the traceback)", file=sys.stderr)
        return EXIT_INTERNAL
