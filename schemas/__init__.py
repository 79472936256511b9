"""Pydantic models of skelcsp's YAML files, and the shipped data (``schemas/data``).

The models are loaded on first use, so a module that needs only the light parts of this
package (:mod:`~skelcsp.schemas.deadline`, :mod:`~skelcsp.schemas.errors`,
:mod:`~skelcsp.schemas.limits`) does not import pydantic and numpy with it.
"""

from __future__ import annotations

from skelcsp.schemas.lazy import lazy_exports

#: public name -> module that defines it
_EXPORTS = {
    "Scene": "skelcsp.schemas.scene", "RobotInScene": "skelcsp.schemas.scene",
    "Plane": "skelcsp.schemas.scene", "Body": "skelcsp.schemas.scene",
    "Sampling": "skelcsp.schemas.scene", "SAMPLING_PRESETS": "skelcsp.schemas.scene",
    "RobotDescription": "skelcsp.schemas.robot", "HandDescription": "skelcsp.schemas.robot",
    "UrdfSource": "skelcsp.schemas.robot", "BaseDescription": "skelcsp.schemas.robot",
}

__all__ = list(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
