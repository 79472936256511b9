"""``skelcsp render``: pictures of a scene, of a solution, of a variable's domain, and of
the key poses of a skeleton in order.

The functions here decide *what* a picture shows -- which states, ghosts, markers and
labels -- from a compiled skeleton and a check result (a :class:`~skelcsp.compiler.Result`
or its saved ``to_dict()`` form); :mod:`skelcsp.backends.pybullet.studio` draws them.

* :func:`render_scene` -- tables, objects, obstacles, robots at their initial poses.
* :func:`render_result` -- the solution: the robot ghosted at each bound base pose with
  its arm at the grasp or place pose it reaches there, gripper markers at the other hand
  poses, the object at its placement, every pose labelled by its reference name.
* :func:`render_domain` -- the paper's Figure 7: every candidate of one variable as a
  numbered marker, kept / removed / rejected / chosen in four colours, with the reasons.
* :func:`render_frames` -- one picture per key pose, in the order the skeleton moves.

* :func:`render_animation` -- a GIF of the whole plan, played from its trajectories.

Key poses follow the skeleton's motions: every path constraint (``validBasePath``,
``validHandPath``) ends at a pose, and the world it declares (objects resting, objects
held) is the world during that motion. The motions themselves come from the result's
trajectories (:class:`~skelcsp.compiler.Trajectory`): frames draw their traces, the
animation plays them; arms are drawn in the configurations the checks recorded.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from skelcsp.schemas.errors import InputError, Diagnostic, SkelcspError, did_you_mean
from skelcsp.schemas.result import check_result

__all__ = ["render_scene", "render_result", "render_domain", "render_frames", "render_animation",
           "RenderInfo", "Keyframe", "keyframes", "load_result", "result_poses", "check_size",
           "skeleton_variable", "file_safe"]

DEFAULT_SIZE = (640, 480)
TUCK = "tuck"  # skelcsp.backends.protocol.TUCK, repeated to keep this module's import light


@dataclass
class RenderInfo:
    """What a render call wrote and noticed."""

    paths: list[Path] = field(default_factory=list)
    size: tuple[int, int] = DEFAULT_SIZE
    seconds: float = 0.0
    #: things the picture could not show as asked (an arm with no IK solution, ...)
    notes: list[str] = field(default_factory=list)
    #: domain view: one row per candidate, numbered as in the picture
    rows: list[dict] = field(default_factory=list)
    #: frames: what each picture shows, in order
    frames: list[str] = field(default_factory=list)


@dataclass
class Keyframe:
    """A moment of the skeleton: where every robot, hand and object is."""

    refs: list[str]                      # the pose references this moment shows
    step: int | None                     # skeleton step (0-based), None for the start
    text: str
    bases: dict                          # robot -> Pose
    hands: dict                          # (robot, hand) -> Pose | TUCK
    objects: dict                        # object -> Pose (resting)
    held: list                           # (robot, hand, object, grasp: hand pose in object frame)
    motion: str = ""                     # "base" | "hand" | "" (start, or no motion)
    constraint: str = ""                 # the path constraint whose motion ends here


# -- results ---------------------------------------------------------------------------------
def load_result(path: str | Path) -> dict:
    """Read a saved ``skelcsp check --json`` result; InputError if it is not one."""
    from skelcsp.schemas.load import load_json

    data = load_json(path, "give the output of `skelcsp check --json` (save one with "
                           "`skelcsp check --json > result.json`)")
    return check_result(data, str(path))


def _as_dict(result) -> dict:
    if isinstance(result, dict):
        return check_result(result, "<result>")
    return result.to_dict(domains=True)


def result_poses(compiled, result: dict) -> dict:
    """Pose reference -> world Pose (or TUCK): the scene's initial poses and the result's
    bindings, matched to the skeleton's variables case-insensitively."""
    from skelcsp.schemas.geometry import Pose

    model = compiled.model
    poses = dict(model.constants)
    by_lower = {k.lower(): k for k in model.variables}
    bound = {}
    unknown = []
    for ref, b in result.get("bindings", {}).items():
        var = by_lower.get(ref.lower())
        if var is None:
            unknown.append(ref)
            continue
        bound[var] = Pose(tuple(b["xyz"]), tuple(b["quat"]))
    if result.get("status") == "feasible":
        missing = [v for v in model.variables if v not in bound]
        if unknown or missing:
            what = []
            if unknown:
                what.append(f"binds {', '.join(unknown)}, which the skeleton does not have")
            if missing:
                what.append(f"leaves {', '.join(missing)} unbound")
            raise InputError([Diagnostic("<result>", None, None, "bindings",
                                      "the result does not match the skeleton: it " + " and ".join(what),
                                      "give the skeleton and scene the result was checked with")])
    poses.update(bound)
    return poses


# -- key poses -------------------------------------------------------------------------------
def _arg_types(compiled, spec) -> dict:
    return compiled.domain.catalogue.predicates[spec.predicate].args


def _owner(compiled, hand: str) -> str | None:
    for r, desc in compiled.model.robots.items():
        if hand in desc.hands:
            return r
    return None


