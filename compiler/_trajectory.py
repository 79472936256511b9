"""Trajectories: the motions that proved a feasible skeleton's path constraints, kept and timed.

Every path hook that holds hands back the path it found (:class:`~skelcsp.backends.Verdict`
``path``), and the memo keeps it with the verdict. After a solve, :func:`build_trajectories`
reads the verdicts of the solution's path constraints back from the memo (nothing is
planned again) and turns each into a :class:`Trajectory`, in skeleton order:

* waypoints in configuration space -- a base's ``(x, y, yaw)`` with the arms tucked, or an
  arm's joint values at a fixed base -- where the straight line between consecutive
  waypoints is the motion. The planner's waypoints are kept, with states added along its
  segments so that no coordinate moves more than :data:`WAYPOINT_STEP` (m or rad) between
  two; the yaw is unwrapped (it may leave [-pi, pi)), so interpolating it linearly turns
  the way the planner did;
* timestamps: each segment takes as long as its slowest coordinate needs at full speed
  (:func:`timestamps`): the URDF's joint velocity limits for an arm, the description's
  ``max_speed`` and ``max_turn_rate`` for a base;
* the world pose of every held object at every waypoint, by the backend's forward
  kinematics, so that a consumer follows a carried object without a simulator.

The file format is docs/trajectories.md; :func:`trajectory_document` writes it and
:func:`read_trajectories` reads it back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from skelcsp.backends.protocol import Held, State, World
from skelcsp.backends.robot_files import resolve_urdf
from skelcsp.backends.robot_model import DEFAULT_JOINT_SPEED, joint_limits
from skelcsp.compiler._constraints import PredicateConstraint
from skelcsp.schemas.errors import Diagnostic, InputError, did_you_mean, shown
from skelcsp.schemas.geometry import Pose, wrap_angle
from skelcsp.schemas.load import Located, validate
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Scene

__all__ = ["Trajectory", "build_trajectories", "hand_configurations", "path_notes", "timestamps", "trajectory_document",
           "read_trajectories", "WAYPOINT_STEP", "FORMAT", "VERSION", "BASE_JOINTS", "TRAJECTORY_SCHEMA"]

#: The largest change of any coordinate between two consecutive waypoints, m or rad.
WAYPOINT_STEP = 0.05
#: The ``format`` and ``version`` of a trajectory file.
FORMAT, VERSION = "skelcsp-trajectories", 1
#: The coordinates of a base trajectory.
BASE_JOINTS = ("x", "y", "yaw")


@dataclass(frozen=True)
class Trajectory:
    """One path constraint's motion, as found by the backend (see the module docstring).

    ``kind`` is ``"base"`` (``joints`` are :data:`BASE_JOINTS`, the arms tucked) or
    ``"arm"`` (the hand's arm joints at the fixed ``base``); ``units`` say "m" or "rad"
    per coordinate, ``speeds`` the top speed of each (per second; a base's x and y share
    one, for the distance on the floor). ``times[i]`` is when ``waypoints[i]`` is
    reached, from 0 at the start of this motion. ``world`` is what rests where and what is held during the
    motion; ``held[i]`` maps each held object to its world pose at ``waypoints[i]``
    (empty when the backend offers no forward kinematics). ``resolution`` is what the
    backend says the path was checked at (per coordinate, None if it does not say).
    """

    constraint: str
    step: int                          # skeleton step, from 1
    action: str                        # the step as written
    robot: str
    hand: str | None
    kind: str
    joints: tuple[str, ...]
    units: tuple[str, ...]
    speeds: tuple[float, ...]
    waypoints: tuple[State, ...]
    times: tuple[float, ...]
    resolution: State | None
    base: Pose | None
    world: World
    held: tuple[dict, ...] = field(default=())

    @property
    def duration(self) -> float:
        """Seconds from the first waypoint to the last."""
        return self.times[-1] if self.times else 0.0

    def base_at(self, state: State) -> Pose:
        """The robot's base pose at a state of this trajectory."""
        return Pose.from_xy_yaw(state[0], state[1], state[2]) if self.kind == "base" else self.base

    def arms_at(self, state: State) -> dict[str, State]:
        """The arm configurations at a state (hand -> joint values; hands not named are tucked)."""
        return {self.hand: tuple(state)} if self.kind == "arm" else {}

    def to_dict(self) -> dict:
        """This trajectory as one entry of the file's ``trajectories`` (docs/trajectories.md)."""
        return {
            "constraint": self.constraint, "step": self.step, "action": self.action, "robot": self.robot,
            "hand": self.hand, "kind": self.kind, "joints": list(self.joints), "units": list(self.units),
            "speeds": list(self.speeds),
            "base": None if self.base is None else self.base.to_dict(),
            "resolution": None if self.resolution is None else list(self.resolution),
            "duration": round(self.duration, 6),
            "world": {"objects": {name: pose.to_dict() for name, pose in self.world.objects},
                      "held": [{"hand": h.hand, "object": h.obj, "grasp": h.grasp.to_dict()}
                               for h in self.world.held]},
            "waypoints": [{"t": round(t, 6), "q": list(q),
                           "held": {name: pose.to_dict() for name, pose in held.items()}}
                          for t, q, held in zip(self.times, self.waypoints, self.held or [{}] * len(self.times))],
        }

    @classmethod
    def from_dict(cls, data: dict) -> "Trajectory":
        """The inverse of :meth:`to_dict`; KeyError, TypeError or ValueError on a bad entry."""
        world = World(tuple((name, _pose(p)) for name, p in data["world"]["objects"].items()),
                      tuple(Held(h["hand"], h["object"], _pose(h["grasp"])) for h in data["world"]["held"]))
        points = data["waypoints"]
        joints = tuple(data["joints"])
        waypoints = tuple(_finite(p["q"]) for p in points)
        if not waypoints or any(len(q) != len(joints) for q in waypoints):
            raise ValueError(f"every waypoint needs {len(joints)} values, one per joint")
        if data["kind"] not in ("base", "arm"):
            raise ValueError(f"kind is base or arm, not {data['kind']!r}")
        if data["kind"] == "base" and len(joints) != len(BASE_JOINTS):
            raise ValueError(f"a base trajectory moves {', '.join(BASE_JOINTS)}, not {len(joints)} joints")
        if data["kind"] == "arm" and (not isinstance(data.get("hand"), str) or data.get("base") is None):
            raise ValueError("an arm trajectory names its hand and the base pose it moves at")
        if len(data["units"]) != len(joints) or len(data["speeds"]) != len(joints):
            raise ValueError(f"units and speeds need {len(joints)} entries, one per joint")
        return cls(str(data["constraint"]), int(data["step"]), str(data.get("action", "")), str(data["robot"]),
                   data.get("hand"), data["kind"], joints, tuple(data["units"]),
                   _finite(data["speeds"]), waypoints, _finite(p["t"] for p in points),
                   None if data.get("resolution") is None else _finite(data["resolution"]),
                   None if data.get("base") is None else _pose(data["base"]), world,
                   tuple({name: _pose(pose) for name, pose in p.get("held", {}).items()} for p in points))


def _pose(d: dict) -> Pose:
    xyz, quat = _finite(d["xyz"]), _finite(d["quat"])
    if len(xyz) != 3 or len(quat) != 4 or abs(math.hypot(*quat) - 1.0) > 1e-3:
        raise ValueError(f"a pose is xyz (3 numbers) and a unit quaternion (4), got {d!r:.80}")
    return Pose(xyz, quat)


def _finite(values) -> tuple[float, ...]:
    out = tuple(float(v) for v in values)
    if not all(math.isfinite(v) for v in out):
        raise ValueError(f"every number must be finite, got {list(out)}")
    return out


# -- building --------------------------------------------------------------------------
def _densify(path: tuple[State, ...], step: float) -> tuple[State, ...]:
    out = [tuple(path[0])]
    for a, b in zip(path, path[1:]):
        n = max(1, math.ceil(max((abs(y - x) for x, y in zip(a, b)), default=0.0) / step - 1e-9))
        out += [tuple(x + (y - x) * i / n for x, y in zip(a, b)) for i in range(1, n + 1)]
    return tuple(out)


def _unwrap_yaw(path: tuple[State, ...]) -> tuple[State, ...]:
    """Base states whose yaw changes the shorter way between neighbours, as the planner
    moves, written without the wrap so that linear interpolation follows it."""
    out = [tuple(path[0])]
    for s in path[1:]:
        yaw = out[-1][2] + wrap_angle(s[2] - out[-1][2])
        out.append((s[0], s[1], yaw))
    return tuple(out)


def timestamps(waypoints, speeds, base: tuple[float, float] | None = None) -> tuple[float, ...]:
    """When each waypoint is reached, from 0: a segment lasts as long as its slowest
    coordinate needs at full speed, ``max_i |dq_i| / speeds[i]``, stopping at every
    waypoint. For a base (``base = (max_speed, max_turn_rate)``) the coordinates are the
    distance on the floor and the yaw: ``max(|dxy| / max_speed, |dyaw| / max_turn_rate)``."""
    t = [0.0]
    for a, b in zip(waypoints, waypoints[1:]):
        if base is not None:
            dt = max(math.hypot(b[0] - a[0], b[1] - a[1]) / base[0], abs(b[2] - a[2]) / base[1])
        else:
            dt = max((abs(y - x) / v for x, y, v in zip(a, b, speeds)), default=0.0)
        t.append(t[-1] + dt)
    return tuple(t)


def _speeds(desc: RobotDescription, hand: str, cache: dict) -> tuple[tuple[str, ...], tuple[float, ...]]:
    """Units and velocity limits of a hand's arm joints, from the URDF."""
    key = (desc.name, hand)
    if key not in cache:
        try:
            limits = joint_limits(resolve_urdf(desc.urdf, desc.source)[0])
        except (OSError, ValueError):
            limits = {}
        joints = desc.hands[hand].arm_joints
        cache[key] = (tuple(limits[j].unit if j in limits else "rad" for j in joints),
                      tuple(limits[j].velocity if j in limits else DEFAULT_JOINT_SPEED for j in joints))
    return cache[key]


def _owner(robots: dict[str, RobotDescription], hand: str, robot: str | None) -> str | None:
    if robot is not None and hand in robots[robot].hands:
        return robot
    return next((r for r, d in robots.items() if hand in d.hands), None)


def _held_poses(backend, scene: Scene, robots, world: World, robot: str, base: Pose, arms: dict) -> dict:
    """Where every held object is with ``robot`` at ``base``, arms at ``arms``: its
    hand's end effector (forward kinematics) times the inverse grasp. Other robots stand
    at their initial poses, tucked, as in the checks."""
    out = {}
    for h in world.held:
        owner = _owner(robots, h.hand, robot)
        if owner is None:
            continue
        at = base if owner == robot else Pose.from_xy_yaw(*scene.robots[owner].base)
        q = arms.get(h.hand) if owner == robot else None
        q = q if q is not None else robots[owner].hands[h.hand].tuck
        out[h.obj] = backend.hand_pose_at(owner, h.hand, at, q) * h.grasp.inverse()
    return out


def _path_verdicts(compiled, solution: dict, memo):
    """Each path constraint of the solution, in skeleton order, with its constraint and
    the verdict ``memo`` holds for it, and whether that verdict kept a path."""
    model = compiled.model
    for spec in model.constraints:
        if spec.kind != "path":
            continue
        constraint = PredicateConstraint(spec, model, memo)
        verdict = constraint.known(solution)
        yield spec, constraint, verdict, verdict is not None and verdict.holds and bool(verdict.path)


def path_notes(compiled, solution: dict, memo) -> list[str]:
    """A note for each path constraint of the solution whose backend kept no path (one
    that returns no paths): what :func:`build_trajectories` notes, without building
    anything."""
    return [_no_path(spec) for spec, _, _, kept in _path_verdicts(compiled, solution, memo) if not kept]


def _no_path(spec) -> str:
    return f"{spec.label}: the backend kept no path"


def build_trajectories(compiled, solution: dict, memo, backend, *,
                       step: float = WAYPOINT_STEP) -> tuple[list[Trajectory], list[str]]:
    """The trajectories of a solution's path constraints in skeleton order, from the
    verdicts ``memo`` holds (nothing is asked of the backend but forward kinematics,
    ``hand_pose_at``, for held objects, when it offers it); and notes on the path
    constraints that have none (:func:`path_notes`)."""
    model = compiled.model
    catalogue = compiled.domain.catalogue.predicates
    # Looked up on the class: a backend answering every hook through __getattr__ offers
    # no forward kinematics.
    fk = backend if callable(getattr(type(backend), "hand_pose_at", None)) else None
    speeds: dict = {}
    out, notes = [], []
    for spec, constraint, verdict, kept in _path_verdicts(compiled, solution, memo):
        if not kept:
            notes.append(_no_path(spec))
            continue
        types = catalogue[spec.predicate].args
        args = constraint.arguments(solution)
        task = {types[k]: v for k, (kind, v) in spec.args.items() if kind == "task"}
        hand = spec.hand or task.get("hand")
        robot = task.get("robot") or _owner(model.robots, hand, None)
        desc = model.robots[robot]
        world = constraint.world(solution)
        arm = any(types[k] == "hand_pose" for k in spec.args)
        if arm:
            base = next(args[k] for k in spec.args if types[k] == "base_pose")
            joints = desc.hands[hand].arm_joints
            units, limits = _speeds(desc, hand, speeds)
            waypoints = _densify(verdict.path, step)
            times = timestamps(waypoints, limits)
        else:
            base, hand, joints, units = None, None, BASE_JOINTS, ("m", "m", "rad")
            limits = (desc.base.max_speed, desc.base.max_speed, desc.base.max_turn_rate)
            waypoints = _densify(_unwrap_yaw(verdict.path), step)
            times = timestamps(waypoints, (), (desc.base.max_speed, desc.base.max_turn_rate))
        trajectory = Trajectory(spec.label, spec.step + 1, str(model.steps[spec.step]), robot, hand,
                                "arm" if arm else "base", tuple(joints), units, limits, waypoints, times,
                                verdict.resolution, base, world)
        held = tuple({} for _ in waypoints)
        if fk is not None and world.held:
            held = tuple(_held_poses(fk, compiled.scene, model.robots, world, robot,
                                     trajectory.base_at(q), trajectory.arms_at(q)) for q in waypoints)
        out.append(replace(trajectory, held=held))
    return out, notes


def hand_configurations(compiled, solution: dict, memo) -> dict[str, dict]:
    """Per hand-pose variable, the arm joint values the IK chose for it, read from the
    verdicts ``memo`` holds: ``{"base": base pose reference, "joints": {name: value}}``.
    A variable no verdict carries a configuration for is left out."""
    model = compiled.model
    catalogue = compiled.domain.catalogue.predicates
    out = {}
    for spec in model.constraints:
        if spec.kind != "pose":
            continue
        entry = catalogue[spec.predicate]
        types = entry.args
        refs = {k: v for k, (kind, v) in spec.args.items() if kind == "ref"}
        # The configuration is the IK solution of the hand pose the predicate samples.
        hand_arg = entry.samples.arg if entry.samples is not None else None
        base_arg = next((k for k in refs if types[k] == "base_pose"), None)
        task = {types[k]: v for k, (kind, v) in spec.args.items() if kind == "task"}
        if spec.hand is not None:
            task["hand"] = spec.hand
        if hand_arg not in refs or types[hand_arg] != "hand_pose" or base_arg is None or "hand" not in task:
            continue
        var = refs[hand_arg]
        if var in out or var not in model.variables:
            continue
        verdict = PredicateConstraint(spec, model, memo).known(solution)
        if verdict is None or verdict.configuration is None:
            continue
        robot = task.get("robot") or _owner(model.robots, task["hand"], None)
        names = model.robots[robot].hands[task["hand"]].arm_joints
        out[var] = {"base": refs[base_arg], "joints": dict(zip(names, verdict.configuration))}
    return out


# -- the file ----------------------------------------------------------------------------
def trajectory_document(scene: Scene, trajectories: list[Trajectory], *, backend: str, seed: int,
                        notes: list[str] = ()) -> dict:
    """The trajectory file (docs/trajectories.md): the scene, who planned, and every
    trajectory in skeleton order with the plan's total duration."""
    return {"format": FORMAT, "version": VERSION, "backend": backend, "seed": seed,
            "duration": round(sum(t.duration for t in trajectories), 6), "notes": list(notes),
            "scene": scene.model_dump(mode="json", exclude_none=True),
            "trajectories": [t.to_dict() for t in trajectories]}


def read_trajectories(data, name: str = "<trajectories>") -> tuple[dict, Scene, list[Trajectory]]:
    """A trajectory file's content (or a ``check --json`` result that holds one, under
    ``trajectories``) checked and read: the document, its scene and its trajectories.
    InputError naming the file and the field when it is not one."""
    hint = "give the file `skelcsp check --trajectories FILE` wrote"
    if isinstance(data, dict) and isinstance(data.get("trajectories"), dict):
        data = data["trajectories"]
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputError([Diagnostic(name, None, None, "format", f"not a {FORMAT} file", hint)])
    if data.get("version") != VERSION:
        raise InputError([Diagnostic(name, None, None, "version",
                                     f"version {data.get('version')!r}; this skelcsp reads version {VERSION}", hint)])
    for key, kind in (("backend", str), ("seed", int)):
        value = data.get(key)
        if value is not None and (not isinstance(value, kind) or isinstance(value, bool)):
            raise InputError([Diagnostic(name, None, None, key, f"expected {'a name' if kind is str else 'an integer'}"
                                         f", got {shown(value)}", hint)])
    if not isinstance(data.get("scene"), dict):
        raise InputError([Diagnostic(name, None, None, "scene", "expected the scene the plan was checked in",
                                     hint)])
    try:
        scene = validate(Scene, Located(data["scene"], name, {}))
    except InputError as exc:   # each field of the scene named, as in a scene file
        raise InputError([Diagnostic(name, None, None, f"scene.{p.field}".rstrip("."), p.message, p.hint or hint)
                          for p in exc.problems]) from None
    trajectories = []
    for i, entry in enumerate(data.get("trajectories") or []):
        try:
            trajectories.append(Trajectory.from_dict(entry))
        except (KeyError, TypeError, ValueError, AttributeError, OverflowError) as exc:   # 1e400 as an int
            raise InputError([Diagnostic(name, None, None, f"trajectories[{i}]", f"not a trajectory: {exc}",
                                         hint)]) from None
    problems = _names_problems(trajectories, scene, name, hint)
    if problems:
        raise InputError(problems)
    return data, scene, trajectories


def _names_problems(trajectories: list[Trajectory], scene: Scene, name: str, hint: str) -> list[Diagnostic]:
    """Every robot, hand and object a trajectory names is one of its scene's."""
    from skelcsp.compiler._robots import load_robots

    robots = load_robots(scene)
    problems = []
    for i, t in enumerate(trajectories):
        def bad(message, choices):
            problems.append(Diagnostic(name, None, None, f"trajectories[{i}]", message,
                                       did_you_mean(message.rsplit(" ", 1)[-1].strip("'"), choices)))
        # A name that is not a string (a list, say) is no name: it cannot even be looked up.
        if not _named(t.robot, robots):
            bad(f"no robot {shown(t.robot)}", robots)
            continue
        hands = robots[t.robot].hands
        for obj in [o for o, _ in t.world.objects] + [h.obj for h in t.world.held] + \
                [o for held in (t.held or ()) for o in held]:
            if not _named(obj, scene.objects):
                bad(f"no object {shown(obj)}", scene.objects)
        for hand in [h.hand for h in t.world.held] + ([t.hand] if t.kind == "arm" else []):
            if not _named(hand, hands):
                bad(f"no hand {shown(hand)}", hands)
    return problems


def _named(value, names) -> bool:
    return isinstance(value, str) and value in names


_POSE = {"type": "object", "required": ["xyz", "quat"], "additionalProperties": False,
         "description": "A world pose: position (m) and unit quaternion (x, y, z, w)",
         "properties": {"xyz": {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3},
                        "quat": {"type": "array", "items": {"type": "number"}, "minItems": 4, "maxItems": 4}}}
_NUMBERS = {"type": "array", "items": {"type": "number"}}

#: The JSON Schema of a trajectory file (``skelcsp schema`` writes it as
#: ``trajectories.schema.json``; docs/trajectories.md explains every field).
TRAJECTORY_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "Trajectories",
    "description": "The motion of every path constraint of a feasible skeleton, in skeleton order, timed",
    "type": "object",
    "required": ["format", "version", "backend", "seed", "duration", "scene", "trajectories"],
    "properties": {
        "format": {"const": FORMAT},
        "version": {"const": VERSION},
        "backend": {"type": "string", "description": "The backend that planned the motions"},
        "seed": {"type": "integer"},
        "duration": {"type": "number", "minimum": 0, "description": "Seconds of motion, all trajectories"},
        "notes": {"type": "array", "items": {"type": "string"},
                  "description": "Path constraints the backend kept no path for"},
        "scene": {"type": "object", "description": "The scene the robot moves in (a scene file's content)"},
        "trajectories": {"type": "array", "items": {"$ref": "#/$defs/trajectory"}},
    },
    "$defs": {
        "pose": _POSE,
        "trajectory": {
            "type": "object",
            "required": ["constraint", "step", "robot", "hand", "kind", "joints", "units", "speeds", "base",
                         "resolution", "duration", "world", "waypoints"],
            "additionalProperties": False,
            "properties": {
                "constraint": {"type": "string", "description": "The path constraint's label"},
                "step": {"type": "integer", "minimum": 1, "description": "Skeleton step, from 1"},
                "action": {"type": "string", "description": "The step as written"},
                "robot": {"type": "string"},
                "hand": {"type": ["string", "null"], "description": "The arm's hand; null for a base motion"},
                "kind": {"enum": ["base", "arm"]},
                "joints": {"type": "array", "items": {"type": "string"},
                           "description": "Coordinate names: x, y, yaw for a base; the arm's joints"},
                "units": {"type": "array", "items": {"enum": ["m", "rad"]}},
                "speeds": {"type": "array", "items": {"type": "number", "exclusiveMinimum": 0},
                           "description": "Top speed per coordinate (unit per second) the timestamps use; "
                                          "a base's x and y share one, for the distance on the floor"},
                "base": {"oneOf": [{"$ref": "#/$defs/pose"}, {"type": "null"}],
                         "description": "An arm motion's fixed base pose; null for a base motion"},
                "resolution": {"oneOf": [_NUMBERS, {"type": "null"}],
                               "description": "Per coordinate: the largest step at which the backend "
                                              "checked the motion"},
                "duration": {"type": "number", "minimum": 0},
                "world": {
                    "type": "object", "required": ["objects", "held"], "additionalProperties": False,
                    "properties": {
                        "objects": {"type": "object", "additionalProperties": {"$ref": "#/$defs/pose"},
                                    "description": "Objects resting during the motion"},
                        "held": {"type": "array", "items": {
                            "type": "object", "required": ["hand", "object", "grasp"], "additionalProperties": False,
                            "properties": {"hand": {"type": "string"}, "object": {"type": "string"},
                                           "grasp": {"$ref": "#/$defs/pose",
                                                     "description": "The hand's pose in the object's frame"}}}},
                    }},
                "waypoints": {"type": "array", "minItems": 1, "items": {
                    "type": "object", "required": ["t", "q"], "additionalProperties": False,
                    "properties": {
                        "t": {"type": "number", "minimum": 0, "description": "Seconds from the motion's start"},
                        "q": _NUMBERS,
                        "held": {"type": "object", "additionalProperties": {"$ref": "#/$defs/pose"},
                                 "description": "World pose of each held object at this waypoint"}}}},
            },
        },
    },
}
