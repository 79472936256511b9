"""The scene file: robots, support planes, movable objects, obstacles, and sampling.

Lengths are metres, angles radians, ``xy``/``xyz`` are world coordinates. A table is a
*plane*: a box top at ``height`` with four legs, all collision geometry (a table model
whose legs are visual only would let a base drive under it). An object either stands ``on`` a
plane at ``xy`` (its z follows from the plane and its size) or is placed at ``xyz``.
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, model_validator

from skelcsp.schemas._validate import validate
from skelcsp.schemas._yaml import Located, _dotted
from skelcsp.schemas.errors import Diagnostic

__all__ = ["Scene", "RobotInScene", "HandInScene", "Plane", "Body", "Sampling", "SAMPLING_PRESETS"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class HandInScene(_Strict):
    pose_ref: str = Field("Hinit", description="Pose reference of the hand's initial (tucked) pose")


class RobotInScene(_Strict):
    plugin: str = Field(description="Robot plugin name, from the skelcsp.robots entry points")
    base: tuple[float, float, float] = Field(
        (0.0, 0.0, 0.0), description="Initial base pose: x, y, yaw")
    pose_ref: str = Field("Binit", description="Pose reference of the initial base pose")
    hands: dict[str, HandInScene] = Field(
        default_factory=dict,
        description="Hands used by skeletons, by the robot description's hand names; "
        "omitted hands get the default initial pose reference")


class Plane(_Strict):
    """A table: a box top of ``size`` (x, y) whose upper surface is at ``height``."""

    center: tuple[float, float]
    size: tuple[float, float]
    height: float = Field(gt=0)
    yaw: float = 0.0
    thickness: float = Field(0.04, gt=0)
    legs: bool = True


class Body(_Strict):
    """A box (size x, y, z) or a cylinder (size diameter, height)."""

    shape: Literal["box", "cylinder"] = "box"
    size: tuple[float, ...]
    on: str | None = Field(None, description="Plane this body stands on (then give xy)")
    xy: tuple[float, float] | None = None
    xyz: tuple[float, float, float] | None = None
    yaw: float = 0.0
    pose_ref: str | None = Field(None, description="Pose reference of the initial pose "
                                 "(movable objects only; default Oinit_<name>)")
    color: tuple[float, float, float, float] | None = None

    @model_validator(mode="after")
    def _shape_and_place(self) -> "Body":
        want = 3 if self.shape == "box" else 2
        if len(self.size) != want:
            raise ValueError(f"a {self.shape} takes {want} sizes "
                             f"({'x, y, z' if want == 3 else 'diameter, height'}), got {len(self.size)}")
        if any(s <= 0 for s in self.size):
            raise ValueError("sizes must be positive")
        if (self.on is None) == (self.xyz is None):
            raise ValueError("give either `on: <plane>` with `xy`, or `xyz`")
        if self.on is not None and self.xy is None:
            raise ValueError(f"`on: {self.on}` needs `xy`")
        return self

    @property
    def height(self) -> float:
        return self.size[2] if self.shape == "box" else self.size[1]

    def half_extent_xy(self) -> tuple[float, float]:
        if self.shape == "box":
            return (self.size[0] / 2, self.size[1] / 2)
        return (self.size[0] / 2, self.size[0] / 2)


# -- sampling (equations 1-4 of the paper) --------------------------------------------
class Ring(_Strict):
    """Base poses on rings around a target, facing it (equation 1): m distances x n angles."""

    distances: tuple[float, ...] = Field(min_length=1)
    angles: int = Field(ge=1)


class HandRing(_Strict):
    """Hand poses around an object at distance d, height h, angle theta (equation 3):
    m distances x k heights x n angles. For pre-grasp/retract ``distances`` are extra
    back-off along the approach; for post-grasp/lower ``heights`` are extra lift."""

    distances: tuple[float, ...] = Field((0.0,), min_length=1)
    heights: tuple[float, ...] = Field((0.0,), min_length=1)
    angles: int = Field(ge=1)


class Grid(_Strict):
    """Object placements on a padded plane (equation 4): rows x columns."""

    rows: int = Field(ge=1)
    columns: int = Field(ge=1)
    padding: float = Field(0.1, ge=0)


class Sampling(_Strict):
    """Discretisation of every pose type. ``preset`` picks Table 10's D1 or D2; any
    field given here overrides the preset's value."""

    preset: Literal["D1", "D2"] = "D1"
    base_reach: Ring | None = None
    base_place: Ring | None = None
    grasp: HandRing | None = None
    pregrasp: HandRing | None = None
    postgrasp: HandRing | None = None
    placement: Grid | None = None
    place: HandRing | None = None
    lower: HandRing | None = None
    retract: HandRing | None = None

    def resolved(self, sampler: str):
        """The settings for ``sampler`` after the preset is applied."""
        own = getattr(self, sampler)
        return own if own is not None else SAMPLING_PRESETS[self.preset][sampler]


def _preset(n_angles: int, rows: int) -> dict:
    return {
        "base_reach": Ring(distances=(0.60, 0.75), angles=n_angles),
        "base_place": Ring(distances=(0.60, 0.75), angles=n_angles),
        "grasp": HandRing(angles=n_angles),
        "pregrasp": HandRing(distances=(0.05, 0.10, 0.15), angles=n_angles),
        "postgrasp": HandRing(heights=(0.05, 0.10, 0.15), angles=n_angles),
        "placement": Grid(rows=rows, columns=5, padding=0.1),
        "place": HandRing(angles=n_angles),
        "lower": HandRing(heights=(0.05, 0.10, 0.15), angles=n_angles),
        "retract": HandRing(distances=(0.05, 0.10, 0.15), angles=n_angles),
    }


#: Table 10: D1 gives Breach 16, Hgrasp 8, Hpre 24, Hpost 24, Oplace 10, Bplace 16,
#: Hplace 8, Hlow 24, Hret 24; D2 doubles every row.
SAMPLING_PRESETS = {"D1": _preset(8, 2), "D2": _preset(16, 4)}


class Scene(_Strict):
    """A whole scene file."""

    robots: dict[str, RobotInScene] = Field(min_length=1)
    planes: dict[str, Plane] = Field(default_factory=dict)
    objects: dict[str, Body] = Field(default_factory=dict, description="Movable objects")
    obstacles: dict[str, Body] = Field(default_factory=dict, description="Fixed obstacles")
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
        # A hair of clearance so a resting object does not start in contact.
        return (body.xy[0], body.xy[1], plane.height + body.height / 2 + 0.001)

    def object_pose_ref(self, name: str) -> str:
        return self.objects[name].pose_ref or f"Oinit_{name}"