def _grasp(compiled, poses: dict, grasp_ref: str):
    """The hand's pose in the object's frame for a held object's grasp reference: its
    candidate is sampled relative to the object pose it was grasped at (the anchor)."""
    from skelcsp.schemas.geometry import Pose

    var = compiled.model.variables.get(grasp_ref)
    anchor = var.domain[0].anchor if var is not None and var.domain else None
    if anchor is None or not isinstance(poses.get(anchor), Pose) or not isinstance(poses.get(grasp_ref), Pose):
        return Pose()
    return poses[anchor].inverse() * poses[grasp_ref]


def _initial(compiled) -> Keyframe:
    model, scene = compiled.model, compiled.scene
    bases, hands, objects = {}, {}, {}
    refs = []
    for r, rs in scene.robots.items():
        bases[r] = model.constants[rs.pose_ref]
        refs.append(rs.pose_ref)
        for hand in model.robots[r].hands:
            hands[(r, hand)] = TUCK
    for o in scene.objects:
        objects[o] = model.constants[scene.object_pose_ref(o)]
    return Keyframe(refs, None, "initial state", bases, hands, objects, [], "")


def _step_text(compiled, spec) -> str:
    return f"step {spec.step + 1} {compiled.model.steps[spec.step]}"


def keyframes(compiled, poses: dict) -> list[Keyframe]:
    """The key moments of the skeleton under ``poses`` (reference -> Pose), in order:
    the start, then the end of every motion (path constraint) with the world it declares;
    a variable no motion reaches gets a moment at its first constraint."""
    model = compiled.model
    preds = compiled.domain.catalogue.predicates
    frames = [_initial(compiled)]
    covered: set[str] = set()
    for spec in model.constraints:
        if spec.kind == "path":
            covered.update(ref for kind, ref in spec.args.values() if kind == "ref")
            covered.update(ref for _, ref in spec.world.objects)
    shown: set[str] = set(frames[0].refs)
    for spec in model.constraints:
        types = _arg_types(compiled, spec)
        task = {types[k]: v for k, (kind, v) in spec.args.items() if kind == "task"}
        if spec.hand is not None:
            task["hand"] = spec.hand
        refs = [(k, v) for k, (kind, v) in spec.args.items() if kind == "ref"]
        prev = frames[-1]
        robot = task.get("robot") or (_owner(compiled, task["hand"]) if "hand" in task else None)
        if spec.kind == "path":
            if not refs or robot is None:
                continue
            goal_arg, goal = refs[-1]
            frame = _carry(prev, spec, preds, compiled, poses)
            if types[goal_arg] == "base_pose":
                frame.bases[robot] = poses[goal]
                for (r, h) in list(frame.hands):
                    if r == robot:
                        frame.hands[(r, h)] = TUCK
                frame.motion = "base"
            elif types[goal_arg] == "hand_pose" and "hand" in task:
                base = next((v for k, v in refs if types[k] == "base_pose"), None)
                if base is not None:
                    frame.bases[robot] = poses[base]
                frame.hands[(robot, task["hand"])] = poses[goal]
                frame.motion = "hand"
            else:
                continue
            new = [goal] + [ref for _, ref in spec.world.objects if ref in model.variables and ref not in shown]
            frame.refs = list(dict.fromkeys(new))
            frame.step = spec.step
            frame.constraint = spec.label
            frame.text = f"{_step_text(compiled, spec)}: {', '.join(frame.refs)}"
            shown.update(frame.refs)
            frames.append(frame)
            continue
        # A pose constraint: moments only for variables no motion reaches.
        for arg, ref in refs:
            if ref not in model.variables or ref in covered or ref in shown:
                continue
            kind = types[arg]
            frame = _carry(prev, spec, preds, compiled, poses)
            if kind == "base_pose" and robot is not None:
                frame.bases[robot] = poses[ref]
            elif kind == "hand_pose" and robot is not None and "hand" in task:
                base = next((v for k, v in refs if types[k] == "base_pose"), None)
                if base is None:
                    continue
                frame.bases[robot] = poses[base]
                frame.hands[(robot, task["hand"])] = poses[ref]
            elif kind == "object_pose" and "object" in task:
                frame.objects[task["object"]] = poses[ref]
                frame.held = [h for h in frame.held if h[2] != task["object"]]
            else:
                continue
            frame.refs, frame.step = [ref], spec.step
            frame.text = f"{_step_text(compiled, spec)}: {ref}"
            shown.add(ref)
            frames.append(frame)
            prev = frame
    return frames


def _carry(prev: Keyframe, spec, preds, compiled, poses) -> Keyframe:
    """The previous moment with the world the constraint declares (what it reads)."""
    reads = preds[spec.predicate].world
    objects = dict(prev.objects)
    held = list(prev.held)
    if "objects" in reads:
        objects = {obj: poses[ref] for obj, ref in spec.world.objects}
    if "held" in reads:
        held = []
        for hand, obj, g in spec.world.held:
            robot = _owner(compiled, hand)
            if robot is not None:
                held.append((robot, hand, obj, _grasp(compiled, poses, g)))
    held = [h for h in held if h[2] not in objects]
    return Keyframe([], prev.step, prev.text, dict(prev.bases), dict(prev.hands), objects, held, "")


