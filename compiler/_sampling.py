"""Semantic domain sampling (the paper's equations 1-4).

A domain value is a :class:`PoseCandidate`: a pose relative to an *anchor* pose reference
(the object a grasp is sampled around, possibly a variable such as ``Oplace``), or an
absolute world pose when ``anchor`` is None. The world pose is ``anchor * rel``.

Conventions (see :mod:`skelcsp.schemas.robot`): a hand pose is the end-effector frame,
z = approach direction, y = finger closing direction, origin between the fingertips.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from skelcsp.schemas.geometry import Pose
from skelcsp.schemas.scene import Body, Grid, HandRing, Plane, Ring

__all__ = ["PoseCandidate", "sample"]


@dataclass(frozen=True)
class PoseCandidate:
    """One value of a variable's domain."""

    type: str                 # base_pose | hand_pose | object_pose
    rel: Pose
    anchor: str | None = None  # pose reference the pose is relative to
    note: str = ""             # how it was sampled, e.g. "ring d=0.60 θ=45°"

    def __str__(self) -> str:
        where = f" @{self.anchor}" if self.anchor else ""
        return f"{self.note or self.rel}{where}"


def _angles(n: int):
    return [2 * math.pi * i / n for i in range(n)]


def _wrap(a: float) -> float:
    # [-pi, pi): OMPL's SE(2) bounds exclude pi itself (docs/solver.md), and base poses
    # are the start and goal states of base path planning.
    return (a + math.pi) % (2 * math.pi) - math.pi


def _deg(a: float) -> str:
    return f"{math.degrees(a):.0f}°"


def base_ring(settings: Ring, center_xy: tuple[float, float], target: str) -> list[PoseCandidate]:
    """Equation 1: base poses at distance d and angle theta around a target, facing it."""
    out = []
    for d in settings.distances:
        for theta in _angles(settings.angles):
            x = center_xy[0] + d * math.cos(theta)
            y = center_xy[1] + d * math.sin(theta)
            out.append(PoseCandidate("base_pose", Pose.from_xy_yaw(x, y, _wrap(theta + math.pi)),
                                     None, f"ring of {target} d={d:.2f} θ={_deg(theta)}"))
    return out


def _hand_frame(theta: float, d: float, z: float) -> Pose:
    """Equation 3: the hand at angle theta around the object's vertical axis, distance d,
    height z (object frame), approaching horizontally, fingers closing horizontally."""
    c, s = math.cos(theta), math.sin(theta)
    approach = (-c, -s, 0.0)   # z axis: towards the object's axis
    closing = (-s, c, 0.0)     # y axis
    up = (0.0, 0.0, 1.0)       # x = y × z
    m = [[up[0], closing[0], approach[0], d * c],
         [up[1], closing[1], approach[1], d * s],
         [up[2], closing[2], approach[2], z],
         [0, 0, 0, 1]]
    return Pose.from_matrix(m)


def hand_ring(settings: HandRing, base: HandRing | None, anchor: str, mode: str) -> list[PoseCandidate]:
    """Hand poses around an object, in its frame.

    ``mode`` is ``grasp`` (the ring itself), ``back`` (the ring of ``base`` settings
    backed off along the approach by each of ``settings.distances``: pre-grasp, retract)
    or ``lift`` (raised by each of ``settings.heights``: post-grasp, lower).
    """
    out = []
    ring = settings if mode == "grasp" else base
    for theta in _angles(settings.angles):
        for d in ring.distances:
            for h in ring.heights:
                grasp = _hand_frame(theta, d, h)
                label = f"θ={_deg(theta)}"
                if mode == "grasp":
                    out.append(PoseCandidate("hand_pose", grasp, anchor, f"{label} d={d:.2f} h={h:.2f}"))
                elif mode == "back":
                    for b in settings.distances:
                        out.append(PoseCandidate("hand_pose", grasp * Pose((0.0, 0.0, -b)), anchor,
                                                 f"{label} back {b:.2f}"))
                else:
                    for lift in settings.heights:
                        out.append(PoseCandidate("hand_pose", Pose((0.0, 0.0, lift)) * grasp, anchor,
                                                 f"{label} up {lift:.2f}"))
    return out


def placement_grid(settings: Grid, plane: Plane, plane_name: str, body: Body, yaw: float) -> list[PoseCandidate]:
    """Equation 4: object poses on a rows x columns grid inside the plane's padding."""
    out = []
    hx, hy = plane.size[0] / 2 - settings.padding, plane.size[1] / 2 - settings.padding
    if hx < 0 or hy < 0:
        return out
    cy, sy = math.cos(plane.yaw), math.sin(plane.yaw)

    def steps(n, half):
        return [0.0] if n == 1 else [-half + 2 * half * i / (n - 1) for i in range(n)]

    z = plane.height + body.height / 2 + 0.001
    for i, u in enumerate(steps(settings.rows, hx)):
        for j, v in enumerate(steps(settings.columns, hy)):
            x = plane.center[0] + cy * u - sy * v
            y = plane.center[1] + sy * u + cy * v
            out.append(PoseCandidate("object_pose", Pose.from_xy_yaw(x, y, yaw, z=z), None,
                                     f"{plane_name} grid ({i},{j})"))
    return out


def sample(sampler: str, sampling, *, anchor: str | None, anchor_pose: Pose | None,
           plane: Plane | None = None, plane_name: str = "", body: Body | None = None,
           target: str = "") -> list[PoseCandidate]:
    """The domain a sampler generates, from the scene's (preset-resolved) settings."""
    settings = sampling.resolved(sampler)
    if sampler in ("base_reach", "base_place"):
        center = (anchor_pose.xyz[0], anchor_pose.xyz[1]) if anchor_pose is not None else plane.center
        return base_ring(settings, center, target)
    if sampler in ("grasp", "place"):
        return hand_ring(settings, None, anchor, "grasp")
    if sampler in ("pregrasp", "retract"):
        return hand_ring(settings, sampling.resolved("grasp" if sampler == "pregrasp" else "place"), anchor, "back")
    if sampler in ("postgrasp", "lower"):
        return hand_ring(settings, sampling.resolved("grasp" if sampler == "postgrasp" else "place"), anchor, "lift")
    if sampler == "placement":
        return placement_grid(settings, plane, plane_name, body, anchor_pose.yaw if anchor_pose else body.yaw)
    raise ValueError(f"unknown sampler {sampler!r}")
