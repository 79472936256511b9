"""Robot descriptions: a robot plugin is data (this model) wherever it can be.

A description names the URDF, how the base moves, and each hand: its arm joints, its
end-effector link, its gripper and its tuck configuration. Conventions every backend and
sampler rely on: the end-effector frame's **z axis is the approach direction** (pointing
from the palm towards the fingertips) and its **y axis is the finger closing direction**;
its origin is the point between the fingertips (the grasp point).
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["RobotDescription", "HandDescription", "UrdfSource", "BaseDescription"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class UrdfSource(_Strict):
    """Where the URDF is: ``path`` inside the data folder of a pip ``package``
    (``pybullet_data``, ``example-robot-data``), or an absolute/relative ``path``."""

    package: str | None = None
    path: str
    package_dirs: dict[str, str] = Field(
        default_factory=dict,
        description="ROS package name -> folder (relative to the package's data root) for package:// URIs")


class BaseDescription(_Strict):
    """A holonomic base (x, y, yaw) modelled as a collision box under the arm."""

    type: Literal["holonomic"] = "holonomic"
    size: tuple[float, float, float] = Field(description="Collision box of the base: x, y, z")
    mount: tuple[float, float, float] = Field(
        description="Position of the URDF root (arm base) in the base frame; base frame is on the floor")
    mount_yaw: float = 0.0
    urdf_is_base: bool = Field(False, description="True when the URDF already contains the mobile base")


class HandDescription(_Strict):
    arm_joints: tuple[str, ...] = Field(min_length=1)
    end_effector: str = Field(description="Link whose frame follows the grasp-frame convention")
    finger_joints: tuple[str, ...] = ()
    finger_open: tuple[float, ...] = Field((), description="Finger joint values when open")
    opening: float = Field(gt=0, description="Largest object width the open gripper takes, m")
    gripper_links: tuple[str, ...] = Field(
        (), description="Links allowed to touch the object being grasped or held")
    tuck: tuple[float, ...] = Field(description="Arm configuration for base moves")
    ik_seeds: tuple[tuple[float, ...], ...] = Field(
        (), description="Arm configurations IK descends from first, in order, before random "
        "restarts (default: the tuck). A natural pose of the arm keeps nearby targets on one "
        "IK branch; a compact tuck is usually a poor seed")


class RobotDescription(_Strict):
    name: str
    urdf: UrdfSource
    base: BaseDescription
    hands: dict[str, HandDescription] = Field(min_length=1)
    reach_radius: float = Field(gt=0, description="Arm reach from the mount, m")
    fixed_joints: dict[str, float] = Field(
        default_factory=dict, description="Joints held at a value (torso, the other arm, ...)")
    allowed_collisions: tuple[tuple[str, str], ...] = Field(
        (), description="Link pairs of the model that touch by design")
    source: str | None = Field(None, exclude=True, description="File it was read from")

    @classmethod
    def from_yaml(cls, path: str | Path) -> "RobotDescription":
        from skelcsp.schemas._validate import load_model

        return load_model(cls, path, extra={"source": str(path)})
