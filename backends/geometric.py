"""The predicates of the catalogue (the paper's Table 13) on top of simulator primitives.

:class:`GeometricBackend` implements every hook of :class:`skelcsp.backends.Backend` once,
against the small :class:`skelcsp.backends.simulator.Simulator` surface; a simulator
package subclasses it and names its simulator::

    class PyBulletBackend(GeometricBackend):
        name = "pybullet"
        simulator_class = PyBulletSimulator

Semantics, for a robot at base pose ``B`` and a hand pose ``H`` (world frame, the
end-effector convention of :mod:`skelcsp.schemas.robot`):

* reachable base pose -- at ``B`` with every arm tucked (carrying what ``world`` holds)
  the robot touches nothing, and the object's centre lies within ``reach_radius`` of
  the arm mount (or the base's ``reach_origin``, if given).
* placeable base pose -- the same while carrying, and the plane's usable area (its top
  minus the placement padding) comes within ``reach_radius`` of the mount.
* graspable hand pose -- the object is no wider across the fingers (the hand's y axis)
  than ``opening`` and lies between them; IK puts the hand at ``H`` moving only that
  hand's arm joints; then nothing collides, the open fingers included, not even with the
  object to be grasped.
* pre-grasp / retract -- ``H`` is the grasp (place) pose backed off along its approach
  axis: ``H = G * Pose((0, 0, -d))``, ``d > 0``; IK; nothing collides (for retract the
  object rests at its placement and counts as an obstacle).
* post-grasp / lower -- ``H`` is the grasp (place) pose raised in world z; IK; nothing
  collides while the object moves with the hand.
* placeable object pose -- the object rests on the plane's top, upright on a face,
  inside the edges, and touches no other object, obstacle or plane.
* placeable hand pose -- the grasp the hand holds puts the object exactly at the
  placement when the hand is at ``H``; IK; nothing collides while carrying.
* valid base path -- an SE(2) path, arms tucked, carrying what the robot holds.
* valid hand path -- a joint-space path at a fixed base between the IK configurations of
  the two hand poses (either may be :data:`TUCK`), carrying what ``world`` says the hand
  holds.

Collision semantics: a held object may touch its hand's ``gripper_links`` (the fingers
close on it); an object resting on a plane 1 mm above its top touches nothing. Pose checks
count contact (distance <= 0). Path planning keeps ``path_margin`` (1 cm) of clearance,
except for pairs already closer than that at the start or goal (fingers just above a
table at a grasp): those must only not touch. Every planned path is then re-checked
densely for contact.

Determinism: a query's verdict does not depend on earlier queries. Every check stages
the whole scene it reads (every robot's base and arms, every object). IK is a function of
the target alone: it descends from the description's ``ik_seeds`` (default: the tuck),
then from a fixed list of restart configurations drawn once from the backend seed (a
``random.Random`` seeded with a blake2b digest, never Python's salted ``hash()``), and
the simulator gets a per-query ``random.Random`` seeded from the backend seed and the
query's digest for anything random of its own. IK results are memoized per (robot,
hand, base, target), so pose and path checks share them. OMPL's randomness is
process-wide; see :mod:`skelcsp.backends._motion` for what that implies and what is
done about it.
"""

from __future__ import annotations

import inspect
import math
import random
from dataclasses import dataclass, fields
from typing import Iterable

import numpy as np

from skelcsp.backends import _motion as planning
from skelcsp.backends.protocol import TUCK, Held, Verdict, World
from skelcsp.schemas.errors import did_you_mean
from skelcsp.schemas.geometry import Pose
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Body, Plane, Scene

__all__ = ["GeometricBackend", "Options"]


@dataclass(frozen=True)
class Options:
    """Tunables of :class:`GeometricBackend`, given as keyword arguments."""

    ik_restarts: int = 10            # restarts after the descents from the IK seeds
    path_timeout: float = 1.0        # seconds per path query
    path_attempts: int = 3           # plans per query when the dense re-check fails
    path_margin: float = 0.01        # clearance kept while planning, m
    base_step: float = 0.04          # planning resolution of base paths, m
    base_dense_step: float = 0.01    # re-check resolution of base paths, m
    joint_step: float = 0.05         # planning resolution of arm paths, rad (L2)
    joint_dense_step: float = 0.02   # re-check resolution of arm paths, rad (max joint)
    relation_tolerance: float = 1e-4  # pose relations (backed off, lifted, consistent), m and rad
    rest_tolerance: float = 0.005    # how far above a plane a resting object may float, m
    path_budget: int | None = None   # counted planner budget per path query; accepted, not yet
                                     # counted by the planners (path_timeout bounds a query)


_MISSING = object()


def _accepts(fn, name: str) -> bool:
    try:
        return name in inspect.signature(fn).parameters
    except (TypeError, ValueError):  # a builtin without a signature
        return False


