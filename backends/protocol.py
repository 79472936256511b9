"""The backend contract: what the compiler asks of a geometry backend.

A backend answers the predicates of the catalogue (``schemas/data/predicates.yaml``).
Each catalogue entry names a *hook*; the hook is a method of this protocol. The compiler
calls hooks only through :meth:`Backend.check`-free keyword calls such as::

    verdict = backend.graspable_hand_pose(world, robot="r", hand="gripper", obj="o1",
                                          obj_pose=..., base=..., hand_pose=...)

and never imports a simulator. The methods below hold only their docstrings (like pluggy's
hook specs); PyBullet and DART implement them in their own packages.

Arguments
---------
* ``world`` -- a :class:`World`: where every movable object is and what each hand holds at
  the moment of the check. Effects of earlier actions are already applied.
* task-level arguments (``robot``, ``hand``, ``obj``, ``plane``) are scene names.
* pose arguments are :class:`~skelcsp.schemas.geometry.Pose` in the world frame, except a hand
  pose may be :data:`TUCK`: the hand's tuck configuration (the initial hand pose ``Hinit``,
  which travels with the base).

Every hook returns a :class:`Verdict`. A false verdict carries a short reason that names
what failed ("base collides with table02", "no IK within 10 restarts"); the solver keeps
these reasons to explain an infeasible skeleton.

Determinism: a backend is created with a seed. The same query must give the same verdict
whatever was asked before it (derive any randomness from the seed and the query), because
the solver memoizes and different orderings ask in different orders.

Example, a backend that a plugin author starts from (every predicate holds)::

    >>> class Permissive:
    ...     name = "permissive"
    ...     def __init__(self, scene, robot, seed=0): pass
    ...     def __getattr__(self, hook):
    ...         return lambda world, **args: Verdict.ok()
    ...     def close(self): pass
    >>> Permissive(None, None).valid_base_path(World(), robot="r", start=None, goal=None)
    Verdict(holds=True, reason='')
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

from skelcsp.schemas.geometry import Pose

__all__ = ["Backend", "Verdict", "World", "Held", "TUCK"]

#: Hand-pose value meaning "the hand's tuck configuration, relative to the base".
TUCK = "tuck"


@dataclass(frozen=True)
class Verdict:
    """Whether a predicate holds and, when it does not, why."""

    holds: bool
    reason: str = ""

    def __bool__(self) -> bool:
        return self.holds

    @classmethod
    def ok(cls) -> "Verdict":
        return cls(True)

    @classmethod
    def fail(cls, reason: str) -> "Verdict":
        return cls(False, reason)


@dataclass(frozen=True)
class Held:
    """An object held by a hand: ``grasp`` is the hand's pose in the object's frame."""

    hand: str
    obj: str
    grasp: Pose


@dataclass(frozen=True)
class World:
    """The movable part of the scene at the moment of a check.

    ``objects`` maps each movable object that rests somewhere to its pose; a held object
    is absent there and present in ``held`` instead, moving with its hand.
    """

    objects: tuple[tuple[str, Pose], ...] = ()
    held: tuple[Held, ...] = field(default=())

    def object_pose(self, name: str) -> Pose | None:
        return dict(self.objects).get(name)

    def held_by(self, hand: str) -> Held | None:
        return next((h for h in self.held if h.hand == hand), None)


@runtime_checkable
class Backend(Protocol):
    """A geometry backend. Constructed as ``Backend(scene, robots, seed=...)``.

    ``scene`` is a validated :class:`skelcsp.schemas.Scene`; ``robots`` maps each robot
    name of the scene to its :class:`skelcsp.schemas.RobotDescription`.
    """

    name: str

    def close(self) -> None:
        """Release the simulator (disconnect, free memory). Idempotent."""

    # -- pose constraints ---------------------------------------------------------
    def reachable_base_pose(self, world: World, *, robot: str, obj: str, obj_pose: Pose, base: Pose) -> Verdict:
        """At ``base`` (arm tucked) the robot collides with nothing and ``obj`` lies
        within its arm's reach radius."""

    def placeable_base_pose(self, world: World, *, robot: str, obj: str, plane: str, base: Pose) -> Verdict:
        """At ``base`` (arm tucked, carrying what it holds) the robot collides with
        nothing and the plane's usable area lies within its arm's reach radius."""

    def graspable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                            base: Pose, hand_pose: Pose) -> Verdict:
        """With the base at ``base``, the arm has an IK solution putting the hand at
        ``hand_pose``, collision-free, with the open fingers around ``obj``, which fits
        between them."""

    def pregraspable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                               base: Pose, grasp: Pose, hand_pose: Pose) -> Verdict:
        """``hand_pose`` is ``grasp`` backed off along the hand's approach axis, and is
        reachable by IK collision-free at ``base``."""

    def postgraspable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                                base: Pose, grasp: Pose, hand_pose: Pose) -> Verdict:
        """``hand_pose`` is ``grasp`` lifted straight up, and is reachable by IK
        collision-free at ``base`` while carrying ``obj``."""

    def placeable_object_pose(self, world: World, *, obj: str, plane: str, obj_pose: Pose) -> Verdict:
        """``obj`` at ``obj_pose`` rests on ``plane`` inside its edges and collides with
        no other object or obstacle."""

    def placeable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                            base: Pose, hand_pose: Pose) -> Verdict:
        """Holding ``obj`` with the grasp in ``world``, the hand at ``hand_pose`` puts it
        at ``obj_pose``; IK exists at ``base`` and nothing collides."""

    def lowerable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                            base: Pose, place: Pose, hand_pose: Pose) -> Verdict:
        """``hand_pose`` is ``place`` lifted straight up, reachable by IK collision-free
        at ``base`` while carrying ``obj``."""

    def retractable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                              base: Pose, place: Pose, hand_pose: Pose) -> Verdict:
        """``hand_pose`` is ``place`` backed off along the approach axis, reachable by IK
        collision-free at ``base`` with ``obj`` left at ``obj_pose``."""

    # -- path constraints ---------------------------------------------------------
    def valid_base_path(self, world: World, *, robot: str, start: Pose, goal: Pose) -> Verdict:
        """A collision-free SE(2) path of the base (arm tucked, carrying what the
        robot holds) from ``start`` to ``goal``."""

    def valid_hand_path(self, world: World, *, robot: str, hand: str, base: Pose,
                        start: Pose | str, goal: Pose | str) -> Verdict:
        """A collision-free joint-space path of the arm at a fixed ``base`` between IK
        solutions of ``start`` and ``goal`` (either may be :data:`TUCK`), carrying
        what ``world`` says the hand holds."""
