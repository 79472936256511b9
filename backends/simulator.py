"""Simulator primitives: the small surface a physics engine must offer.

The built-in backends share one implementation of the predicates
(:class:`skelcsp.backends.geometric.GeometricBackend`) written against this protocol;
PyBullet and DART each provide a :class:`Simulator`. A third-party backend may do the
same, or implement :class:`skelcsp.backends.protocol.Backend` directly.

Names: every collision body is named. Scene bodies keep their scene names (``table01``,
``object03``, ``box1``); robot links are ``"<robot>/<link>"`` (``"r1/panda_hand"``).
"""

from __future__ import annotations

from typing import Protocol, Sequence

from skelcsp.schemas.geometry import Pose
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Scene

Config = tuple[float, ...]


class Simulator(Protocol):
    def load(self, scene: Scene, robots: dict[str, RobotDescription]) -> None:
        """Build the scene: planes (top and legs as boxes), objects, obstacles, robots
        at their initial poses with arms tucked and grippers open."""

    def close(self) -> None:
        """Free the engine. Idempotent."""

    # -- robot state --------------------------------------------------------------
    def set_base(self, robot: str, base: Pose) -> None:
        """Put the robot's base frame (on the floor) at ``base``."""

    def set_arm(self, robot: str, hand: str, q: Sequence[float]) -> None:
        """Set the hand's arm joints (in the description's order)."""

    def arm_limits(self, robot: str, hand: str) -> list[tuple[float, float]]:
        """Joint limits of the hand's arm joints."""

    def end_effector(self, robot: str, hand: str) -> Pose:
        """World pose of the hand's end-effector frame (forward kinematics)."""

    def solve_ik(self, robot: str, hand: str, target: Pose, rng) -> Config | None:
        """An arm configuration putting the end effector at ``target`` (world) with the
        base where it is now, moving only the hand's arm joints, within joint limits,
        verified by forward kinematics to 1 mm and 0.01 rad; None if none found.
        ``rng`` is a ``random.Random`` for restarts. Leaves the arm at the solution."""

    # -- world state --------------------------------------------------------------
    def set_object_pose(self, name: str, pose: Pose) -> None:
        """Move a movable object (its centre) to ``pose``."""

    def collisions(self, bodies: Sequence[str] | None = None, margin: float = 0.0,
                   ignore: frozenset[frozenset[str]] = frozenset()) -> list[tuple[str, str]]:
        """Named pairs closer than ``margin`` (touching or penetrating when 0), among
        pairs that involve at least one of ``bodies`` (robot names count for all their
        links; None: every pair). Self-collisions of a robot count, except the pairs its
        description allows and adjacent links. Pairs in ``ignore`` are skipped."""
