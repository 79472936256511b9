"""``skelcsp check``, ``verify`` and ``compile``: a skeleton's verdict and its CSP."""

from __future__ import annotations

import json

from skelcsp.backends.stdio import stdout_to_stderr
from skelcsp.cli._common import (EXIT_BY_STATUS, EXIT_INFEASIBLE, EXIT_OK, EXIT_TIMEOUT, add_backend_options,
                                 add_inputs, add_solver, backend_options, print_result, solver_options)
from skelcsp.cli._progress import progress_line

__all__ = ["register"]


def register(sub) -> None:
    """Add ``check``, ``verify`` and ``compile`` to the ``skelcsp`` parser."""
    p = sub.add_parser("check", help="check a skeleton's motion feasibility")
    add_inputs(p)
    p.add_argument("--backend", default="pybullet", help="geometry backend (default: pybullet)")
    p.add_argument("--seed", type=int, default=0, help="seed of every sampler and planner")
    p.add_argument("--timeout", type=float, default=None, help="search time limit, seconds")
    p.add_argument("--json", action="store_true", help="print the result as JSON only")
    p.add_argument("--domains", action="store_true",
                   help="with --json: include every candidate and what preprocessing removed")
    p.add_argument("--png", metavar="FILE", help="also draw the result (see `skelcsp render`)")
    p.add_argument("--quiet", action="store_true", help="no progress line on stderr")
    add_backend_options(p)
    add_solver(p)
    p.set_defaults(run=_check)

    p = sub.add_parser("verify", help="solve on one backend, re-check the solution on another")
    add_inputs(p)
    p.add_argument("--backend", default="pybullet", help="backend that solves (default: pybullet)")
    p.add_argument("--against", default="dart", help="backend that re-checks (default: dart)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timeout", type=float, default=None)
    p.add_argument("--json", action="store_true")
    p.add_argument("--quiet", action="store_true", help="no progress line on stderr")
    add_backend_options(p)
    add_solver(p)
    p.set_defaults(run=_verify)

    p = sub.add_parser("compile", help="show the CSP a skeleton compiles to")
    add_inputs(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=_compile)


def _check(args) -> int:
    from skelcsp.compiler import check, compile_skeleton
    from skelcsp.plugins import open_backend

    options, extra = solver_options(args), backend_options(args)
    compiled = compile_skeleton(args.skeleton, scene=args.scene, domain=args.domain)
    with stdout_to_stderr(args.json):
        with open_backend(args.backend, compiled.scene, compiled.model.robots, seed=args.seed,
                          **extra) as backend, progress_line(args.quiet) as progress:
            result = check(compiled, backend, options, progress=progress)
        if args.png:
            from skelcsp.pictures.render import render_result

            render_result(compiled, result, args.png, seed=args.seed)
    if args.json:
        print(json.dumps(result.to_dict(domains=args.domains), indent=2))
    else:
        print_result(result, args.backend)
    return EXIT_BY_STATUS[result.status]


def _verify(args) -> int:
    import contextlib

    from skelcsp.compiler import check, compile_skeleton, verify
    from skelcsp.plugins import open_backend

    options, extra = solver_options(args), backend_options(args)
    compiled = compile_skeleton(args.skeleton, scene=args.scene, domain=args.domain)
    with stdout_to_stderr(args.json), contextlib.ExitStack() as stack:
        backends = {name: stack.enter_context(open_backend(name, compiled.scene, compiled.model.robots,
                                                           seed=args.seed, **extra))
                    for name in dict.fromkeys((args.backend, args.against))}
        with progress_line(args.quiet) as progress:
            result = check(compiled, backends[args.backend], options, progress=progress)
        checked, disagreements = (verify(compiled, result.solution, backends)
                                  if result.status == "feasible" else (0, []))
    out = {"status": result.status, "solved_on": args.backend, "checked_on": args.against,
           "constraints": checked, "disagreements": [d.__dict__ for d in disagreements]}
    if args.json:
        print(json.dumps(out, indent=2))
    elif result.status != "feasible":
        print(f"{args.backend} found no solution ({result.status}): nothing to cross-check")
    else:
        print(f"solved on {args.backend}, re-checked {checked} constraints on {args.against}: "
              f"{checked - len(disagreements)} agree, {len(disagreements)} disagree")
        for d in disagreements:
            print(f"  {d.constraint}")
            for name, v in d.verdicts.items():
                print(f"    {name:<10} {'holds' if v['holds'] else 'fails'}  {v['reason']}")
    if result.status != "feasible":
        return EXIT_TIMEOUT if result.status == "timeout" else EXIT_INFEASIBLE
    return EXIT_OK if not disagreements else EXIT_INFEASIBLE


def _compile(args) -> int:
    from skelcsp.compiler import compile_skeleton

    compiled = compile_skeleton(args.skeleton, scene=args.scene, domain=args.domain)
    d = compiled.describe()
    if args.json:
        print(json.dumps(d, indent=2))
        return 0
    print("variables (pose references):")
    for v in d["variables"]:
        print(f"  {v['name']:<16} {v['type']:<12} domain {v['domain_size']}")
    print("constraints:")
    for c in d["constraints"]:
        arity = {1: "unary", 2: "binary"}.get(len(c["scope"]), "n-ary")
        print(f"  step {c['step']}  {c['kind']:<4} {arity:<6} {c['predicate']}({', '.join(c['variables'])})")
    print(f"order: {' '.join(d['order'])}")
    return 0
