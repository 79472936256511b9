"""Carrying upright: the arm configuration a hand travels in while it holds an object.

An empty hand travels tucked. A hand holding an object travels in the tuck too when the
object does not care how it is held (its ``tilt`` is null) or when the tuck already holds
it within its tilt bound; otherwise in a *carry configuration* chosen for the grasp: IK
puts the object upright -- its z axis vertical -- at one of a few places (30 cm above the
centre of the base's top, where the tuck holds it, 45 cm above the base's top, 60 and 90
cm above the reach origin over the base's centre, 35 cm in front of the reach origin and
25 cm above it), turned about the vertical by one of :data:`CARRY_TURNS` headings
(nearest the tuck's first), descending from the IK seeds (the branch grasps are solved
on). A candidate counts if the object touches no link of the robot but the gripper's;
the first that reaches no more than :data:`CARRY_REACH_OUT` out of the base's footprint
is taken (a carry configuration is what every base move of the robot drives around),
else the one reaching out least. The choice is a function of the robot, hand, object and grasp alone (and the backend's seed, which
draws the IK restarts), and is memoized, in memory and on disk next to the reach bounds
(:func:`~skelcsp.backends._reach.disk_cached`) under a digest of everything it depends on:
a search costs up to 48 IK solves, and every grasp candidate of every object asks one.

The tilt of an object is the angle between its z axis and the vertical (objects stand
on their z axis in scenes and placements).
"""

from __future__ import annotations

import hashlib
import math
from typing import Callable

import numpy as np

from skelcsp.backends._reach import ArmIK, disk_cached, mount_point
from skelcsp.backends.simulator import Config
from skelcsp.schemas.geometry import Pose
from skelcsp.schemas.robot import RobotDescription

__all__ = ["Carry", "tilt", "CARRY_TURNS", "CARRY_REACH_OUT"]

#: Headings about the vertical tried for a carried object, a full turn in equal steps.
CARRY_TURNS = 8
#: How far out of its base's footprint a carry configuration may reach and be taken at
#: once, m; beyond it the search goes on for the one reaching out least. Measured against
#: 5 cm over the bench grid's 36 P1/P2 checks and 9 shipped examples (docs/backends.md):
#: the first places' candidates mostly reach 8-20 cm out, and from them OMPL is left
#: shorter plans (80,000 states checked instead of 99,000; 0.90x of the seconds).
CARRY_REACH_OUT = 0.15
# Bumped whenever the choice is made differently: old cache entries are then ignored.
_CARRY_VERSION = 1


def tilt(obj_rotation: np.ndarray) -> float:
    """How far an object with this world rotation is tilted from upright, rad."""
    return math.acos(max(-1.0, min(1.0, float(obj_rotation[2, 2]))))


class Carry:
    """The travel configuration of each hand holding each object by each grasp.

    ``tucked`` maps (robot, hand) to the tucked end effector in the base frame; ``fit``
    answers, with the arm at a configuration and the object held by ``rel``, None when the
    object touches a link of the robot but the gripper's, else how far the robot reaches
    out of its base's footprint (m, 0 inside it). ``context`` (robot, hand, object) names
    what else the choice depends on (the engine, the robot's files, the object's shape,
    the seed); with it, choices are kept on disk.
    """

    def __init__(self, ik: ArmIK, robots: dict[str, RobotDescription], tucked: dict[tuple[str, str], Pose],
                 fit: Callable[[str, str, str, Pose, Config], float | None],
                 context: Callable[[str, str, str], str] | None = None):
        self._ik = ik
        self._robots = robots
        self._tucked = tucked
        self._fit = fit
        self._context = context
        self._memo: dict[tuple, Config | None] = {}

    def config(self, robot: str, hand: str, obj: str, rel: Pose, bound: float | None) -> Config | None:
        """The arm configuration for travelling with ``obj`` held by ``rel`` (the hand
        in the object's frame) within ``bound`` of upright (None: any tilt); None when
        no candidate is found."""
        tuck = tuple(self._robots[robot].hands[hand].tuck)
        if bound is None:
            return tuck
        key = (robot, hand, obj, rel, bound)
        if key in self._memo:
            return self._memo[key]
        held_tucked = self._tucked[(robot, hand)] * rel.inverse()
        if tilt(held_tucked.rotation()) <= bound:
            found = tuck
        else:
            found = self._stored(robot, hand, obj, rel, bound, lambda: self._search(robot, hand, obj, rel, held_tucked))
        self._memo[key] = found
        return found

    def _stored(self, robot: str, hand: str, obj: str, rel: Pose, bound: float, search) -> Config | None:
        """``search()``'s answer, from the disk cache when it holds it."""
        if self._context is None:
            return search()
        h = hashlib.blake2b(digest_size=16)
        h.update(repr((self._context(robot, hand, obj), rel.xyz, rel.quat, bound, CARRY_TURNS,
                       CARRY_REACH_OUT, _CARRY_VERSION)).encode())
        joints = len(self._robots[robot].hands[hand].arm_joints)

        def decode(doc) -> Config | None:
            if doc["config"] is None:
                return None
            config = tuple(float(v) for v in doc["config"])
            if len(config) != joints or not all(math.isfinite(v) for v in config):
                raise ValueError("not a configuration of this arm")
            return config

        return disk_cached("carry", h.hexdigest(), search, decode,
                           lambda found: {"robot": robot, "hand": hand, "object": obj,
                                          "config": None if found is None else list(found)})

    def _search(self, robot: str, hand: str, obj: str, rel: Pose, held_tucked: Pose) -> Config | None:
        desc = self._robots[robot]
        x_axis = held_tucked.rotation()[:, 0]
        first = math.atan2(x_axis[1], x_axis[0]) if math.hypot(x_axis[0], x_axis[1]) > 1e-6 else 0.0
        top = desc.base.size[2]
        origin = mount_point(desc, Pose())
        places = [np.array([0.0, 0.0, top + 0.3]), np.asarray(held_tucked.xyz), np.array([0.0, 0.0, top + 0.45]),
                  np.array([0.0, 0.0, origin[2] + 0.6]), np.array([0.0, 0.0, origin[2] + 0.9]),
                  origin + np.array([0.35, 0.0, 0.25])]
        step = 2 * math.pi / CARRY_TURNS
        turns = sorted(range(CARRY_TURNS), key=lambda k: (min(k, CARRY_TURNS - k), k))
        best, least = None, math.inf
        for place in places:
            for k in turns:
                upright = Pose.from_xy_yaw(float(place[0]), float(place[1]), first + k * step, z=float(place[2]))
                q = self._ik.solve(robot, hand, Pose(), upright * rel)
                if q is None:
                    continue
                out = self._fit(robot, hand, obj, rel, q)
                if out is None:
                    continue
                if out <= CARRY_REACH_OUT:
                    return q
                if out < least:
                    best, least = q, out
        return best
