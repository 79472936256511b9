"""Pydantic models of skelcsp's YAML files, and the shipped data (``schemas/data``).

The models are loaded on first use, so a module that needs only the light parts of this
package (:mod:`~skelcsp.schemas.deadline`, :mod:`~skelcsp.schemas.errors`,
:mod:`~skelcsp.schemas.limits`) does not import pydantic and numpy with it.
"""

from __future__ import annotations

import importlib

#: public name -> module that defines it
_EXPORTS = {
    "Scene": "skelcsp.schemas.scene", "RobotInScene": "skelcsp.schemas.scene",
    "Plane": "skelcsp.schemas.scene", "Body": "skelcsp.schemas.scene",
    "Sampling": "skelcsp.schemas.scene", "SAMPLING_PRESETS": "skelcsp.schemas.scene",
    "RobotDescription": "skelcsp.schemas.robot", "HandDescription": "skelcsp.schemas.robot",
    "UrdfSource": "skelcsp.schemas.robot", "BaseDescription": "skelcsp.schemas.robot",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'skelcsp.schemas' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
