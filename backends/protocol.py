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
  pose may be :data:`TUCK`: the hand's travel configuration (the initial hand pose
  ``Hinit``, which travels with the base): its tuck, or while it holds an object that must
  stay upright, the carry configuration of that grasp (:meth:`Backend.upright_carry`).

Every hook returns a :class:`Verdict`. A false verdict carries a short reason that names
what failed ("base collides with table02", "no IK within 10 restarts"); the solver keeps
these reasons to explain an infeasible skeleton. A path hook that holds should return
the path it found (``Verdict.ok(path=..., resolution=...)``) and a hand-pose hook the
arm configuration it checked (``configuration=...``): the compiler keeps them as the
plan's trajectories (docs/trajectories.md). A backend that returns neither still
checks skeletons; its feasible verdicts just come without trajectories.

Optional, not a predicate: ``proximity(world, *, robot, base, arms, horizon=0.1)`` puts
``robot`` at ``base`` with its arms at ``arms`` (hand -> joint values; hands not named
tucked) in ``world``, with no IK and no planning, and returns a :class:`Proximity`.
Replaying trajectories (``skelcsp verify --replay``) asks it; a backend without it checks
skeletons but cannot replay. It is not a member of :class:`Backend`, so a backend
without it still is one.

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

__all__ = ["Backend", "Verdict", "World", "Held", "Proximity", "TUCK", "State"]

#: Hand-pose value meaning "the hand's travel configuration, relative to the base": its tuck,
#: or its carry configuration while it holds an object that must stay upright.
TUCK = "tuck"


#: A state of a motion in configuration space: (x, y, yaw) of a base, or an arm's joint
#: values in the description's order.
State = tuple[float, ...]


@dataclass(frozen=True)
class Verdict:
    """Whether a predicate holds and, when it does not, why.

    A verdict may also carry what proved it, for the caller to keep (all optional: a
    backend returning ``Verdict(holds, reason)`` is complete):

    * ``path`` -- from a path hook that holds: the motion found, as waypoints in
      configuration space from start to goal (a base: ``(x, y, yaw)`` with the arms
      tucked; an arm: its joint values at the fixed base). The motion is the straight
      line between consecutive waypoints (a base's yaw turning the shorter way).
    * ``resolution`` -- with ``path``: the path is collision-free at every state of that
      line spaced at most this much apart in each coordinate (m for x and y, rad for a
      yaw or a joint).
    * ``configuration`` -- from a hand-pose hook: the arm joint values the IK chose for
      the hand pose (the configuration that was checked).

    Equality and hashing look at the judgement (``holds``, ``reason``) only: two answers
    to one question are the same verdict whichever path proved it.
    """

    holds: bool
    reason: str = ""
    path: tuple[State, ...] | None = field(default=None, compare=False, repr=False)
    resolution: State | None = field(default=None, compare=False, repr=False)
    configuration: State | None = field(default=None, compare=False, repr=False)

    def __bool__(self) -> bool:
        return self.holds

    @classmethod
    def ok(cls, *, path=None, resolution=None, configuration=None) -> "Verdict":
        """A verdict that holds, with what proved it if the backend keeps that."""
        return cls(True, "", _states(path), None if resolution is None else tuple(map(float, resolution)),
                   None if configuration is None else tuple(map(float, configuration)))

    @classmethod
    def fail(cls, reason: str, *, configuration=None) -> "Verdict":
        """A verdict that does not hold, and why."""
        return cls(False, reason, configuration=None if configuration is None else tuple(map(float, configuration)))


def _states(path) -> tuple[State, ...] | None:
    if path is None:
        return None
    return tuple(tuple(float(v) for v in state) for state in path)


