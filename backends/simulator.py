"""Simulator primitives: the small surface a physics engine must offer.

The built-in backends share one implementation of the predicates
(:class:`skelcsp.backends.geometric.GeometricBackend`) written against this protocol;
PyBullet and DART each provide a :class:`Simulator`. A third-party backend may do the
same, or implement :class:`skelcsp.backends.protocol.Backend` directly.

A simulator declares that it conforms by subclassing :class:`Simulator` (as both built-in
ones do); it then inherits the defaults of the optional parts below. Every method without
a default must be implemented. The optional capabilities are:

* :attr:`Simulator.single_descent_ik` -- ``solve_ik(..., restarts=0)`` runs exactly one
  descent, from the arm's current configuration. :class:`GeometricBackend` then runs the
  restarts itself (seeded, with each solution's self-collisions checked between
  attempts) and offers straight Cartesian lines to the path planner. Without it,
  ``solve_ik`` is called with its own restarts.
* :attr:`Simulator.skips_self_collisions` -- ``collisions(..., self_collisions=False)``
  leaves out the pairs within one robot, for motions that cannot change them (a base move
  with the arms tucked); a simulator can answer that faster. Without it, every query
  counts them.
* :meth:`Simulator.set_object_relative` -- a held object placed relative to the end
  effector; the default composes :meth:`end_effector` and :meth:`set_object_pose`.
* :meth:`Simulator.end_effector_rotation` -- the end effector's world rotation matrix,
  asked for every state of a path that carries an object upright; the default takes
  :meth:`end_effector`'s.
* :meth:`Simulator.proximity` -- the clearance of some bodies and the depth of their
  contacts, for replaying trajectories; the default bisects :meth:`collisions`' margin
  and cannot measure depths.
* :meth:`Simulator.bounding_boxes` -- world boxes around the collision shapes of named
  bodies. :class:`GeometricBackend` decides most nodes of its floor maps from them
  without a collision query; without it (the default answers None) every node is asked.

Names: every collision body is named. Scene bodies keep their scene names (``table01``,
``object03``, ``box1``); robot links are ``"<robot>/<link>"`` (``"r1/panda_hand"``), a
base box ``"<robot>/base"``.

The shared tests every simulator passes are
:class:`skelcsp.plugins.testing.SimulatorContract`.
"""

from __future__ import annotations

from abc import abstractmethod
from typing import ClassVar, Protocol, Sequence, runtime_checkable

import numpy as np

from skelcsp.backends.protocol import Proximity
from skelcsp.schemas.geometry import Pose
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Scene

__all__ = ["Simulator", "Config", "Box"]

#: An arm configuration: one value per arm joint, in the description's order.
Config = tuple[float, ...]

#: An axis-aligned box: (low corner, high corner), world x, y, z.
Box = tuple[tuple[float, float, float], tuple[float, float, float]]


