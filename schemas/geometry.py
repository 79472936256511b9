"""Rigid transforms shared by the compiler and every backend.

A :class:`Pose` is a position and a unit quaternion ``(x, y, z, w)`` -- the order PyBullet
uses. Poses are frozen and rounded to a micrometre so that two computations of the same
pose hash equal: the solver memoizes predicate calls on their arguments.

>>> a = Pose.from_xy_yaw(1.0, 0.0, math.pi / 2)
>>> b = a * Pose((1.0, 0.0, 0.0))
>>> [round(v, 6) for v in b.xyz]
[1.0, 1.0, 0.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Pose"]

_DIGITS = 6


def _round(values) -> tuple[float, ...]:
    # `+ 0.0` folds -0.0 into 0.0 so equal poses hash equal.
    return tuple(round(float(v), _DIGITS) + 0.0 for v in values)


@dataclass(frozen=True)
class Pose:
    """A rigid transform: ``xyz`` in metres, ``quat`` as ``(x, y, z, w)``."""

    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        q = np.asarray(self.quat, dtype=float)
        n = float(np.linalg.norm(q))
        if n == 0.0:
            raise ValueError("a quaternion of length zero is not a rotation")
        q = _round(q / n)
        # One sign per rotation, so q and -q hash equal; decided after rounding, or a
        # w of 1e-17 would keep (0, 0, -1, 0) apart from (0, 0, 1, 0).
        if q[3] < 0 or (q[3] == 0 and next(v for v in q if v != 0) < 0):
            q = tuple(-v + 0.0 for v in q)
        object.__setattr__(self, "xyz", _round(self.xyz))
        object.__setattr__(self, "quat", q)

    # -- constructors -------------------------------------------------------------
    @classmethod
    def from_xy_yaw(cls, x: float, y: float, yaw: float, z: float = 0.0) -> "Pose":
        return cls((x, y, z), (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)))

    @classmethod
    def from_axis_angle(cls, axis, angle: float, xyz=(0.0, 0.0, 0.0)) -> "Pose":
        a = np.asarray(axis, dtype=float)
        a = a / np.linalg.norm(a)
        s = math.sin(angle / 2)
        return cls(tuple(xyz), (a[0] * s, a[1] * s, a[2] * s, math.cos(angle / 2)))

    @classmethod
    def from_matrix(cls, m) -> "Pose":
        m = np.asarray(m, dtype=float)
        return cls(tuple(m[:3, 3]), _quat_from_rotation(m[:3, :3]))

    # -- views --------------------------------------------------------------------
    @property
    def yaw(self) -> float:
        x, y, z, w = self.quat
        return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))

    def rotation(self) -> np.ndarray:
        x, y, z, w = self.quat
        return np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )

    def matrix(self) -> np.ndarray:
        m = np.eye(4)
        m[:3, :3] = self.rotation()
        m[:3, 3] = self.xyz
        return m

    # -- algebra ------------------------------------------------------------------
    def __mul__(self, other: "Pose") -> "Pose":
        return Pose.from_matrix(self.matrix() @ other.matrix())

    def inverse(self) -> "Pose":
        r = self.rotation().T
        m = np.eye(4)
        m[:3, :3] = r
        m[:3, 3] = -r @ np.asarray(self.xyz)
        return Pose.from_matrix(m)

    def distance(self, other: "Pose") -> tuple[float, float]:
        """Translation (m) and rotation (rad) between two poses."""
        dt = float(np.linalg.norm(np.subtract(self.xyz, other.xyz)))
        a = np.asarray(self.quat) / np.linalg.norm(self.quat)
        b = np.asarray(other.quat) / np.linalg.norm(other.quat)
        # The chord form stays accurate near zero, where acos of a dot product does not.
        chord = min(float(np.linalg.norm(a - b)), float(np.linalg.norm(a + b)))
        return dt, 4 * math.asin(min(1.0, chord / 2))

    def to_dict(self) -> dict:
        return {"xyz": list(self.xyz), "quat": list(self.quat)}


def _quat_from_rotation(r: np.ndarray) -> tuple[float, float, float, float]:
    # Shepperd's method: pick the largest diagonal term for numerical stability.
    t = np.trace(r)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        return ((r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s)
    i = int(np.argmax(np.diag(r)))
    if i == 0:
        s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
        return (0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s)
    if i == 1:
        s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
        return ((r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s)
    s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
    return ((r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s, (r[1, 0] - r[0, 1]) / s)
