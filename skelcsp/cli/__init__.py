"""The ``skelcsp`` command: one module per command group, each with ``register(sub)``.

Exit codes: 0 feasible (or success), 1 infeasible, 2 bad input, 3 timeout. Command modules
import their heavy dependencies lazily, so ``skelcsp --help`` starts fast.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from skelcsp.cli._common import EXIT_INPUT
from skelcsp.schemas.errors import InputError, PluginError, SkelcspError

__all__ = ["main"]

_COMMAND_MODULES = ["skelcsp.cli.check", "skelcsp.cli.files", "skelcsp.cli.plugins", "skelcsp.cli.render",
                    "skelcsp.cli.plan", "skelcsp.cli.bench", "skelcsp.cli.batch"]
#: Which module registers each command: running one imports only its module (rendering
#: and the bench import modules of their own that ``check`` has no use for).
_COMMANDS = {"check": "skelcsp.cli.check", "verify": "skelcsp.cli.check", "compile": "skelcsp.cli.check",
             "validate": "skelcsp.cli.files", "schema": "skelcsp.cli.files", "backends": "skelcsp.cli.plugins",
             "robots": "skelcsp.cli.plugins", "robot-check": "skelcsp.cli.plugins", "render": "skelcsp.cli.render",
             "plan": "skelcsp.cli.plan", "bench": "skelcsp.cli.bench", "batch": "skelcsp.cli.batch"}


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


def main(argv: list[str] | None = None) -> int:
    """Run the ``skelcsp`` command line; returns the exit code."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = _parser(argv).parse_args(argv)
    try:
        return args.run(args)
    except BrokenPipeError:
        # `skelcsp ... | head` closed the pipe: not an error of ours. Point stdout at
        # devnull so the interpreter's final flush does not raise again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except InputError as exc:
        print(f"skelcsp: {len(exc.problems)} problem{'s' if len(exc.problems) != 1 else ''} in the input:",
              file=sys.stderr)
        for problem in exc.problems:
            print(f"  {problem}", file=sys.stderr)
        return EXIT_INPUT
    except (PluginError, SkelcspError) as exc:
        print(f"skelcsp: {exc}", file=sys.stderr)
        return EXIT_INPUT