@runtime_checkable
class Simulator(Protocol):
    """The primitives :class:`~skelcsp.backends.geometric.GeometricBackend` asks of a
    physics engine. Constructed without arguments, then :meth:`load`-ed."""

    #: ``solve_ik(..., restarts=0)`` is one descent from the current configuration.
    single_descent_ik: ClassVar[bool] = False
    #: ``collisions(..., self_collisions=False)`` leaves out each robot's own pairs.
    skips_self_collisions: ClassVar[bool] = False

    @abstractmethod
    def load(self, scene: Scene, robots: dict[str, RobotDescription]) -> None:
        """Build the scene: planes (top and legs as boxes), objects, obstacles, robots
        at their initial poses with arms tucked and grippers open."""

    @abstractmethod
    def close(self) -> None:
        """Free the engine. Idempotent."""

    # -- robot state --------------------------------------------------------------
    @abstractmethod
    def set_base(self, robot: str, base: Pose) -> None:
        """Put the robot's base frame (on the floor) at ``base``."""

    @abstractmethod
    def set_arm(self, robot: str, hand: str, q: Sequence[float]) -> None:
        """Set the hand's arm joints (in the description's order)."""

    @abstractmethod
    def arm_limits(self, robot: str, hand: str) -> list[tuple[float, float]]:
        """Joint limits of the hand's arm joints."""

    @abstractmethod
    def end_effector(self, robot: str, hand: str) -> Pose:
        """World pose of the hand's end-effector frame (forward kinematics)."""

    def end_effector_rotation(self, robot: str, hand: str) -> np.ndarray:
        """The world rotation (3 x 3) of the hand's end-effector frame: the tilt test of
        a carrying path asks it for every state, and a simulator may answer it without
        building a Pose."""
        return self.end_effector(robot, hand).rotation()

    @abstractmethod
    def solve_ik(self, robot: str, hand: str, target: Pose, rng, restarts: int = 10) -> Config | None:
        """An arm configuration putting the end effector at ``target`` (world) with the
        base where it is now, moving only the hand's arm joints, within joint limits,
        verified by forward kinematics to 1 mm and 0.01 rad; None if none found.

        The first descent starts from the arm's current configuration; ``restarts``
        more start from configurations drawn from ``rng`` (a ``random.Random``). Leaves
        the arm at the solution, or where it was when there is none."""

    # -- world state --------------------------------------------------------------
    @abstractmethod
    def set_object_pose(self, name: str, pose: Pose | None) -> None:
        """Move a movable object (its centre) to ``pose``; None parks it out of the
        world (where it touches nothing)."""

    def set_object_relative(self, name: str, robot: str, hand: str, rel: Pose) -> None:
        """Move a movable object to the end effector's pose times ``rel`` (the object
        in the end-effector frame): a held object riding with its hand, asked in a
        planner's inner loop. A simulator may do it without building Poses."""
        self.set_object_pose(name, self.end_effector(robot, hand) * rel)

    def bounding_boxes(self, bodies: Sequence[str]) -> list[Box] | None:
        """World axis-aligned boxes, as (low corner, high corner), that together contain
        every collision shape of ``bodies`` (robot names count for all their links), as
        they are now; None when the simulator cannot tell. Boxes may be loose, never
        tight: a shape outside its box would make a floor map call a node free that is
        not."""
        return None

    @abstractmethod
    def collisions(self, bodies: Sequence[str] | None = None, margin: float = 0.0,
                   ignore: frozenset[frozenset[str]] = frozenset(),
                   self_collisions: bool = True) -> list[tuple[str, str]]:
        """Named pairs closer than ``margin`` (touching or penetrating when 0), among
        pairs that involve at least one of ``bodies`` (robot names count for all their
        links; None: every pair), each as ``(a, b)`` with ``a < b``, sorted.
        Self-collisions of a robot count, except the pairs its description allows and
        adjacent links (:func:`skelcsp.backends.robot_model.allowed_self_collisions`);
        they are checked for contact only, whatever the margin. Pairs in ``ignore`` are
        skipped. ``self_collisions=False`` is asked only of a simulator that declares
        :attr:`skips_self_collisions`."""

    def proximity(self, bodies: Sequence[str], horizon: float,
                  ignore: frozenset[frozenset[str]] = frozenset()) -> Proximity:
        """How near ``bodies`` (as for :meth:`collisions`) come to every other body, up to
        ``horizon`` (m), and which pairs are in contact, as :meth:`collisions` counts
        them (a robot's own links for contact only).

        This default asks :meth:`collisions` only: the contacts, then a bisection of the
        margin to 1/1000 of the horizon for the clearance; depths are unknown (None). A
        simulator that measures distances overrides it.
        """
        touching = self.collisions(bodies, 0.0, ignore)
        if touching:
            return Proximity(0.0, touching[0], tuple((a, b, None) for a, b in touching))
        near = self.collisions(bodies, horizon, ignore)
        if not near:
            return Proximity(float(horizon))
        lo, hi = 0.0, float(horizon)
        while hi - lo > horizon / 1000:
            mid = (lo + hi) / 2
            found = self.collisions(bodies, mid, ignore)
            if found:
                hi, near = mid, found
            else:
                lo = mid
        return Proximity(hi, near[0])
