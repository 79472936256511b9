"""``skelcsp check``, ``verify`` and ``compile``: a skeleton's verdict and its CSP."""

from __future__ import annotations

import json
import math

from skelcsp.backends.stdio import stdout_to_stderr
from skelcsp.cli._common import (EXIT_BY_STATUS, EXIT_INFEASIBLE, EXIT_OK, EXIT_TIMEOUT, add_backend_options,
                                 add_inputs, add_solver, add_timeout, backend_options, file_name, print_result,
                                 solver_options)
from skelcsp.cli._progress import progress_line
from skelcsp.schemas import deadline

__all__ = ["register"]


def register(sub) -> None:
    """Add ``check``, ``verify`` and ``compile`` to the ``skelcsp`` parser."""
    p = sub.add_parser("check", help="check a skeleton's motion feasibility")
    add_inputs(p)
    p.add_argument("--backend", default="pybullet", help="geometry backend (default: pybullet)")
    p.add_argument("--seed", type=int, default=0, help="seed of every sampler and planner")
    add_timeout(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON only")
    p.add_argument("--domains", action="store_true",
                   help="with --json: include every candidate and what preprocessing removed")
    p.add_argument("--png", metavar="FILE", type=file_name, help="also draw the result (see `skelcsp render`)")
    p.add_argument("--trajectories", metavar="FILE", type=file_name, help="write the motion of every path "
                   "constraint, timed, to FILE (docs/trajectories.md); with --json the result carries it too")
    p.add_argument("--quiet", action="store_true", help="no progress line on stderr")
    add_backend_options(p)
    add_solver(p)
    p.set_defaults(run=_check)

    p = sub.add_parser("verify", help="solve on one backend, re-check the solution on another; "
                       "or replay a saved plan's trajectories (--replay)")
    add_inputs(p)
    p.add_argument("--backend", default="pybullet", help="backend that solves (default: pybullet)")
    p.add_argument("--against", default="dart", help="backend that re-checks (default: dart)")
    p.add_argument("--replay", action="store_true",
                   help="SKELETON is a trajectory file (`check --trajectories`, or `check --json "
                   "--trajectories` output): replay every trajectory with its recorded joint values "
                   "on the backend that planned it and on --against, and report clearances and contacts")
    p.add_argument("--resolution", default="0.01,1", metavar="M,DEG",
                   help="with --replay: largest step between replayed states, metres and degrees "
                   "(default: 0.01,1)")
    p.add_argument("--seed", type=int, default=0)
    add_timeout(p)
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
    deadline.check("starting the backend")
    with stdout_to_stderr(args.json):
        with open_backend(args.backend, compiled.scene, compiled.model.robots, seed=args.seed,
                          **extra) as backend, progress_line(args.quiet) as progress:
            result = check(compiled, backend, options, progress=progress, trajectories=bool(args.trajectories))
        if args.png:
            from skelcsp.pictures.render import render_result

            render_result(compiled, result, args.png, seed=args.seed)
    out = result.to_dict(domains=args.domains)
    document = _write_trajectories(args, compiled, result) if args.trajectories else None
    if args.json:
        if document is not None:
            out["trajectories"] = document
        print(json.dumps(out, indent=2))
    else:
        print_result(result, args.backend)
        if document is not None:
            print(f"\nwrote {args.trajectories}: {len(result.trajectories)} trajectories, "
                  f"{document['duration']:.1f} s of motion")
    return EXIT_BY_STATUS[result.status]


def _write_trajectories(args, compiled, result) -> dict | None:
    """Write ``--trajectories``; None (and a note) when there is no plan to write."""
    import sys

    from skelcsp.compiler import trajectory_document
    from skelcsp.schemas.errors import SkelcspError

    if result.status != "feasible":
        print(f"skelcsp: note: the skeleton is {result.status}: no trajectories written", file=sys.stderr)
        return None
    document = trajectory_document(compiled.scene, result.trajectories, backend=args.backend, seed=args.seed,
                                   notes=result.notes)
    try:
        with open(args.trajectories, "w", encoding="utf-8") as f:
            json.dump(document, f, indent=1)
            f.write("\n")
    except OSError as exc:
        raise SkelcspError(f"cannot write {args.trajectories}: {exc.strerror or exc}") from None
    return document


def _verify(args) -> int:
    import contextlib

    if args.replay:
        return _replay(args)

    from skelcsp.compiler import check, compile_skeleton, verify
    from skelcsp.plugins import open_backend

    options, extra = solver_options(args), backend_options(args)
    compiled = compile_skeleton(args.skeleton, scene=args.scene, domain=args.domain)
    deadline.check("starting the backends")
    with stdout_to_stderr(args.json), contextlib.ExitStack() as stack:
        backends = {name: stack.enter_context(open_backend(name, compiled.scene, compiled.model.robots,
                                                           seed=args.seed, **extra))
                    for name in dict.fromkeys((args.backend, args.against))}
        with progress_line(args.quiet) as progress:
            result = check(compiled, backends[args.backend], options, progress=progress, trajectories=False)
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


def _parse_resolution(text: str) -> tuple[float, float]:
    import math

    from skelcsp.schemas.errors import Diagnostic, InputError

    try:
        metres, degrees = (float(v) for v in text.split(","))
    except ValueError:
        metres = degrees = float("nan")
    if not (metres > 0 and degrees > 0 and math.isfinite(metres) and math.isfinite(degrees)):
        raise InputError([Diagnostic("--resolution", None, None, "", f"expected M,DEG with both positive, "
                                     f"got {text!r}", "e.g. 0.01,1 for 1 cm and 1 degree")])
    return metres, math.radians(degrees)


def _replay(args) -> int:
    import contextlib

    from skelcsp.compiler import load_robots, read_trajectories, replay
    from skelcsp.plugins import open_backend
    from skelcsp.schemas.load import load_json

    linear, angular = _parse_resolution(args.resolution)
    if args.skeleton is None:
        from skelcsp.schemas.errors import Diagnostic, InputError

        raise InputError([Diagnostic("verify --replay", None, None, "", "no trajectory file given",
                                     "save one with `skelcsp check --trajectories plan.json`")])
    name = args.skeleton
    document, scene, trajectories = read_trajectories(
        load_json(name, "save one with `skelcsp check --trajectories plan.json`"), name)
    robots = load_robots(scene)
    from skelcsp.schemas.errors import Diagnostic, InputError

    arms = {i: len(robots[t.robot].hands[t.hand].arm_joints) for i, t in enumerate(trajectories) if t.kind == "arm"}
    wrong = [Diagnostic(name, None, None, f"trajectories[{i}]", f"{len(trajectories[i].joints)} joint values for "
                        f"hand {trajectories[i].hand}, whose arm has {n} joints")
             for i, n in arms.items() if len(trajectories[i].joints) != n]
    if wrong:   # the engines would index past the arm's joints
        raise InputError(wrong)
    planned_on = document.get("backend") or args.backend
    names = list(dict.fromkeys((planned_on, args.against)))
    reports = {}
    with stdout_to_stderr(args.json), contextlib.ExitStack() as stack:
        for backend_name in names:
            backend = stack.enter_context(open_backend(backend_name, scene, robots,
                                                       seed=document.get("seed", args.seed)))
            reports[backend_name] = replay(trajectories, backend, linear_step=linear, angular_step=angular)
    rows = []
    disagreements = []
    for i, trajectory in enumerate(trajectories):
        per = {n: reports[n][i] for n in names}
        if len({r.clean for r in per.values()}) > 1:
            disagreements.append(trajectory.constraint)
        rows.append({"constraint": trajectory.constraint, "step": trajectory.step, "kind": trajectory.kind,
                     "duration": round(trajectory.duration, 6), "backends": {n: r.to_dict() for n, r in per.items()}})
    penetrating = {n: sum(not r.clean for r in reports[n]) for n in names}
    states = {n: sum(r.states for r in reports[n]) for n in names}
    out = {"replayed_on": names, "planned_on": planned_on, "trajectories": rows,
           "resolution": {"m": linear, "deg": round(math.degrees(angular), 6)},
           "states": states, "penetrating": penetrating, "disagreements": disagreements}
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        _print_replay(out, names)
    clean = not disagreements and not any(penetrating.values())
    return EXIT_OK if clean else EXIT_INFEASIBLE


def _print_replay(out: dict, names: list[str]) -> None:
    res = out["resolution"]
    print(f"replayed {len(out['trajectories'])} trajectories on {' and '.join(names)} "
          f"(every {res['m'] * 100:g} cm / {res['deg']:g}°; {', '.join(f'{n} {k} states' for n, k in out['states'].items())})")
    width = max((len(row["constraint"]) for row in out["trajectories"]), default=0)
    for row in out["trajectories"]:
        cells = []
        for n in names:
            r = row["backends"][n]
            if r["penetrations"]:
                worst = r["penetrations"][0]
                depth = "?" if worst["depth"] is None else f"{worst['depth'] * 1000:.1f} mm"
                more = f" (+{len(r['penetrations']) - 1} more)" if len(r["penetrations"]) > 1 else ""
                cells.append(f"{n}: {worst['a']} in {worst['b']} {depth} at {worst['first']:.2f} s{more}")
            else:
                near = f" ({r['nearest'][0]} - {r['nearest'][1]})" if r["nearest"] else ""
                cells.append(f"{n}: clear {r['clearance'] * 1000:.1f} mm{near}")
        print(f"  {row['constraint']:<{width}}  {row['kind']:<4} {row['duration']:6.2f} s  " + "   ".join(cells))
    counts = ", ".join(f"{n} {k}" for n, k in out["penetrating"].items())
    print(f"trajectories with penetrations: {counts}; {len(out['disagreements'])} disagree")


def _compile(args) -> int:
    from skelcsp.compiler import compile_skeleton

    compiled = compile_skeleton(args.skeleton, scene=args.scene, domain=args.domain)
    d = compiled.describe()
    if args.json:
        print(json.dumps(d, indent=2))
        return 0
    print("variables (pose references):")
    for v in d["variables"]:
        empty = f" (infeasible: {v['why_empty']})" if "why_empty" in v else ""
        print(f"  {v['name']:<16} {v['type']:<12} domain {v['domain_size']}{empty}")
    print("constraints:")
    for c in d["constraints"]:
        arity = {1: "unary", 2: "binary"}.get(len(c["scope"]), "n-ary")
        print(f"  step {c['step']}  {c['kind']:<4} {arity:<6} {c['predicate']}({', '.join(c['variables'])})")
    print(f"order: {' '.join(d['order'])}")
    return 0
