"""Field types with the bounds of :mod:`skelcsp.schemas.limits`, shared by the scene and
robot models. Every float is finite as well (``allow_inf_nan=False`` in the models)."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, StringConstraints

from skelcsp.schemas.limits import MAX_ANGLE, MIN_LENGTH, WORLD_HALF_WIDTH, WORLD_HEIGHT

__all__ = ["Name", "Coordinate", "Height", "Length", "Angle", "Fraction", "NAME_PATTERN"]

#: A scene name as a skeleton can write it (schemas/skeleton.py reads the same).
NAME_PATTERN = r"^[A-Za-z_][\w.-]*$"

Name = Annotated[str, StringConstraints(pattern=NAME_PATTERN, max_length=100)]
#: An x or y in the world, m.
Coordinate = Annotated[float, Field(ge=-WORLD_HALF_WIDTH, le=WORLD_HALF_WIDTH)]
#: A z or a height above the floor, m.
Height = Annotated[float, Field(ge=0.0, le=WORLD_HEIGHT)]
#: A size: positive, from a millimetre to the world's width, m.
Length = Annotated[float, Field(ge=MIN_LENGTH, le=2 * WORLD_HALF_WIDTH)]
#: An angle of at most one turn either way, rad.
Angle = Annotated[float, Field(ge=-MAX_ANGLE, le=MAX_ANGLE)]
#: A colour channel.
Fraction = Annotated[float, Field(ge=0.0, le=1.0)]
