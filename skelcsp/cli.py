"""The ``skelcsp`` command.

Exit codes: 0 feasible (or success), 1 infeasible, 2 bad input, 3 timeout.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from pathlib import Path

from skelcsp.errors import InputError, PluginError, Problem, SkelcspError

__all__ = ["main"]

EXIT_FEASIBLE, EXIT_INFEASIBLE, EXIT_INPUT, EXIT_TIMEOUT = 0, 1, 2, 3


@contextlib.contextmanager
def _stdout_to_stderr(active: bool):
    """Send everything written to fd 1 (C libraries included: pybullet prints its build
    time, OMPL its logs) to stderr, so ``--json`` output stays the only thing on stdout."""
    if not active:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def _add_inputs(p: argparse.ArgumentParser) -> None:
    p.add_argument("skeleton", nargs="?", help="skeleton file: YAML or Fast Downward plan text "
                   "(default: the built-in Table 2 example, schemas/data/examples/table2.yaml)")
    p.add_argument("--scene", help="scene YAML (default: the built-in example scene)")
    p.add_argument("--domain", help="domain YAML (default: the built-in pick-and-place domain)")


def _add_solver(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("solver")
    g.add_argument("--preset", default="paper", choices=["paper", "lozano-perez", "lagriffoul"],
                   help="solver configuration (default: paper)")
    g.add_argument("--ordering", choices=["paper", "action", "mrv", "degree", "random"])
    g.add_argument("--propagation", choices=["pose-fc", "fc", "ac", "none"])
    g.add_argument("--no-preprocessing", action="store_true", help="skip node consistency")
    g.add_argument("--no-constraint-ordering", action="store_true",
                   help="check constraints in declaration order, not pose before path")


def _options(args):
    from skelcsp.compiler import options_from

    overrides = {"seed": args.seed, "timeout": args.timeout}
    if args.ordering:
        overrides["ordering"] = args.ordering
    if args.propagation:
        overrides["propagation"] = args.propagation
    if args.no_preprocessing:
        overrides["preprocessing"] = False
    if args.no_constraint_ordering:
        overrides["constraint_ordering"] = False
    return options_from(args.preset, **overrides)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="skelcsp", description="Check the motion feasibility of task plan skeletons.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("check", help="check a skeleton's motion feasibility")
    _add_inputs(p)
    p.add_argument("--backend", default="pybullet", help="geometry backend (default: pybullet)")
    p.add_argument("--seed", type=int, default=0, help="seed of every sampler and planner")
    p.add_argument("--timeout", type=float, default=None, help="search time limit, seconds")
    p.add_argument("--json", action="store_true", help="print the result as JSON only")
    p.add_argument("--domains", action="store_true",
                   help="with --json: include every candidate and what preprocessing removed")
    p.add_argument("--png", metavar="FILE", help="also draw the result (see `skelcsp render`)")
    _add_solver(p)

    p = sub.add_parser("verify", help="solve on one backend, re-check the solution on another")
    _add_inputs(p)
    p.add_argument("--backend", default="pybullet", help="backend that solves (default: pybullet)")
    p.add_argument("--against", default="dart", help="backend that re-checks (default: dart)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--timeout", type=float, default=None)
    p.add_argument("--json", action="store_true")
    _add_solver(p)

    p = sub.add_parser("compile", help="show the CSP a skeleton compiles to")
    _add_inputs(p)
    p.add_argument("--json", action="store_true")

    p = sub.add_parser("validate", help="validate YAML and plan files")
    p.add_argument("files", nargs="+")
    p.add_argument("--scene", help="scene to check skeletons against")
    p.add_argument("--domain", help="domain to check skeletons against")

    p = sub.add_parser("schema", help="write the JSON Schema of each file kind")
    p.add_argument("--out", default="schemas/json", help="folder to write to (default: schemas/json)")

    sub.add_parser("backends", help="list installed backends")
    sub.add_parser("robots", help="list installed robots")
    # Commands that live in their own modules: each has `register(sub)`, which adds its
    # parser with `set_defaults(run=...)`. They import their heavy dependencies lazily.
    import importlib

    for module in _COMMAND_MODULES:
        importlib.import_module(module).register(sub)
    return parser


_COMMAND_MODULES: list[str] = ["skelcsp._render", "skelcsp._plan", "skelcsp._robot_check", "skelcsp._bench"]


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        run = getattr(args, "run", None) or _COMMANDS[args.command]
        return run(args)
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


# -- commands ------------------------------------------------------------------------------
def _cmd_check(args) -> int:
    from skelcsp.compiler import check, compile_skeleton
    from skelcsp.plugins import load_backend

    options = _options(args)
    compiled = compile_skeleton(args.skeleton, scene=args.scene, domain=args.domain)
    with _stdout_to_stderr(args.json):
        backend_cls = load_backend(args.backend)
        backend = backend_cls(compiled.scene, compiled.model.robots, seed=args.seed)
        try:
            result = check(compiled, backend, options)
        finally:
            backend.close()
        if args.png:
            from skelcsp._render import render_result

            render_result(compiled, result, args.png, seed=args.seed)
    if args.json:
        print(json.dumps(result.to_dict(domains=args.domains), indent=2))
    else:
        _print_result(result, args.backend)
    return {"feasible": EXIT_FEASIBLE, "infeasible": EXIT_INFEASIBLE, "timeout": EXIT_TIMEOUT}[result.status]


def _cmd_verify(args) -> int:
    from skelcsp.compiler import check, compile_skeleton, verify
    from skelcsp.plugins import load_backend

    options = _options(args)
    compiled = compile_skeleton(args.skeleton, scene=args.scene, domain=args.domain)
    with _stdout_to_stderr(args.json):
        classes = {name: load_backend(name) for name in (args.backend, args.against)}
        backends = {name: cls(compiled.scene, compiled.model.robots, seed=args.seed) for name, cls in classes.items()}
        try:
            result = check(compiled, backends[args.backend], options)
            checked, disagreements = (verify(compiled, result.solution, backends)
                                      if result.status == "feasible" else (0, []))
        finally:
            for b in backends.values():
                b.close()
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
    return 0 if not disagreements else EXIT_INFEASIBLE


def _print_result(result, backend: str) -> None:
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


def _cmd_compile(args) -> int:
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


def _kind_of(path: Path) -> str:
    if not path.name.endswith((".yaml", ".yml")):
        return "skeleton"
    from skelcsp.schemas._yaml import load_yaml

    data = load_yaml(path).data
    if isinstance(data, list) or (isinstance(data, dict) and "skeleton" in data):
        return "skeleton"
    if isinstance(data, dict):
        for key, kind in (("actions", "domain"), ("predicates", "catalogue"), ("robots", "scene"),
                          ("urdf", "robot"), ("hands", "robot")):
            if key in data:
                return kind
    raise InputError([Problem(
        str(path), 1, 1, "", "cannot tell what kind of file this is",
        "a domain has `actions`, a catalogue `predicates`, a scene `robots`, "
        "a skeleton is a list or has `skeleton`, a robot description has `urdf`")])


def _cmd_validate(args) -> int:
    from skelcsp.compiler import compile_skeleton
    from skelcsp.schemas import RobotDescription
    from skelcsp.schemas.load import load_catalogue, load_domain, load_scene

    problems = []
    for name in args.files:
        path = Path(name)
        try:
            kind = _kind_of(path) if path.exists() else "missing"
            if kind == "missing":
                raise InputError([Problem(name, None, None, "", "file not found")])
            if kind == "domain":
                load_domain(path)
            elif kind == "catalogue":
                load_catalogue(path)
            elif kind == "scene":
                from skelcsp.compiler import load_robots
                load_robots(load_scene(path))
            elif kind == "robot":
                RobotDescription.from_yaml(path)
            else:
                compile_skeleton(path, scene=args.scene, domain=args.domain)
            print(f"{name}: ok ({kind})")
        except InputError as exc:
            problems += exc.problems
    if problems:
        raise InputError(problems)
    return 0


def _cmd_schema(args) -> int:
    from skelcsp.schemas import RobotDescription, Scene
    from skelcsp.schemas.domain import Catalogue, Domain

    out = Path(args.out)
    skeleton = {
        "$schema": "https://json-schema.org/draft/2020-12/schema", "title": "Skeleton",
        "description": "A task plan skeleton: ground actions in order.",
        "oneOf": [{"$ref": "#/$defs/steps"},
                  {"type": "object", "properties": {"skeleton": {"$ref": "#/$defs/steps"}},
                   "required": ["skeleton"], "additionalProperties": False}],
        "$defs": {"steps": {"type": "array", "minItems": 1, "items": {"oneOf": [
            {"type": "string", "description": "'(action arg ...)' or 'Action(arg, ...)'"},
            {"type": "object", "properties": {"action": {"type": "string"},
                                              "args": {"type": "array", "items": {"type": "string"}}},
             "required": ["action"], "additionalProperties": False}]}}},
    }
    schemas = {"domain": Domain.model_json_schema(), "catalogue": Catalogue.model_json_schema(),
               "scene": Scene.model_json_schema(), "robot": RobotDescription.model_json_schema(),
               "skeleton": skeleton}
    rendered = {k: json.dumps(v, indent=2) + "\n" for k, v in schemas.items()}
    out.mkdir(parents=True, exist_ok=True)
    for kind, text in rendered.items():
        (out / f"{kind}.schema.json").write_text(text, encoding="utf-8")
        print(out / f"{kind}.schema.json")
    return 0


def _cmd_list(group: str):
    def run(args) -> int:
        from skelcsp.plugins import available

        found = available(group)
        if not found:
            print(f"no plugins in {group}")
        for info in sorted(found.values(), key=lambda i: i.name):
            print(f"{info.name:<16} {info.target:<50} from {info.distribution}")
        return 0
    return run


_COMMANDS = {"check": _cmd_check, "verify": _cmd_verify, "compile": _cmd_compile, "validate": _cmd_validate,
             "schema": _cmd_schema, "backends": _cmd_list("skelcsp.backends"),
             "robots": _cmd_list("skelcsp.robots")}


if __name__ == "__main__":
    sys.exit(main())