def _contacts(frames: list[Keyframe]) -> list[int]:
    """Indices of hand moments where what is held changes right after: grasps, releases."""
    out = []
    for i, f in enumerate(frames[:-1]):
        if f.motion != "hand":
            continue
        nxt = frames[i + 1]
        if {h[2] for h in f.held} != {h[2] for h in nxt.held}:
            out.append(i)
    return out


# -- drawing helpers -------------------------------------------------------------------------
def _studio(compiled_or_scene, seed: int):
    from skelcsp.backends.pybullet.studio import Studio

    if hasattr(compiled_or_scene, "model"):
        return Studio(compiled_or_scene.scene, compiled_or_scene.model.robots, seed=seed)
    from skelcsp.compiler import load_robots

    return Studio(compiled_or_scene, load_robots(compiled_or_scene), seed=seed)


def _configurations(data: dict, poses: dict) -> dict:
    """(base pose, hand pose) -> the arm configuration the checks recorded for it, from
    the result's hand-pose bindings."""
    known = {}
    for ref, binding in (data.get("bindings") or {}).items():
        config = binding.get("configuration") if isinstance(binding, dict) else None
        if not isinstance(config, dict):   # the result was checked: a configuration is well formed
            continue
        base = next((p for r, p in poses.items() if r.lower() == str(config.get("base", "")).lower()), None)
        joints = config.get("joints")
        if base is not None and isinstance(joints, dict):
            from skelcsp.schemas.geometry import Pose

            known[(base, Pose(tuple(binding["xyz"]), tuple(binding["quat"])))] = tuple(float(v) for v in joints.values())
    return known


def _trajectories(result, data: dict) -> list:
    """The result's trajectories: a Result's own, or those of a saved result that holds
    a trajectory document (``check --json --trajectories``)."""
    if not isinstance(result, dict):
        return list(getattr(result, "trajectories", []))
    document = data.get("trajectories")
    if not isinstance(document, dict):
        return []
    from skelcsp.compiler import read_trajectories

    return read_trajectories(document, "<result>")[2]


def _state(studio, frame: Keyframe, notes: list[str], known: dict | None = None):
    """The drawable state of a moment: arms in the configurations the result recorded,
    else by the checks' IK (tucked when none)."""
    from skelcsp.backends.pybullet.studio import State

    st = State(bases=dict(frame.bases), objects=dict(frame.objects), held=list(frame.held))
    for (r, hand), target in frame.hands.items():
        q = (known or {}).get((frame.bases[r], target)) if not isinstance(target, str) else None
        if q is None:
            q = studio.ik(r, hand, frame.bases[r], target)
        if q is None:
            notes.append(f"{frame.text}: no IK solution for robot {r}'s {hand} at this base; arm drawn tucked")
            q = studio.tuck(r, hand)
        st.arms[(r, hand)] = q
    return st


def _camera_args(camera, default_elevation: float = 45.0):
    az, el = camera if camera is not None else (-70.0, default_elevation)
    return {"azimuth": float(az), "elevation": float(el)}


def _scale(size) -> int:
    return 2 if min(size) >= 900 else 1


def _legend(studio, canvas, scene) -> None:
    """Name tags on every body (at its top) and on each robot."""
    from skelcsp.backends.pybullet.studio import PALETTE

    for name in list(scene.planes) + list(scene.obstacles) + list(scene.objects):
        top = studio.label_point(name)
        px = None if top is None else studio.pixel(top)
        if px is not None:
            colour = tuple(int(c * 255 * 0.7) for c in studio.colour_of(name)[:3])
            canvas.label(px, name, colour)
    for r in scene.robots:
        top = studio.label_point(r)
        px = None if top is None else studio.pixel(top)
        if px is not None:
            canvas.label(px, r, PALETTE["initial"])


def _finish(canvas, path, info: RenderInfo, t0: float) -> RenderInfo:
    info.paths.append(write(canvas, path))
    info.seconds = round(time.perf_counter() - t0, 3)
    return info


def check_size(size) -> tuple[int, int]:
    """A picture size (width, height) as two ints; SkelcspError outside 16-4096 pixels."""
    w, h = (int(v) for v in size)
    if not (16 <= w <= 4096 and 16 <= h <= 4096):
        raise SkelcspError(f"picture size {w}x{h} is out of range (16 to 4096 pixels a side)")
    return w, h


