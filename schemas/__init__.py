"""Pydantic models of skelcsp's YAML files, and the shipped data (``schemas/data``)."""

from skelcsp.schemas.robot import BaseDescription, HandDescription, RobotDescription, UrdfSource
from skelcsp.schemas.scene import SAMPLING_PRESETS, Body, Plane, RobotInScene, Sampling, Scene

__all__ = [
    "Scene", "RobotInScene", "Plane", "Body", "Sampling", "SAMPLING_PRESETS",
    "RobotDescription", "HandDescription", "UrdfSource", "BaseDescription",
]