@dataclass(frozen=True)
class Proximity:
    """How near a robot (and what it holds) comes to everything else in one state.

    ``clearance`` is the smallest distance between one of its bodies and a body that is
    not its own (m), capped at the horizon it was asked with; ``nearest`` names that pair
    (None when nothing lies within the horizon). ``penetrations`` are the pairs in
    contact, its own links among themselves included, as ``(a, b, depth)`` with ``a <
    b``, deepest first; ``depth`` is how far they overlap (m, 0 for touching), None
    when the engine cannot measure it. Pairs a check would skip (a held object and its
    gripper links, a robot's allowed self-collisions) are left out.
    """

    clearance: float
    nearest: tuple[str, str] | None = None
    penetrations: tuple[tuple[str, str, float | None], ...] = ()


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
        """At ``base`` (arms in their travel configuration) the robot keeps its
        clearance from everything and ``obj`` lies within its arm's reach."""

    def placeable_base_pose(self, world: World, *, robot: str, obj: str, plane: str, base: Pose) -> Verdict:
        """At ``base`` (arms in their travel configuration, carrying what it holds) the
        robot keeps its clearance from everything and the plane's usable area lies
        within its arm's reach."""

    def graspable_hand_pose(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                            base: Pose, hand_pose: Pose) -> Verdict:
        """With the base at ``base``, the arm has an IK solution putting the hand at
        ``hand_pose``, collision-free, with the open fingers around ``obj``, which fits
        between them."""

    def upright_carry(self, world: World, *, robot: str, hand: str, obj: str, obj_pose: Pose,
                      grasp: Pose) -> Verdict:
        """Holding ``obj`` by ``grasp`` (the hand pose at which it is taken from
        ``obj_pose``), the arm has a travel configuration -- the one it holds the object
        in for base moves, and what :data:`TUCK` means while it holds it -- that keeps the
        object within its ``tilt`` bound of upright (always, when the object has none)."""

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

    def stackable_object_pose(self, world: World, *, obj: str, support: str, support_pose: Pose,
                              obj_pose: Pose) -> Verdict:
        """``obj`` at ``obj_pose`` rests on the top of the movable object ``support`` (at
        ``support_pose``): that top is flat (a box, a cylinder on an end) and takes the
        whole of ``obj``'s footprint, and ``obj`` touches nothing but ``support``. A
        false verdict says which: a top not flat, too small, an overhang, a collision."""

    def exchangeable_object_pose(self, world: World, *, robot: str, obj: str, base: Pose,
                                 obj_pose: Pose) -> Verdict:
        """With the base at ``base``, ``obj`` at ``obj_pose`` (in the air, where one hand
        hands it to another) lies within the arms' reach radius and touches nothing, the
        robot with its arms tucked included."""

    def givable_hand_pose(self, world: World, *, robot: str, hand: str, receiver: str, obj: str,
                          obj_pose: Pose, base: Pose, take: Pose, hand_pose: Pose) -> Verdict:
        """``hand``, holding ``obj`` with the grasp in ``world``, holds it out at
        ``obj_pose`` from ``hand_pose``, while ``receiver`` at ``take`` closes on it:
        ``obj`` fits between the receiver's open fingers; IK exists at ``base`` for both
        arms at once, and nothing collides, the two arms with each other included."""

    # -- path constraints ---------------------------------------------------------
    def valid_base_path(self, world: World, *, robot: str, start: Pose, goal: Pose) -> Verdict:
        """A collision-free SE(2) path of the base (arms in their travel configuration,
        carrying what the robot holds) from ``start`` to ``goal``; when it holds,
        ``path`` lists ``(x, y, yaw)`` waypoints from start to goal."""

    def valid_hand_path(self, world: World, *, robot: str, hand: str, base: Pose,
                        start: Pose | str, goal: Pose | str) -> Verdict:
        """A collision-free joint-space path of the arm at a fixed ``base`` between IK
        solutions of ``start`` and ``goal`` (either may be :data:`TUCK`), carrying
        what ``world`` says the hand holds; when it holds, ``path`` lists the arm's
        joint values from the start configuration to the goal's."""

    def valid_hand_path_beside(self, world: World, *, robot: str, other: str, other_pose: Pose,
                               hand: str, base: Pose, start: Pose | str, goal: Pose | str) -> Verdict:
        """As :meth:`valid_hand_path`, while the robot's ``other`` hand stays at
        ``other_pose`` (its IK solution at ``base``) with what it holds, instead of tucked."""