# -- public functions ------------------------------------------------------------------------
def render_scene(scene, path, *, size=DEFAULT_SIZE, legend: bool = False, camera=None,
                 title: str | None = None) -> RenderInfo:
    """Write a PNG of ``scene`` (a Scene, or a path to a scene file; None: the built-in
    example): planes, objects, obstacles, robots at their initial poses, tucked.

    ``camera`` is ``(azimuth, elevation)`` in degrees (default ``(-70, 45)``); the camera
    is framed on everything drawn. ``legend`` names every body. Returns a RenderInfo.
    """
    from skelcsp.backends.pybullet.studio import Canvas
    from skelcsp.schemas.load import load_scene
    from skelcsp.schemas.scene import Scene

    t0 = time.perf_counter()
    size = check_size(size)
    scene = scene if isinstance(scene, Scene) else load_scene(scene)
    with _studio(scene, 0) as studio:
        studio.frame(*size, **_camera_args(camera))
        canvas = Canvas(studio.snap().rgb, _scale(size))
        if title:
            canvas.caption(title)
        if legend:
            _legend(studio, canvas, scene)
        return _finish(canvas, path, RenderInfo(size=size), t0)


def render_result(compiled, result, path, *, size=DEFAULT_SIZE, legend: bool = False,
                  seed: int = 0, camera=None) -> RenderInfo:
    """Write a PNG of a check result on its compiled skeleton.

    Feasible: the scene at its start, the robot ghosted (tinted, see-through) at each
    bound base pose with its arm at the grasp or place pose it reaches there (the arm
    configuration is the checks' IK for ``seed``: pass the seed the check ran with),
    gripper markers at the other hand poses, objects at their placements, every pose
    labelled with its reference name. Infeasible or timed out: the scene with the verdict
    as caption and, when the result carries domains, the failing variable's candidates as
    in :func:`render_domain`.

    ``result`` is a :class:`~skelcsp.compiler.Result` or its ``to_dict()`` (a saved
    ``skelcsp check --json``). ``camera`` is ``(azimuth, elevation)`` in degrees.
    """
    import numpy as np

    from skelcsp.backends.pybullet.studio import PALETTE, Canvas, State

    t0 = time.perf_counter()
    size = check_size(size)
    data = _as_dict(result)
    if data["status"] != "feasible":
        return _render_failure(compiled, data, path, size=size, legend=legend, seed=seed, camera=camera, t0=t0)
    poses = result_poses(compiled, data)
    frames = keyframes(compiled, poses)
    known = _configurations(data, poses)
    info = RenderInfo(size=size)
    model = compiled.model
    colours = PALETTE["ghosts"]
    with _studio(compiled, seed) as studio:
        # One ghost per bound base pose: at the moment the robot grasps or releases
        # there if it does, else when it arrives.
        contacts = _contacts(frames)
        ghosts = []            # (base ref, frame, colour)
        base_colour = {}
        base_vars = [v for v in model.variables if model.variables[v].type == "base_pose"]
        for i, b in enumerate(base_vars):
            colour = colours[i % len(colours)]
            base_colour[b] = colour
            pose = poses[b]
            at = [frames[k] for k in contacts if pose in frames[k].bases.values()]
            arrive = [f for f in frames if b in f.refs]
            if at or arrive:
                ghosts.append((b, (at or arrive)[0], colour))
        shown_hands = set()
        states = []
        for b, frame, colour in ghosts:
            st = _state(studio, frame, info.notes, known)
            states.append((b, frame, st, colour))
            for (r, h), target in frame.hands.items():
                if target != TUCK:
                    shown_hands.add(next((ref for ref in frame.refs if poses.get(ref) == target), None))
        # Which base each hand pose is reached from: the base of the moment that shows it.
        hand_base = {}
        for f in frames:
            for ref in f.refs:
                if model.variables.get(ref) is not None and model.variables[ref].type == "hand_pose":
                    hand_base[ref] = next((b for b in base_vars if poses[b] in f.bases.values()), None)
        # Markers first (they are part of the base picture and of the camera bounds).
        for v, var in model.variables.items():
            if var.type == "hand_pose" and v not in shown_hands:
                studio.hand_marker(poses[v], base_colour.get(hand_base.get(v), PALETTE["initial"]))
        # Camera: everything at the start, and every ghost state.
        pts = [studio.bounds()]
        held_poses = []
        for b, frame, st, colour in states:
            studio.show(st)
            pts.append(studio.bounds())
            held_poses += [(h[2], studio.object_pose(h[2])) for h in st.held]
        # Placements no ghost already carries to their place get a ghost of their own.
        placements = []
        for v, var in model.variables.items():
            if var.type != "object_pose":
                continue
            obj = _object_of(compiled, v)
            if obj is None:
                continue
            if any(o == obj and p.distance(poses[v])[0] < 0.01 for o, p in held_poses):
                continue
            placements.append((v, obj))
        start = _state(studio, frames[0], info.notes, known)
        if placements:
            studio.show(State(objects={o: poses[v] for v, o in placements}))
            pts.append(studio.bounds())
        studio.show(start)
        studio.frame(*size, points=np.concatenate(pts), **_camera_args(camera))
        base = studio.snap()
        for b, frame, st, colour in sorted(states, key=lambda s: -_distance(studio, s[2].bases)):
            studio.show(st)
            layer = studio.snap()
            robots = [r for r in frame.bases if st.bases[r] != start.bases.get(r)] or list(frame.bases)
            mask = np.zeros(layer.seg.shape, bool)
            for r in robots:
                mask |= studio.robot_mask(layer.seg, r, [h[2] for h in st.held if h[0] == r])
            studio.ghost(base, layer, mask, colour)
        if placements:
            moved = State(objects={**start.objects, **{o: poses[v] for v, o in placements}})
            studio.show(moved)
            layer = studio.snap()
            studio.ghost(base, layer, studio.object_mask(layer.seg, [o for _, o in placements]),
                         PALETTE["ghosts"][len(base_vars) % len(colours)], alpha=0.7, tint=0.35)
        studio.show(start)
        studio.xray(base)
        canvas = Canvas(base.rgb, _scale(size))
        canvas.caption(f"feasible: {len(model.variables)} pose references bound"
                       f" ({' '.join(data.get('order') or model.variables)})")
        _label_solution(studio, canvas, compiled, poses, base_colour, hand_base, frames)
        if legend:
            _legend(studio, canvas, compiled.scene)
        # The colour key is always drawn: without it a ghost's colour says nothing.
        entries = [(f"robot at {b}" + (f" reaching {_reached(frame)}" if _reached(frame) else ""), colour)
                   for b, frame, colour in ghosts]
        entries.append(("start (solid)", PALETTE["initial"]))
        canvas.key(entries)
        return _finish(canvas, path, info, t0)


