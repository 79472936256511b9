"""What a scene's bodies are as collision geometry, whatever the engine.

Both simulators build a plane the same way -- a box top and four box legs -- and park
the movable objects that are out of the world in the same places, so the two backends
check the same tables; the shapes are decided here, once.

>>> from skelcsp.schemas.scene import Plane
>>> top, *legs = plane_boxes(Plane(center=(1.0, 0.0), size=(0.6, 0.8), height=0.6))
>>> top
((0.6, 0.8, 0.04), (0.0, 0.0, 0.58))
>>> len(legs), [round(v, 6) for v in legs[0][0]]
(4, [0.04, 0.04, 0.56])
"""

from __future__ import annotations

import math
from typing import Iterable

from skelcsp.schemas.scene import Plane, Scene

__all__ = ["plane_boxes", "parking_spot", "scene_bounds", "PARKED_BELOW", "LEG_SIDE", "LEG_INSET"]

#: Table legs: side of their square section, and their inset from the top's corners, m.
LEG_SIDE = 0.04
LEG_INSET = 0.03

#: Every parked object lies below this height (and nothing in the world does).
PARKED_BELOW = -10.0

Box = tuple[tuple[float, float, float], tuple[float, float, float]]


def plane_boxes(plane: Plane) -> list[Box]:
    """The boxes of a plane, each as (size, centre) in the plane's frame (on the floor
    under ``plane.center``, turned by ``plane.yaw``): the top first, then the legs (none
    when ``plane.legs`` is off or the top reaches the floor)."""
    sx, sy = plane.size
    t = plane.thickness
    boxes = [((sx, sy, t), (0.0, 0.0, plane.height - t / 2))]
    leg_height = plane.height - t
    if plane.legs and leg_height > 0:
        ox = max(0.0, sx / 2 - LEG_INSET - LEG_SIDE / 2)
        oy = max(0.0, sy / 2 - LEG_INSET - LEG_SIDE / 2)
        for kx in (-1, 1):
            for ky in (-1, 1):
                boxes.append(((LEG_SIDE, LEG_SIDE, leg_height), (kx * ox, ky * oy, leg_height / 2)))
    return boxes


def scene_bounds(scene: Scene, points: Iterable[tuple[float, float]] = ()) -> tuple[float, float, float, float]:
    """(xmin, xmax, ymin, ymax) around every plane (its top, whatever its yaw), every
    object's and obstacle's initial centre, and the extra ``points`` (x, y)."""
    xs, ys = [], []
    for p in scene.planes.values():
        r = math.hypot(*p.size) / 2
        xs += [p.center[0] - r, p.center[0] + r]
        ys += [p.center[1] - r, p.center[1] + r]
    for name in list(scene.objects) + list(scene.obstacles):
        x, y, _ = scene.body_center(name)
        xs.append(x)
        ys.append(y)
    for x, y in points:
        xs.append(x)
        ys.append(y)
    return (min(xs), max(xs), min(ys), max(ys))


def parking_spot(index: int) -> tuple[float, float, float]:
    """Where the ``index``-th movable object of a scene waits while it is out of the
    world (held elsewhere, or absent): far below the floor and apart from every other
    parked object, so it touches nothing."""
    return (1000.0 + 10.0 * index, 1000.0, -50.0)
