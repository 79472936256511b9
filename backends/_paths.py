"""What the path constraints hand the planner (:mod:`skelcsp.backends._motion`): the two
validity functions of a motion, and the waypoint shortcuts tried before OMPL.
"""

from __future__ import annotations

import math
from typing import Callable, Iterable

__all__ = ["validity", "base_vias", "pose_detours", "joint_detours"]

Pairs = list[tuple[str, str]]


def validity(place: Callable, collide: Callable[[float], Pairs], ends_ok: Iterable[Pairs],
             margin: float):
    """Planning and dense validity functions for states that ``place(state)`` puts in the
    simulator; ``collide(margin)`` lists the pairs that matter closer than ``margin``.

    The planning function keeps ``margin`` of clearance, except that pairs already within
    it at an end of the motion (``ends_ok``) are tolerated down to contact: the motion has
    to start and end there anyway (fingers just above a table at a grasp). The dense
    function, for the re-check of a planned path, asks for contact only.
    """
    tolerated = {p for pairs in ends_ok for p in pairs}

    def dense(state) -> bool:
        place(state)
        return not collide(0.0)

    def plan(state) -> bool:
        place(state)
        near = collide(margin)
        if not near:
            return True
        if any(p not in tolerated for p in near):
            return False
        return not collide(0.0)

    return plan, dense


def base_vias(s, g) -> list[list[tuple]]:
    """One-waypoint detours for a base move from ``s`` to ``g`` (x, y, yaw), shortest
    first: points around the goal and the start (0.9 and 1.3 m away, 8 directions),
    reached with the goal's yaw. Going around a table to its far side is such a detour;
    when one is free the move needs no random numbers at all."""
    vias = []
    for cx, cy in ((g[0], g[1]), (s[0], s[1])):
        for r in (0.9, 1.3):
            for k in range(8):
                a = k * math.pi / 4
                vias.append((cx + r * math.cos(a), cy + r * math.sin(a), g[2]))

    def length(v):
        return math.hypot(v[0] - s[0], v[1] - s[1]) + math.hypot(g[0] - v[0], g[1] - v[1])

    return [[v] for v in sorted(vias, key=length)]


def pose_detours(a: tuple, b: tuple, poses: list[tuple]) -> list[list[tuple]]:
    """Two-waypoint detours of an arm from ``a`` to ``b`` through a natural arm pose
    (an IK seed): unfold into it at ``a``'s first joint, swing the first joint round in
    it, fold out of it at ``b``'s. A tucked arm folded behind the robot reaches the table
    in front this way, where the straight motion through the pose sweeps the hand
    through the robot's own base."""
    return [[(a[0],) + tuple(p[1:]), (b[0],) + tuple(p[1:])] for p in poses if a[0] != b[0]]


def joint_detours(a: tuple, b: tuple) -> list[list[tuple]]:
    """One-waypoint detours of an arm from ``a`` to ``b``: move the first k joints first,
    or the last ones first (swing the folded arm round, then unfold; or unfold, then
    swing)."""
    out = []
    for k in range(1, len(a)):
        out.append([tuple(b[:k]) + tuple(a[k:])])
        out.append([tuple(a[:k]) + tuple(b[k:])])
    return out
