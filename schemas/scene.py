"""The scene file: robots, support planes, movable objects, obstacles, and sampling.

Lengths are metres, angles radians, ``xy``/``xyz`` are world coordinates. Every number is
finite and within the bounds of :mod:`skelcsp.schemas.limits` (docs/limits.md). A table is a
*plane*: a box top at ``height`` with four legs, all collision geometry (a table model
whose legs are visual only would let a base drive under it). An object either stands ``on`` a
plane at ``xy`` (its z follows from the plane and its size) or is placed at ``xyz``.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, PrivateAttr, field_validator, model_validator
from pydantic.json_schema import SkipJsonSchema

from skelcsp.schemas._types import Angle, Coordinate, Fraction, Height, Length, Name
from skelcsp.schemas._validate import validate
from skelcsp.schemas._yaml import Located, _dotted
from skelcsp.schemas.errors import Diagnostic
from skelcsp.schemas.geometry import resting_height
from skelcsp.schemas.limits import (MAX_BODIES, MAX_CANDIDATES, MAX_GRID, MAX_HAND_OFFSET, MAX_OFFSETS,
                                    MAX_PLANES, MAX_RING_ANGLES, MAX_RING_DISTANCE, MAX_ROBOTS, MIN_LENGTH,
                                    WORLD_HALF_WIDTH, WORLD_HEIGHT)

__all__ = ["Scene", "RobotInScene", "HandInScene", "Plane", "Body", "Sampling", "Grasp", "Ring", "BackOff",
           "Lift", "Grid", "Handover", "SAMPLING_PRESETS", "CARRY_TILT"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


#: A hand's offset from the object it is sampled around (a ring distance, a back-off), m.
_Offset = Annotated[float, Field(ge=0, le=MAX_HAND_OFFSET)]
#: A height or depth relative to the object (a grasp height, a lift), m.
_Rise = Annotated[float, Field(ge=-MAX_HAND_OFFSET, le=MAX_HAND_OFFSET)]


class HandInScene(_Strict):
    pose_ref: Name = Field("Hinit", description="Pose reference of the hand's initial (tucked) pose")


class RobotInScene(_Strict):
    plugin: str = Field(max_length=100, description="Robot plugin name, from the skelcsp.robots entry points")
    base: tuple[Coordinate, Coordinate, Angle] = Field(
        (0.0, 0.0, 0.0), description="Initial base pose: x, y, yaw")
    pose_ref: Name = Field("Binit", description="Pose reference of the initial base pose")
    hands: dict[Name, HandInScene] = Field(
        default_factory=dict,
        description="Hands used by skeletons, by the robot description's hand names; "
        "omitted hands get the default initial pose reference")


class Plane(_Strict):
    """A table: a box top of ``size`` (x, y) whose upper surface is at ``height``."""

    center: tuple[Coordinate, Coordinate]
    size: tuple[Length, Length]
    height: float = Field(ge=MIN_LENGTH, le=WORLD_HEIGHT)
    yaw: Angle = 0.0
    thickness: Length = 0.04
    legs: bool = True

    @model_validator(mode="after")
    def _top_above_floor(self) -> "Plane":
        if self.thickness > self.height:
            raise ValueError(f"the top ({self.thickness:g} m thick) reaches below the floor at "
                             f"height {self.height:g} m; make `thickness` at most `height`")
        return self


# -- sampling (equations 1-4 of the paper) --------------------------------------------
def _gone(message: str):
    """A key that a scene file may no longer give: any value is an error saying why."""
    def refuse(value):
        raise ValueError(message)
    return Annotated[SkipJsonSchema[Any], BeforeValidator(refuse)]


class Ring(_Strict):
    """Base poses on rings around a target, facing it (equation 1): m distances x n angles."""

    distances: tuple[Annotated[float, Field(gt=0, le=MAX_RING_DISTANCE)], ...] = Field(
        min_length=1, max_length=MAX_OFFSETS)
    angles: int = Field(ge=1, le=MAX_RING_ANGLES)

    def count(self) -> int:
        return len(self.distances) * self.angles


class Grasp(_Strict):
    """Hand poses that hold an object (equation 3, on the object's faces; docs/sampling.md).

    A box is held across a pair of opposite faces: a side grasp approaches one of its four
    side faces along the face normal, a top grasp comes straight down; a face pair wider
    than the hand's opening gives no candidate. A cylinder is held from any of ``angles``
    directions. ``rolls: 2`` adds each candidate rolled 180 degrees about its approach.
    """

    types: tuple[Literal["side", "top"], ...] = Field(
        ("side",), min_length=1, description="Which grasps: side (horizontal approach) and/or top")
    angles: int = Field(4, ge=1, le=MAX_RING_ANGLES, description="Cylinders: approach directions of side grasps around "
                        "the axis, closing directions of top grasps over half a turn")
    rolls: Literal[1, 2] = Field(2, description="1: side grasps keep the hand's x axis up; 2: each "
                                 "candidate also rolled 180 degrees about its approach")
    distances: tuple[_Offset, ...] = Field(
        (0.0,), min_length=1, max_length=MAX_OFFSETS, description="Side grasps: the grasp point's distance "
        "from the object's centre towards the hand, m")
    heights: tuple[_Rise, ...] = Field(
        (0.0,), min_length=1, max_length=MAX_OFFSETS,
        description="Side grasps: the grasp point's height above the object's centre, m")
    depths: tuple[_Rise, ...] = Field(
        (0.02,), min_length=1, max_length=MAX_OFFSETS,
        description="Top grasps: the grasp point's depth below the object's top, m")

    def count(self) -> int:
        """At most how many grasps these settings give an object (a box has 4 side faces
        and 2 face pairs from above, a cylinder ``angles`` directions)."""
        side = max(4, self.angles) * self.rolls * len(self.distances) * len(self.heights)
        top = max(2, self.angles) * self.rolls * len(self.depths)
        return side * ("side" in self.types) + top * ("top" in self.types)


_FOLLOWS_GRASP = ("hand poses derived from grasps follow the `grasp` settings "
                  "(sampling.grasp, or objects.<name>.grasp); give `angles` there")


class BackOff(_Strict):
    """Pre-grasp and retract poses: each grasp (place) candidate backed off along its
    approach by each of ``distances``."""

    distances: tuple[_Offset, ...] = Field(min_length=1, max_length=MAX_OFFSETS)
    angles: _gone(_FOLLOWS_GRASP) = None


class Lift(_Strict):
    """Post-grasp and lower poses: each grasp (place) candidate raised by each of ``heights``."""

    heights: tuple[_Rise, ...] = Field(min_length=1, max_length=MAX_OFFSETS)
    angles: _gone(_FOLLOWS_GRASP) = None


class Grid(_Strict):
    """Object placements on a padded plane (equation 4): rows x columns. On another
    object's top (``stack``), the grid spans where the object's whole footprint stays
    ``padding`` inside that top; a top too small for it gives the centre alone, which
    the check then refuses with the reason."""

    rows: int = Field(ge=1, le=MAX_GRID)
    columns: int = Field(ge=1, le=MAX_GRID)
    padding: float = Field(0.1, ge=0, le=WORLD_HALF_WIDTH)


class Handover(_Strict):
    """Where one hand hands an object to another: object poses in the frame of the base
    (x forward, y left, on the floor), ``distances`` ahead x ``offsets`` sideways x
    ``heights`` above the floor x ``turns`` yaws of the object spread over a full turn."""

    distances: tuple[Annotated[float, Field(ge=0, le=MAX_RING_DISTANCE)], ...] = Field(
        min_length=1, max_length=MAX_OFFSETS)
    offsets: tuple[Annotated[float, Field(ge=-MAX_RING_DISTANCE, le=MAX_RING_DISTANCE)], ...] = Field(
        (0.0,), min_length=1, max_length=MAX_OFFSETS)
    heights: tuple[Annotated[float, Field(gt=0, le=WORLD_HEIGHT)], ...] = Field(
        min_length=1, max_length=MAX_OFFSETS)
    turns: int = Field(4, ge=1, le=MAX_RING_ANGLES)

    def count(self) -> int:
        return len(self.distances) * len(self.offsets) * len(self.heights) * self.turns


class Sampling(_Strict):
    """Discretisation of every pose type. ``preset`` picks Table 10's D1 or D2; any
    field given here overrides the preset's value, key by key."""

    preset: Literal["D1", "D2"] = "D1"
    base_reach: Ring | None = None
    base_place: Ring | None = None
    grasp: Grasp | None = None
    pregrasp: BackOff | None = None
    postgrasp: Lift | None = None
    placement: Grid | None = None
    lower: Lift | None = None
    retract: BackOff | None = None
    stack: Grid | None = None
    handover: Handover | None = None
    place: _gone("`place` is gone: put-down hand poses are the grasp candidates of the "
                 "object held, so they follow its `grasp` settings (sampling.grasp, or "
                 "objects.<name>.grasp)") = None

    def resolved(self, sampler: str):
        """The settings for ``sampler`` after the preset is applied: the keys given here
        replace the preset's."""
        base = SAMPLING_PRESETS[self.preset][sampler]
        return _merged(base, getattr(self, sampler))

    def too_many(self, grasp: Grasp | None = None) -> list[str]:
        """``"sampler count"`` for each sampler giving a variable more than
        :data:`MAX_CANDIDATES` candidates, with ``grasp`` (default: ``self``'s) for the
        hand poses derived from grasps."""
        grasps = (grasp or self.resolved("grasp")).count()
        counts = {"base_reach": self.resolved("base_reach").count(), "base_place": self.resolved("base_place").count(),
                  "placement": self.resolved("placement").rows * self.resolved("placement").columns,
                  "stack": self.resolved("stack").rows * self.resolved("stack").columns,
                  "handover": self.resolved("handover").count(), "grasp": grasps}
        for sampler, extra in (("pregrasp", "distances"), ("retract", "distances"),
                               ("postgrasp", "heights"), ("lower", "heights")):
            counts[sampler] = grasps * len(getattr(self.resolved(sampler), extra))
        return [f"{s} {n}" for s, n in counts.items() if n > MAX_CANDIDATES]

    @model_validator(mode="after")
    def _bounded(self) -> "Sampling":
        many = self.too_many()
        if many:
            raise ValueError(f"at most {MAX_CANDIDATES} candidates per variable; these give more: {', '.join(many)}")
        return self


def _merged(base: BaseModel, own: BaseModel | None) -> BaseModel:
    if own is None:
        return base
    return base.model_copy(update={k: getattr(own, k) for k in own.model_fields_set})


def _preset(n_angles: int, n_rows: int, heights: tuple[float, ...], depths: tuple[float, ...],
            exchange_heights: tuple[float, ...]) -> dict:
    return {
        "base_reach": Ring(distances=(0.60, 0.75), angles=n_angles),
        "base_place": Ring(distances=(0.60, 0.75), angles=n_angles),
        "grasp": Grasp(types=("side",), angles=4, rolls=2, distances=(0.0,), heights=heights, depths=depths),
        "pregrasp": BackOff(distances=(0.05, 0.10, 0.15)),
        "postgrasp": Lift(heights=(0.05, 0.10, 0.15)),
        "placement": Grid(rows=n_rows, columns=5, padding=0.1),
        "lower": Lift(heights=(0.05, 0.10, 0.15)),
        "retract": BackOff(distances=(0.05, 0.10, 0.15)),
        "stack": Grid(rows=1, columns=1, padding=0.0),
        "handover": Handover(distances=(0.45, 0.55), offsets=(0.0,), heights=exchange_heights, turns=4),
    }


#: Table 10: D1 gives Breach 16, Hgrasp 8, Hpre 24, Hpost 24, Oplace 10, Bplace 16,
#: Hplace 8, Hlow 24, Hret 24 (a box's 4 side faces x 2 rolls, or a cylinder's 4 angles
#: x 2 rolls, make the 8 grasps); D2 doubles every row (two grasp heights). Beyond the
#: paper: an object stacked on another is centred on its top; a hand-over happens at 8
#: object poses ahead of the base (16 in D2).
SAMPLING_PRESETS = {"D1": _preset(8, 2, (0.0,), (0.02,), (1.0,)),
                    "D2": _preset(16, 4, (0.0, 0.02), (0.02, 0.03), (0.95, 1.05))}


#: How far a carried object may tilt from upright unless its ``tilt`` says otherwise, rad.
CARRY_TILT = round(math.radians(15.0), 6)


class Body(_Strict):
    """A box (size x, y, z), a cylinder standing on an end (size diameter, height) or a
    sphere (size diameter)."""

    shape: Literal["box", "cylinder", "sphere"] = "box"
    size: tuple[Length, ...] = Field(max_length=3)
    on: Name | None = Field(None, description="Plane this body stands on (then give xy)")
    xy: tuple[Coordinate, Coordinate] | None = None
    xyz: tuple[Coordinate, Coordinate, Height] | None = None
    yaw: Angle = 0.0
    pose_ref: Name | None = Field(None, description="Pose reference of the initial pose "
                                  "(movable objects only; default Oinit_<name>)")
    color: tuple[Fraction, Fraction, Fraction, Fraction] | None = None
    grasp: Grasp | None = Field(None, description="Movable objects: grasp settings of this object, "
                                "replacing those of `sampling.grasp` key by key")
    tilt: float | None = Field(
        CARRY_TILT, ge=0, le=math.pi, description="Movable objects: how far the object may tilt from "
        "upright (its z axis from the vertical) while carried, in arm transfers and base moves, radians "
        "(default 15 degrees); null: any tilt (a sphere has no upright)")

    @field_validator("tilt", mode="before")
    @classmethod
    def _tilt_is_an_angle(cls, value):
        # YAML reads `off` and `no` as false, which would otherwise become a bound of 0.
        if isinstance(value, bool):
            raise ValueError("give an angle in radians, or null for any tilt")
        return value

    @model_validator(mode="after")
    def _shape_and_place(self) -> "Body":
        want, names = {"box": (3, "x, y, z"), "cylinder": (2, "diameter, height"),
                       "sphere": (1, "the diameter")}[self.shape]
        if len(self.size) != want:
            raise ValueError(f"a {self.shape} takes {want} size{'s' if want > 1 else ''} "
                             f"({names}), got {len(self.size)}")
        if (self.on is None) == (self.xyz is None):
            raise ValueError("give either `on: <plane>` with `xy`, or `xyz`")
        if self.on is not None and self.xy is None:
            raise ValueError(f"`on: {self.on}` needs `xy`")
        return self

    @property
    def height(self) -> float:
        if self.shape == "box":
            return self.size[2]
        return self.size[1] if self.shape == "cylinder" else self.size[0]

    def half_extent_xy(self) -> tuple[float, float]:
        if self.shape == "box":
            return (self.size[0] / 2, self.size[1] / 2)
        return (self.size[0] / 2, self.size[0] / 2)


class Scene(_Strict):
    """A whole scene file."""

    robots: dict[Name, RobotInScene] = Field(min_length=1, max_length=MAX_ROBOTS)
    planes: dict[Name, Plane] = Field(default_factory=dict, max_length=MAX_PLANES)
    objects: dict[Name, Body] = Field(default_factory=dict, max_length=MAX_BODIES,
                                      description="Movable objects")
    obstacles: dict[Name, Body] = Field(default_factory=dict, max_length=MAX_BODIES,
                                        description="Fixed obstacles")
    sampling: Sampling = Field(default_factory=Sampling)
    _source: Located | None = PrivateAttr(None)

    @classmethod
    def from_located(cls, located: Located) -> "Scene":
        """Validate YAML read with line numbers (:func:`skelcsp.schemas.load.load_yaml`),
        keeping it as :attr:`source`. Raises InputError with file:line."""
        scene = validate(cls, located)
        scene._source = located
        return scene

    @property
    def source(self) -> Located | None:
        """The YAML this scene was read from, with the line of every key; None for a scene
        built in code. Copies (``model_copy``) keep it."""
        return self._source

    def diagnostic(self, loc: tuple, message: str, hint: str = "") -> Diagnostic:
        """An input error about the scene at key path ``loc`` (``("robots", "r", "plugin")``):
        with file and line when the scene was read from a file."""
        if self._source is None:
            return Diagnostic("<scene>", None, None, _dotted(loc), message, hint)
        return self._source.problem(loc, message, hint)

    # -- derived geometry, shared by compiler and backends ----------------------------
    def body_center(self, name: str) -> tuple[float, float, float]:
        """World position of a body's centre in its initial pose."""
        body = self.objects.get(name) or self.obstacles[name]
        if body.xyz is not None:
            return body.xyz
        plane = self.planes[body.on]
        return (body.xy[0], body.xy[1], resting_height(plane.height, body.height))

    def object_pose_ref(self, name: str) -> str:
        return self.objects[name].pose_ref or f"Oinit_{name}"

    def grasp(self, name: str) -> Grasp:
        """The grasp settings of movable object ``name``: the preset's, replaced key by key
        by ``sampling.grasp``, then by the object's own ``grasp``."""
        return _merged(self.sampling.resolved("grasp"), self.objects[name].grasp)
