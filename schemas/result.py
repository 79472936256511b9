"""A saved result: what ``skelcsp check --json`` prints, read back by ``skelcsp render --result``.

Only what drawing reads is checked; other keys (stats, details) pass through. Poses lie
in the world and their quaternions have length 1 (to the 6 digits a result is written
with), so a hand-edited ``[1e-300, 0, 0, 0]`` or ``[1e308, 1e308, 0, 0]`` is bad input.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, ValidationError, model_validator

from skelcsp.schemas._types import Coordinate, Name
from skelcsp.schemas._validate import problems_from
from skelcsp.schemas._yaml import Located
from skelcsp.schemas.errors import Diagnostic, InputError

__all__ = ["SavedResult", "check_result"]

HINT = "give the output of `skelcsp check --json`"


class _Open(BaseModel):
    model_config = ConfigDict(extra="allow", allow_inf_nan=False)


def _unit(quat) -> None:
    # hypot neither underflows nor overflows where a sum of squares would.
    if quat is not None and abs(math.hypot(*quat) - 1.0) > 1e-3:
        raise ValueError(f"a quaternion has length 1, this one {math.hypot(*quat):.6g}")


class SavedConfiguration(_Open):
    """The arm configuration IK chose for a hand pose, at a base pose reference."""

    base: str
    joints: dict[str, float]


class SavedPose(_Open):
    xyz: tuple[Coordinate, Coordinate, Coordinate]
    quat: tuple[float, float, float, float]
    configuration: SavedConfiguration | None = None

    @model_validator(mode="after")
    def _rotation(self) -> "SavedPose":
        _unit(self.quat)
        return self


class SavedCandidate(_Open):
    """One row of a variable's domain; a candidate anchored on an unbound variable has no pose."""

    candidate: str = ""
    status: Literal["chosen", "kept", "removed", "rejected"] = "kept"
    reason: str = ""
    xyz: tuple[Coordinate, Coordinate, Coordinate] | None = None
    quat: tuple[float, float, float, float] | None = None
    anchor: str | None = None

    @model_validator(mode="after")
    def _rotation(self) -> "SavedCandidate":
        _unit(self.quat)
        return self


class SavedFailure(_Open):
    variable: str | None = None


class SavedResult(_Open):
    status: Literal["feasible", "infeasible", "timeout"]
    bindings: dict[Name, SavedPose] = {}
    order: list[Name] = []
    reason: str | None = None
    details: list[str] = []
    failure: SavedFailure | None = None
    domains: dict[Name, list[SavedCandidate]] = {}

    @model_validator(mode="after")
    def _bound(self) -> "SavedResult":
        if self.status == "feasible" and not self.bindings:
            raise ValueError("a feasible result binds its pose references")
        return self


def check_result(data, file: str) -> dict:
    """``data`` (parsed JSON) if it is a saved result; else :class:`InputError` naming
    each bad field."""
    if not isinstance(data, dict):
        raise InputError([Diagnostic(file, None, None, "", f"a result is a JSON object, not {type(data).__name__}",
                                     HINT)])
    try:
        SavedResult.model_validate(data)
    except ValidationError as exc:
        located = Located(data, file, {})
        raise InputError([Diagnostic(p.file, None, None, p.field, p.message, p.hint or HINT)
                          for p in problems_from(exc, located, SavedResult)]) from None
    return data