def _reached(frame: Keyframe) -> str:
    """The hand pose a moment ends a hand motion at ("" for base moves)."""
    return frame.refs[0] if frame.motion == "hand" and frame.refs else ""


def _distance(studio, bases: dict) -> float:
    """How far a state's robots are from the camera (ghosts are blended far to near)."""
    import numpy as np

    if not bases:
        return 0.0
    return float(np.mean([np.linalg.norm(np.asarray(p.xyz) - studio.camera.eye) for p in bases.values()]))


def _task_of(compiled, ref: str, task: str) -> str | None:
    """The scene name of type ``task`` (robot, object, ...) that a constraint taking the
    pose reference ``ref`` names: whose base a base pose is, which object a placement
    places."""
    for spec in compiled.model.constraints:
        types = _arg_types(compiled, spec)
        if any(kind == "ref" and v == ref for kind, v in spec.args.values()):
            name = next((v for k, (kind, v) in spec.args.items() if kind == "task" and types[k] == task), None)
            if name is not None:
                return name
    return None


def _object_of(compiled, ref: str) -> str | None:
    """The object an object-pose reference places."""
    return _task_of(compiled, ref, "object")


def _base_height(compiled, ref: str) -> float:
    """Height of the top of the base box of the robot a base pose belongs to (labels sit there)."""
    robots = compiled.model.robots
    robot = _task_of(compiled, ref, "robot") or next(iter(robots))
    return robots[robot].base.size[2]


def _label_solution(studio, canvas, compiled, poses, base_colour, hand_base, frames) -> None:
    from skelcsp.backends.pybullet.studio import PALETTE
    from skelcsp.schemas.geometry import Pose

    model, scene = compiled.model, compiled.scene
    order = []
    for f in frames:
        order += [r for r in f.refs if r not in order]
    order += [v for v in model.variables if v not in order]
    # Initial poses that some variable moves away from.
    moved_objects = {_object_of(compiled, v) for v, var in model.variables.items() if var.type == "object_pose"}
    for r, rs in scene.robots.items():
        desc = model.robots[r]
        p = model.constants[rs.pose_ref]
        px = studio.pixel((p.xyz[0], p.xyz[1], desc.base.size[2]))
        if px is not None:
            canvas.label(px, rs.pose_ref, PALETTE["initial"])
    for o in scene.objects:
        if o in moved_objects:
            ref = scene.object_pose_ref(o)
            px = studio.pixel(model.constants[ref].xyz)
            if px is not None:
                canvas.label(px, ref, PALETTE["initial"])
    for v in order:
        var = model.variables.get(v)
        pose = poses.get(v)
        if var is None or not isinstance(pose, Pose):
            continue
        if var.type == "base_pose":
            px = studio.pixel((pose.xyz[0], pose.xyz[1], _base_height(compiled, v)))
            colour = base_colour.get(v, PALETTE["initial"])
        elif var.type == "hand_pose":
            px = studio.pixel(pose.xyz)
            colour = base_colour.get(hand_base.get(v), PALETTE["initial"])
        else:
            px = studio.pixel(pose.xyz)
            colour = PALETTE["ghosts"][len(base_colour) % len(PALETTE["ghosts"])]
        if px is not None:
            canvas.label(px, v, _darker(colour))


def _darker(colour):
    return tuple(int(c * 0.8) for c in colour)


def _render_failure(compiled, data, path, *, size, legend, seed, camera, t0) -> RenderInfo:
    failure = data.get("failure") or {}
    var = failure.get("variable")
    caption = f"{data['status']}: {data.get('reason') or 'no solution'}"
    if var and data.get("domains", {}).get(var):
        return render_domain(compiled, data, var, path, size=size, legend=legend, seed=seed,
                             camera=camera, title=caption, _t0=t0)
    info = render_scene(compiled.scene, path, size=size, legend=legend, camera=camera, title=caption)
    info.seconds = round(time.perf_counter() - t0, 3)
    return info


