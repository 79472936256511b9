"""Semantic domain sampling (the paper's equations 1-4).

A domain value is a :class:`PoseCandidate`: a pose relative to an *anchor* pose reference
(the object a grasp is sampled around, possibly a variable such as ``Oplace``), or an
absolute world pose when ``anchor`` is None. The world pose is ``anchor * rel``.

Conventions (see :mod:`skelcsp.schemas.robot`): a hand pose is the end-effector frame,
z = approach direction, y = finger closing direction, origin between the fingertips.
Grasps close on two opposite faces of a box, or on a cylinder from any angle; every hand
pose of a pick or a put-down derives from the grasps of the object (docs/sampling.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skelcsp.schemas.geometry import Pose, resting_height, wrap_angle
from skelcsp.schemas.scene import BackOff, Body, Grasp, Grid, Handover, Lift, Plane, Ring

__all__ = ["PoseCandidate", "GRASP_SAMPLERS", "sample", "grasps", "backed_off", "lifted", "base_ring",
           "placement_grid", "stack_grid", "exchange_poses"]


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


def _deg(a: float) -> str:
    return f"{math.degrees(a):.0f}°"


def base_ring(settings: Ring, center_xy: tuple[float, float], target: str,
              anchor: str | None = None) -> list[PoseCandidate]:
    """Equation 1: base poses at distance d and angle theta around a target, facing it.
    With ``anchor`` (an object pose that is itself a variable) the ring lies around the
    origin of the anchor's floor frame: on the floor under the object, turned with it."""
    out = []
    for d in settings.distances:
        for theta in _angles(settings.angles):
            x = center_xy[0] + d * math.cos(theta)
            y = center_xy[1] + d * math.sin(theta)
            out.append(PoseCandidate("base_pose", Pose.from_xy_yaw(x, y, wrap_angle(theta + math.pi)),
                                     anchor, f"ring of {target} d={d:.2f} θ={_deg(theta)}"))
    return out


def _frame(approach, closing, position) -> Pose:
    """The hand frame with z = ``approach``, y = ``closing`` (both unit, orthogonal) and
    x = y x z, its origin (the grasp point) at ``position``: the convention of
    :mod:`skelcsp.schemas.robot`."""
    z, y = np.asarray(approach, dtype=float), np.asarray(closing, dtype=float)
    x = np.cross(y, z)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, z, position
    return Pose.from_matrix(m)


def _side(theta: float, rolled: bool, d: float, h: float) -> Pose:
    """Equation 3: the hand on the object's side at angle ``theta`` (object frame), the
    grasp point ``d`` from the vertical axis towards the hand and ``h`` above the centre,
    approaching horizontally; x up, or down when ``rolled``."""
    c, s = math.cos(theta), math.sin(theta)
    sign = -1.0 if rolled else 1.0
    return _frame((-c, -s, 0.0), (-s * sign, c * sign, 0.0), (d * c, d * s, h))


def _top(psi: float, top: float) -> Pose:
    """The hand straight above the object, fingers closing along angle ``psi`` (object
    frame), the grasp point at height ``top`` above the centre."""
    return _frame((0.0, 0.0, -1.0), (math.cos(psi), math.sin(psi), 0.0), (0.0, 0.0, top))


