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
* stackable object pose -- the same on another object's top, which must be flat (a box,
  a cylinder on an end; not a sphere) and take the whole footprint.
* placeable hand pose -- the grasp the hand holds puts the object exactly at the
  placement when the hand is at ``H``; IK; nothing collides while carrying.
* exchangeable object pose -- a held object's pose in the air, within reach of the
  base's arms, touching nothing (arms tucked).
* givable hand pose -- the giving hand at ``H`` holds the object there with its grasp,
  and the receiving hand (at its IK for its hand pose) has it between its open fingers;
  with both arms at their IK solutions nothing collides, the arms with each other
  included.
* valid base path -- an SE(2) path, arms tucked, carrying what the robot holds.
* valid hand path -- a joint-space path at a fixed base between the IK configurations of
  the two hand poses (either may be :data:`TUCK`), carrying what ``world`` says the hand
  holds; *beside* another hand: that hand's arm held at its IK for a pose, not tucked.

A path verdict that holds carries the path (the planner's waypoints) and the resolution
it was re-checked at; a hand-pose verdict carries the IK configuration it checked.

Collision semantics: a held object may touch its hand's ``gripper_links`` (the fingers
close on it); an object resting on a plane 1 mm above its top touches nothing. Pose checks
count contact (distance <= 0). Path planning keeps ``path_margin`` (1 cm) of clearance,
except for pairs already closer than that at the start or goal (fingers just above a
table at a grasp): those must only not touch. Every planned path is then re-checked
densely for contact.

Determinism: a query's verdict does not depend on earlier queries. Every check stages
the whole scene it reads (every robot's base and arms, every object;
:mod:`skelcsp.backends._staging`). IK (:mod:`skelcsp.backends._reach`) is a function of
the target alone: it descends from the description's ``ik_seeds`` (default: the tuck),
then from a fixed list of restart configurations drawn once from the backend seed (a
``random.Random`` seeded with a blake2b digest, never Python's salted ``hash()``), and
the simulator gets a per-query ``random.Random`` seeded from the backend seed and the
query's digest for anything random of its own. IK results are memoized per (robot,
hand, base, target), so pose and path checks share them. OMPL's randomness is
process-wide; see :mod:`skelcsp.backends._motion` for what that implies and what is
done about it.

The simulator's optional capabilities (:class:`~skelcsp.backends.simulator.Simulator`)
are read from its class: single-descent IK lets the restarts run here and straight hand
lines be offered to the planner; skipping self-collisions speeds up base moves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Iterable

import numpy as np

from skelcsp.backends import _motion as planning
from skelcsp.backends import _shapes as shapes
from skelcsp.backends._paths import base_vias, joint_detours, pose_detours, validity
from skelcsp.backends._reach import ArmIK, mount_point
from skelcsp.backends._staging import Attached, Staging
from skelcsp.backends.protocol import TUCK, Held, Proximity, Verdict, World
from skelcsp.backends.scene_model import scene_bounds
from skelcsp.backends.simulator import Config, Simulator
from skelcsp.schemas.errors import did_you_mean
from skelcsp.schemas.geometry import Pose, resting_height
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