def render_domain(compiled, result, variable: str, path, *, size=DEFAULT_SIZE, legend: bool = False,
                  seed: int = 0, camera=None, title: str | None = None, _t0: float | None = None) -> RenderInfo:
    """Write a PNG of one variable's candidates (the paper's Figure 7) and return them
    numbered as in the picture (``info.rows``: number, status, candidate, reason).

    Base poses are drawn as floor discs with a heading arrow, hand poses as small open
    grippers, object poses as footprints; kept candidates green, removed (by
    preprocessing) red, rejected (by a constraint the search asked) orange, the chosen
    one blue. ``result`` must carry domains (a Result, or ``to_dict(domains=True)``).
    A candidate anchored on a variable the result left unbound has no pose: it is listed,
    not drawn.
    """
    from skelcsp.backends.pybullet.studio import PALETTE, Canvas
    from skelcsp.schemas.geometry import Pose

    t0 = _t0 if _t0 is not None else time.perf_counter()
    size = check_size(size)
    data = _as_dict(result)
    model = compiled.model
    var = skeleton_variable(compiled, variable)
    rows = (data.get("domains") or {}).get(var)
    if rows is None:
        rows = next((v for k, v in (data.get("domains") or {}).items() if k.lower() == var.lower()), None)
    if rows is None:
        raise SkelcspError(f"the result carries no domain for {var}: save it with its domains "
                           "(Result.to_dict(domains=True)) or let `skelcsp render` solve afresh")
    vtype = model.variables[var].type
    obj = _object_of(compiled, var) if vtype == "object_pose" else None
    info = RenderInfo(size=size)
    with _studio(compiled, seed) as studio:
        numbered = []
        for i, row in enumerate(rows, 1):
            status = row.get("status", "kept")
            out = {"number": i, "status": status, "candidate": row.get("candidate", ""),
                   "reason": row.get("reason", ""), "drawn": False}
            if row.get("xyz") is not None and row.get("quat") is not None:
                pose = Pose(tuple(row["xyz"]), tuple(row["quat"]))
                colour = PALETTE.get(status, PALETTE["kept"])
                if vtype == "base_pose":
                    studio.base_marker(pose, colour)
                    anchor = (pose.xyz[0], pose.xyz[1], 0.012)
                elif vtype == "hand_pose":
                    studio.hand_marker(pose, colour)
                    anchor = pose.xyz
                elif obj is not None:
                    studio.footprint_marker(obj, pose, colour)
                    body = compiled.scene.objects[obj]
                    anchor = (pose * Pose((0.0, 0.0, -body.height / 2 + 0.006))).xyz
                else:
                    anchor = None
                if anchor is not None:
                    out["drawn"] = True
                    numbered.append((i, anchor, colour))
            elif row.get("anchor"):
                out["reason"] = out["reason"] or f"no pose: anchored on {row['anchor']}, which is unbound"
            info.rows.append(out)
        # Frame on the candidates and the bodies the variable's constraints name.
        import numpy as np

        # A placement is framed on its plane, a base or hand pose on its object.
        named = {"object": set(), "plane": set()}
        for spec in model.constraints:
            if var in spec.own:
                types = _arg_types(compiled, spec)
                for k, (kind, v) in spec.args.items():
                    if kind == "task" and types[k] in named:
                        named[types[k]].add(v)
        named = named["plane"] if vtype == "object_pose" and named["plane"] else named["object"] | named["plane"]
        pts = np.concatenate([studio.body_bounds(n for n in named if n in studio.uids), studio.marker_bounds()])
        if not len(pts):
            pts = studio.bounds()
        elevation = 65.0 if vtype == "base_pose" else 45.0
        studio.frame(*size, points=pts, **_camera_args(camera, elevation))
        shot = studio.snap()
        studio.xray(shot)
        canvas = Canvas(shot.rgb, _scale(size))
        statuses = ("kept", "rejected", "removed", "chosen")
        counts = {s: sum(r["status"] == s for r in info.rows) for s in statuses}
        rejected = f", {counts['rejected']} rejected in search" if counts["rejected"] else ""
        canvas.caption(title or f"domain of {var} ({vtype}): {len(rows)} candidates, "
                       f"{counts['kept'] + counts['chosen']} kept, {counts['removed']} removed{rejected}")
        for i, anchor, colour in numbered:
            px = studio.pixel(anchor)
            if px is not None:
                canvas.label(px, str(i), _darker(colour))
        if legend:
            _legend(studio, canvas, compiled.scene)
        names = {"rejected": "rejected in search", "removed": "removed (preprocessing)"}
        canvas.key([(f"{names.get(s, s)} ({counts[s]})", PALETTE[s]) for s in statuses if counts[s]])
        return _finish(canvas, path, info, t0)


def skeleton_variable(compiled, name: str) -> str:
    """The skeleton's variable called ``name`` (any case); SkelcspError naming the
    closest one otherwise."""
    model = compiled.model
    by_lower = {v.lower(): v for v in model.variables}
    var = by_lower.get(name.lower())
    if var is None:
        const = " (an initial pose, not a variable)" if name in model.constants or \
            name.lower() in {c.lower() for c in model.constants} else ""
        raise SkelcspError(f"{name!r} is not a variable of the skeleton{const}: "
                           f"{did_you_mean(name, model.variables)}")
    return var