class GeometricBackend:
    """Every hook of the backend contract, on top of a simulator.

    Constructed as ``GeometricBackend(scene, robots, seed=0, **options)``; subclasses set
    :attr:`simulator_class` and :attr:`name`. Options are the fields of :class:`Options`.
    """

    name = "geometric"
    simulator_class: type | None = None

    def __init__(self, scene: Scene, robots: dict[str, RobotDescription], seed: int = 0, **opts):
        if self.simulator_class is None:
            raise TypeError(f"{type(self).__name__} sets no simulator_class")
        known = {f.name for f in fields(Options)}
        for key in opts:
            if key not in known:
                raise TypeError(f"unknown option {key!r} for backend {self.name!r}: {did_you_mean(key, known)}")
        missing = [r for r in scene.robots if r not in robots]
        if missing:
            raise ValueError(f"no robot description for {', '.join(missing)}")
        for r, desc in robots.items():
            for hname, h in desc.hands.items():
                for what, q in [("tuck", h.tuck)] + [("ik_seeds", s) for s in h.ik_seeds]:
                    if len(q) != len(h.arm_joints):
                        raise ValueError(f"robot {desc.name!r} hand {hname!r}: {what} has {len(q)} "
                                         f"values for {len(h.arm_joints)} arm joints")
        self.options = Options(**opts)
        self.scene = scene
        self.robots = robots
        self.seed = int(seed)
        self.sim = self.simulator_class()
        self.sim.load(scene, robots)
        self._closed = False
        self._ik_memo: dict[tuple, tuple | None] = {}
        self._restarts: dict[tuple, list[tuple]] = {}
        self._objects: dict[str, object] = {}
        self._bases: dict[str, Pose] = {}
        self._arms: dict[tuple[str, str], tuple] = {}
        self._initial = {r: Pose.from_xy_yaw(*rs.base) for r, rs in scene.robots.items()}
        self._robot_prefixes = tuple(f"{r}/" for r in scene.robots)
        # Optional simulator extensions, used when offered: IK without restarts (the
        # restarts are run here), collision queries without a robot's own pairs, and a
        # held object placed relative to the end effector.
        self._ik_takes_restarts = _accepts(self.sim.solve_ik, "restarts")
        self._skip_self = _accepts(self.sim.collisions, "self_collisions")
        self._fast_carry = callable(getattr(self.sim, "set_object_relative", None))
        planning.seed_process(self.seed)
        # The tucked end effector relative to the base, per hand: where a held object
        # rides during base moves.
        self._tuck_rel: dict[tuple[str, str], Pose] = {}
        origin = Pose()
        for r, desc in robots.items():
            self._stage(World(), r, origin)
            for hand in desc.hands:
                self._tuck_rel[(r, hand)] = self.sim.end_effector(r, hand)
        self._bounds = self._scene_bounds()

    # -- lifecycle ------------------------------------------------------------------------
    def close(self) -> None:
        """Release the simulator. Idempotent."""
        if not self._closed:
            self._closed = True
            self.sim.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- public helpers (tests, tools) ----------------------------------------------------
    def arm_ik(self, robot: str, hand: str, base: Pose, hand_pose: Pose | str):
        """The arm configuration the checks use for ``hand_pose`` at ``base`` (memoized,
        deterministic), the tuck configuration for :data:`TUCK`, or None."""
        if isinstance(hand_pose, str):
            return self._tuck(robot, hand)
        return self._ik(robot, hand, base, hand_pose)

    def hand_pose_at(self, robot: str, hand: str, base: Pose, q) -> Pose:
        """Forward kinematics: the end-effector pose for arm configuration ``q``."""
        self._set_base(robot, base)
        self._set_arm(robot, hand, tuple(q))
        return self.sim.end_effector(robot, hand)

    # -- staging --------------------------------------------------------------------------
    def _tuck(self, robot: str, hand: str) -> tuple:
        return tuple(self.robots[robot].hands[hand].tuck)

    def _restart_set(self, robot: str, hand: str, n: int) -> list[tuple]:
        """The random restart configurations, one fixed list per arm (drawn once from the
        backend seed): every target restarts from the same configurations, so nearby
        targets that need a restart land on the same branch, as with the seeds."""
        key = (robot, hand, n)
        found = self._restarts.get(key)
        if found is None:
            rng = random.Random(planning.stable_seed(self.seed, "ik-restarts", robot, hand))
            limits = self.sim.arm_limits(robot, hand)
            found = [tuple(rng.uniform(a, b) for a, b in limits) for _ in range(n)]
            self._restarts[key] = found
        return found

    def _seeds(self, robot: str, hand: str) -> list[tuple]:
        h = self.robots[robot].hands[hand]
        return [tuple(s) for s in h.ik_seeds] or [tuple(h.tuck)]

    def _set_base(self, robot: str, base: Pose) -> None:
        if self._bases.get(robot) != base:
            self.sim.set_base(robot, base)
            self._bases[robot] = base

    def _set_arm(self, robot: str, hand: str, q: tuple) -> None:
        if self._arms.get((robot, hand)) != q:
            self.sim.set_arm(robot, hand, q)
            self._arms[(robot, hand)] = q

    def _set_object(self, name: str, pose: Pose | None) -> None:
        if self._objects.get(name, _MISSING) != pose:
            self.sim.set_object_pose(name, pose)
            self._objects[name] = pose

    def _owner(self, hand: str, robot: str | None) -> str | None:
        if robot is not None and hand in self.robots[robot].hands:
            return robot
        return next((r for r, d in self.robots.items() if hand in d.hands), None)

    def _stage(self, world: World, robot: str | None, base: Pose | None,
               arms: dict[str, tuple] | None = None, objects: dict[str, Pose | None] | None = None,
               held: Iterable[Held] | None = None) -> list[tuple[Held, str]]:
        """Put the whole scene in the state a check reads; returns the attached held
        objects with the robot holding each.

        ``robot`` goes to ``base`` with ``arms`` (hand -> configuration; others tucked);
        every other robot stands at its initial pose, tucked. ``objects`` overrides the
        world's resting objects (None parks one); held objects (``held``, default the
        world's) ride with their hands; one held by an unknown hand is parked.
        """
        arms = arms or {}
        for r, desc in self.robots.items():
            self._set_base(r, base if r == robot else self._initial[r])
            for hand in desc.hands:
                q = arms.get(hand) if r == robot else None
                self._set_arm(r, hand, tuple(q) if q is not None else self._tuck(r, hand))
        held = tuple(world.held if held is None else held)
        poses = dict(world.objects)
        if objects:
            poses.update(objects)
        held_names = {h.obj for h in held}
        for name in self.scene.objects:
            if name not in held_names:
                self._set_object(name, poses.get(name))
        for name in poses:
            if name not in self.scene.objects:
                raise ValueError(f"world names unknown object {name!r}: {did_you_mean(name, self.scene.objects)}")
        attached = []
        for h in held:
            owner = self._owner(h.hand, robot)
            if owner is None:
                self._set_object(h.obj, None)
                continue
            self._set_object(h.obj, self.sim.end_effector(owner, h.hand) * h.grasp.inverse())
            attached.append((h, owner))
        return attached

    def _carry_ignore(self, attached: list[tuple[Held, str]]) -> frozenset:
        pairs = set()
        for h, owner in attached:
            for link in self.robots[owner].hands[h.hand].gripper_links:
                pairs.add(frozenset({h.obj, f"{owner}/{link}"}))
        return frozenset(pairs)

    # -- collision verdicts ---------------------------------------------------------------
    def _collisions(self, robot: str, attached, margin: float = 0.0, **extra) -> list[tuple[str, str]]:
        bodies = [robot] + [h.obj for h, _ in attached]
        return self.sim.collisions(bodies, margin=margin, ignore=self._carry_ignore(attached), **extra)

    def _describe(self, pairs, robot: str | None, held: Iterable[str] = ()) -> str:
        held = set(held)
        mine = f"{robot}/" if robot else None

        def rank(name):
            if mine and name.startswith(mine):
                return 0
            return 1 if name in held else 2

        a, b = sorted(pairs[0], key=rank)
        if b.startswith(mine or "\0") and a.startswith(mine or "\0"):
            text = f"{a} collides with {b} (self-collision)"
        elif a in held:
            text = f"held {a} collides with {b}"
        else:
            text = f"{a} collides with {b}"
        if len(pairs) > 1:
            text += f" (+{len(pairs) - 1} more)"
        return text

    def _clear(self, robot: str, attached, prefix: str = "") -> Verdict:
        pairs = self._collisions(robot, attached)
        if pairs:
            return Verdict.fail(prefix + self._describe(pairs, robot, [h.obj for h, _ in attached]))
        return Verdict.ok()

    # -- IK -------------------------------------------------------------------------------
    def _self_pairs(self, robot: str) -> list[tuple[str, str]]:
        mine = f"{robot}/"
        return [p for p in self.sim.collisions([robot])
                if p[0].startswith(mine) and p[1].startswith(mine)]

    def _ik(self, robot: str, hand: str, base: Pose, target: Pose):
        key = (robot, hand, base, target)
        if key in self._ik_memo:
            return self._ik_memo[key]
        self._set_base(robot, base)
        rng = random.Random(planning.stable_seed(self.seed, "ik", key))
        restarts = self.options.ik_restarts
        found = None
        # The restarts are run here, one descent per simulator call, so that a solution
        # whose arm hits its own body or base (useless whatever the world) counts as a
        # failed attempt and the next start is tried. The description's IK seeds come
        # first (a natural arm pose): nearby targets then tend to land on the same IK
        # branch, so the straight joint-space motion between them is usually valid.
        #
        # When no seed descends to a solution, every restart is run and the solution
        # nearest the first seed (in joint space) is kept rather than the first one found:
        # the first is an arbitrary IK branch, and two nearby targets (a grasp and its
        # pre-grasp) solved on different branches have no short joint-space motion
        # between them, so their path check would fail after the whole planning timeout.
        # The choice is a function of the target alone: deterministic, and independent
        # of earlier queries.
        seeds = self._seeds(robot, hand)
        if self._ik_takes_restarts:
            randoms, per_call = restarts, {"restarts": 0}
        else:  # a simulator that runs its own restarts
            randoms, per_call = 2, {}
        candidates = []
        restart_set = self._restart_set(robot, hand, randoms)
        for attempt in range(len(seeds) + randoms):
            seeded = attempt < len(seeds)
            start = seeds[attempt] if seeded else restart_set[attempt - len(seeds)]
            self.sim.set_arm(robot, hand, start)
            self._arms.pop((robot, hand), None)
            q = self.sim.solve_ik(robot, hand, target, rng, **per_call)
            if q is None:
                continue
            q = tuple(float(v) for v in q)
            self.sim.set_arm(robot, hand, q)
            if self._self_pairs(robot):
                continue
            if seeded:
                found = q
                break
            candidates.append(q)
        if found is None and candidates:
            ref = seeds[0]
            found = min(candidates, key=lambda c: sum((a - b) ** 2 for a, b in zip(c, ref)))
        self._arms.pop((robot, hand), None)
        self._ik_memo[key] = found
        return found

    def _ik_verdict(self, robot: str, hand: str, base: Pose, target: Pose):
        q = self._ik(robot, hand, base, target)
        if q is None:
            return None, Verdict.fail(f"no IK solution ({self.options.ik_restarts} restarts)")
        return q, None

    # -- pose relations -------------------------------------------------------------------
    @staticmethod
    def _angle(a: Pose, b: Pose) -> float:
        r = a.rotation().T @ b.rotation()
        s = np.linalg.norm([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / 2
        c = (np.trace(r) - 1) / 2
        return float(math.atan2(s, c))

    def _backed_off(self, ref: Pose, hand_pose: Pose, what: str) -> Verdict:
        tol = self.options.relation_tolerance
        rel = ref.inverse() * hand_pose
        x, y, z = rel.xyz
        ang = self._angle(ref, hand_pose)
        if ang > tol:
            return Verdict.fail(f"hand pose is turned {math.degrees(ang):.1f}° from the {what} pose")
        if math.hypot(x, y) > tol or z > -tol:
            return Verdict.fail(f"hand pose is not the {what} pose backed off along its approach "
                                f"(offset {x:+.3f} {y:+.3f} {z:+.3f} m in the hand frame)")
        return Verdict.ok()

    def _lifted(self, ref: Pose, hand_pose: Pose, what: str) -> Verdict:
        tol = self.options.relation_tolerance
        dx, dy, dz = np.subtract(hand_pose.xyz, ref.xyz)
        ang = self._angle(ref, hand_pose)
        if ang > tol:
            return Verdict.fail(f"hand pose is turned {math.degrees(ang):.1f}° from the {what} pose")
        if math.hypot(dx, dy) > tol or dz < tol:
            return Verdict.fail(f"hand pose is not the {what} pose lifted straight up "
                                f"(offset {dx:+.3f} {dy:+.3f} {dz:+.3f} m)")
        return Verdict.ok()

    def _held(self, world: World, hand: str, obj: str) -> tuple[Held | None, Verdict | None]:
        h = world.held_by(hand)
        if h is None:
            return None, Verdict.fail(f"{hand} holds nothing")
        if h.obj != obj:
            return None, Verdict.fail(f"{hand} holds {h.obj}, not {obj}")
        return h, None

    # -- object geometry ------------------------------------------------------------------
    def _body(self, obj: str) -> Body:
        try:
            return self.scene.objects[obj]
        except KeyError:
            raise ValueError(f"unknown object {obj!r}: {did_you_mean(obj, self.scene.objects)}") from None

    def _plane(self, plane: str) -> Plane:
        try:
            return self.scene.planes[plane]
        except KeyError:
            raise ValueError(f"unknown plane {plane!r}: {did_you_mean(plane, self.scene.planes)}") from None

    @staticmethod
    def _boundary(body: Body, pose: Pose) -> np.ndarray:
        """World points on the body's outline: box corners, cylinder rims."""
        if body.shape == "box":
            h = np.asarray(body.size) / 2
            local = np.array([[sx * h[0], sy * h[1], sz * h[2]]
                              for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        else:
            r, hh = body.size[0] / 2, body.size[1] / 2
            t = np.linspace(0, 2 * math.pi, 32, endpoint=False)
            rim = np.stack([r * np.cos(t), r * np.sin(t), np.zeros_like(t)], axis=1)
            local = np.vstack([rim + [0, 0, hh], rim - [0, 0, hh]])
        return local @ pose.rotation().T + np.asarray(pose.xyz)

    @staticmethod
    def _width_across(body: Body, pose: Pose, axis_world: np.ndarray) -> float:
        a = pose.rotation().T @ axis_world
        if body.shape == "box":
            return float(np.sum(np.abs(a) * np.asarray(body.size)))
        c = min(1.0, abs(float(a[2])))
        return body.size[0] * math.sqrt(1 - c * c) + body.size[1] * c

    @staticmethod
    def _between_fingers(body: Body, pose: Pose, hand_pose: Pose) -> bool:
        """Whether the fingers' closing line (the hand's y axis through its origin) meets
        the body: closing the fingers would then catch it."""
        r = pose.rotation()
        p = r.T @ (np.asarray(hand_pose.xyz) - np.asarray(pose.xyz))
        d = r.T @ hand_pose.rotation()[:, 1]
        if body.shape == "box":
            lo, hi = -math.inf, math.inf
            for i, h in enumerate(np.asarray(body.size) / 2):
                if abs(d[i]) < 1e-12:
                    if abs(p[i]) > h:
                        return False
                    continue
                t0, t1 = sorted(((-h - p[i]) / d[i], (h - p[i]) / d[i]))
                lo, hi = max(lo, t0), min(hi, t1)
            return lo <= hi
        rad, hh = body.size[0] / 2, body.size[1] / 2
        if abs(d[2]) < 1e-12:
            if abs(p[2]) > hh:
                return False
            t0, t1 = -10.0, 10.0
        else:
            t0, t1 = sorted(((-hh - p[2]) / d[2], (hh - p[2]) / d[2]))
        # Closest approach of the line's xy part to the axis, within [t0, t1].
        a = d[0] ** 2 + d[1] ** 2
        t = 0.0 if a < 1e-12 else -(p[0] * d[0] + p[1] * d[1]) / a
        t = min(max(t, t0), t1)
        return math.hypot(p[0] + t * d[0], p[1] + t * d[1]) <= rad

    # -- pose constraints -----------------------------------------------------------------
    def _mount(self, robot: str, base: Pose) -> np.ndarray:
        """World point that ``reach_radius`` is measured from: the base's
        ``reach_origin`` if it gives one (a URDF that is its own base mounts on the
        floor), else the arm mount."""
        b = self.robots[robot].base
        return np.asarray((base * Pose(b.reach_origin if b.reach_origin is not None else b.mount)).xyz)

    def reachable_base_pose(self, world: World, *, robot: str, obj: str, obj_pose: Pose, base: Pose) -> Verdict:
        """At ``base`` (arms tucked, carrying what it holds) the robot collides with
        nothing and ``obj``'s centre lies within ``reach_radius`` of the arm mount."""
        self._body(obj)
        radius = self.robots[robot].reach_radius
        dist = float(np.linalg.norm(np.asarray(obj_pose.xyz) - self._mount(robot, base)))
        if dist > radius:
            return Verdict.fail(f"{obj} not within reach ({dist:.2f} m > {radius:.2f} m)")
        attached = self._stage(world, robot, base, objects={obj: obj_pose})
        return self._clear(robot, attached)

    def placeable_base_pose(self, world: World, *, robot: str, obj: str, plane: str, base: Pose) -> Verdict:
        """At ``base`` (arms tucked, carrying what it holds) the robot collides with
        nothing and the plane's usable (padded) area comes within ``reach_radius`` of the
        arm mount, at the height the object's centre would have there."""
        body, p = self._body(obj), self._plane(plane)
        radius = self.robots[robot].reach_radius
        pad = self.scene.sampling.resolved("placement").padding
        mount = self._mount(robot, base)
        c, s = math.cos(p.yaw), math.sin(p.yaw)
        dx, dy = mount[0] - p.center[0], mount[1] - p.center[1]
        u, v = c * dx + s * dy, -s * dx + c * dy
        hu, hv = max(0.0, p.size[0] / 2 - pad), max(0.0, p.size[1] / 2 - pad)
        nu, nv = min(max(u, -hu), hu), min(max(v, -hv), hv)
        z = p.height + body.height / 2 + 0.001
        dist = math.sqrt((u - nu) ** 2 + (v - nv) ** 2 + (mount[2] - z) ** 2)
        if dist > radius:
            return Verdict.fail(f"{plane}'s usable area not within reach ({dist:.2f} m > {radius:.2f} m)")
        attached = self._stage(world, robot, base)
        return self._clear(robot, attached)

    def _reach_clear(self, world: World, robot: str, hand: str, base: Pose, hand_pose: Pose, *,
                     objects: dict[str, Pose | None] | None = None,
                     held: Iterable[Held] | None = None) -> Verdict:
        """IK puts the hand at ``hand_pose`` from ``base``, and that configuration, in the
        world as staged (``objects``, ``held``), collides with nothing: the common tail of
        every hand-pose predicate."""
        q, bad = self._ik_verdict(robot, hand, base, hand_pose)
        if bad is not None:
            return bad
        attached = self._stage(world, robot, base, {hand: q}, objects=objects, held=held)
        return self._clear(robot, attached)

    def graspable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                            base: Pose, hand_pose: Pose) -> Verdict:
        """The object fits the open gripper and lies between the fingers at
        ``hand_pose``; IK reaches it from ``base``; nothing collides (the target object
        included)."""
        body = self._body(obj)
        opening = self.robots[robot].hands[hand].opening
        width = self._width_across(body, obj_pose, hand_pose.rotation()[:, 1])
        if width > opening + 1e-9:
            return Verdict.fail(f"{obj} is {width:.3f} m wide across the fingers > opening {opening:.3f} m")
        if not self._between_fingers(body, obj_pose, hand_pose):
            return Verdict.fail(f"{obj} is not between the fingers at the hand pose")
        return self._reach_clear(world, robot, hand, base, hand_pose, objects={obj: obj_pose},
                                 held=[h for h in world.held if h.obj != obj])

    def pregraspable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                               base: Pose, grasp: Pose, hand_pose: Pose) -> Verdict:
        """``hand_pose`` is ``grasp`` backed off along the approach axis; IK reaches it
        from ``base``; nothing collides (the object rests at ``obj_pose``)."""
        self._body(obj)
        rel = self._backed_off(grasp, hand_pose, "grasp")
        if not rel:
            return rel
        return self._reach_clear(world, robot, hand, base, hand_pose, objects={obj: obj_pose},
                                 held=[h for h in world.held if h.obj != obj])

    def postgraspable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                                base: Pose, grasp: Pose, hand_pose: Pose) -> Verdict:
        """``hand_pose`` is ``grasp`` lifted straight up; IK reaches it from ``base``;
        nothing collides while the object moves with the hand."""
        self._body(obj)
        rel = self._lifted(grasp, hand_pose, "grasp")
        if not rel:
            return rel
        taken = Held(hand, obj, obj_pose.inverse() * grasp)
        held = [h for h in world.held if h.obj != obj and h.hand != hand] + [taken]
        return self._reach_clear(world, robot, hand, base, hand_pose, held=held)

    def placeable_object_pose(self, world: World, *, obj: str, plane: str, obj_pose: Pose) -> Verdict:
        """``obj`` at ``obj_pose`` rests upright on ``plane``'s top inside its edges and
        touches no other object, obstacle or plane (robots and held objects are not
        considered: where they are is not part of this query)."""
        body, p = self._body(obj), self._plane(plane)
        r = obj_pose.rotation()
        if body.shape == "box":
            upright = float(np.max(np.abs(r[2, :]))) > 1 - 1e-4
        else:
            az = abs(float(r[2, 2]))
            upright = az > 1 - 1e-4 or az < 1e-4
        if not upright:
            return Verdict.fail(f"{obj} is tilted: it would not rest on a face")
        pts = self._boundary(body, obj_pose)
        gap = float(pts[:, 2].min()) - p.height
        if gap < -self.options.relation_tolerance:
            return Verdict.fail(f"{obj} sinks {-gap:.3f} m into {plane}")
        if gap > self.options.rest_tolerance:
            return Verdict.fail(f"{obj} does not rest on {plane} (bottom {gap:.3f} m above its top)")
        c, s = math.cos(p.yaw), math.sin(p.yaw)
        dx, dy = pts[:, 0] - p.center[0], pts[:, 1] - p.center[1]
        u, v = c * dx + s * dy, -s * dx + c * dy
        over = max(float(np.max(np.abs(u))) - p.size[0] / 2, float(np.max(np.abs(v))) - p.size[1] / 2)
        if over > 0:
            return Verdict.fail(f"{obj} overhangs the edge of {plane} by {over:.3f} m")
        others = {name: world.object_pose(name) for name in self.scene.objects if name != obj}
        others[obj] = obj_pose
        for name, pose in others.items():
            self._set_object(name, pose)
        pairs = [pr for pr in self.sim.collisions([obj], ignore=frozenset({frozenset({obj, plane})}))
                 if not any(n.startswith(self._robot_prefixes) for n in pr)]
        if pairs:
            other = [n for n in pairs[0] if n != obj][0]
            more = f" (+{len(pairs) - 1} more)" if len(pairs) > 1 else ""
            return Verdict.fail(f"{obj} collides with {other}{more}")
        return Verdict.ok()

    def placeable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                            base: Pose, hand_pose: Pose) -> Verdict:
        """With the grasp ``world`` says ``hand`` holds ``obj`` by, the hand at
        ``hand_pose`` puts the object at ``obj_pose``; IK reaches it from ``base``;
        nothing collides while carrying."""
        self._body(obj)
        h, bad = self._held(world, hand, obj)
        if bad is not None:
            return bad
        put = hand_pose * h.grasp.inverse()
        off, ang = put.distance(obj_pose)[0], self._angle(put, obj_pose)
        tol = self.options.relation_tolerance
        if off > tol or ang > tol:
            return Verdict.fail(f"the grasp held puts {obj} {off:.3f} m / {math.degrees(ang):.1f}° "
                                f"away from the placement at this hand pose")
        return self._reach_clear(world, robot, hand, base, hand_pose)

    def lowerable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                            base: Pose, place: Pose, hand_pose: Pose) -> Verdict:
        """``hand_pose`` is the place pose ``place`` lifted straight up; IK reaches it
        from ``base``; nothing collides while carrying."""
        self._body(obj)
        rel = self._lifted(place, hand_pose, "place")
        if not rel:
            return rel
        h, bad = self._held(world, hand, obj)
        if bad is not None:
            return bad
        return self._reach_clear(world, robot, hand, base, hand_pose)

    def retractable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                              base: Pose, place: Pose, hand_pose: Pose) -> Verdict:
        """``hand_pose`` is the place pose backed off along the approach axis; IK
        reaches it from ``base``; nothing collides, with ``obj`` left at ``obj_pose``."""
        self._body(obj)
        rel = self._backed_off(place, hand_pose, "place")
        if not rel:
            return rel
        held = [h for h in world.held if h.obj != obj]
        return self._reach_clear(world, robot, hand, base, hand_pose, objects={obj: obj_pose}, held=held)

    # -- path constraints -----------------------------------------------------------------
    def _scene_bounds(self) -> tuple[float, float, float, float]:
        xs, ys = [], []
        for p in self.scene.planes.values():
            r = math.hypot(*p.size) / 2
            xs += [p.center[0] - r, p.center[0] + r]
            ys += [p.center[1] - r, p.center[1] + r]
        for name in list(self.scene.objects) + list(self.scene.obstacles):
            x, y, _ = self.scene.body_center(name)
            xs.append(x)
            ys.append(y)
        for pose in self._initial.values():
            xs.append(pose.xyz[0])
            ys.append(pose.xyz[1])
        return (min(xs), max(xs), min(ys), max(ys))

    def _path_validity(self, robot: str, place, attached, ends_ok: list[list], moving_self: bool = True):
        """Planning and dense validity functions for states that ``place(state)`` puts
        in the simulator, with the ``attached`` held objects riding along.

        Pairs within the margin at an end of the motion (``ends_ok``) are tolerated down
        to contact while planning: the motion has to start and end there anyway.
        ``moving_self=False`` says the robot's own pairs cannot change (a base move with
        tucked arms), which a simulator may use to skip them.
        """
        margin = self.options.path_margin
        tolerated = {p for pairs in ends_ok for p in pairs}
        extra = {} if moving_self or not self._skip_self else {"self_collisions": False}

        def dense(state) -> bool:
            place(state)
            return not self._collisions(robot, attached, **extra)

        def plan(state) -> bool:
            place(state)
            near = self._collisions(robot, attached, margin, **extra)
            if not near:
                return True
            if any(p not in tolerated for p in near):
                return False
            return not self._collisions(robot, attached, **extra)

        return plan, dense

    def _rider(self, robot: str, hand: str, rel: Pose):
        """A function moving a held object to where ``rel`` (object in the end-effector
        frame) puts it at the current arm configuration."""
        if self._fast_carry:
            sim = self.sim
            return lambda obj: sim.set_object_relative(obj, robot, hand, rel)

        def ride(obj):
            self.sim.set_object_pose(obj, self.sim.end_effector(robot, hand) * rel)
        return ride

    def valid_base_path(self, world: World, *, robot: str, start: Pose, goal: Pose) -> Verdict:
        """A collision-free SE(2) path of the base from ``start`` to ``goal``, arms
        tucked, carrying what the robot holds (OMPL RRT-Connect, dense re-check)."""
        opt = self.options
        ends = []
        attached = []
        for label, pose in (("start", start), ("goal", goal)):
            attached = self._stage(world, robot, pose)
            v = self._clear(robot, attached, f"{label} base pose: ")
            if not v:
                return v
            ends.append(self._collisions(robot, attached, opt.path_margin))
        mine = [(h, o) for h, o in attached if o == robot]
        # A held object rides with its (tucked) hand, which rides with the base.
        riders = [(h.obj, self._rider(robot, h.hand, h.grasp.inverse())) for h, _ in mine]
        self._objects.update({h.obj: _MISSING for h, _ in mine})   # moved below without the cache

        def place(state):
            half = state[2] / 2
            self._set_base(robot, Pose((state[0], state[1], 0.0), (0.0, 0.0, math.sin(half), math.cos(half))))
            for obj, ride in riders:
                ride(obj)

        plan_valid, dense_valid = self._path_validity(robot, place, mine, ends, moving_self=False)
        s = (start.xyz[0], start.xyz[1], start.yaw)
        g = (goal.xyz[0], goal.xyz[1], goal.yaw)
        x0, x1, y0, y1 = self._bounds
        pad = 1.5
        bounds = (min(x0, s[0], g[0]) - pad, max(x1, s[0], g[0]) + pad,
                  min(y0, s[1], g[1]) - pad, max(y1, s[1], g[1]) + pad)
        desc = self.robots[robot]
        radius = math.hypot(desc.base.size[0], desc.base.size[1]) / 2
        for h, _ in mine:
            t = self._tuck_rel[(robot, h.hand)].xyz
            radius = max(radius, math.hypot(t[0], t[1]) + 0.1)
        result = planning.plan_se2(plan_valid, s, g, bounds, timeout=opt.path_timeout,
                                   dense_valid=dense_valid, step=opt.base_step,
                                   dense_step=opt.base_dense_step, radius=radius,
                                   attempts=opt.path_attempts, shortcuts=self._base_vias(s, g))
        return Verdict.ok() if result.found else Verdict.fail(result.reason)

    @staticmethod
    def _base_vias(s, g) -> list[list[tuple]]:
        """One-waypoint detours for a base move, shortest first: points around the goal
        and the start (0.9 and 1.3 m away, 8 directions), reached with the goal's yaw.
        Going around a table to its far side is such a detour; when one is free the
        move needs no random numbers at all."""
        vias = []
        for cx, cy in ((g[0], g[1]), (s[0], s[1])):
            for r in (0.9, 1.3):
                for k in range(8):
                    a = k * math.pi / 4
                    vias.append((cx + r * math.cos(a), cy + r * math.sin(a), g[2]))

        def length(v):
            return math.hypot(v[0] - s[0], v[1] - s[1]) + math.hypot(g[0] - v[0], g[1] - v[1])

        return [[v] for v in sorted(vias, key=length)]

    def valid_hand_path(self, world: World, *, robot: str, hand: str, base: Pose,
                        start: Pose | str, goal: Pose | str) -> Verdict:
        """A collision-free joint-space path of ``hand``'s arm at ``base`` between the IK
        configurations of ``start`` and ``goal`` (either may be :data:`TUCK`), carrying
        what ``world`` says the hand holds (OMPL RRT-Connect, dense re-check)."""
        opt = self.options
        configs = []
        for label, pose in (("start", start), ("goal", goal)):
            if isinstance(pose, str):
                if pose != TUCK:
                    raise ValueError(f"hand pose {pose!r} is neither a Pose nor TUCK")
                configs.append(self._tuck(robot, hand))
                continue
            q = self._ik(robot, hand, base, pose)
            if q is None:
                return Verdict.fail(f"no IK solution for the {label} hand pose "
                                    f"({opt.ik_restarts} restarts)")
            configs.append(q)
        ends = []
        attached = []
        for label, q in zip(("start", "goal"), configs):
            attached = self._stage(world, robot, base, {hand: q})
            v = self._clear(robot, attached, f"{label} configuration: ")
            if not v:
                return v
            ends.append(self._collisions(robot, attached, opt.path_margin))
        if configs[0] == configs[1]:
            return Verdict.ok()
        # Only what this hand holds moves with the arm; other held objects stay put.
        riders = [(h.obj, self._rider(robot, hand, h.grasp.inverse()))
                  for h, o in attached if h.hand == hand and o == robot]
        for obj, _ in riders:
            self._objects[obj] = _MISSING    # moved below without the cache

        def place(q):
            self._set_arm(robot, hand, tuple(q))
            for obj, ride in riders:
                ride(obj)

        plan_valid, dense_valid = self._path_validity(robot, place, attached, ends)
        shortcuts = [[seed] for seed in self._seeds(robot, hand) if seed not in configs]
        # Joint-space detours: move the first k joints first, or the last ones first
        # (swing the folded arm round, then unfold; or unfold, then swing).
        a, b = configs
        for k in range(1, len(a)):
            shortcuts.append([tuple(b[:k]) + tuple(a[k:])])
            shortcuts.append([tuple(a[:k]) + tuple(b[k:])])
        if not isinstance(start, str) and not isinstance(goal, str):
            shortcuts.insert(0, lambda: self._cartesian(robot, hand, base, start, goal, configs))
        result = planning.plan_joints(plan_valid, configs[0], configs[1],
                                      self.sim.arm_limits(robot, hand), timeout=opt.path_timeout,
                                      dense_valid=dense_valid, step=opt.joint_step,
                                      dense_step=opt.joint_dense_step, attempts=opt.path_attempts,
                                      shortcuts=shortcuts)
        self._arms.pop((robot, hand), None)
        return Verdict.ok() if result.found else Verdict.fail(result.reason)

    def _cartesian(self, robot: str, hand: str, base: Pose, start: Pose, goal: Pose, configs):
        """Waypoints moving the hand along the straight line (and shortest rotation) from
        ``start`` to ``goal``, each solved by IK from the previous one; None when the
        line is long, leaves the IK branch or does not end at the goal's configuration.

        Pre-grasp, lift, lower and retract motions are such lines; the straight joint
        motion between their end configurations can sweep a finger into the object
        where the hand's straight line does not.
        """
        if not self._ik_takes_restarts:
            return None
        dist = float(np.linalg.norm(np.subtract(goal.xyz, start.xyz)))
        ang = self._angle(start, goal)
        if dist > 0.3 or ang > 0.5:
            return None
        n = max(2, math.ceil(max(dist / 0.01, ang / 0.05)))
        self._set_base(robot, base)
        self.sim.set_arm(robot, hand, configs[0])
        self._arms.pop((robot, hand), None)
        rng = random.Random(0)   # unused with restarts=0: each step is one descent
        qa = np.asarray(start.quat)
        qb = np.asarray(goal.quat)
        if float(np.dot(qa, qb)) < 0:
            qb = -qb
        waypoints = []
        previous = np.asarray(configs[0])
        for i in range(1, n):
            t = i / n
            xyz = tuple(np.asarray(start.xyz) * (1 - t) + np.asarray(goal.xyz) * t)
            target = Pose(xyz, tuple(_slerp(qa, qb, t)))
            q = self.sim.solve_ik(robot, hand, target, rng, restarts=0)
            if q is None or float(np.max(np.abs(np.asarray(q) - previous))) > 0.3:
                return None
            previous = np.asarray(q)
            waypoints.append(tuple(float(v) for v in q))
        if float(np.max(np.abs(previous - np.asarray(configs[1])))) > 0.3:
            return None
        return waypoints


def _slerp(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    dot = min(1.0, float(np.dot(a, b)))
    if dot > 0.9995:
        q = a + t * (b - a)
        return q / np.linalg.norm(q)
    theta = math.acos(dot)
    return (math.sin((1 - t) * theta) * a + math.sin(t * theta) * b) / math.sin(theta)