class GeometricBackend:
    """Every hook of the backend contract, on top of a simulator.

    Constructed as ``GeometricBackend(scene, robots, seed=0, **options)``; subclasses set
    :attr:`simulator_class` (a :class:`~skelcsp.backends.simulator.Simulator`) and
    :attr:`name`. Options are the fields of :class:`Options`.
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
        if not isinstance(self.sim, Simulator):
            raise TypeError(f"{self.simulator_class.__name__} is not a skelcsp.backends.simulator.Simulator "
                            f"(subclass it to get the defaults of its optional parts)")
        self.sim.load(scene, robots)
        self._closed = False
        self._staging = Staging(self.sim, scene, robots)
        self._ik = ArmIK(self._staging, robots, self.seed, self.options.ik_restarts)
        self._robot_prefixes = tuple(f"{r}/" for r in scene.robots)
        planning.seed_process(self.seed)
        # The tucked end effector relative to the base, per hand: where a held object
        # rides during base moves.
        self._tuck_rel: dict[tuple[str, str], Pose] = {}
        origin = Pose()
        for r, desc in robots.items():
            self.stage(World(), r, origin)
            for hand in desc.hands:
                self._tuck_rel[(r, hand)] = self.sim.end_effector(r, hand)
        self._bounds = scene_bounds(scene, [self._staging.initial_base(r).xyz[:2] for r in scene.robots])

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
    def arm_ik(self, robot: str, hand: str, base: Pose, hand_pose: Pose | str) -> Config | None:
        """The arm configuration the checks use for ``hand_pose`` at ``base`` (memoized,
        deterministic), the tuck configuration for :data:`TUCK`, or None."""
        if isinstance(hand_pose, str):
            return self._staging.tuck(robot, hand)
        return self._ik.solve(robot, hand, base, hand_pose)

    @property
    def ik_memo(self) -> dict[tuple, Config | None]:
        """The IK memo, (robot, hand, base, target) -> configuration or None: a tool
        clears it to time a query cold, or fills it to ask with given configurations."""
        return self._ik.memo

    def hand_pose_at(self, robot: str, hand: str, base: Pose, q) -> Pose:
        """Forward kinematics: the end-effector pose for arm configuration ``q``."""
        self._staging.base(robot, base)
        self._staging.arm(robot, hand, tuple(q))
        return self.sim.end_effector(robot, hand)

    def proximity(self, world: World, *, robot: str, base: Pose, arms: dict[str, Config] | None = None,
                  horizon: float = 0.1) -> Proximity:
        """``robot`` at ``base`` with its arms at ``arms`` (hand -> joint values, others
        tucked) in ``world``, set directly (no IK, no planning): how near it and what it
        holds come to everything else, up to ``horizon`` m, and every contact with its
        depth. A held object may touch its hand's gripper links, as in the checks."""
        attached = self.stage(world, robot, base, arms)
        bodies = [robot] + [h.obj for h, _ in attached]
        return self.sim.proximity(bodies, horizon, self._carry_ignore(attached))

    def stage(self, world: World, robot: str | None, base: Pose | None,
              arms: dict[str, Config] | None = None, objects: dict[str, Pose | None] | None = None,
              held: Iterable[Held] | None = None) -> list[Attached]:
        """Put the whole scene into :attr:`sim` as a check reads it, for a tool that
        then asks the simulator directly; returns the held objects attached, each with
        the robot holding it.

        ``robot`` goes to ``base`` with ``arms`` (hand -> configuration; others tucked);
        every other robot stands at its initial pose, tucked. ``objects`` overrides the
        world's resting objects (None parks one); held objects (``held``, default the
        world's) ride with their hands.
        """
        return self._staging.stage(world, robot, base, arms, objects, held)

    # -- collision verdicts ---------------------------------------------------------------
    def _carry_ignore(self, attached: list[Attached]) -> frozenset:
        """Pairs a held object may touch: its hand's gripper links."""
        pairs = set()
        for h, owner in attached:
            for link in self.robots[owner].hands[h.hand].gripper_links:
                pairs.add(frozenset({h.obj, f"{owner}/{link}"}))
        return frozenset(pairs)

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

    # -- arguments ------------------------------------------------------------------------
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
    def _held(world: World, hand: str, obj: str) -> tuple[Held | None, Verdict | None]:
        h = world.held_by(hand)
        if h is None:
            return None, Verdict.fail(f"{hand} holds nothing")
        if h.obj != obj:
            return None, Verdict.fail(f"{hand} holds {h.obj}, not {obj}")
        return h, None

    def _holds_at(self, world: World, hand: str, obj: str, hand_pose: Pose, obj_pose: Pose,
                  where: str) -> Verdict:
        """``hand`` holds ``obj``, and with the grasp ``world`` says it holds it by, the
        hand at ``hand_pose`` has the object at ``obj_pose`` (the ``where``: the
        placement, the exchange pose)."""
        h, bad = self._held(world, hand, obj)
        if bad is not None:
            return bad
        off, ang = (hand_pose * h.grasp.inverse()).distance(obj_pose)
        tol = self.options.relation_tolerance
        if off > tol or ang > tol:
            return Verdict.fail(f"the grasp held puts {obj} {off:.3f} m / {math.degrees(ang):.1f}° "
                                f"away from the {where} at this hand pose")
        return Verdict.ok()

    def _fits_fingers(self, robot: str, hand: str, obj: str, obj_pose: Pose, hand_pose: Pose,
                      whose: str = "the") -> Verdict:
        """``obj`` at ``obj_pose`` is no wider than ``hand``'s opening across its fingers
        at ``hand_pose``, and lies between them (``whose`` names the fingers in reasons)."""
        body = self._body(obj)
        opening = self.robots[robot].hands[hand].opening
        width = shapes.width_across(body, obj_pose, hand_pose.rotation()[:, 1])
        if width > opening + 1e-9:
            return Verdict.fail(f"{obj} is {width:.3f} m wide across {whose} fingers > opening {opening:.3f} m")
        if not shapes.between_fingers(body, obj_pose, hand_pose):
            return Verdict.fail(f"{obj} is not between {whose} fingers at the hand pose")
        return Verdict.ok()

    # -- pose constraints -----------------------------------------------------------------
    def reachable_base_pose(self, world: World, *, robot: str, obj: str, obj_pose: Pose, base: Pose) -> Verdict:
        """At ``base`` (arms tucked, carrying what it holds) the robot collides with
        nothing and ``obj``'s centre lies within ``reach_radius`` of the arm mount."""
        self._body(obj)
        desc = self.robots[robot]
        dist = float(np.linalg.norm(np.asarray(obj_pose.xyz) - mount_point(desc, base)))
        if dist > desc.reach_radius:
            return Verdict.fail(f"{obj} not within reach ({dist:.2f} m > {desc.reach_radius:.2f} m)")
        attached = self.stage(world, robot, base, objects={obj: obj_pose})
        return self._clear(robot, attached)

    def placeable_base_pose(self, world: World, *, robot: str, obj: str, plane: str, base: Pose) -> Verdict:
        """At ``base`` (arms tucked, carrying what it holds) the robot collides with
        nothing and the plane's usable (padded) area comes within ``reach_radius`` of the
        arm mount, at the height the object's centre would have there."""
        body, p = self._body(obj), self._plane(plane)
        desc = self.robots[robot]
        pad = self.scene.sampling.resolved("placement").padding
        dist = shapes.plane_area_distance(mount_point(desc, base), p, pad, resting_height(p.height, body.height))
        if dist > desc.reach_radius:
            return Verdict.fail(f"{plane}'s usable area not within reach ({dist:.2f} m > {desc.reach_radius:.2f} m)")
        attached = self.stage(world, robot, base)
        return self._clear(robot, attached)

    def _reach_clear(self, world: World, robot: str, hand: str, base: Pose, hand_pose: Pose, *,
                     objects: dict[str, Pose | None] | None = None,
                     held: Iterable[Held] | None = None) -> Verdict:
        """IK puts the hand at ``hand_pose`` from ``base``, and that configuration, in the
        world as staged (``objects``, ``held``), collides with nothing: the common tail of
        every hand-pose predicate."""
        q = self._ik.solve(robot, hand, base, hand_pose)
        if q is None:
            return Verdict.fail(f"no IK solution ({self.options.ik_restarts} restarts)")
        attached = self.stage(world, robot, base, {hand: q}, objects=objects, held=held)
        clear = self._clear(robot, attached)
        return Verdict.ok(configuration=q) if clear else Verdict.fail(clear.reason, configuration=q)

    def graspable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                            base: Pose, hand_pose: Pose) -> Verdict:
        """The object fits the open gripper and lies between the fingers at
        ``hand_pose``; IK reaches it from ``base``; nothing collides (the target object
        included)."""
        fits = self._fits_fingers(robot, hand, obj, obj_pose, hand_pose)
        if not fits:
            return fits
        return self._reach_clear(world, robot, hand, base, hand_pose, objects={obj: obj_pose},
                                 held=[h for h in world.held if h.obj != obj])

    def pregraspable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                               base: Pose, grasp: Pose, hand_pose: Pose) -> Verdict:
        """``hand_pose`` is ``grasp`` backed off along the approach axis; IK reaches it
        from ``base``; nothing collides (the object rests at ``obj_pose``)."""
        self._body(obj)
        rel = shapes.backed_off(grasp, hand_pose, "grasp", self.options.relation_tolerance)
        if not rel:
            return rel
        return self._reach_clear(world, robot, hand, base, hand_pose, objects={obj: obj_pose},
                                 held=[h for h in world.held if h.obj != obj])

    def postgraspable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                                base: Pose, grasp: Pose, hand_pose: Pose) -> Verdict:
        """``hand_pose`` is ``grasp`` lifted straight up; IK reaches it from ``base``;
        nothing collides while the object moves with the hand."""
        self._body(obj)
        rel = shapes.lifted(grasp, hand_pose, "grasp", self.options.relation_tolerance)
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
        if not shapes.upright(body, obj_pose):
            return Verdict.fail(f"{obj} is tilted: it would not rest on a face")
        pts = shapes.boundary(body, obj_pose)
        rests = self._rests_on(obj, pts, p.height, plane)
        if not rests:
            return rests
        u, v = shapes.in_plane_frame(p, pts[:, 0], pts[:, 1])
        over = max(float(np.max(np.abs(u))) - p.size[0] / 2, float(np.max(np.abs(v))) - p.size[1] / 2)
        if over > 0:
            return Verdict.fail(f"{obj} overhangs the edge of {plane} by {over:.3f} m")
        return self._touches_only(world, obj, obj_pose, plane)

    def stackable_object_pose(self, world: World, *, obj: str, support: str, support_pose: Pose,
                              obj_pose: Pose) -> Verdict:
        """``obj`` at ``obj_pose`` rests upright on the flat top of ``support`` (at
        ``support_pose``), its whole footprint on that top, and touches no other object,
        obstacle or plane (robots and held objects are not considered, as for a plane)."""
        body, under = self._body(obj), self._body(support)
        if obj == support:
            return Verdict.fail(f"{obj} cannot rest on itself")
        top = shapes.flat_top(under, support_pose)
        if isinstance(top, str):
            return Verdict.fail(f"{obj} cannot rest on {support}: {top}")
        if not shapes.upright(body, obj_pose):
            return Verdict.fail(f"{obj} is tilted: it would not rest on a face")
        pts = shapes.boundary(body, obj_pose)
        bottom = pts[np.abs(pts[:, 2] - pts[:, 2].min()) < 1e-4, :2]
        spread, room = top.extent(bottom)
        if spread > room + 1e-9:
            return Verdict.fail(f"the top of {support} ({top.size_text()}) is too small for {obj} "
                                f"({2 * spread:.3f} m wide where the top has {2 * room:.3f} m)")
        over = top.overhang(bottom)
        if over > 1e-9:
            return Verdict.fail(f"{obj} overhangs the top of {support} by {over:.3f} m")
        rests = self._rests_on(obj, pts, top.z, support)
        if not rests:
            return rests
        return self._touches_only(world, obj, obj_pose, support, {support: support_pose})

    def _rests_on(self, obj: str, pts: np.ndarray, top: float, what: str) -> Verdict:
        """The lowest of ``obj``'s outline points ``pts`` lies on height ``top`` (of
        ``what``), neither sunk into it nor floating above the rest tolerance."""
        gap = float(pts[:, 2].min()) - top
        if gap < -self.options.relation_tolerance:
            return Verdict.fail(f"{obj} sinks {-gap:.3f} m into {what}")
        if gap > self.options.rest_tolerance:
            return Verdict.fail(f"{obj} does not rest on {what} (bottom {gap:.3f} m above its top)")
        return Verdict.ok()

    def _touches_only(self, world: World, obj: str, obj_pose: Pose, support: str,
                      objects: dict[str, Pose] | None = None) -> Verdict:
        """``obj`` at ``obj_pose``, every other object where ``world`` (then ``objects``)
        puts it, touches nothing but ``support``; robots are not considered."""
        others = {name: world.object_pose(name) for name in self.scene.objects if name != obj}
        others.update(objects or {})
        others[obj] = obj_pose
        for name, pose in others.items():
            self._staging.object(name, pose)
        pairs = [pr for pr in self.sim.collisions([obj], ignore=frozenset({frozenset({obj, support})}))
                 if not any(n.startswith(self._robot_prefixes) for n in pr)]
        return self._object_clear(obj, pairs)

    @staticmethod
    def _object_clear(obj: str, pairs: list[tuple[str, str]]) -> Verdict:
        """Holds when ``pairs`` (the collisions of ``obj``) is empty, else names the first."""
        if not pairs:
            return Verdict.ok()
        other = [n for n in pairs[0] if n != obj][0]
        more = f" (+{len(pairs) - 1} more)" if len(pairs) > 1 else ""
        return Verdict.fail(f"{obj} collides with {other}{more}")

    def placeable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                            base: Pose, hand_pose: Pose) -> Verdict:
        """With the grasp ``world`` says ``hand`` holds ``obj`` by, the hand at
        ``hand_pose`` puts the object at ``obj_pose``; IK reaches it from ``base``;
        nothing collides while carrying."""
        self._body(obj)
        held = self._holds_at(world, hand, obj, hand_pose, obj_pose, "placement")
        if not held:
            return held
        return self._reach_clear(world, robot, hand, base, hand_pose)

    def lowerable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                            base: Pose, place: Pose, hand_pose: Pose) -> Verdict:
        """``hand_pose`` is the place pose ``place`` lifted straight up; IK reaches it
        from ``base``; nothing collides while carrying."""
        self._body(obj)
        rel = shapes.lifted(place, hand_pose, "place", self.options.relation_tolerance)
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
        rel = shapes.backed_off(place, hand_pose, "place", self.options.relation_tolerance)
        if not rel:
            return rel
        held = [h for h in world.held if h.obj != obj]
        return self._reach_clear(world, robot, hand, base, hand_pose, objects={obj: obj_pose}, held=held)

    def exchangeable_object_pose(self, world: World, *, robot: str, obj: str, base: Pose,
                                 obj_pose: Pose) -> Verdict:
        """``obj``'s centre at ``obj_pose`` lies within ``reach_radius`` of the arm mount at
        ``base``, and ``obj`` there touches nothing (every arm tucked, nothing held)."""
        self._body(obj)
        desc = self.robots[robot]
        dist = float(np.linalg.norm(np.asarray(obj_pose.xyz) - mount_point(desc, base)))
        if dist > desc.reach_radius:
            return Verdict.fail(f"{obj} not within reach ({dist:.2f} m > {desc.reach_radius:.2f} m)")
        self.stage(world, robot, base, objects={obj: obj_pose}, held=[h for h in world.held if h.obj != obj])
        return self._object_clear(obj, self.sim.collisions([obj]))

    def givable_hand_pose(self, world: World, *, robot: str, hand: str, receiver: str, obj: str,
                          obj_pose: Pose, base: Pose, take: Pose, hand_pose: Pose) -> Verdict:
        """With the grasp ``world`` says ``hand`` holds ``obj`` by, the hand at
        ``hand_pose`` holds the object at ``obj_pose``; ``obj`` fits ``receiver``'s open
        fingers and lies between them at ``take``; IK reaches both hand poses from
        ``base``, and with both arms there nothing collides (the two arms included; only
        the giving hand's fingers touch ``obj``)."""
        self._body(obj)
        if receiver == hand:
            return Verdict.fail(f"{hand} cannot hand {obj} to itself")
        held = self._holds_at(world, hand, obj, hand_pose, obj_pose, "exchange pose")
        if not held:
            return held
        fits = self._fits_fingers(robot, receiver, obj, obj_pose, take, f"{receiver}'s")
        if not fits:
            return fits
        arms = {}
        for which, pose in ((hand, hand_pose), (receiver, take)):
            q = self._ik.solve(robot, which, base, pose)
            if q is None:
                return Verdict.fail(f"no IK solution for {which} ({self.options.ik_restarts} restarts)")
            arms[which] = q
        attached = self.stage(world, robot, base, arms)
        clear = self._clear(robot, attached)
        return Verdict.ok(configuration=arms[hand]) if clear else Verdict.fail(clear.reason, configuration=arms[hand])

    # -- path constraints -----------------------------------------------------------------
    def _validity(self, robot: str, place, attached, ends_ok, moving_self: bool = True):
        """The planner's validity functions for states ``place`` puts in the simulator,
        with the ``attached`` held objects riding along. ``moving_self=False`` says the
        robot's own pairs cannot change (a base move with tucked arms), which a simulator
        may use to skip them."""
        extra = {} if moving_self or not self.sim.skips_self_collisions else {"self_collisions": False}
        return validity(place, lambda margin: self._collisions(robot, attached, margin, **extra),
                        ends_ok, self.options.path_margin)

    def valid_base_path(self, world: World, *, robot: str, start: Pose, goal: Pose) -> Verdict:
        """A collision-free SE(2) path of the base from ``start`` to ``goal``, arms
        tucked, carrying what the robot holds (OMPL RRT-Connect, dense re-check)."""
        opt = self.options
        ends = []
        attached = []
        for label, pose in (("start", start), ("goal", goal)):
            attached = self.stage(world, robot, pose)
            v = self._clear(robot, attached, f"{label} base pose: ")
            if not v:
                return v
            ends.append(self._collisions(robot, attached, opt.path_margin))
        # A held object rides with its (tucked) hand, which rides with the base.
        mine = [(h, o) for h, o in attached if o == robot]
        riders = [(h.obj, h.hand, h.grasp.inverse()) for h, _ in mine]
        staging = self._staging

        def place(state):
            staging.base(robot, Pose.from_xy_yaw(state[0], state[1], state[2]))
            for obj, by, rel in riders:
                staging.ride(obj, robot, by, rel)

        plan_valid, dense_valid = self._validity(robot, place, mine, ends, moving_self=False)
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
                                   attempts=opt.path_attempts, shortcuts=base_vias(s, g))
        if not result.found:
            return Verdict.fail(result.reason)
        # The dense re-check steps at most base_dense_step in translation and that much
        # of the sweep radius's arc in yaw.
        step = opt.base_dense_step
        return Verdict.ok(path=result.path, resolution=(step, step, step / radius))

    def valid_hand_path(self, world: World, *, robot: str, hand: str, base: Pose,
                        start: Pose | str, goal: Pose | str) -> Verdict:
        """A collision-free joint-space path of ``hand``'s arm at ``base`` between the IK
        configurations of ``start`` and ``goal`` (either may be :data:`TUCK`), carrying
        what ``world`` says the hand holds (OMPL RRT-Connect, dense re-check)."""
        return self._hand_path(world, robot, hand, base, start, goal, {})

    def valid_hand_path_beside(self, world: World, *, robot: str, other: str, other_pose: Pose,
                               hand: str, base: Pose, start: Pose | str, goal: Pose | str) -> Verdict:
        """:meth:`valid_hand_path` with the ``other`` hand's arm at its IK configuration
        for ``other_pose`` (what it holds with it) instead of tucked."""
        if other == hand:
            return Verdict.fail(f"{hand} cannot stay put while it moves")
        q = self.arm_ik(robot, other, base, other_pose)
        if q is None:
            return Verdict.fail(f"no IK solution for {other} ({self.options.ik_restarts} restarts)")
        return self._hand_path(world, robot, hand, base, start, goal, {other: q})

    def _hand_path(self, world: World, robot: str, hand: str, base: Pose, start: Pose | str,
                   goal: Pose | str, fixed: dict[str, Config]) -> Verdict:
        """The path of ``hand``'s arm, the arms of ``fixed`` (hand -> configuration) held
        there and every other arm tucked."""
        opt = self.options
        configs = []
        for label, pose in (("start", start), ("goal", goal)):
            if isinstance(pose, str):
                if pose != TUCK:
                    raise ValueError(f"hand pose {pose!r} is neither a Pose nor TUCK")
                configs.append(self._staging.tuck(robot, hand))
                continue
            q = self._ik.solve(robot, hand, base, pose)
            if q is None:
                return Verdict.fail(f"no IK solution for the {label} hand pose "
                                    f"({opt.ik_restarts} restarts)")
            configs.append(q)
        ends = []
        attached = []
        for label, q in zip(("start", "goal"), configs):
            attached = self.stage(world, robot, base, {**fixed, hand: q})
            v = self._clear(robot, attached, f"{label} configuration: ")
            if not v:
                return v
            ends.append(self._collisions(robot, attached, opt.path_margin))
        resolution = (opt.joint_dense_step,) * len(configs[0])
        if configs[0] == configs[1]:
            return Verdict.ok(path=(configs[0],), resolution=resolution)
        # Only what this hand holds moves with the arm; other held objects stay put.
        riders = [(h.obj, h.grasp.inverse()) for h, o in attached if h.hand == hand and o == robot]
        staging = self._staging

        def place(q):
            staging.arm(robot, hand, tuple(q))
            for obj, rel in riders:
                staging.ride(obj, robot, hand, rel)

        plan_valid, dense_valid = self._validity(robot, place, attached, ends)
        seeds = self._ik.seeds(robot, hand)
        shortcuts = [[seed] for seed in seeds if seed not in configs]
        shortcuts += pose_detours(*configs, seeds)
        shortcuts += joint_detours(*configs)
        if not isinstance(start, str) and not isinstance(goal, str):
            shortcuts.insert(0, lambda: self._ik.cartesian(robot, hand, base, start, goal, configs))
        result = planning.plan_joints(plan_valid, configs[0], configs[1],
                                      self.sim.arm_limits(robot, hand), timeout=opt.path_timeout,
                                      dense_valid=dense_valid, step=opt.joint_step,
                                      dense_step=opt.joint_dense_step, attempts=opt.path_attempts,
                                      shortcuts=shortcuts)
        if not result.found:
            return Verdict.fail(result.reason)
        return Verdict.ok(path=result.path, resolution=resolution)
