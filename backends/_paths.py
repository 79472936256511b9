"""What the path constraints hand the planner (:mod:`skelcsp.backends._motion`): the two
validity functions of a motion, the waypoint shortcuts tried before OMPL, and the
outlines a floor map (:mod:`skelcsp.backends._floor`) is built from.
"""

from __future__ import annotations

import math
from typing import Callable, Iterable

import numpy as np

from skelcsp.backends._floor import Outline, box_outline, points_outline
from skelcsp.backends._shapes import boundary
from skelcsp.backends.scene_model import plane_boxes
from skelcsp.backends.simulator import Box
from skelcsp.schemas.geometry import Pose
from skelcsp.schemas.scene import Scene

__all__ = ["validity", "base_vias", "pose_detours", "joint_detours", "scene_outlines", "box_outlines"]

Pairs = list[tuple[str, str]]


def validity(place: Callable, collide: Callable[[float], Pairs], ends_ok: Iterable[Pairs],
             margin: float, dense_margin: float = 0.0):
    """Planning and dense validity functions for states that ``place(state)`` puts in the
    simulator; ``collide(margin)`` lists the pairs that matter closer than ``margin``.

    The planning function keeps ``margin`` of clearance, the dense one, for the re-check
    of a planned path, ``dense_margin`` (contact only when 0). Pairs already within the
    margin at an end of the motion (``ends_ok``) are tolerated down to contact by both:
    the motion has to start and end there anyway (fingers just above a table at a grasp,
    a base that starts near a wall).
    """
    tolerated = {p for pairs in ends_ok for p in pairs}

    def keeps(state, m: float) -> bool:
        place(state)
        near = collide(m)
        if not near:
            return True
        if m <= 0.0 or any(p not in tolerated for p in near):
            return False
        return not collide(0.0)

    def dense(state) -> bool:
        return keeps(state, dense_margin)

    def plan(state) -> bool:
        return keeps(state, margin)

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


def scene_outlines(scene: Scene, objects: Iterable[tuple[str, Pose]]) -> list[Outline]:
    """The floor outlines of a scene's fixed bodies (every plane's top and legs, every
    obstacle) and of the movable ``objects`` resting at the given poses."""
    out = []
    for plane in scene.planes.values():
        c, s = math.cos(plane.yaw), math.sin(plane.yaw)
        for size, (x, y, z) in plane_boxes(plane):
            out.append(box_outline(size, (plane.center[0] + c * x - s * y, plane.center[1] + s * x + c * y, z),
                                   plane.yaw))
    for name, body in scene.obstacles.items():
        centre = scene.body_center(name)
        if body.shape == "box":
            out.append(box_outline(body.size, centre, body.yaw))
        else:
            out.append(points_outline(boundary(body, Pose(centre))))
    for name, pose in objects:
        out.append(points_outline(boundary(scene.objects[name], pose)))
    return out


def box_outlines(boxes: Iterable[Box], grow: float = 0.0) -> list[Outline]:
    """Outlines of axis-aligned boxes (a simulator's bounding boxes), each grown by
    ``grow`` on every side; never exact."""
    out = []
    for lo, hi in boxes:
        x0, y0, x1, y1 = lo[0] - grow, lo[1] - grow, hi[0] + grow, hi[1] + grow
        out.append(Outline(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]]), (lo[2] - grow, hi[2] + grow)))
    return out
