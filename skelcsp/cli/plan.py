"""``skelcsp plan``: close the TAMP loop with Fast Downward.

Solve a PDDL task problem, turn the plan into a skeleton of the YAML domain, check its
motion feasibility, and when it fails, add what failed to the task problem and plan
again. See docs/planning.md. Needs the optional extra ``skelcsp[planning]``.
"""

from __future__ import annotations

import argparse
import json
import sys

from skelcsp.cli._common import (EXIT_BY_STATUS, add_backend_options, add_solver, backend_options, count,
                                 file_name, print_result, seconds, solver_options)
from skelcsp.backends.stdio import stdout_to_stderr

__all__ = ["register"]


def register(subparsers) -> None:
    """Add the ``plan`` command to the ``skelcsp`` parser."""
    p = subparsers.add_parser(
        "plan", help="solve a PDDL task problem and check each plan until one is motion-feasible",
        description="Solve DOMAIN + PROBLEM with Fast Downward, check the plan's motion feasibility, "
        "and when it fails, teach the planner why and plan again.")
    p.add_argument("domain", type=file_name, help="PDDL domain (e.g. schemas/data/pddl/pick-place.pddl)")
    p.add_argument("problem", type=file_name, help="PDDL problem")
    p.add_argument("--scene", type=file_name, help="scene YAML (default: the built-in example scene)")
    p.add_argument("--mapping", type=file_name, help="PDDL-to-YAML mapping (default: <domain>.mapping.yaml next to DOMAIN)")
    p.add_argument("--backend", default="pybullet", help="geometry backend (default: pybullet)")
    p.add_argument("--seed", type=int, default=0, help="seed of every sampler and planner")
    p.add_argument("--max-plans", type=count(1, 1000), default=5, metavar="K",
                   help="check at most K plans (default: 5)")
    p.add_argument("--planner", default="fast-downward-opt", choices=["fast-downward-opt", "fast-downward"],
                   help="Fast Downward configuration: cost-optimal A* (default) or LAMA's first, "
                   "satisficing plan")
    p.add_argument("--planner-timeout", type=seconds, default=None, help="time limit per planner call, seconds")
    p.add_argument("--timeout", type=seconds, default=None, help="time limit per motion check, seconds")
    p.add_argument("--json", action="store_true", help="print the result as JSON only")
    add_backend_options(p)
    add_solver(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the loop; exit 0 with a motion-feasible plan, 1 without, 3 on a timeout."""
    from skelcsp.tamp.planner import require_planning

    # Before any file is read: without the extra nothing else can be said.
    require_planning()
    from skelcsp.tamp import plan_and_check

    with stdout_to_stderr(args.json):
        loop = plan_and_check(args.domain, args.problem, scene=args.scene, mapping=args.mapping,
                              backend=args.backend, seed=args.seed, options=solver_options(args),
                              max_plans=args.max_plans, planner=args.planner,
                              planner_timeout=args.planner_timeout, backend_options=backend_options(args),
                              on_attempt=None if args.json else _print_attempt)
    if args.json:
        print(json.dumps(loop.to_dict(), indent=2))
    else:
        _print_summary(loop, args.backend)
    return EXIT_BY_STATUS[loop.status]


def _call(step_text: str) -> str:
    """``(Action a b)`` -> ``Action(a, b)``, the way skeletons are written in the docs."""
    name, *args = step_text.strip("()").split()
    return f"{name}({', '.join(args)})"


def _print_attempt(attempt) -> None:
    print(f"plan {attempt.number} (planner {attempt.planner_seconds:.2f} s)")
    width = max((len(p) for p in attempt.plan), default=0)
    for i, pddl in enumerate(attempt.plan):
        step = f"  ->  {_call(attempt.skeleton[i])}" if i < len(attempt.skeleton) else ""
        print(f"  {i + 1}. {pddl:<{width}}{step}")
    print(f"  motion check: {attempt.status.upper()} in {attempt.check_seconds:.2f} s")
    b = attempt.blame
    if b is not None:
        print(f"  breaks at step {b.step}: {b.evidence}"
              + (f" ({b.prefix_checks} prefix check{'s' if b.prefix_checks != 1 else ''}, {b.seconds:.2f} s)"
                 if b.prefix_checks else ""))
        if b.predicates:
            print(f"  failing there: {', '.join(b.predicates)}")
        for line in b.reasons[:4]:
            print(f"    {line}")
        if len(b.reasons) > 4:
            print(f"    ... {len(b.reasons) - 4} more")
        if b.prefix_checks and attempt.reason:
            # The solver's own explanation is its search's first dead end, which can lie
            # in an earlier step; shown for completeness.
            print(f"  (the full search's first dead end: {attempt.reason})")
    elif attempt.status != "feasible" and attempt.reason:
        print(f"  reason: {attempt.reason}")
        for line in attempt.details[:4]:
            print(f"    {line}")
    for fact in attempt.learned:
        print(f"  learned: {fact}")
    if attempt.note:
        print(f"  {attempt.note}")
    print()
    sys.stdout.flush()


def _why(attempt) -> str:
    b = attempt.blame
    if b is None:
        return attempt.reason or attempt.status
    return (f"breaks at step {b.step} {attempt.plan[b.step - 1]}"
            + (f": {b.predicates[0]}" if b.predicates else "")
            + (f" ({b.reasons[0]})" if b.reasons else ""))


def _print_summary(loop, backend: str) -> None:
    print(f"{loop.status.upper()}: {loop.reason}")
    print(f"{loop.planner_calls} planner call{'s' if loop.planner_calls != 1 else ''}, "
          f"{len(loop.attempts)} plan{'s' if len(loop.attempts) != 1 else ''} checked, {loop.seconds:.2f} s in all")
    if loop.learned:
        print(f"learned: {', '.join(loop.learned)}")
    ok = loop.feasible
    if ok is not None and ok.result is not None:
        print()
        print_result(ok.result, backend)
    elif loop.attempts:
        print("\nplans tried:")
        for a in loop.attempts:
            print(f"  plan {a.number}: {a.status}, {_why(a)}"
                  + (f" -> learned {', '.join(a.learned)}" if a.learned else ""))
