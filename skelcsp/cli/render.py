"""``skelcsp render``: pictures of a scene, a solution, a variable's candidates, key frames."""

from __future__ import annotations

import math
import sys

from skelcsp.cli._common import add_inputs, add_solver, add_timeout, file_name, solver_options
from skelcsp.pictures.render import (RenderInfo, check_size, file_safe, load_result, render_animation,
                                     render_domain, render_frames, render_result, render_scene, result_poses,
                                     skeleton_variable)
from skelcsp.schemas.errors import InputError, Diagnostic, SkelcspError

__all__ = ["register"]


def register(subparsers) -> None:
    """Add the ``render`` command to the CLI's subparsers."""
    p = subparsers.add_parser(
        "render", help="draw a scene, a solution, a domain (Figure 7), key frames or an animation",
        description="Draw a PNG with PyBullet's TinyRenderer (headless). Without a skeleton "
        "or --result: the scene. With a SKELETON or --result: its solution. --domain-view "
        "VAR: the candidates of one variable. --frames DIR: one picture per key pose. "
        "--animate GIF: the whole plan in motion.")
    add_inputs(p)
    p.add_argument("--out", type=file_name, help="PNG to write (default: scene.png, result.png or domain-VAR.png)")
    p.add_argument("--size", default="640x480", help="picture size WIDTHxHEIGHT (default: 640x480)")
    p.add_argument("--legend", action="store_true", help="name every body in the picture")
    p.add_argument("--result", type=file_name, help="a saved `skelcsp check --json` result to draw (not solved again)")
    p.add_argument("--domain-view", metavar="VAR", help="draw the candidates of variable VAR, kept and "
                   "removed, and list them numbered with the removal reasons")
    p.add_argument("--frames", metavar="DIR", type=file_name, help="write one PNG per key pose, in skeleton "
                   "order, to DIR, each with the trace of the motion that led there")
    p.add_argument("--animate", metavar="GIF", type=file_name, help="write an animation of the whole plan, "
                   "played from its trajectories, to GIF")
    p.add_argument("--fps", type=float, default=10.0, help="with --animate: pictures per second of motion "
                   "(default: 10)")
    p.add_argument("--camera", metavar="AZ,EL", help="view direction: azimuth and elevation in degrees "
                   "(default: -70,45; 65 elevation for base-pose domains)")
    p.add_argument("--seed", type=int, default=0, help="seed of the check and of the IK the arms are "
                   "drawn with: the one the result was checked with (default: 0)")
    add_timeout(p)
    add_solver(p)
    p.set_defaults(run=_run)


def _parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = text.lower().split("x")
        return check_size((int(w), int(h)))
    except ValueError:
        raise SkelcspError(f"--size {text!r}: expected WIDTHxHEIGHT, e.g. 640x480") from None


def _parse_camera(text: str | None):
    if text is None:
        return None
    try:
        az, el = (float(v) for v in text.split(","))
    except ValueError:
        raise SkelcspError(f"--camera {text!r}: expected AZIMUTH,ELEVATION in degrees, e.g. -70,45") from None
    if not (-89.0 <= el <= 89.0) or not (math.isfinite(az)):
        raise SkelcspError(f"--camera {text!r}: elevation must lie within -89..89 degrees")
    return (az, el)


def _solve(compiled, args) -> dict:
    from skelcsp.compiler import check, trajectory_document
    from skelcsp.plugins import open_backend

    # The solver of `skelcsp check` with the same switches, so the picture shows its answer.
    with open_backend("pybullet", compiled.scene, compiled.model.robots, seed=args.seed) as backend:
        result = check(compiled, backend, solver_options(args))
    data = result.to_dict(domains=True)
    if result.status == "feasible":
        data["trajectories"] = trajectory_document(compiled.scene, result.trajectories, backend="pybullet",
                                                   seed=args.seed, notes=result.notes)
    return data


def _run(args) -> int:
    from skelcsp.compiler import compile_skeleton

    size = _parse_size(args.size)
    camera = _parse_camera(args.camera)
    common = {"size": size, "legend": args.legend, "camera": camera}
    wants_solution = args.result or args.domain_view or args.frames or args.animate or args.skeleton
    if not wants_solution:
        out = args.out or "scene.png"
        from skelcsp.schemas.load import load_scene

        info = render_scene(load_scene(args.scene), out, **common)
        _report(info)
        return 0
    compiled = compile_skeleton(args.skeleton, scene=args.scene, domain=args.domain)
    if args.result:
        data = load_result(args.result)
        try:
            result_poses(compiled, data)
        except InputError as exc:
            raise InputError([Diagnostic(args.result, p.line, p.column, p.field, p.message, p.hint)
                              for p in exc.problems]) from None
    else:
        data = None
    if args.domain_view:
        var = skeleton_variable(compiled, args.domain_view)
        if data is None or not data.get("domains"):
            if data is not None:
                print(f"skelcsp: {args.result} holds no domains; solving afresh to get them", file=sys.stderr)
            data = _solve(compiled, args)
        info = render_domain(compiled, data, var, args.out or f"domain-{file_safe(var)}.png", seed=args.seed, **common)
        vtype, why = compiled.model.variables[var].type, compiled.model.variables[var].why_empty
        print(f"domain of {var} ({vtype}), {len(info.rows)} candidates" + (f" ({why})" if why else "") + ":")
        for row in info.rows:
            reason = f"  {row['reason']}" if row["reason"] else ""
            drawn = "" if row["drawn"] else "  (not drawn)"
            print(f"  {row['number']:>3}  {row['status']:<8} {row['candidate']}{reason}{drawn}")
        _report(info)
        return 0
    if data is None:
        data = _solve(compiled, args)
    if args.animate:
        info = render_animation(compiled, data, args.animate, seed=args.seed, fps=args.fps, **common)
        _report(info)
        if not (args.frames or args.out):
            return 0
    if args.frames:
        info = render_frames(compiled, data, args.frames, seed=args.seed, **common)
        for path, text in zip(info.paths, info.frames):
            print(f"{path}  {text}")
        _report(info, list_paths=False)
        if args.out:
            _report(render_result(compiled, data, args.out, seed=args.seed, **common))
        return 0
    info = render_result(compiled, data, args.out or "result.png", seed=args.seed, **common)
    if data["status"] != "feasible":
        print(f"verdict: {data['status'].upper()}: {data.get('reason') or ''}".rstrip())
    _report(info)
    return 0


def _report(info: RenderInfo, list_paths: bool = True) -> None:
    for note in info.notes:
        print(f"skelcsp: note: {note}", file=sys.stderr)
    if list_paths:
        for path in info.paths:
            print(f"wrote {path} ({info.size[0]}x{info.size[1]}, {info.seconds:.2f} s)")
    else:
        print(f"wrote {len(info.paths)} frames ({info.size[0]}x{info.size[1]}, {info.seconds:.2f} s)")
