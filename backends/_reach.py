"""Reach and inverse kinematics as the checks use them.

:class:`ArmIK` turns a simulator's IK into a function of the target alone: it descends
from the description's ``ik_seeds`` (default: the tuck), then from a fixed list of
restart configurations drawn once from the backend seed, keeps no solution whose arm hits
its own body or base, and memoizes per (robot, hand, base, target) so that pose and path
checks share one configuration per hand pose. It also finds the IK waypoints of a straight
line of the hand (:meth:`ArmIK.cartesian`), a shortcut for the path planner.

:meth:`ArmIK.reach` is how far a hand's grasp point gets from the robot's reach origin
(:func:`mount_point`) over the arm's joint limits, from forward kinematics: the largest
distance over :data:`REACH_SAMPLES` joint configurations drawn with a fixed seed, raised
by a local search from the farthest ones, plus :data:`REACH_MARGIN`. No IK solution lies
farther (IK stays within the limits), so a base-pose check that rejects a target beyond
it never rejects one IK reaches; ``benchmarks/reach.py`` verifies this on every shipped
robot. The bound depends on the URDF and the description only, and is kept on disk
(:func:`cache_dir`) under a digest of both.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import random
from pathlib import Path

import numpy as np

from skelcsp.backends import _motion as planning
from skelcsp.backends._staging import Staging
from skelcsp.backends.robot_files import resolve_urdf
from skelcsp.backends.simulator import Config
from skelcsp.schemas.geometry import Pose
from skelcsp.schemas.robot import RobotDescription

__all__ = ["ArmIK", "mount_point", "cache_dir", "disk_cached", "robot_digest", "REACH_SAMPLES", "REACH_MARGIN"]

#: Joint configurations sampled for a hand's reach bound, and what is added to the largest
#: distance found, m.
REACH_SAMPLES = 4000
REACH_MARGIN = 0.02
# Bumped whenever the bound is computed differently: old cache entries are then ignored.
_REACH_VERSION = 1


def cache_dir() -> Path:
    """Where computed robot facts are kept: ``$SKELCSP_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/skelcsp``, else ``~/.cache/skelcsp``."""
    if os.environ.get("SKELCSP_CACHE_DIR"):
        return Path(os.environ["SKELCSP_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "skelcsp"


def disk_cached(kind: str, digest: str, compute, decode, encode):
    """``compute()``'s value, kept on disk as ``cache_dir()/kind/digest.json``: read back
    by ``decode(document)`` (which raises ValueError, KeyError or TypeError on a document
    it does not accept: then it is computed again and rewritten), written by
    ``encode(value)`` through a temporary file, so concurrent processes never read half
    a file. A cache that cannot be written costs the computation next time, nothing else.
    """
    path = cache_dir() / kind / f"{digest}.json"
    try:
        return decode(json.loads(path.read_text()))
    except (OSError, ValueError, KeyError, TypeError):
        pass
    value = compute()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps(encode(value)))
        os.replace(tmp, path)
    except OSError:
        pass
    return value


def mount_point(desc: RobotDescription, base: Pose) -> np.ndarray:
    """World point a hand's reach is measured from: the base's ``reach_origin`` if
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
        # Where no solution was kept but some were found, the robot's own pair the first hit.
        self._self_hits: dict[tuple, tuple[str, str]] = {}
        self._restart_sets: dict[tuple, list[Config]] = {}
        self._reach: dict[tuple[str, str], float] = {}

    # -- reach -----------------------------------------------------------------------------
    def reach(self, robot: str, hand: str) -> float:
        """How far the hand's grasp point gets from the robot's reach origin (module
        docstring): from the disk cache, else computed and stored."""
        key = (robot, hand)
        found = self._reach.get(key)
        if found is not None:
            return found
        desc = self._robots[robot]
        found = disk_cached(
            "reach", robot_digest(desc, hand, REACH_SAMPLES, REACH_MARGIN, _REACH_VERSION),
            lambda: self._compute_reach(robot, hand),
            lambda doc: float(doc["reach"]),
            lambda reach: {"robot": desc.name, "hand": hand, "reach": reach,
                           "samples": REACH_SAMPLES, "margin": REACH_MARGIN})
        self._reach[key] = found
        return found

    def _compute_reach(self, robot: str, hand: str) -> float:
        staging, sim = self._staging, self._sim
        desc = self._robots[robot]
        staging.base(robot, Pose())
        origin = mount_point(desc, Pose())
        limits = np.asarray(sim.arm_limits(robot, hand), float)
        lo, hi = limits[:, 0], limits[:, 1]
        rng = random.Random(planning.stable_seed("reach", desc.name, hand))

        def distance(q) -> float:
            staging.arm(robot, hand, tuple(float(v) for v in q))
            return float(np.linalg.norm(np.asarray(sim.end_effector(robot, hand).xyz) - origin))

        samples = [np.array([rng.uniform(a, b) for a, b in limits]) for _ in range(REACH_SAMPLES)]
        scored = sorted(((distance(q), i) for i, q in enumerate(samples)), reverse=True)
        best = scored[0][0]
        # Coordinate ascent from the farthest few: the distance is smooth in the joints,
        # and its maximum (the arm stretched) lies on few joint limits.
        for d, i in scored[:8]:
            q = samples[i].copy()
            step = 0.2
            while step >= 0.005:
                improved = False
                for j in range(len(q)):
                    for sign in (1.0, -1.0):
                        trial = q.copy()
                        trial[j] = min(hi[j], max(lo[j], trial[j] + sign * step))
                        dt = distance(trial)
                        if dt > d + 1e-9:
                            q, d, improved = trial, dt, True
                if not improved:
                    step /= 2
            best = max(best, d)
        return round(best + REACH_MARGIN, 4)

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

    def _self_hit(self, robot: str) -> tuple[str, str] | None:
        """A pair of the robot's own links (or base) in contact, if any."""
        mine = f"{robot}/"
        return next(((a, b) for a, b in self._sim.collisions([robot]) if a.startswith(mine) and b.startswith(mine)),
                    None)

    def failure(self, robot: str, hand: str, base: Pose, target: Pose, what: str = "") -> str:
        """Why :meth:`solve` gave None for this target (``what`` names it in the text):
        no descent converged, or every solution found hit the robot itself (which pair)."""
        hit = self._self_hits.get((robot, hand, base, target))
        why = f"no IK solution{what} ({self.restarts} restarts"
        if hit is None:
            return why + ")"
        return why + f"; the solutions found hit the robot itself: {hit[0]} with {hit[1]})"

    def solve(self, robot: str, hand: str, base: Pose, target: Pose, first: Config | None = None) -> Config | None:
        """The arm configuration the checks use for the hand at ``target`` with the base
        at ``base``, or None. ``first`` is a configuration to descend from before the IK
        seeds (the tuck, for a carry configuration near it)."""
        key = (robot, hand, base, target) if first is None else (robot, hand, base, target, first)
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
        seeds = self.seeds(robot, hand) if first is None else [tuple(first)] + self.seeds(robot, hand)
        if self._sim.single_descent_ik:
            randoms, per_call = self.restarts, {"restarts": 0}
        else:  # a simulator that runs its own restarts
            randoms, per_call = 2, {}
        candidates = []
        restart_set = self._restart_set(robot, hand, randoms)
        found = None
        hit = None
        for attempt in range(len(seeds) + randoms):
            seeded = attempt < len(seeds)
            start = seeds[attempt] if seeded else restart_set[attempt - len(seeds)]
            staging.arm(robot, hand, start)
            q = staging.solve_ik(robot, hand, target, rng, **per_call)
            if q is None:
                continue
            q = tuple(float(v) for v in q)
            staging.arm(robot, hand, q)
            pair = self._self_hit(robot)
            if pair is not None:
                hit = hit or pair
                continue
            if seeded:
                found = q
                break
            candidates.append(q)
        if found is None and candidates:
            ref = seeds[0]
            found = min(candidates, key=lambda c: sum((a - b) ** 2 for a, b in zip(c, ref)))
        if found is None and hit is not None:
            self._self_hits[key] = hit
        self.memo[key] = found
        return found

    def upright_line(self, robot: str, hand: str, base: Pose, configs: tuple[Config, Config],
                     up: np.ndarray, bound: float, step: float = 0.05) -> list[Config] | None:
        """Waypoints from ``configs[0]`` to ``configs[1]`` keeping ``up`` (a direction in
        the hand's frame, the held object's z axis) within ``bound`` of the vertical:
        each step heads straight for the goal configuration, and where that tilts the
        object more than half the bound the hand is turned back upright (the least
        rotation about the grasp point) by one IK descent. None when the tilt cannot be
        held (a descent fails or jumps more than 0.3 rad on a joint while the tilt is
        beyond the bound) or the steps do not close in on the goal. Needs a simulator
        whose IK is one descent from the current configuration; the path's checks
        decide whether the result is kept.
        """
        if not self._sim.single_descent_ik:
            return None
        staging = self._staging
        staging.base(robot, base)
        q, goal = np.asarray(configs[0], float), np.asarray(configs[1], float)
        n = max(2, math.ceil(float(np.max(np.abs(goal - q))) / step))
        rng = random.Random(0)   # unused with restarts=0: each step is one descent
        vertical = np.array([0.0, 0.0, 1.0])
        waypoints = []
        for i in range(1, n):
            ahead = q + (goal - q) / (n - i + 1)
            staging.arm(robot, hand, tuple(float(v) for v in ahead))
            ee = self._sim.end_effector(robot, hand)
            u = ee.rotation() @ up
            axis = np.cross(u, vertical)
            angle = math.atan2(float(np.linalg.norm(axis)), float(u @ vertical))
            q = ahead
            if angle > bound / 2:
                turn = Pose.from_axis_angle(tuple(axis / np.linalg.norm(axis)), angle)
                target = Pose(ee.xyz) * turn * Pose((0.0, 0.0, 0.0), ee.quat)
                solved = staging.solve_ik(robot, hand, target, rng, restarts=0)
                if solved is not None and float(np.max(np.abs(np.asarray(solved) - ahead))) <= 0.3:
                    q = np.asarray(solved, float)
                elif angle > bound:
                    return None
            waypoints.append(tuple(float(v) for v in q))
        if float(np.max(np.abs(goal - q))) > 2 * step:
            return None
        return waypoints

    def carried_route(self, robot: str, hand: str, base: Pose, configs: tuple[Config, Config],
                      up: np.ndarray, rise: float | None, step: float = 0.02,
                      turn_step: float = 0.05) -> list[Config] | None:
        """Waypoints carrying the hand's object exactly upright -- ``up`` (its z axis in
        the hand's frame) vertical -- between the hand poses of ``configs``: along the
        straight line (``rise`` None) or up ``rise`` m above the higher end, across and
        down. The hand turns about the vertical only, from the start's heading to the
        goal's; each waypoint is one IK descent from the previous one. None when a
        descent fails, a joint jumps more than 0.3 rad, or the route does not end near
        the goal configuration; the path's checks decide whether the result is kept.

        A joint-space search for an upright path looks for a thin set (the tilt bound)
        in 7 dimensions and wastes its budget; along this route the object is upright
        by construction, so what remains to check is collisions.
        """
        if not self._sim.single_descent_ik:
            return None
        staging = self._staging
        staging.base(robot, base)
        ends = []
        for q in configs:
            staging.arm(robot, hand, q)
            ends.append(self._sim.end_effector(robot, hand))
        vertical = np.array([0.0, 0.0, 1.0])

        def upright(ee: Pose) -> np.ndarray:
            """The hand's rotation turned (least) so that ``up`` is vertical."""
            u = ee.rotation() @ up
            axis = np.cross(u, vertical)
            norm = float(np.linalg.norm(axis))
            angle = math.atan2(norm, float(u @ vertical))
            if norm < 1e-9:
                return np.asarray(ee.quat) if angle < 1.0 else None
            return np.asarray((Pose.from_axis_angle(tuple(axis / norm), angle) * Pose((0.0, 0.0, 0.0), ee.quat)).quat)

        qa, qb = upright(ends[0]), upright(ends[1])
        if qa is None or qb is None:
            return None
        if float(np.dot(qa, qb)) < 0:
            qb = -qb
        a, b = np.asarray(ends[0].xyz), np.asarray(ends[1].xyz)
        corners = [a, b]
        if rise is not None:
            top = max(a[2], b[2]) + rise
            corners = [a, np.array([a[0], a[1], top]), np.array([b[0], b[1], top]), b]
        legs = [float(np.linalg.norm(y - x)) for x, y in zip(corners, corners[1:])]
        length = sum(legs)
        turn = 2 * math.acos(min(1.0, abs(float(np.dot(qa, qb)))))
        n = max(2, math.ceil(max(length / step, turn / turn_step)))
        rng = random.Random(0)   # unused with restarts=0: each step is one descent
        previous, goal_q = np.asarray(configs[0], float), np.asarray(configs[1], float)
        waypoints = []
        for i in range(1, n):
            s = length * i / n
            leg = 0
            while leg < len(legs) - 1 and s > legs[leg]:
                s -= legs[leg]
                leg += 1
            x, y = corners[leg], corners[leg + 1]
            xyz = x + (y - x) * (s / legs[leg] if legs[leg] > 0 else 1.0)
            target = Pose(tuple(float(v) for v in xyz), tuple(float(v) for v in _slerp(qa, qb, i / n)))
            # Descending from a step along the joint line towards the goal configuration
            # keeps the redundant arm's null space from drifting to another branch; from
            # the previous waypoint, 2 cm away, when that descent does not converge.
            ahead = previous + (goal_q - previous) / (n - i + 1)
            for seed in (ahead, previous):
                staging.arm(robot, hand, tuple(float(v) for v in seed))
                q = staging.solve_ik(robot, hand, target, rng, restarts=0)
                if q is not None and float(np.max(np.abs(np.asarray(q) - previous))) <= 0.3:
                    break
            else:
                return None
            previous = np.asarray(q, float)
            waypoints.append(tuple(float(v) for v in q))
        if float(np.max(np.abs(previous - np.asarray(configs[1], float)))) > 0.3:
            return None
        return waypoints

    def from_above(self, robot: str, hand: str, base: Pose, configs: tuple[Config, Config], end: Pose,
                   rise: float) -> list[Config] | None:
        """Waypoints from ``configs[0]`` to ``configs[1]`` (the arm at the hand pose
        ``end``) that come down onto ``end`` from ``rise`` m straight above it: the
        joint motion to the configuration above (one IK descent from ``configs[1]``,
        so on its branch), then the straight line down. A hand reaching for a pose at
        a table top arrives so; heading straight for it, the arm sweeps its wrist
        through the table. None when either part cannot be built; the path's checks
        decide whether the result is kept."""
        if not self._sim.single_descent_ik:
            return None
        staging = self._staging
        staging.base(robot, base)
        above = Pose((end.xyz[0], end.xyz[1], end.xyz[2] + rise), end.quat)
        staging.arm(robot, hand, configs[1])
        rng = random.Random(0)   # unused with restarts=0: one descent from the goal's branch
        q = staging.solve_ik(robot, hand, above, rng, restarts=0)
        if q is None:
            return None
        q = tuple(float(v) for v in q)
        down = self.cartesian(robot, hand, base, above, end, (q, configs[1]))
        return None if down is None else [q, *down]

    def cartesian(self, robot: str, hand: str, base: Pose, start: Pose, goal: Pose,
                  configs: tuple[Config, Config], limits: tuple[float, float] = (0.3, 0.5)) -> list[Config] | None:
        """Waypoints moving the hand along the straight line (and shortest rotation) from
        ``start`` to ``goal``, each solved by IK from the previous one; None when the
        line is longer than ``limits`` (m, rad), leaves the IK branch or does not end at
        the goal's configuration.

        Pre-grasp, lift, lower and retract motions are such lines; the straight joint
        motion between their end configurations can sweep a finger into the object
        where the hand's straight line does not. Needs a simulator whose IK is one
        descent from the current configuration.
        """
        if not self._sim.single_descent_ik:
            return None
        dist, ang = start.distance(goal)
        if dist > limits[0] or ang > limits[1]:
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


def robot_digest(desc: RobotDescription, hand: str, *parts) -> str:
    """A digest of what a robot's hand is -- its URDF's bytes, its description -- and of
    ``parts`` (how a fact about it is computed)."""
    urdf, _ = resolve_urdf(desc.urdf, desc.source)
    h = hashlib.blake2b(digest_size=16)
    h.update(urdf.read_bytes())
    h.update(desc.model_dump_json().encode())
    h.update(repr((hand, *parts)).encode())
    return h.hexdigest()


def _slerp(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    dot = min(1.0, float(np.dot(a, b)))
    if dot > 0.9995:
        q = a + t * (b - a)
        return q / np.linalg.norm(q)
    theta = math.acos(dot)
    return (math.sin((1 - t) * theta) * a + math.sin(t * theta) * b) / math.sin(theta)
