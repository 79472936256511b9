"""Reach and inverse kinematics as the checks use them.

:class:`ArmIK` turns a simulator's IK into a function of the target alone: it descends
from the description's ``ik_seeds`` (default: the tuck), then from a fixed list of
restart configurations drawn once from the backend seed, keeps no solution whose arm hits
its own body or base, and memoizes per (robot, hand, base, target) so that pose and path
checks share one configuration per hand pose. It also finds the IK waypoints of a straight
line of the hand (:meth:`ArmIK.cartesian`), a shortcut for the path planner.
"""

from __future__ import annotations

import math
import random

import numpy as np

from skelcsp.backends import _motion as planning
from skelcsp.backends._staging import Staging
from skelcsp.backends.simulator import Config
from skelcsp.schemas.geometry import Pose
from skelcsp.schemas.robot import RobotDescription

__all__ = ["ArmIK", "mount_point"]


def mount_point(desc: RobotDescription, base: Pose) -> np.ndarray:
    """World point that ``reach_radius`` is measured from: the base's ``reach_origin`` if
    it gives one (a URDF that is its own base mounts on the floor), else the arm mount."""
    b = desc.base
    return np.asarray((base * Pose(b.reach_origin if b.reach_origin is not None else b.mount)).xyz)


class ArmIK:
    """Deterministic, memoized IK for every hand of the robots, through ``staging``.

    ``restarts`` is the number of random restarts after the seeds. ``memo`` maps (robot,
    hand, base, target) to the configuration the checks use, or None.
    """

    def __init__(self, staging: Staging, robots: dict[str, RobotDescription], seed: int, restarts: int):
        self._staging = staging
        self._sim = staging.sim
        self._robots = robots
        self._seed = seed
        self.restarts = restarts
        self.memo: dict[tuple, Config | None] = {}
        self._restart_sets: dict[tuple, list[Config]] = {}

    def seeds(self, robot: str, hand: str) -> list[Config]:
        """The configurations every descent for this hand starts from first."""
        h = self._robots[robot].hands[hand]
        return [tuple(s) for s in h.ik_seeds] or [tuple(h.tuck)]

    def _restart_set(self, robot: str, hand: str, n: int) -> list[Config]:
        """The random restart configurations, one fixed list per arm (drawn once from the
        backend seed): every target restarts from the same configurations, so nearby
        targets that need a restart land on the same branch, as with the seeds."""
        key = (robot, hand, n)
        found = self._restart_sets.get(key)
        if found is None:
            rng = random.Random(planning.stable_seed(self._seed, "ik-restarts", robot, hand))
            limits = self._sim.arm_limits(robot, hand)
            found = [tuple(rng.uniform(a, b) for a, b in limits) for _ in range(n)]
            self._restart_sets[key] = found
        return found

    def _self_collides(self, robot: str) -> bool:
        mine = f"{robot}/"
        return any(a.startswith(mine) and b.startswith(mine) for a, b in self._sim.collisions([robot]))

    def solve(self, robot: str, hand: str, base: Pose, target: Pose) -> Config | None:
        """The arm configuration the checks use for the hand at ``target`` with the base
        at ``base``, or None."""
        key = (robot, hand, base, target)
        if key in self.memo:
            return self.memo[key]
        staging = self._staging
        staging.base(robot, base)
        # The robot's other arms tucked: which solutions hit the robot's own body must not
        # depend on where an earlier query left them.
        for other in self._robots[robot].hands:
            if other != hand:
                staging.arm(robot, other, staging.tuck(robot, other))
        rng = random.Random(planning.stable_seed(self._seed, "ik", key))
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
        seeds = self.seeds(robot, hand)
        if self._sim.single_descent_ik:
            randoms, per_call = self.restarts, {"restarts": 0}
        else:  # a simulator that runs its own restarts
            randoms, per_call = 2, {}
        candidates = []
        restart_set = self._restart_set(robot, hand, randoms)
        found = None
        for attempt in range(len(seeds) + randoms):
            seeded = attempt < len(seeds)
            start = seeds[attempt] if seeded else restart_set[attempt - len(seeds)]
            staging.arm(robot, hand, start)
            q = staging.solve_ik(robot, hand, target, rng, **per_call)
            if q is None:
                continue
            q = tuple(float(v) for v in q)
            staging.arm(robot, hand, q)
            if self._self_collides(robot):
                continue
            if seeded:
                found = q
                break
            candidates.append(q)
        if found is None and candidates:
            ref = seeds[0]
            found = min(candidates, key=lambda c: sum((a - b) ** 2 for a, b in zip(c, ref)))
        self.memo[key] = found
        return found

    def cartesian(self, robot: str, hand: str, base: Pose, start: Pose, goal: Pose,
                  configs: tuple[Config, Config]) -> list[Config] | None:
        """Waypoints moving the hand along the straight line (and shortest rotation) from
        ``start`` to ``goal``, each solved by IK from the previous one; None when the
        line is long, leaves the IK branch or does not end at the goal's configuration.

        Pre-grasp, lift, lower and retract motions are such lines; the straight joint
        motion between their end configurations can sweep a finger into the object
        where the hand's straight line does not. Needs a simulator whose IK is one
        descent from the current configuration.
        """
        if not self._sim.single_descent_ik:
            return None
        dist, ang = start.distance(goal)
        if dist > 0.3 or ang > 0.5:
            return None
        n = max(2, math.ceil(max(dist / 0.01, ang / 0.05)))
        staging = self._staging
        staging.base(robot, base)
        staging.arm(robot, hand, configs[0])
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
            q = staging.solve_ik(robot, hand, target, rng, restarts=0)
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
