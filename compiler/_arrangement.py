"""Is the scene physically possible at its start? Geometry only, no simulator.

A verdict on a scene whose objects float, sink into a table or overlap, or whose robot
starts inside a table, is a verdict on a world that cannot exist: :func:`scene_problems`
reports those as input errors, each at its line of the scene file (docs/sampling.md,
"A scene's start"). The tests are on footprints in the floor plane (a box is a rotated
rectangle, a cylinder a disc, a table its top) plus height intervals:

* a movable object rests on the floor, on a plane's top or on another body's top (its
  bottom within :data:`REST_TOLERANCE` above it), and no part of it overhangs the edge of
  the plane it stands on;
* no movable object overlaps another object, an obstacle or a table top; an obstacle
  standing ``on`` a plane does not overhang its edge; no two tables overlap;
* a robot's base footprint (the robot description's ``base.size``) overlaps no table,
  obstacle, object or other robot: the robot stands on the floor and reaches up, so
  anything above its footprint is in its way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skelcsp.schemas.errors import Diagnostic, InputError
from skelcsp.schemas.robot import RobotDescription
from skelcsp.schemas.scene import Body, Scene

__all__ = ["scene_problems", "check_scene", "REST_TOLERANCE", "OVERLAP_TOLERANCE"]

#: How far above its support an object's bottom may be and still rest on it, m (an
#: object placed ``on`` a plane floats 1 mm above it, so that it starts in no contact).
REST_TOLERANCE = 0.005
#: Penetration below which two bodies touch rather than overlap, m.
OVERLAP_TOLERANCE = 1e-4


@dataclass(frozen=True)
class _Footprint:
    """A rotated rectangle (``half`` extents, ``yaw``) or, with ``radius``, a disc."""

    center: tuple[float, float]
    half: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0
    radius: float = 0.0

    def corners(self) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        hx, hy = self.half
        local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
        return local @ np.array([[c, s], [-s, c]]) + np.asarray(self.center)

    def axes(self) -> list[np.ndarray]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return [np.array([c, s]), np.array([-s, c])]

    def to_local(self, xy) -> np.ndarray:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        d = np.asarray(xy, dtype=float) - np.asarray(self.center)
        return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


def _penetration(a: _Footprint, b: _Footprint) -> float:
    """How deep two footprints overlap, m (<= 0: apart or touching)."""
    if a.radius and b.radius:
        return a.radius + b.radius - math.dist(a.center, b.center)
    if a.radius or b.radius:
        disc, rect = (a, b) if a.radius else (b, a)
        u = rect.to_local(disc.center)
        hx, hy = rect.half
        outside = math.hypot(max(abs(u[0]) - hx, 0.0), max(abs(u[1]) - hy, 0.0))
        if outside > 0:
            return disc.radius - outside
        return disc.radius + min(hx - abs(u[0]), hy - abs(u[1]))
    # Separating axes of two rectangles: the least overlap along the four edge normals.
    ca, cb = a.corners(), b.corners()
    depth = math.inf
    for axis in a.axes() + b.axes():
        pa, pb = ca @ axis, cb @ axis
        depth = min(depth, min(pa.max(), pb.max()) - max(pa.min(), pb.min()))
    return depth


def _overhang(inner: _Footprint, outer: _Footprint) -> float:
    """How far ``inner`` reaches beyond the rectangle ``outer``, m (<= 0: inside)."""
    hx, hy = outer.half
    if inner.radius:
        u = outer.to_local(inner.center)
        return max(abs(u[0]) + inner.radius - hx, abs(u[1]) + inner.radius - hy)
    pts = np.array([outer.to_local(p) for p in inner.corners()])
    return max(float(np.abs(pts[:, 0]).max()) - hx, float(np.abs(pts[:, 1]).max()) - hy)


@dataclass(frozen=True)
class _Solid:
    """A footprint between two heights, with where it is given in the scene file."""

    name: str
    what: str           # "object", "obstacle", "table", "robot"
    footprint: _Footprint
    bottom: float
    top: float
    loc: tuple


def _body_solid(scene: Scene, group: str, name: str, body: Body) -> _Solid:
    x, y, z = scene.body_center(name)
    hx, hy = body.half_extent_xy()
    fp = _Footprint((x, y), radius=hx) if body.shape != "box" else _Footprint((x, y), (hx, hy), body.yaw)
    key = "xyz" if body.xyz is not None else "xy"
    return _Solid(name, group[:-1], fp, z - body.height / 2, z + body.height / 2, (group, name, key))


def _table_solids(scene: Scene) -> list[_Solid]:
    return [_Solid(name, "table", _Footprint(p.center, (p.size[0] / 2, p.size[1] / 2), p.yaw),
                   p.height - p.thickness, p.height, ("planes", name))
            for name, p in scene.planes.items()]


def _overlap(a: _Solid, b: _Solid) -> float:
    """Penetration of two solids, m: the lesser of the footprints' and the heights'."""
    return min(_penetration(a.footprint, b.footprint), min(a.top, b.top) - max(a.bottom, b.bottom))


def scene_problems(scene: Scene, robots: dict[str, RobotDescription]) -> list[Diagnostic]:
    """Every way the scene's start is physically impossible, as diagnostics with the line
    of the body (or robot) at fault."""
    objects = [_body_solid(scene, "objects", n, b) for n, b in scene.objects.items()]
    obstacles = [_body_solid(scene, "obstacles", n, b) for n, b in scene.obstacles.items()]
    tables = _table_solids(scene)
    problems: list[Diagnostic] = []
    for solid in objects:
        message = _support_problem(scene, solid, objects + obstacles, tables)
        if message:
            hint = ("move it inside the plane's top" if "overhangs" in message
                    else "give `on: <plane>` with `xy`: its height then follows from the plane")
            problems.append(scene.diagnostic(solid.loc, message, hint))
    for solid in obstacles:
        on = scene.obstacles[solid.name].on
        table = next((t for t in tables if t.name == on), None)
        over = _overhang(solid.footprint, table.footprint) if table is not None else 0.0
        if over > OVERLAP_TOLERANCE:
            problems.append(scene.diagnostic(solid.loc, f"obstacle {solid.name} overhangs the edge of {on} "
                                             f"by {over:.3f} m", "move it inside the plane's top"))
    for i, a in enumerate(tables):
        for b in tables[i + 1:]:
            depth = _penetration(a.footprint, b.footprint)
            if depth > OVERLAP_TOLERANCE:
                problems.append(scene.diagnostic(b.loc, f"table {b.name} overlaps table {a.name} by {depth:.3f} m",
                                                 "two tables cannot stand in one place; move one"))
    bodies = objects + obstacles
    for i, a in enumerate(objects):
        for b in bodies[i + 1:]:
            depth = _overlap(a, b)
            if depth > OVERLAP_TOLERANCE:
                problems.append(scene.diagnostic(a.loc, f"object {a.name} overlaps {b.what} {b.name} "
                                                 f"by {depth:.3f} m", "move one of them apart"))
    feet = {r: _Footprint(robot.base[:2], (robots[r].base.size[0] / 2, robots[r].base.size[1] / 2), robot.base[2])
            for r, robot in scene.robots.items() if r in robots}
    for rname, fp in feet.items():
        size = robots[rname].base.size
        for other in tables + obstacles + objects:
            depth = _penetration(fp, other.footprint)
            if depth > OVERLAP_TOLERANCE:
                problems.append(scene.diagnostic(
                    ("robots", rname, "base"), f"robot {rname} starts in collision: its base "
                    f"footprint ({size[0]:.2f} x {size[1]:.2f} m) overlaps {other.what} {other.name} "
                    f"by {depth:.3f} m", "move the robot's base pose clear"))
    names = list(feet)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            depth = _penetration(feet[a], feet[b])
            if depth > OVERLAP_TOLERANCE:
                problems.append(scene.diagnostic(("robots", b, "base"), f"robot {b} starts in collision: "
                                                 f"its base footprint overlaps robot {a}'s by {depth:.3f} m",
                                                 "move the robot's base pose clear"))
    return problems


def _support_problem(scene: Scene, solid: _Solid, bodies: list[_Solid], tables: list[_Solid]) -> str | None:
    """Why a movable object does not rest where it is, or None when it does."""
    body = scene.objects[solid.name]
    if body.on is not None:
        table = next(t for t in tables if t.name == body.on)
        over = _overhang(solid.footprint, table.footprint)
        if over > OVERLAP_TOLERANCE:
            return f"object {solid.name} overhangs the edge of {body.on} by {over:.3f} m"
        return None
    bottom = solid.bottom
    for t in tables:
        if _overlap(solid, t) > OVERLAP_TOLERANCE:
            return f"object {solid.name} sinks {t.top - bottom:.3f} m into {t.name}"
    if bottom < -OVERLAP_TOLERANCE:
        return f"object {solid.name} sinks {-bottom:.3f} m into the floor"
    if bottom <= REST_TOLERANCE:
        return None
    # What lies under it: tables and bodies whose footprint it overlaps, topped below it.
    under = [s for s in tables + bodies if s.name != solid.name and s.top <= bottom + OVERLAP_TOLERANCE
             and _penetration(solid.footprint, s.footprint) > OVERLAP_TOLERANCE]
    below = max(under, key=lambda s: s.top, default=None)
    if below is None:
        return f"object {solid.name} floats {bottom:.3f} m above the floor"
    if bottom - below.top > REST_TOLERANCE:
        return f"object {solid.name} floats {bottom - below.top:.3f} m above {below.what} {below.name}"
    if below.what == "table":
        over = _overhang(solid.footprint, below.footprint)
        if over > OVERLAP_TOLERANCE:
            return f"object {solid.name} overhangs the edge of {below.name} by {over:.3f} m"
    return None


def check_scene(scene: Scene, robots: dict[str, RobotDescription]) -> None:
    """Raise :class:`InputError` with every problem :func:`scene_problems` finds."""
    problems = scene_problems(scene, robots)
    if problems:
        raise InputError(problems)