def render_frames(compiled, result, folder, *, size=DEFAULT_SIZE, legend: bool = False, seed: int = 0,
                  camera=None) -> RenderInfo:
    """Write one PNG per key moment of a feasible result into ``folder`` (created):
    ``000-initial.png``, then ``NNN-<ref>.png`` for the end of every motion in skeleton
    order, the robot solid, the pose reached labelled, the step as caption. Every frame
    has the same camera. With the result's trajectories, each frame also draws the
    motion that led to it -- a base's trace on the floor, the hand's trace in space --
    over the fainter traces of the motions before.
    """
    from skelcsp.backends.pybullet.studio import PALETTE, Canvas
    from skelcsp.schemas.geometry import Pose

    t0 = time.perf_counter()
    size = check_size(size)
    data = _as_dict(result)
    if data["status"] != "feasible":
        raise SkelcspError(f"the result is {data['status']}: there are no bound poses to show "
                           "(use --domain-view to see why)")
    poses = result_poses(compiled, data)
    frames = keyframes(compiled, poses)
    known = _configurations(data, poses)
    motions = {t.constraint: t for t in _trajectories(result, data)}
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SkelcspError(f"cannot create the frames folder {folder}: {exc.strerror}") from None
    info = RenderInfo(size=size)
    if not motions:
        info.notes.append("the result holds no trajectories: motions are not traced "
                          "(save it with `skelcsp check --json --trajectories FILE`)")
    import numpy as np

    with _studio(compiled, seed) as studio:
        traces = {label: _trace(studio, t) for label, t in motions.items()}
        states = [_state(studio, f, info.notes, known) for f in frames]
        pts = [trace for trace in traces.values() if len(trace)]
        for st in states:
            studio.show(st)
            pts.append(studio.bounds())
        studio.frame(*size, points=np.concatenate(pts), **_camera_args(camera))
        width = len(str(len(frames) - 1))
        pixels = {label: studio.pixels(trace) for label, trace in traces.items()}
        done: list[str] = []
        for k, (frame, st) in enumerate(zip(frames, states)):
            studio.show(st)
            shot = studio.snap()
            canvas = Canvas(shot.rgb, _scale(size))
            depth = studio.camera.distances(shot.depth)
            for label in done:
                _draw_trace(canvas, motions[label], pixels[label], depth, alpha=0.35)
            if frame.constraint in motions:
                _draw_trace(canvas, motions[frame.constraint], pixels[frame.constraint], depth)
                done.append(frame.constraint)
            # The pose first: a narrow picture cuts the caption's end, not its point.
            where = frame.text.rsplit(": ", 1)[0]
            canvas.caption(f"{k}/{len(frames) - 1}  " + (f"{', '.join(frame.refs)}  {where}" if k else frame.text))
            colour = PALETTE["ghosts"][0]
            for ref in frame.refs:
                pose = poses.get(ref)
                if not isinstance(pose, Pose):
                    continue
                z = pose.xyz[2]
                if compiled.model.constant_types.get(ref, getattr(compiled.model.variables.get(ref), "type", "")) == "base_pose":
                    z = _base_height(compiled, ref)
                px = studio.pixel((pose.xyz[0], pose.xyz[1], z))
                if px is not None:
                    canvas.label(px, ref, colour)
            if legend:
                _legend(studio, canvas, compiled.scene)
            name = "initial" if k == 0 else file_safe(frame.refs[0] if frame.refs else f"frame{k}")
            info.paths.append(write(canvas, folder / f"{k:0{max(3, width)}d}-{name}.png"))
            info.frames.append(frame.text)
    info.seconds = round(time.perf_counter() - t0, 3)
    return info


#: Height of a base's trace above the floor, m (on the floor it would fight the grid).
_FLOOR_TRACE_Z = 0.004


def _trace_point(studio, trajectory, q) -> tuple[float, float, float]:
    """Where a trajectory's trace is at state ``q``: a base's (x, y) on the floor, or an
    arm's end effector in space (forward kinematics)."""
    if trajectory.kind == "base":
        return (q[0], q[1], _FLOOR_TRACE_Z)
    return studio.hand_at(trajectory.robot, trajectory.hand, trajectory.base, q).xyz


def _trace(studio, trajectory):
    """The points a trajectory's trace passes through, one per waypoint, shape (n, 3)."""
    import numpy as np

    return np.array([_trace_point(studio, trajectory, q) for q in trajectory.waypoints], float)


def _draw_trace(canvas, trajectory, pixels, depth, alpha: float = 1.0) -> None:
    """A trace (its points' ``pixels`` with depths) as a line on the picture, hidden
    behind what the picture's camera ``depth`` shows nearer: bases in the first ghost
    colour, hands in the second."""
    from skelcsp.backends.pybullet.studio import PALETTE

    colour = PALETTE["ghosts"][0 if trajectory.kind == "base" else 1]
    canvas.polyline([p for p in pixels if p is not None], colour, width=2 * canvas.scale, alpha=alpha,
                    scene_depth=depth)


