"""The predicates of the catalogue (the paper's Table 13) on top of simulator primitives.

:class:`GeometricBackend` implements every hook of :class:`skelcsp.backends.Backend` once,
against the small :class:`skelcsp.backends.simulator.Simulator` surface; a simulator
package subclasses it and names its simulator::

    class PyBulletBackend(GeometricBackend):
        name = "pybullet"
        simulator_class = PyBulletSimulator

Semantics, for a robot at base pose ``B`` and a hand pose ``H`` (world frame, the
end-effector convention of :mod:`skelcsp.schemas.robot`):

* reachable base pose -- at ``B`` with every arm in its travel configuration (carrying
  what ``world`` holds) the robot keeps ``base_clearance`` from everything, and the
  object's centre lies within a hand's kinematic reach (:meth:`ArmIK.reach
  <skelcsp.backends._reach.ArmIK.reach>`, plus how far a grasp point may lie from the
  centre) of the arm mount (or the base's ``reach_origin``, if given).
* placeable base pose -- the same while carrying, and the plane's usable area (its top
  minus the placement padding) comes within the holding hand's reach of the mount.
* upright carry -- the hand holding the object by the grasp has a travel configuration
  keeping it within its ``tilt`` of upright (:mod:`skelcsp.backends._carry`).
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
* valid base path -- an SE(2) path keeping ``base_clearance``, arms in their travel
  configuration, carrying what the robot holds; over a floor map of the world state
  (:mod:`skelcsp.backends._floor`), which also proves "not connected at its resolution".
* valid hand path -- a joint-space path at a fixed base between the IK configurations of
  the two hand poses (either may be :data:`TUCK`: the travel configuration), carrying
  what ``world`` says the hand holds within its tilt bound; *beside* another hand: that
  hand's arm held at its IK for a pose.

A path verdict that holds carries the path (the planner's waypoints) and the resolution
it was re-checked at; a hand-pose verdict carries the IK configuration it checked.

Collision semantics: a held object may touch its hand's ``gripper_links`` (the fingers
close on it); an object resting on a plane 1 mm above its top touches nothing. Pose checks
count contact (distance <= 0), base poses ``base_clearance`` (3 cm) from everything around
the robot. Arm path planning keeps ``path_margin`` (1 cm) of clearance, base path
planning ``base_clearance``, except for pairs already closer than that at the start or
goal (fingers just above a table at a grasp): those must only not touch. Every planned
path is then re-checked densely: arm paths for contact, base paths for half the base
clearance. Planners are stopped by counts (``path_budget`` states), never by the clock.

Determinism: a query's verdict does not depend on earlier queries. Every check stages
the whole scene it reads (every robot's base and arms, every object;
:mod:`skelcsp.backends._staging`). IK (:mod:`skelcsp.backends._reach`) is a function of
the target alone: it descends from the description's ``ik_seeds`` (default: the tuck),
then from a fixed list of restart configurations drawn once from the backend seed (a
``random.Random`` seeded with a blake2b digest, never Python's salted ``hash()``), and
the simulator gets a per-query ``random.Random`` seeded from the backend seed and the
query's digest for anything random of its own. IK results are memoized per (robot,
hand, base, target), so pose and path checks share them. Each OMPL solve is seeded from
the backend seed and its query (:mod:`skelcsp.backends._motion`), so a path verdict does
not depend on what was planned before it.

The simulator's optional capabilities (:class:`~skelcsp.backends.simulator.Simulator`)
are read from its class: single-descent IK lets the restarts run here and straight hand
lines be offered to the planner; skipping self-collisions speeds up base moves.
"""

from __future__ import annotations

import functools
import math
from collections import OrderedDict
from dataclasses import dataclass, fields
from typing import Iterable

import numpy as np

from skelcsp.backends import _motion as planning
from skelcsp.backends import _shapes as shapes
from skelcsp.backends._carry import Carry
from skelcsp.backends._floor import FloorMap, box_outline
from skelcsp.backends._paths import base_vias, box_outlines, joint_detours, pose_detours, scene_outlines, validity
from skelcsp.backends._reach import ArmIK, mount_point, robot_digest
from skelcsp.backends._staging import Attached, Staging
from skelcsp.backends.protocol import TUCK, Held, Proximity, Verdict, World
from skelcsp.backends.scene_model import scene_bounds
from skelcsp.backends.simulator import Config, Simulator
from skelcsp.schemas.errors import did_you_mean
from skelcsp.schemas.geometry import Pose, resting_height, wrap_angle
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Body, Plane, Scene