def _orientations(settings: Grasp, body: Body, opening: float | None):
    """(kind, angle, rolled, label) of every grasp orientation of ``body`` the hand can
    close on. For a side grasp the angle is where the hand stands around the object (its
    approach points back at the axis), for a top grasp the finger closing direction."""
    rolls = (False, True) if settings.rolls == 2 else (False,)

    def fits(width: float) -> bool:
        return opening is None or width <= opening + 1e-9

    out = []
    if body.shape == "box":
        sx, sy = body.size[0], body.size[1]
        if "side" in settings.types:
            # A face's pads close across the other pair of side faces.
            for theta, face, width in ((0.0, "+x", sy), (math.pi / 2, "+y", sx),
                                       (math.pi, "-x", sy), (3 * math.pi / 2, "-y", sx)):
                if fits(width):
                    out += [("side", theta, r, f"side {face}" + (" rolled" if r else "")) for r in rolls]
        if "top" in settings.types:
            for psi, axis, width in ((math.pi / 2, "y", sy), (0.0, "x", sx)):
                if fits(width):
                    out += [("top", psi + (math.pi if r else 0.0), r, f"top across {axis}" + (" rolled" if r else ""))
                            for r in rolls]
        return out
    if not fits(body.size[0]):
        return out
    if "side" in settings.types:
        for theta in _angles(settings.angles):
            out += [("side", theta, r, f"side θ={_deg(theta)}" + (" rolled" if r else "")) for r in rolls]
    if "top" in settings.types:
        # Closing directions over half a turn: the roll gives the other half.
        for i in range(settings.angles):
            psi = math.pi * i / settings.angles
            out += [("top", psi + (math.pi if r else 0.0), r, f"top ψ={_deg(psi)}" + (" rolled" if r else ""))
                    for r in rolls]
    return out


def grasps(settings: Grasp, body: Body, opening: float | None, anchor: str) -> list[PoseCandidate]:
    """The hand poses that hold ``body``, in its frame (docs/sampling.md): side grasps on
    each face (box) or angle (cylinder) x rolls x distances x heights, then top grasps on
    each face pair or angle x rolls x depths. A face pair wider than ``opening`` (None:
    unknown) gives none."""
    out = []
    for kind, angle, rolled, label in _orientations(settings, body, opening):
        if kind == "side":
            for d in settings.distances:
                for h in settings.heights:
                    out.append(PoseCandidate("hand_pose", _side(angle, rolled, d, h), anchor,
                                             f"{label} d={d:.2f} h={h:.2f}"))
        else:
            for depth in settings.depths:
                out.append(PoseCandidate("hand_pose", _top(angle, body.height / 2 - depth), anchor,
                                         f"{label} depth {depth:.2f}"))
    return out


def backed_off(held: list[PoseCandidate], settings: BackOff) -> list[PoseCandidate]:
    """Pre-grasp and retract: each grasp backed off along its approach axis."""
    return [PoseCandidate("hand_pose", g.rel * Pose((0.0, 0.0, -b)), g.anchor, f"{g.note} back {b:.2f}")
            for g in held for b in settings.distances]


def lifted(held: list[PoseCandidate], settings: Lift) -> list[PoseCandidate]:
    """Post-grasp and lower: each grasp raised in the object's (upright) frame."""
    return [PoseCandidate("hand_pose", Pose((0.0, 0.0, lift)) * g.rel, g.anchor, f"{g.note} up {lift:.2f}")
            for g in held for lift in settings.heights]


def placement_grid(settings: Grid, plane: Plane, plane_name: str, body: Body, yaw: float) -> list[PoseCandidate]:
    """Equation 4: object poses on a rows x columns grid inside the plane's padding."""
    out = []
    hx, hy = plane.size[0] / 2 - settings.padding, plane.size[1] / 2 - settings.padding
    if hx < 0 or hy < 0:
        return out
    cy, sy = math.cos(plane.yaw), math.sin(plane.yaw)

    def steps(n, half):
        return [0.0] if n == 1 else [-half + 2 * half * i / (n - 1) for i in range(n)]

    z = resting_height(plane.height, body.height)
    for i, u in enumerate(steps(settings.rows, hx)):
        for j, v in enumerate(steps(settings.columns, hy)):
            x = plane.center[0] + cy * u - sy * v
            y = plane.center[1] + sy * u + cy * v
            out.append(PoseCandidate("object_pose", Pose.from_xy_yaw(x, y, yaw, z=z), None,
                                     f"{plane_name} grid ({i},{j})"))
    return out


