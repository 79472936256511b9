"""Staging: putting the state a check reads into the simulator, and nothing else writing it.

Every write of :class:`~skelcsp.backends.geometric.GeometricBackend` to its simulator's
movable state -- a base, an arm, an object -- goes through one :class:`Staging`. It
remembers, per body, the value it last wrote, and a write of that same value is skipped:
a check that stages the scene the previous check left costs no simulator call. A write
whose outcome it cannot name records *unknown* instead (an IK solve leaves the arm
wherever the solver stopped; a held object rides with the hand through a planner's
inner loop), so the next write of that body goes through. Because nothing else writes,
the record is never stale: there is nothing to invalidate by hand.
"""

from __future__ import annotations

from typing import Iterable

from skelcsp.backends.protocol import Held, World
from skelcsp.backends.simulator import Config, Simulator
from skelcsp.schemas.errors import did_you_mean
from skelcsp.schemas.geometry import Pose
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Scene

__all__ = ["Staging", "Attached"]

#: A held object staged in the simulator, with the robot whose hand holds it.
Attached = tuple[Held, str]

# What the record holds for a body after a write it cannot name.
_UNKNOWN = object()


class Staging:
    """The one writer of a simulator's movable state, for one scene and its robots."""

    def __init__(self, sim: Simulator, scene: Scene, robots: dict[str, RobotDescription]):
        self.sim = sim
        self._scene = scene
        self._robots = robots
        self._initial = {r: Pose.from_xy_yaw(*rs.base) for r, rs in scene.robots.items()}
        self._written: dict[tuple, object] = {}

    def initial_base(self, robot: str) -> Pose:
        """The robot's base pose in the scene file."""
        return self._initial[robot]

    def tuck(self, robot: str, hand: str) -> Config:
        """The hand's tuck configuration."""
        return tuple(self._robots[robot].hands[hand].tuck)

    # -- single writes ----------------------------------------------------------------------
    def _changes(self, key: tuple, value) -> bool:
        if self._written.get(key, _UNKNOWN) == value:
            return False
        self._written[key] = value
        return True

    def base(self, robot: str, pose: Pose) -> None:
        """Put the robot's base at ``pose``."""
        if self._changes(("base", robot), pose):
            self.sim.set_base(robot, pose)

    def arm(self, robot: str, hand: str, q: Config) -> None:
        """Set the hand's arm joints to ``q``."""
        if self._changes(("arm", robot, hand), tuple(q)):
            self.sim.set_arm(robot, hand, q)

    def object(self, name: str, pose: Pose | None) -> None:
        """Put a movable object at ``pose``; None parks it out of the world."""
        if self._changes(("object", name), pose):
            self.sim.set_object_pose(name, pose)

    def ride(self, name: str, robot: str, hand: str, rel: Pose) -> None:
        """Put a held object where ``rel`` (the object in the end-effector frame) puts it
        at the arm's configuration now."""
        self._written[("object", name)] = _UNKNOWN
        self.sim.set_object_relative(name, robot, hand, rel)

    def solve_ik(self, robot: str, hand: str, target: Pose, rng, **restarts) -> Config | None:
        """The simulator's IK from the arm's configuration now; leaves the arm where the
        solver left it."""
        self._written[("arm", robot, hand)] = _UNKNOWN
        return self.sim.solve_ik(robot, hand, target, rng, **restarts)

    # -- a whole check's state ----------------------------------------------------------------
    def owner(self, hand: str, robot: str | None) -> str | None:
        """The robot with a hand called ``hand``: ``robot`` if it has one, else the first."""
        if robot is not None and hand in self._robots[robot].hands:
            return robot
        return next((r for r, d in self._robots.items() if hand in d.hands), None)

    def stage(self, world: World, robot: str | None, base: Pose | None,
              arms: dict[str, Config] | None = None, objects: dict[str, Pose | None] | None = None,
              held: Iterable[Held] | None = None) -> list[Attached]:
        """Put the whole scene in the state a check reads; returns the attached held
        objects with the robot holding each.

        ``robot`` goes to ``base`` with ``arms`` (hand -> configuration; others tucked);
        every other robot stands at its initial pose, tucked. ``objects`` overrides the
        world's resting objects (None parks one); held objects (``held``, default the
        world's) ride with their hands; one held by an unknown hand is parked.
        """
        arms = arms or {}
        for r, desc in self._robots.items():
            self.base(r, base if r == robot else self._initial[r])
            for hand in desc.hands:
                q = arms.get(hand) if r == robot else None
                self.arm(r, hand, tuple(q) if q is not None else self.tuck(r, hand))
        held = tuple(world.held if held is None else held)
        poses = dict(world.objects)
        if objects:
            poses.update(objects)
        held_names = {h.obj for h in held}
        for name in self._scene.objects:
            if name not in held_names:
                self.object(name, poses.get(name))
        for name in poses:
            if name not in self._scene.objects:
                raise ValueError(f"world names unknown object {name!r}: {did_you_mean(name, self._scene.objects)}")
        attached = []
        for h in held:
            owner = self.owner(h.hand, robot)
            if owner is None:
                self.object(h.obj, None)
                continue
            self.object(h.obj, self.sim.end_effector(owner, h.hand) * h.grasp.inverse())
            attached.append((h, owner))
        return attached