__all__ = ["GeometricBackend", "Options"]

# Floor maps kept per backend (one per robot and world state asked), least recently used
# dropped first: a map holds a few MB.
_FLOOR_MAPS_KEPT = 16
#: How many times the path budget an arm path carrying an object upright gets. Most of
#: the states RRT-Connect samples tilt the object too far; that test (forward kinematics)
#: runs before the collision query and costs a fraction of it, and on the built-in
#: example a budget of 10,000 found a carrying path that exists in 1 of 2 seeds, 40,000 in both.
CARRY_BUDGET_FACTOR = 4


@dataclass(frozen=True)
class Options:
    """Tunables of :class:`GeometricBackend`, given as keyword arguments."""

    ik_restarts: int = 10            # restarts after the descents from the IK seeds
    path_budget: int = 10000         # states OMPL may check per path query (counted, not timed)
    path_attempts: int = 3           # plans per query when the dense re-check fails
    path_margin: float = 0.01        # clearance kept while planning arm paths, m
    base_clearance: float = 0.03     # clearance of base poses and base paths from obstacles, m
    floor_resolution: float = 0.05   # floor map lattice step, m
    floor_headings: int = 16         # floor map headings (yaw steps of 360/16 degrees)
    base_step: float = 0.04          # planning resolution of base paths, m
    base_dense_step: float = 0.01    # re-check resolution of base paths, m
    joint_step: float = 0.05         # planning resolution of arm paths, rad (L2)
    joint_dense_step: float = 0.02   # re-check resolution of arm paths, rad (max joint)
    joint_range: float = 1.5         # RRT-Connect's longest edge in arm paths, rad (L2)
    relation_tolerance: float = 1e-4  # pose relations (backed off, lifted, consistent), m and rad
    rest_tolerance: float = 0.005    # how far above a plane a resting object may float, m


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
        # The tucked end effector relative to the base, per hand: where a held object
        # rides during base moves.
        self._tuck_rel: dict[tuple[str, str], Pose] = {}
        origin = Pose()
        for r, desc in robots.items():
            self.stage(World(), r, origin)
            for hand in desc.hands:
                self._tuck_rel[(r, hand)] = self.sim.end_effector(r, hand)
        self._bounds = scene_bounds(scene, [self._staging.initial_base(r).xyz[:2] for r in scene.robots])
        self._floor_maps: OrderedDict[tuple, FloorMap] = OrderedDict()
        self._digests: dict[tuple[str, str], str] = {}
        self._carry = Carry(self._ik, robots, self._tuck_rel, self._carry_fit, self._carry_context)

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

    def travel_arm(self, world: World, robot: str, hand: str) -> Config | None:
        """The configuration :data:`TUCK` means for ``hand`` in ``world``: its tuck, or
        while it holds an object the carry configuration of its grasp
        (:mod:`skelcsp.backends._carry`); None when no carry configuration keeps the
        object within its tilt bound."""
        h = world.held_by(hand)
        if h is None or self._staging.owner(hand, robot) != robot:
            return self._staging.tuck(robot, hand)
        return self._carry.config(robot, hand, h.obj, h.grasp, self._tilt(h.obj))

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

    def _clear_base(self, robot: str, attached) -> Verdict:
        """The robot as staged touches nothing and keeps ``base_clearance`` from
        everything around it (what it holds and its own links are checked for contact)."""
        v = self._clear(robot, attached)
        if not v:
            return v
        c = self.options.base_clearance
        near = self._base_collisions(robot, [(h, o) for h, o in attached if o == robot], c)
        if near:
            text = self._describe(near, robot, [h.obj for h, _ in attached]).replace(" collides with ", " is within ")
            a, _, b = text.partition(" is within ")
            return Verdict.fail(f"{a} is closer than {c:g} m to {b} (base clearance)")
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

    # -- travel configurations ------------------------------------------------------------
    def _travel(self, robot: str, held: Iterable[Held], skip: str | None = None) -> tuple[dict[str, Config], Verdict | None]:
        """The travel configuration of each hand of ``robot`` holding something in
        ``held`` (but ``skip``), or why one has none (:mod:`skelcsp.backends._carry`)."""
        arms: dict[str, Config] = {}
        for h in held:
            if h.hand == skip or self._staging.owner(h.hand, robot) != robot:
                continue
            bound = self._tilt(h.obj)
            q = self._carry.config(robot, h.hand, h.obj, h.grasp, bound)
            if q is None:
                return arms, Verdict.fail(_no_carry(h.obj, bound))
            arms[h.hand] = q
        return arms, None

    def _carry_context(self, robot: str, hand: str, obj: str) -> str:
        """What a carry configuration depends on besides the grasp and the tilt bound."""
        shape = self.scene.objects[obj].model_dump(include={"shape", "size"})
        if (robot, hand) not in self._digests:   # it reads the URDF
            self._digests[(robot, hand)] = robot_digest(self.robots[robot], hand)
        return repr((type(self.sim).__qualname__, self._digests[(robot, hand)], shape, self.seed,
                     self.options.ik_restarts, self.options.path_margin))

    def _carry_fit(self, robot: str, hand: str, obj: str, rel: Pose, q: Config) -> float | None:
        """With the base at the origin, the arm at ``q`` and ``obj`` held by ``rel``: None
        when the object comes within ``path_margin`` of a link of the robot but its
        gripper's (the arm must move it there and away), else how far the robot and the
        object reach out of the base's footprint (0 without bounding boxes to tell)."""
        attached = self.stage(World(held=(Held(hand, obj, rel),)), robot, Pose(), {hand: q})
        mine = f"{robot}/"
        near = self.sim.collisions([obj], margin=self.options.path_margin, ignore=self._carry_ignore(attached))
        if any(n.startswith(mine) for p in near for n in p):
            return None
        boxes = self.sim.bounding_boxes([robot, obj])
        if not boxes:
            return 0.0
        hx, hy = self.robots[robot].base.size[0] / 2, self.robots[robot].base.size[1] / 2
        return max(0.0, max(max(-lo[0] - hx, hi[0] - hx, -lo[1] - hy, hi[1] - hy) for lo, hi in boxes))

    # -- pose constraints -----------------------------------------------------------------
    def upright_carry(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                      grasp: Pose) -> Verdict:
        """Holding ``obj`` by ``grasp`` (taken at ``obj_pose``), ``hand`` has a travel
        configuration within the object's tilt bound of upright: the tuck if it holds
        the object so, else a carry configuration found by IK
        (:mod:`skelcsp.backends._carry`)."""
        bound = self._tilt(obj)
        if bound is None:
            return Verdict.ok()
        if self._carry.config(robot, hand, obj, obj_pose.inverse() * grasp, bound) is None:
            return Verdict.fail(_no_carry(obj, bound))
        return Verdict.ok()

    def _tilt(self, obj: str) -> float | None:
        """How far ``obj`` may tilt from upright while carried (None: any tilt; a sphere
        has no upright)."""
        body = self._body(obj)
        return None if body.shape == "sphere" else body.tilt

    def _grasp_slack(self, obj: str) -> float:
        """How far a grasp point of ``obj`` may lie from its centre: anywhere in the
        object, or off it by the grasp settings' distances and heights."""
        body = self._body(obj)
        g = self.scene.grasp(obj)
        half = math.hypot(*body.half_extent_xy(), body.height / 2)
        return half + max(abs(d) for d in g.distances) + max(abs(h) for h in g.heights)

    def reachable_base_pose(self, world: World, *, robot: str, obj: str, obj_pose: Pose, base: Pose) -> Verdict:
        """At ``base`` (arms tucked, carrying what it holds) the robot keeps its clearance
        from everything, and ``obj`` lies within reach of one of its hands: its centre
        no farther from the reach origin than the hand's kinematic reach plus how far a
        grasp point may lie from the centre."""
        desc = self.robots[robot]
        limit = max(self._ik.reach(robot, hand) for hand in desc.hands) + self._grasp_slack(obj)
        dist = float(np.linalg.norm(np.asarray(obj_pose.xyz) - mount_point(desc, base)))
        if dist > limit:
            return Verdict.fail(f"{obj} not within reach ({dist:.2f} m > {limit:.2f} m)")
        arms, bad = self._travel(robot, world.held)
        if bad is not None:
            return bad
        attached = self.stage(world, robot, base, arms, objects={obj: obj_pose})
        return self._clear_base(robot, attached)

    def placeable_base_pose(self, world: World, *, robot: str, obj: str, plane: str, base: Pose) -> Verdict:
        """At ``base`` (arms tucked, carrying what it holds) the robot keeps its clearance
        from everything, and the plane's usable (padded) area, at the height the object's
        centre would have there, comes within reach of the hand holding ``obj`` (its
        kinematic reach plus the grasp's offset from the object's centre)."""
        body, p = self._body(obj), self._plane(plane)
        desc = self.robots[robot]
        held = next((h for h in world.held if h.obj == obj and h.hand in desc.hands), None)
        if held is None:
            limit = max(self._ik.reach(robot, hand) for hand in desc.hands) + self._grasp_slack(obj)
        else:
            limit = self._ik.reach(robot, held.hand) + float(np.linalg.norm(held.grasp.xyz))
        pad = self.scene.sampling.resolved("placement").padding
        dist = shapes.plane_area_distance(mount_point(desc, base), p, pad, resting_height(p.height, body.height))
        if dist > limit:
            return Verdict.fail(f"{plane}'s usable area not within reach ({dist:.2f} m > {limit:.2f} m)")
        arms, bad = self._travel(robot, world.held)
        if bad is not None:
            return bad
        attached = self.stage(world, robot, base, arms)
        return self._clear_base(robot, attached)

    def _reach_clear(self, world: World, robot: str, hand: str, base: Pose, hand_pose: Pose, *,
                     objects: dict[str, Pose | None] | None = None,
                     held: Iterable[Held] | None = None) -> Verdict:
        """IK puts the hand at ``hand_pose`` from ``base``, and that configuration, in the
        world as staged (``objects``, ``held``), collides with nothing: the common tail of
        every hand-pose predicate."""
        q = self._ik.solve(robot, hand, base, hand_pose)
        if q is None:
            return Verdict.fail(self._ik.failure(robot, hand, base, hand_pose))
        held = tuple(world.held if held is None else held)
        travel, bad = self._travel(robot, held, skip=hand)
        if bad is not None:
            return bad
        attached = self.stage(world, robot, base, {**travel, hand: q}, objects=objects, held=held)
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
        """``obj``'s centre at ``obj_pose`` lies within the arms' kinematic reach (plus how
        far a grasp point may lie from it) of the reach origin at ``base``, and ``obj``
        there touches nothing (every arm tucked, nothing held)."""
        self._body(obj)
        desc = self.robots[robot]
        limit = max(self._ik.reach(robot, hand) for hand in desc.hands) + self._grasp_slack(obj)
        dist = float(np.linalg.norm(np.asarray(obj_pose.xyz) - mount_point(desc, base)))
        if dist > limit:
            return Verdict.fail(f"{obj} not within reach ({dist:.2f} m > {limit:.2f} m)")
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
                return Verdict.fail(self._ik.failure(robot, which, base, pose, f" for {which}"))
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

    def _base_collisions(self, robot: str, mine: list[Attached], margin: float, **extra) -> list[tuple[str, str]]:
        """Pairs closer than ``margin`` for a base move: the robot and what it holds
        against the rest of the world. Pairs within the moving group (an arm and the
        object it holds) cannot change while the base moves and are left to the end
        poses' contact check."""
        group = (f"{robot}/", *(h.obj for h, _ in mine))
        return [p for p in self._collisions(robot, mine, margin, **extra)
                if not all(n.startswith(group) for n in p)]

    def _base_place(self, robot: str, mine: list[Attached]):
        """A function putting the base at an (x, y, yaw) state, the held objects riding."""
        riders = [(h.obj, h.hand, h.grasp.inverse()) for h, _ in mine]
        staging = self._staging

        def place(state):
            staging.base(robot, Pose.from_xy_yaw(state[0], state[1], state[2]))
            for obj, by, rel in riders:
                staging.ride(obj, robot, by, rel)

        return place

    def floor_map(self, world: World, robot: str) -> FloorMap | None:
        """The floor map of ``robot``'s base in ``world`` (arms in their travel
        configuration, carrying what ``world`` says it holds), built on first use and
        kept for every later base path in the same world (:mod:`skelcsp.backends._floor`);
        None when the simulator gives no bounding boxes to build one from."""
        key = (robot, world)
        if key in self._floor_maps:
            self._floor_maps.move_to_end(key)
            return self._floor_maps[key]
        opt = self.options
        arms, _ = self._travel(robot, world.held)
        attached = self.stage(world, robot, Pose(), arms)
        mine = [(h, o) for h, o in attached if o == robot]
        place = self._base_place(robot, mine)
        extra = {"self_collisions": False} if self.sim.skips_self_collisions else {}

        def check(state) -> bool:
            place(state)
            return not self._base_collisions(robot, mine, opt.base_clearance, **extra)

        # With the base at the origin, heading zero, world boxes are base-frame boxes.
        boxes = self.sim.bounding_boxes([robot] + [h.obj for h, _ in mine])
        obstacles = scene_outlines(self.scene, [(n, p) for n, p in world.objects if p is not None])
        for other in self.scene.robots:
            if other != robot and boxes is not None:
                theirs = self.sim.bounding_boxes([other] + [h.obj for h, o in attached if o == other])
                boxes = None if theirs is None else boxes
                obstacles += box_outlines(theirs or ())
        built = None
        if boxes:
            base = self.robots[robot].base
            exact = [] if base.urdf_is_base else [box_outline(base.size, (0.0, 0.0, base.size[2] / 2), 0.0)]
            x0, x1, y0, y1 = self._bounds
            pad = 1.5
            heights = (0.0, max(b[1][2] for b in boxes) + opt.base_clearance)
            built = FloorMap((x0 - pad, x1 + pad, y0 - pad, y1 + pad), opt.floor_resolution, opt.floor_headings,
                             opt.base_clearance, check, box_outlines(boxes), obstacles, exact,
                             turn_radius=self._turn_radius(robot, mine, boxes), heights=heights)
        self._floor_maps[key] = built
        while len(self._floor_maps) > _FLOOR_MAPS_KEPT:
            self._floor_maps.popitem(last=False)
        return built

    def _turn_radius(self, robot: str, mine: list[Attached], boxes=None) -> float:
        """How far the robot reaches from its base's centre in the floor plane: a turn of
        the base by a radian moves its farthest point that far."""
        if boxes:
            return max(math.hypot(x, y) for lo, hi in boxes for x in (lo[0], hi[0]) for y in (lo[1], hi[1]))
        desc = self.robots[robot]
        radius = math.hypot(desc.base.size[0], desc.base.size[1]) / 2
        for h, _ in mine:
            t = self._tuck_rel[(robot, h.hand)].xyz
            radius = max(radius, math.hypot(t[0], t[1]) + 0.1)
        return radius

    def valid_base_path(self, world: World, *, robot: str, start: Pose, goal: Pose) -> Verdict:
        """A collision-free SE(2) path of the base from ``start`` to ``goal``, arms in
        their travel configuration, carrying what the robot holds, keeping
        ``base_clearance`` from everything: the straight motion, else a path on the floor
        map (which also proves "not connected at its resolution"), else OMPL RRT-Connect
        within the counted budget; every path re-checked densely."""
        opt = self.options
        arms, bad = self._travel(robot, world.held)
        if bad is not None:
            return bad
        ends = []
        attached = []
        for label, pose in (("start", start), ("goal", goal)):
            attached = self.stage(world, robot, pose, arms)
            v = self._clear(robot, attached, f"{label} base pose: ")
            if not v:
                return v
            ends.append(self._base_collisions(robot, [(h, o) for h, o in attached if o == robot],
                                              opt.base_clearance))
        mine = [(h, o) for h, o in attached if o == robot]
        place = self._base_place(robot, mine)
        extra = {"self_collisions": False} if self.sim.skips_self_collisions else {}
        plan_valid, dense_valid = validity(
            place, lambda margin: self._base_collisions(robot, mine, margin, **extra), ends,
            opt.base_clearance, opt.base_clearance / 2)
        s = (start.xyz[0], start.xyz[1], wrap_angle(start.yaw))
        g = (goal.xyz[0], goal.xyz[1], wrap_angle(goal.yaw))
        radius = self._turn_radius(robot, mine)

        def densify(a, b):
            return planning.interpolate_se2(a, b, opt.base_dense_step, radius)

        def free_motion(a, b) -> bool:
            return planning.all_valid(densify(a, b), dense_valid)

        # A free straight motion or one-waypoint detour needs no map (most moves); the
        # order is fixed, so a verdict never depends on which maps exist already.
        via = (s, g) if free_motion(s, g) else planning.first_shortcut(s, g, base_vias(s, g), densify, dense_valid)
        if via is not None:
            result = planning.PlanResult(via, direct=True)
        else:
            floor = self.floor_map(world, robot)
            shortcuts: list = []
            if floor is not None and floor.covers(s) and floor.covers(g):
                route = self._floor_route(floor, s, g, free_motion)
                if isinstance(route, tuple):
                    return Verdict.fail(self._not_connected(floor, s, g, route))
                if route is not None:
                    shortcuts.append(lambda: route)
            x0, x1, y0, y1 = self._bounds
            pad = 1.5
            bounds = (min(x0, s[0], g[0]) - pad, max(x1, s[0], g[0]) + pad,
                      min(y0, s[1], g[1]) - pad, max(y1, s[1], g[1]) + pad)
            result = planning.plan_se2(plan_valid, s, g, bounds, budget=opt.path_budget,
                                       dense_valid=dense_valid, step=opt.base_step,
                                       dense_step=opt.base_dense_step, radius=radius,
                                       attempts=opt.path_attempts, shortcuts=shortcuts, straight=False,
                                       seed=self.seed)
        if not result.found:
            return Verdict.fail(f"base path: {result.reason}")
        # The dense re-check steps at most base_dense_step in translation and that much
        # of the sweep radius's arc in yaw.
        step = opt.base_dense_step
        return Verdict.ok(path=result.path, resolution=(step, step, step / radius))

    @staticmethod
    def _floor_route(floor: FloorMap, s, g, motion_ok):
        """Waypoints of a floor map path from ``s`` to ``g``, or why there is none.

        The start attaches to the nearest free node near ``s`` that a straight motion
        reaches, the goal to the nearest free node near ``g`` from which one reaches
        ``g`` and that lies in the start node's component; the lattice path between
        them has its corners shortened greedily where a straight motion is free. Returns
        the waypoints; a node near ``g`` (a tuple) when nodes attach at both ends but no
        start node's component holds an attached goal node (not connected on the map);
        None when no node near one end attaches to it."""
        near_goal = floor.nearby(g)
        joins: dict = {}

        def attaches(node) -> bool:
            if node not in joins:
                joins[node] = motion_ok(floor.state(node), g)
            return joins[node]

        first_goal = next((n for n in near_goal if attaches(n)), None)
        if first_goal is None:
            return None
        attached = False
        tried = set()
        for node in floor.nearby(s):
            if floor.component(node) in tried or not motion_ok(s, floor.state(node)):
                continue
            attached = True
            for goal in near_goal:
                # A search that failed labelled the start's component: a goal node
                # outside it needs neither its motion checked nor a second search.
                label = floor.component(node)
                if (label and floor.component(goal) != label) or not attaches(goal):
                    continue
                nodes = floor.path([node], [goal], g[:2])
                if nodes is None:
                    continue
                states = [s] + [floor.state(n) for n in _corners(nodes)] + [g]
                out = [s]
                i = 0
                while i < len(states) - 1:
                    j = len(states) - 1
                    while j > i + 1 and not motion_ok(states[i], states[j]):
                        j -= 1
                    out.append(states[j])
                    i = j
                return out[1:-1]
            tried.add(floor.component(node) or node)
        return first_goal if attached else None

    def _not_connected(self, floor: FloorMap, s, g, goal_node) -> str:
        """Why no base path exists at the floor map's resolution, and where (``goal_node``
        a free node that attaches to ``g``)."""
        at = f"not connected at {floor.resolution:g} m, {floor.headings} headings"
        way = floor.widest_way(s[:2], g[:2], floor.heights)
        if way is None:
            x0, x1, y0, y1 = floor.region(goal_node)
            return f"base path: goal region x {x0:.2f}..{x1:.2f}, y {y0:.2f}..{y1:.2f} closed off ({at})"
        width, (x, y) = way
        return f"base path: {at}; the widest way narrows to {width:.2f} m at ({x:.2f}, {y:.2f})"

    def valid_hand_path(self, world: World, *, robot: str, hand: str, base: Pose,
                        start: Pose | str, goal: Pose | str) -> Verdict:
        """A collision-free joint-space path of ``hand``'s arm at ``base`` between the IK
        configurations of ``start`` and ``goal`` (either may be :data:`TUCK`: the travel
        configuration), carrying what ``world`` says the hand holds, within its tilt
        bound of upright (the straight motion, shortcuts, else OMPL RRT-Connect within
        the counted budget; dense re-check)."""
        return self._hand_path(world, robot, hand, base, start, goal, {})

    def valid_hand_path_beside(self, world: World, *, robot: str, other: str, other_pose: Pose,
                               hand: str, base: Pose, start: Pose | str, goal: Pose | str) -> Verdict:
        """:meth:`valid_hand_path` with the ``other`` hand's arm at its IK configuration
        for ``other_pose`` (what it holds with it) instead of its travel configuration."""
        if other == hand:
            return Verdict.fail(f"{hand} cannot stay put while it moves")
        q = self.arm_ik(robot, other, base, other_pose)
        if q is None:
            return Verdict.fail(self._ik.failure(robot, other, base, other_pose, f" for {other}"))
        return self._hand_path(world, robot, hand, base, start, goal, {other: q})

    def _hand_path(self, world: World, robot: str, hand: str, base: Pose, start: Pose | str,
                   goal: Pose | str, fixed: dict[str, Config]) -> Verdict:
        """The path of ``hand``'s arm, the arms of ``fixed`` (hand -> configuration) held
        there and every other arm in its travel configuration."""
        opt = self.options
        travel, bad = self._travel(robot, world.held, skip=hand)
        if bad is not None:
            return bad
        travel.update(fixed)
        mine = world.held_by(hand) if self._staging.owner(hand, robot) == robot else None
        bound = None if mine is None else self._tilt(mine.obj)
        configs = []
        for label, pose in (("start", start), ("goal", goal)):
            if isinstance(pose, str):
                if pose != TUCK:
                    raise ValueError(f"hand pose {pose!r} is neither a Pose nor TUCK")
                if mine is None:
                    configs.append(self._staging.tuck(robot, hand))
                    continue
                q = self._carry.config(robot, hand, mine.obj, mine.grasp, bound)
                if q is None:
                    return Verdict.fail(_no_carry(mine.obj, bound))
                configs.append(q)
                continue
            q = self._ik.solve(robot, hand, base, pose)
            if q is None:
                return Verdict.fail(self._ik.failure(robot, hand, base, pose, f" for the {label} hand pose"))
            configs.append(q)
        upright = self._upright(robot, hand, mine, bound)
        ends = []
        attached = []
        for label, q in zip(("start", "goal"), configs):
            attached = self.stage(world, robot, base, {**travel, hand: q})
            v = self._clear(robot, attached, f"{label} configuration: ")
            if not v:
                return v
            if not upright(q):
                return Verdict.fail(f"{mine.obj} tilts more than {math.degrees(bound):.0f}° "
                                    f"at the {label} configuration")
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
        if bound is not None:
            # The tilt first: forward kinematics is cheaper than the collision query.
            plan_valid = _both(upright, plan_valid)
            dense_valid = _both(upright, dense_valid)
        seeds = self._ik.seeds(robot, hand)
        shortcuts = [[seed] for seed in seeds if seed not in configs]
        shortcuts += pose_detours(*configs, seeds)
        shortcuts += joint_detours(*configs)
        if not isinstance(start, str) and not isinstance(goal, str):
            shortcuts.insert(0, lambda: self._ik.cartesian(robot, hand, base, start, goal, configs))
        elif bound is None:
            # Arriving from above first: of the free transfers to and from the travel
            # configuration in the bench grid and the shipped examples, it is what most
            # often holds, and the IK seeds and detours cost more in total before it.
            shortcuts[:0] = self._from_above(robot, hand, base, configs, start, goal)
        if bound is not None:
            # To and from the carry configuration: the straight joint motion, turned
            # back upright by IK where it tilts the object, from either end.
            up = mine.grasp.inverse().rotation()[:, 2]

            def backwards():
                line = self._ik.upright_line(robot, hand, base, configs[::-1], up, bound)
                return None if line is None else line[::-1]

            # The straight joint motion turned back upright, from the start end, then from
            # the goal end; then routes that hold it upright by construction (10 cm up,
            # across and down; straight). Over the carrying transfers of the bench grid and
            # the shipped examples the two lines hold most often, and a route, which costs
            # more when it fails, is the only one to hold in one (docs/backends.md).
            routes = [lambda rise=rise: self._ik.carried_route(robot, hand, base, configs, up, rise)
                      for rise in (0.1, None)]
            shortcuts[:0] = [lambda: self._ik.upright_line(robot, hand, base, configs, up, bound), backwards,
                             *routes]
        result = planning.plan_joints(plan_valid, configs[0], configs[1],
                                      self.sim.arm_limits(robot, hand),
                                      budget=opt.path_budget * (1 if bound is None else CARRY_BUDGET_FACTOR),
                                      dense_valid=dense_valid, step=opt.joint_step,
                                      dense_step=opt.joint_dense_step, attempts=opt.path_attempts,
                                      shortcuts=shortcuts, reach=opt.joint_range, seed=self.seed)
        if not result.found:
            return Verdict.fail(result.reason)
        return Verdict.ok(path=result.path, resolution=resolution)

    def _from_above(self, robot: str, hand: str, base: Pose, configs, start, goal) -> list:
        """Shortcuts between the travel configuration and a hand pose that arrive at (or
        leave) the hand pose vertically, from 10 and 20 cm above it
        (:meth:`ArmIK.from_above`), straight or through a natural arm pose as
        :func:`pose_detours` go."""
        towards = not isinstance(goal, str)
        if not towards and isinstance(start, str):
            return []
        pose, ends = (goal, configs) if towards else (start, configs[::-1])
        seeds = self._ik.seeds(robot, hand)
        out = []
        for rise in (0.1, 0.2):
            chain = functools.lru_cache(maxsize=1)(
                lambda r=rise: self._ik.from_above(robot, hand, base, ends, pose, r))
            for k in range(len(seeds) + 1):
                def via(chain=chain, k=k):
                    found = chain()
                    if found is None:
                        return None
                    if k:
                        detour = pose_detours(ends[0], found[0], [seeds[k - 1]])
                        if not detour:
                            return None
                        found = [*detour[0], *found]
                    return found if towards else found[::-1]
                out.append(via)
        return out

    def _upright(self, robot: str, hand: str, held: Held | None, bound: float | None):
        """A test of the arm's configuration now: the object ``held`` stays within
        ``bound`` of upright (always true without either)."""
        if held is None or bound is None:
            return lambda q: True
        z_in_hand = held.grasp.inverse().rotation()[:, 2]
        least = math.cos(bound) - 1e-9

        def upright(q) -> bool:
            self._staging.arm(robot, hand, tuple(q))
            return float(self.sim.end_effector_rotation(robot, hand)[2] @ z_in_hand) >= least

        return upright


def _both(first, second):
    def valid(state) -> bool:
        return first(state) and second(state)
    return valid


def _no_carry(obj: str, bound: float) -> str:
    return f"no carry configuration keeps {obj} within {math.degrees(bound):.0f}° of upright"


def _corners(nodes: list[tuple]) -> list[tuple]:
    """The nodes of a lattice path where its direction changes (ends included)."""
    if len(nodes) <= 2:
        return list(nodes)
    out = [nodes[0]]
    for a, b, c in zip(nodes, nodes[1:], nodes[2:]):
        if tuple(y - x for x, y in zip(a, b)) != tuple(y - x for x, y in zip(b, c)):
            out.append(b)
    out.append(nodes[-1])
    return out