def stack_grid(settings: Grid, support: Body, support_name: str, body: Body, anchor: str) -> list[PoseCandidate]:
    """Object poses on the top of another object, in its frame (anchored on its pose): a
    rows x columns grid of centres over where the whole footprint of ``body`` stays
    ``padding`` inside the top. A top too small for the footprint gives its centre alone,
    for the check to refuse with the reason."""
    sx, sy = support.half_extent_xy()
    bx, by = body.half_extent_xy()
    hx, hy = max(0.0, sx - bx - settings.padding), max(0.0, sy - by - settings.padding)

    def steps(n, half):
        return [0.0] if n == 1 or half == 0.0 else [-half + 2 * half * i / (n - 1) for i in range(n)]

    z = resting_height(support.height / 2, body.height)
    out = []
    for i, u in enumerate(steps(settings.rows, hx)):
        for j, v in enumerate(steps(settings.columns, hy)):
            note = f"on {support_name}" + (f" ({i},{j})" if (settings.rows, settings.columns) != (1, 1) else "")
            out.append(PoseCandidate("object_pose", Pose((u, v, z)), anchor, note))
    return out


def exchange_poses(settings: Handover, anchor: str) -> list[PoseCandidate]:
    """Object poses for a hand-over, in the frame of the base pose ``anchor``: ahead of
    it, sideways, at heights above the floor, turned about the vertical."""
    out = []
    for d in settings.distances:
        for off in settings.offsets:
            for h in settings.heights:
                for k in range(settings.turns):
                    yaw = 2 * math.pi * k / settings.turns
                    out.append(PoseCandidate("object_pose", Pose.from_xy_yaw(d, off, wrap_angle(yaw), z=h), anchor,
                                             f"exchange d={d:.2f} y={off:+.2f} h={h:.2f} yaw={_deg(yaw)}"))
    return out


#: The samplers whose candidates derive from the grasps of the object: the place pose
#: puts the object down with the grasp held, so it is a grasp candidate around the placement.
GRASP_SAMPLERS = ("grasp", "pregrasp", "postgrasp", "place", "lower", "retract")


def sample(sampler: str, sampling, *, anchor: str | None, anchor_pose: Pose | None,
           plane: Plane | None = None, plane_name: str = "", body: Body | None = None,
           target: str = "", grasp: Grasp | None = None, opening: float | None = None,
           support: Body | None = None) -> list[PoseCandidate]:
    """The domain a sampler generates, from the scene's (preset-resolved) settings;
    ``grasp`` and ``opening`` (the hand's) for the samplers of :data:`GRASP_SAMPLERS`,
    ``support`` (the object below, named ``target``) for ``stack``. A base ring with an
    ``anchor`` is sampled relative to it (:func:`base_ring`)."""
    if sampler in ("base_reach", "base_place"):
        if anchor is not None:
            return base_ring(sampling.resolved(sampler), (0.0, 0.0), target, anchor)
        center = (anchor_pose.xyz[0], anchor_pose.xyz[1]) if anchor_pose is not None else plane.center
        return base_ring(sampling.resolved(sampler), center, target)
    if sampler == "stack":
        return stack_grid(sampling.resolved(sampler), support, target, body, anchor)
    if sampler == "handover":
        return exchange_poses(sampling.resolved(sampler), anchor)
    if sampler in GRASP_SAMPLERS:
        held = grasps(grasp, body, opening, anchor)
        if sampler in ("pregrasp", "retract"):
            return backed_off(held, sampling.resolved(sampler))
        if sampler in ("postgrasp", "lower"):
            return lifted(held, sampling.resolved(sampler))
        return held
    if sampler == "placement":
        return placement_grid(sampling.resolved(sampler), plane, plane_name, body,
                              anchor_pose.yaw if anchor_pose else body.yaw)
    raise ValueError(f"unknown sampler {sampler!r}")
