"""What several commands share: input and solver options, exit codes, the verdict printout."""

from __future__ import annotations

import argparse
import math

from skelcsp.schemas.limits import MAX_TIMEOUT

__all__ = ["EXIT_OK", "EXIT_INFEASIBLE", "EXIT_INPUT", "EXIT_TIMEOUT", "EXIT_INTERNAL", "EXIT_IO",
           "EXIT_INTERRUPTED", "EXIT_TERMINATED", "EXIT_BY_STATUS", "add_inputs", "add_solver",
           "add_timeout", "file_name", "seconds", "count", "solver_options", "add_backend_options",
           "backend_options", "print_result"]

#: 0 feasible (or success), 1 infeasible, 2 bad input, 3 timeout.
EXIT_OK, EXIT_INFEASIBLE, EXIT_INPUT, EXIT_TIMEOUT = 0, 1, 2, 3
#: A bug of skelcsp's (sysexits' EX_SOFTWARE), Ctrl-C and SIGTERM (128 + the signal).
EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_TERMINATED = 70, 130, 143
#: The system refused a read or write (a full disk, a vanished terminal; sysexits' EX_IOERR).
EXIT_IO = 74
EXIT_BY_STATUS = {"feasible": EXIT_OK, "infeasible": EXIT_INFEASIBLE, "timeout": EXIT_TIMEOUT}


# -- argument types: argparse turns their ArgumentTypeError into usage and exit 2 --------
def file_name(text: str) -> str:
    """A file argument: an empty name would otherwise mean the built-in file."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a file name, got an empty one")
    return text


def seconds(text: str) -> float:
    """A positive, finite number of seconds, at most a day."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (0 < value <= MAX_TIMEOUT):
        raise argparse.ArgumentTypeError(
            f"expected a number of seconds greater than 0 and at most {MAX_TIMEOUT:g}, got {text!r}")
    return value


def count(low: int, high: int):
    """An integer argument within [low, high]."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = low - 1
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected a whole number from {low} to {high}, got {text!r}")
        return value
    return parse


def add_inputs(p: argparse.ArgumentParser) -> None:
    p.add_argument("skeleton", nargs="?", type=file_name, help="skeleton file: YAML or Fast Downward "
                   "plan text (default: the built-in Table 2 example, schemas/data/examples/table2.yaml)")
    p.add_argument("--scene", type=file_name, help="scene YAML (default: the built-in example scene)")
    p.add_argument("--domain", type=file_name, help="domain YAML (default: the built-in pick-and-place domain)")


def add_timeout(p: argparse.ArgumentParser, what: str = "the whole command") -> None:
    """``--timeout``: wall-clock seconds for the whole command (reading, sampling, starting
    the backend, solving), from the moment it starts; a timeout exits 3."""
    p.add_argument("--timeout", type=seconds, default=None,
                   help=f"time limit for {what}, seconds (reading, sampling, starting the backend "
                   "and solving; exit 3 when it runs out)")
    p.set_defaults(timeout_covers_command=True)


def add_solver(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("solver")
    from skelcsp.compiler import ORDERINGS, PATH_CHECKS, PRESETS, PROPAGATIONS

    g.add_argument("--preset", default="skelcsp", choices=list(PRESETS),
                   help="solver configuration (default: skelcsp; paper, lozano-perez and "
                        "lagriffoul are the methods of the paper's evaluation)")
    g.add_argument("--ordering", choices=ORDERINGS)
    g.add_argument("--propagation", choices=PROPAGATIONS)
    g.add_argument("--no-preprocessing", action="store_true", help="skip node consistency")
    g.add_argument("--no-constraint-ordering", action="store_true",
                   help="check constraints in declaration order, not pose before path")
    g.add_argument("--path-checks", choices=PATH_CHECKS,
                   help="when a path constraint is checked: as soon as its variables are bound "
                        "(on-bind), once their action group has poses (group), or once every "
                        "variable has one (pose-complete)")
    g.add_argument("--no-backjumping", action="store_true", help="backtrack chronologically")
    g.add_argument("--no-nogoods", action="store_true",
                   help="do not prune with the failed path checks remembered")


def solver_options(args):
    """The SolverOptions that the solver switches of ``args`` ask for."""
    from skelcsp.compiler import options_from

    overrides = {"seed": args.seed, "timeout": args.timeout}
    for option in ("ordering", "propagation", "path_checks"):
        if getattr(args, option):
            overrides[option] = getattr(args, option)
    for option in ("preprocessing", "constraint_ordering", "backjumping", "nogoods"):
        if getattr(args, f"no_{option}"):
            overrides[option] = False
    return options_from(args.preset, **overrides)


def add_backend_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--path-budget", type=int, metavar="N",
                   help="the motion planner's budget per path query, counted in the backend's "
                   "units (default: the backend's own)")


def backend_options(args) -> dict:
    """The backend constructor keywords that ``args`` ask for (only those given)."""
    from skelcsp.schemas.errors import Diagnostic, InputError

    if args.path_budget is None:
        return {}
    if args.path_budget < 1:
        raise InputError([Diagnostic("--path-budget", None, None, "", f"expected at least 1, got {args.path_budget}")])
    return {"path_budget": args.path_budget}


def print_result(result, backend: str) -> None:
    """The human-readable verdict of ``skelcsp check``."""
    print(f"verdict: {result.status.upper()}  (backend {backend})")
    if result.bindings:
        print()
        print(f"  {'pose reference':<16} {'type':<12} {'x':>7} {'y':>7} {'z':>7}  {'quat (x y z w)':<30} candidate")
        for name in result.order or result.bindings:
            b = result.bindings[name]
            x, y, z = b["xyz"]
            quat = " ".join(f"{q:+.3f}" for q in b["quat"])
            print(f"  {name:<16} {b['type']:<12} {x:7.3f} {y:7.3f} {z:7.3f}  {quat:<30} {b['candidate']}")
    if result.reason:
        print(f"\nreason: {result.reason}")
        for line in result.details:
            print(f"  {line}")
    s = result.stats
    print(f"\nstats: {s['pose_checks']} pose checks, {s['path_checks']} path checks "
          f"({s['path_constraints']} path constraints), {s['cache_hits']} cache hits, "
          f"{s['nodes']} nodes, {s['backtracks']} backtracks, {s['seconds']:.3f} s")