def render_animation(compiled, result, path, *, size=DEFAULT_SIZE, fps: float = 10.0, seed: int = 0,
                     camera=None, legend: bool = False) -> RenderInfo:
    """Write a looping GIF of a feasible result's whole plan, played from its
    trajectories in real time (``fps`` pictures per second of motion, and each motion's
    last state): the robot moving, held objects riding with their hands, the trace of
    the motion under way drawn as it goes. Every picture has the same camera.
    ``info.frames`` lists what each picture shows."""
    import numpy as np

    from skelcsp.backends.pybullet.studio import Canvas, State, write_gif

    t0 = time.perf_counter()
    size = check_size(size)
    if not (0.5 <= fps <= 50):
        raise SkelcspError(f"an animation takes 0.5 to 50 pictures per second, not {fps}")
    data = _as_dict(result)
    if data["status"] != "feasible":
        raise SkelcspError(f"the result is {data['status']}: there is no plan to animate")
    motions = _trajectories(result, data)
    if not motions:
        raise SkelcspError("the result holds no trajectories to animate: let `skelcsp render` solve, "
                           "or save the result with `skelcsp check --json --trajectories FILE`")
    info = RenderInfo(size=size)
    initial = _initial(compiled)

    def state(trajectory, q) -> State:
        robot = trajectory.robot
        st = State(bases={r: p for r, p in initial.bases.items()}, objects=dict(trajectory.world.objects))
        st.bases[robot] = trajectory.base_at(q)
        for (r, hand) in initial.hands:
            st.arms[(r, hand)] = studio.tuck(r, hand)
        for hand, q_arm in trajectory.arms_at(q).items():
            st.arms[(robot, hand)] = q_arm
        for h in trajectory.world.held:
            owner = _owner(compiled, h.hand)
            if owner is not None:
                st.held.append((owner, h.hand, h.obj, h.grasp))
        return st

    with _studio(compiled, seed) as studio:
        traces = [_trace(studio, t) for t in motions]
        # Pictures: every 1/fps s of each motion, and its last state.
        shots = []
        for i, t in enumerate(motions):
            times = list(np.arange(0.0, t.duration, 1.0 / fps)) + [t.duration]
            for at in times:
                k = min(int(np.searchsorted(t.times, at, side="right")) - 1, len(t.times) - 1)
                k = max(k, 0)
                if k + 1 < len(t.times) and t.times[k + 1] > t.times[k]:
                    f = (at - t.times[k]) / (t.times[k + 1] - t.times[k])
                    q = tuple(a + (b - a) * f for a, b in zip(t.waypoints[k], t.waypoints[k + 1]))
                else:
                    q = t.waypoints[k]
                shots.append((i, at, k, q))
        pts = [trace for trace in traces]
        for i, t in enumerate(motions):
            for q in (t.waypoints[0], t.waypoints[-1]):
                studio.show(state(t, q))
                pts.append(studio.bounds())
        studio.frame(*size, points=np.concatenate(pts), **_camera_args(camera))
        pixels = [studio.pixels(trace) for trace in traces]
        heads = [studio.pixels([_trace_point(studio, motions[i], q)])[0] for i, _, _, q in shots]
        pictures, durations = [], []
        for n, (i, at, k, q) in enumerate(shots):
            t = motions[i]
            studio.show(state(t, q))
            shot = studio.snap()
            canvas = Canvas(shot.rgb, _scale(size))
            depth = studio.camera.distances(shot.depth)
            _draw_trace(canvas, t, pixels[i], depth, alpha=0.35)
            _draw_trace(canvas, t, pixels[i][:k + 1] + [heads[n]], depth)
            elapsed = sum(m.duration for m in motions[:i]) + at
            canvas.caption(f"{elapsed:5.1f} s  step {t.step} {t.constraint.rsplit(' [', 1)[0]}")
            if legend:
                _legend(studio, canvas, compiled.scene)
            pictures.append(canvas.rgb)
            last = n + 1 == len(shots) or shots[n + 1][0] != i
            durations.append(1.0 / fps if not last else max(1.0 / fps, 0.5))
            info.frames.append(f"{elapsed:.2f} s: {t.constraint}")
        try:
            info.paths.append(write_gif(path, pictures, durations))
        except OSError as exc:
            raise SkelcspError(f"cannot write {path}: {exc.strerror or exc}") from None
    info.seconds = round(time.perf_counter() - t0, 3)
    return info


def write(canvas, path) -> Path:
    """Write a canvas as a PNG (atomically); SkelcspError when the file cannot be made."""
    from skelcsp.backends.pybullet.studio import write_png

    try:
        return write_png(path, canvas.rgb)
    except OSError as exc:
        raise SkelcspError(f"cannot write {path}: {exc.strerror or exc}") from None


def file_safe(name: str) -> str:
    """``name`` with every character but letters, digits, '-' and '_' turned into '_'."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)
