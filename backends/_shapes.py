"""The pure geometry of the checks: object shapes against hands and planes, and the pose
relations between hand poses. No simulator: both backends answer these identically.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skelcsp.backends.protocol import Verdict
from skelcsp.schemas.geometry import Pose
from skelcsp.schemas.scene import Body, Plane

__all__ = ["boundary", "width_across", "between_fingers", "upright", "in_plane_frame",
           "plane_area_distance", "backed_off", "lifted", "Top", "flat_top"]


def boundary(body: Body, pose: Pose) -> np.ndarray:
    """World points on the body's outline: box corners, cylinder rims, a sphere's poles
    and its equator."""
    if body.shape == "box":
        h = np.asarray(body.size) / 2
        local = np.array([[sx * h[0], sy * h[1], sz * h[2]]
                          for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    elif body.shape == "sphere":
        r = body.size[0] / 2
        t = np.linspace(0, 2 * math.pi, 32, endpoint=False)
        rim = np.stack([r * np.cos(t), r * np.sin(t), np.zeros_like(t)], axis=1)
        local = np.vstack([rim, [[0.0, 0.0, r], [0.0, 0.0, -r]]])
    else:
        r, hh = body.size[0] / 2, body.size[1] / 2
        t = np.linspace(0, 2 * math.pi, 32, endpoint=False)
        rim = np.stack([r * np.cos(t), r * np.sin(t), np.zeros_like(t)], axis=1)
        local = np.vstack([rim + [0, 0, hh], rim - [0, 0, hh]])
    return local @ pose.rotation().T + np.asarray(pose.xyz)


def width_across(body: Body, pose: Pose, axis_world: np.ndarray) -> float:
    """The body's extent along a world direction."""
    a = pose.rotation().T @ axis_world
    if body.shape == "box":
        return float(np.sum(np.abs(a) * np.asarray(body.size)))
    if body.shape == "sphere":
        return body.size[0]
    c = min(1.0, abs(float(a[2])))
    return body.size[0] * math.sqrt(1 - c * c) + body.size[1] * c


def between_fingers(body: Body, pose: Pose, hand_pose: Pose) -> bool:
    """Whether the fingers' closing line (the hand's y axis through its origin) meets
    the body: closing the fingers would then catch it."""
    r = pose.rotation()
    p = r.T @ (np.asarray(hand_pose.xyz) - np.asarray(pose.xyz))
    d = r.T @ hand_pose.rotation()[:, 1]
    if body.shape == "box":
        lo, hi = -math.inf, math.inf
        for i, h in enumerate(np.asarray(body.size) / 2):
            if abs(d[i]) < 1e-12:
                if abs(p[i]) > h:
                    return False
                continue
            t0, t1 = sorted(((-h - p[i]) / d[i], (h - p[i]) / d[i]))
            lo, hi = max(lo, t0), min(hi, t1)
        return lo <= hi
    if body.shape == "sphere":
        # Distance from the centre to the closing line.
        return float(np.linalg.norm(p - np.dot(p, d) / np.dot(d, d) * d)) <= body.size[0] / 2
    rad, hh = body.size[0] / 2, body.size[1] / 2
    if abs(d[2]) < 1e-12:
        if abs(p[2]) > hh:
            return False
        t0, t1 = -10.0, 10.0
    else:
        t0, t1 = sorted(((-hh - p[2]) / d[2], (hh - p[2]) / d[2]))
    # Closest approach of the line's xy part to the axis, within [t0, t1].
    a = d[0] ** 2 + d[1] ** 2
    t = 0.0 if a < 1e-12 else -(p[0] * d[0] + p[1] * d[1]) / a
    t = min(max(t, t0), t1)
    return math.hypot(p[0] + t * d[0], p[1] + t * d[1]) <= rad


def upright(body: Body, pose: Pose) -> bool:
    """Whether the body at ``pose`` stands on a face: a box on any face, a cylinder on
    an end or on its side; a sphere rests whatever its orientation."""
    r = pose.rotation()
    if body.shape == "box":
        return float(np.max(np.abs(r[2, :]))) > 1 - 1e-4
    if body.shape == "sphere":
        return True
    az = abs(float(r[2, 2]))
    return az > 1 - 1e-4 or az < 1e-4


def in_plane_frame(plane: Plane, x, y):
    """World ``x``, ``y`` (numbers or arrays) as coordinates along the plane's own axes,
    from its centre."""
    c, s = math.cos(plane.yaw), math.sin(plane.yaw)
    dx, dy = x - plane.center[0], y - plane.center[1]
    return c * dx + s * dy, -s * dx + c * dy


