"""Robot descriptions: a robot plugin is data (this model) wherever it can be.

A description names the URDF, how the base moves, and each hand: its arm joints, its
end-effector link, its gripper and its tuck configuration. Conventions every backend and
sampler rely on: the end-effector frame's **z axis is the approach direction** (pointing
from the palm towards the fingertips) and its **y axis is the finger closing direction**;
its origin is the point between the fingertips (the grasp point). A URDF whose gripper
link follows another convention (PR2's ``r_gripper_tool_frame`` approaches along x) gives
the fixed transform from that link to the convention's frame as ``tool_frame``.

A base is either a collision box with the URDF mounted on it, or (``urdf_is_base``) the
URDF's own mobile base: then the URDF root (a footprint frame on the floor) is placed at
the base pose and the robot's own links are its collision geometry.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from skelcsp.schemas._types import Angle, Coordinate, Length, Name
from skelcsp.schemas.geometry import Pose

__all__ = ["RobotDescription", "HandDescription", "UrdfSource", "BaseDescription", "ToolFrame"]


class _Strict(BaseModel):
    # Every number finite; lengths and angles within the bounds of schemas/limits.py.
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class UrdfSource(_Strict):
    """Where the URDF is: ``path`` inside the data folder of a pip ``package``
    (``pybullet_data``, ``example-robot-data``), or an absolute/relative ``path``."""

    package: str | None = None
    path: str
    package_dirs: dict[str, str] = Field(
        default_factory=dict,
        description="ROS package name -> folder (relative to the package's data root) for package:// URIs")
    srdf: str | None = Field(
        None, description="SRDF file, found like `path` (same package or folder): its "
        "<disable_collisions> link pairs (MoveIt's pairs that touch by design or never can) "
        "are allowed self-collisions, in addition to `allowed_collisions`")


class BaseDescription(_Strict):
    """A holonomic base (x, y, yaw): a collision box under the arm, or (``urdf_is_base``)
    the URDF's own base, its root placed at the base pose."""

    type: Literal["holonomic"] = "holonomic"
    size: tuple[Length, Length, Length] = Field(
        description="Collision box of the base: x, y, z. With urdf_is_base no box is built: "
        "the size of the footprint, for drawings and for how far a turn of the base sweeps")
    mount: tuple[Coordinate, Coordinate, Coordinate] = Field(
        description="Position of the URDF root (arm base) in the base frame; base frame is on the floor. "
        "With urdf_is_base usually [0, 0, 0]: the URDF root is the footprint on the floor")
    mount_yaw: Angle = 0.0
    urdf_is_base: bool = Field(False, description="True when the URDF already contains the mobile base")
    reach_origin: tuple[Coordinate, Coordinate, Coordinate] | None = Field(
        None, description="Point of the base frame that reach_radius is measured from "
        "(default: the mount). A URDF that is its own base mounts at the floor: give its shoulders")
    max_speed: float = Field(0.5, gt=0, description="Top speed of the base on the floor, m/s: "
                             "the timestamps of base trajectories")
    max_turn_rate: float = Field(1.0, gt=0, description="Top yaw rate of the base, rad/s: the "
                                 "timestamps of base trajectories")


class ToolFrame(_Strict):
    """A fixed transform from a link's frame to the grasp frame: translation ``xyz`` (m),
    then rotation ``rpy`` (rad; URDF's convention: R = Rz(yaw) Ry(pitch) Rx(roll))."""

    xyz: tuple[Coordinate, Coordinate, Coordinate] = (0.0, 0.0, 0.0)
    rpy: tuple[Angle, Angle, Angle] = (0.0, 0.0, 0.0)

    def matrix(self) -> list[list[float]]:
        """The transform as an exact 4x4 matrix (a :class:`Pose` rounds its quaternion to
        6 digits, which some engines reject as not quite a rotation when composed)."""
        r, p, y = self.rpy
        cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                                  math.cos(y), math.sin(y))
        return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr, self.xyz[0]],
                [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr, self.xyz[1]],
                [-sp, cp * sr, cp * cr, self.xyz[2]],
                [0.0, 0.0, 0.0, 1.0]]

    def pose(self) -> Pose:
        return Pose.from_matrix(self.matrix())


class HandDescription(_Strict):
    arm_joints: tuple[str, ...] = Field(min_length=1)
    end_effector: str = Field(description="Link whose frame (times tool_frame, if given) follows "
                              "the grasp-frame convention")
    tool_frame: ToolFrame | None = Field(
        None, description="Grasp frame relative to the end_effector link, when the link's own "
        "frame does not follow the convention (z approach, y finger closing, origin between "
        "the fingertips)")
    finger_joints: tuple[str, ...] = ()
    finger_open: tuple[float, ...] = Field((), description="Finger joint values when open")
    opening: Length = Field(description="Largest object width the open gripper takes, m")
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
    hands: dict[Name, HandDescription] = Field(min_length=1)
    reach_radius: Length = Field(description="Arm reach from the mount, m")
    fixed_joints: dict[str, float] = Field(
        default_factory=dict, description="Joints held at a value (torso, the other arm, ...)")
    allowed_collisions: tuple[tuple[str, str], ...] = Field(
        (), description="Link pairs of the model that touch by design")
    ignore_links: tuple[str, ...] = Field(
        (), description="Links whose collision geometry is left out of every check: volumes "
        "of the URDF that are not the robot's shape (TIAGo's hand_safety_box encloses the open "
        "hand, so any grasped object would touch it)")
    source: str | None = Field(None, exclude=True, description="File it was read from")

    @classmethod
    def from_yaml(cls, path: str | Path) -> "RobotDescription":
        from skelcsp.schemas._validate import load_model

        return load_model(cls, path, extra={"source": str(path)})