def plane_area_distance(point, plane: Plane, padding: float, z: float) -> float:
    """Distance from the world ``point`` to the plane's usable area (its top less
    ``padding`` on every side) raised to height ``z``."""
    u, v = in_plane_frame(plane, point[0], point[1])
    hu, hv = max(0.0, plane.size[0] / 2 - padding), max(0.0, plane.size[1] / 2 - padding)
    nu, nv = min(max(u, -hu), hu), min(max(v, -hv), hv)
    return math.sqrt((u - nu) ** 2 + (v - nv) ** 2 + (point[2] - z) ** 2)


@dataclass(frozen=True)
class Top:
    """The flat top face of a body: a rectangle (``half`` lengths along the horizontal
    unit ``axes``) or a disc (``radius``), centred at ``centre`` (x, y) at height ``z``."""

    z: float
    centre: np.ndarray
    axes: np.ndarray | None = None
    half: np.ndarray | None = None
    radius: float | None = None

    def size_text(self) -> str:
        if self.radius is not None:
            return f"{2 * self.radius:.3f} m across"
        return f"{2 * self.half[0]:.3f} x {2 * self.half[1]:.3f} m"

    def extent(self, xy: np.ndarray) -> tuple[float, float]:
        """How far world points ``xy`` (n x 2) spread, against how far the top does: along
        each edge for a rectangle (the larger excess), from their centre for a disc."""
        d = xy - self.centre
        if self.radius is not None:
            mid = (xy.max(axis=0) + xy.min(axis=0)) / 2
            return float(np.max(np.linalg.norm(xy - mid, axis=1))), self.radius
        uv = d @ self.axes.T
        spread = (uv.max(axis=0) - uv.min(axis=0)) / 2
        k = int(np.argmax(spread - self.half))
        return float(spread[k]), float(self.half[k])

    def overhang(self, xy: np.ndarray) -> float:
        """How far the furthest of world points ``xy`` (n x 2) lies outside the top, m
        (<= 0: all inside)."""
        d = xy - self.centre
        if self.radius is not None:
            return float(np.max(np.linalg.norm(d, axis=1))) - self.radius
        uv = np.abs(d @ self.axes.T)
        return float(np.max(uv - self.half))


def flat_top(body: Body, pose: Pose) -> Top | str:
    """The flat top of ``body`` at ``pose``, or why it has none: a sphere's top is a point,
    a cylinder lying on its side has a line on top, a tilted box an edge."""
    r = pose.rotation()
    centre = np.asarray(pose.xyz[:2])
    if body.shape == "sphere":
        return "a sphere has no flat top"
    if body.shape == "cylinder":
        if abs(float(r[2, 2])) < 1 - 1e-4:
            return "a cylinder not standing on an end has no flat top"
        return Top(pose.xyz[2] + body.size[1] / 2, centre, radius=body.size[0] / 2)
    up = int(np.argmax(np.abs(r[2, :])))
    if abs(float(r[2, up])) < 1 - 1e-4:
        return "a tilted box has no flat top"
    edges = [i for i in range(3) if i != up]
    return Top(pose.xyz[2] + body.size[up] / 2, centre, axes=r[:2, edges].T,
               half=np.asarray([body.size[i] / 2 for i in edges]))


def backed_off(ref: Pose, hand_pose: Pose, what: str, tol: float) -> Verdict:
    """``hand_pose`` is ``ref`` moved back along its approach axis (the hand's -z)."""
    x, y, z = (ref.inverse() * hand_pose).xyz
    ang = ref.distance(hand_pose)[1]
    if ang > tol:
        return Verdict.fail(f"hand pose is turned {math.degrees(ang):.1f}° from the {what} pose")
    if math.hypot(x, y) > tol or z > -tol:
        return Verdict.fail(f"hand pose is not the {what} pose backed off along its approach "
                            f"(offset {x:+.3f} {y:+.3f} {z:+.3f} m in the hand frame)")
    return Verdict.ok()


def lifted(ref: Pose, hand_pose: Pose, what: str, tol: float) -> Verdict:
    """``hand_pose`` is ``ref`` raised straight up (world z)."""
    dx, dy, dz = np.subtract(hand_pose.xyz, ref.xyz)
    ang = ref.distance(hand_pose)[1]
    if ang > tol:
        return Verdict.fail(f"hand pose is turned {math.degrees(ang):.1f}° from the {what} pose")
    if math.hypot(dx, dy) > tol or dz < tol:
        return Verdict.fail(f"hand pose is not the {what} pose lifted straight up "
                            f"(offset {dx:+.3f} {dy:+.3f} {dz:+.3f} m)")
    return Verdict.ok()
