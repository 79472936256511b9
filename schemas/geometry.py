"""Rigid transforms shared by the compiler and every backend.

A :class:`Pose` is a position and a unit quaternion ``(x, y, z, w)`` -- the order PyBullet
uses. Poses are frozen and rounded to a micrometre so that two computations of the same
pose hash equal: the solver memoizes predicate calls on their arguments.

>>> a = Pose.from_xy_yaw(1.0, 0.0, math.pi / 2)
>>> b = a * Pose((1.0, 0.0, 0.0))
>>> [round(v, 6) for v in b.xyz]
[1.0, 1.0, 0.0]

The functions beside :class:`Pose` are the rotation arithmetic every layer shares, written
once: quaternion to matrix, the angle and axis-angle vector of a rotation, a yaw as a
quaternion, an angle wrapped into [-pi, pi), and the height of an object resting on a
plane.

>>> round(rotation_angle(quat_matrix(yaw_quat(3.0))), 6)
3.0
>>> wrap_angle(math.pi) == -math.pi
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Pose", "quat_matrix", "yaw_quat", "rotation_angle", "rotation_vector", "wrap_angle",
           "resting_height", "RESTING_CLEARANCE"]

_DIGITS = 6

#: How far above a plane's top an object rests, m. Without it a resting object would sit
#: exactly on the contact boundary, where rounding (a Pose keeps 6 digits) decides
#: whether it touches the plane; 1 mm is clearly free in both engines.
RESTING_CLEARANCE = 0.001


def _round(values) -> tuple[float, ...]:
    # `+ 0.0` folds -0.0 into 0.0 so equal poses hash equal.
    return tuple([round(v, _DIGITS) + 0.0 for v in map(float, values)])


# Pose algebra is quaternion arithmetic in plain Python: the solver asks thousands of
# pose checks whose arguments are compositions of candidate poses, and a 4x4 matrix
# product through numpy costs about ten times as much for the same digits.
def _unit(q) -> tuple[float, float, float, float]:
    x, y, z, w = q
    n = math.sqrt(x * x + y * y + z * z + w * w)
    return (x / n, y / n, z / n, w / n)


def _qmul(a, b) -> tuple[float, float, float, float]:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def _rotate(q, v) -> tuple[float, float, float]:
    """``v`` rotated by the unit quaternion ``q``."""
    x, y, z, w = q
    vx, vy, vz = v
    tx, ty, tz = 2 * (y * vz - z * vy), 2 * (z * vx - x * vz), 2 * (x * vy - y * vx)
    return (vx + w * tx + y * tz - z * ty, vy + w * ty + z * tx - x * tz, vz + w * tz + x * ty - y * tx)


@dataclass(frozen=True)
class Pose:
    """A rigid transform: ``xyz`` in metres, ``quat`` as ``(x, y, z, w)``."""

    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quat: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        x, y, z, w = (float(v) for v in self.quat)
        n = math.sqrt(x * x + y * y + z * z + w * w)
        if n == 0.0:
            raise ValueError("a quaternion of length zero is not a rotation")
        q = _round((x / n, y / n, z / n, w / n))
        # One sign per rotation, so q and -q hash equal; decided after rounding, or a
        # w of 1e-17 would keep (0, 0, -1, 0) apart from (0, 0, 1, 0).
        if q[3] < 0 or (q[3] == 0 and next(v for v in q if v != 0) < 0):
            q = tuple(-v + 0.0 for v in q)
        object.__setattr__(self, "xyz", _round(self.xyz))
        object.__setattr__(self, "quat", q)

    # -- constructors -------------------------------------------------------------
    @classmethod
    def from_xy_yaw(cls, x: float, y: float, yaw: float, z: float = 0.0) -> "Pose":
        return cls((x, y, z), yaw_quat(yaw))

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
        return quat_matrix(self.quat)

    def matrix(self) -> np.ndarray:
        m = np.eye(4)
        m[:3, :3] = self.rotation()
        m[:3, 3] = self.xyz
        return m

    # -- algebra ------------------------------------------------------------------
    def __mul__(self, other: "Pose") -> "Pose":
        q = _unit(self.quat)
        t = _rotate(q, other.xyz)
        a = self.xyz
        return Pose((a[0] + t[0], a[1] + t[1], a[2] + t[2]), _qmul(q, _unit(other.quat)))

    def inverse(self) -> "Pose":
        x, y, z, w = _unit(self.quat)
        conj = (-x, -y, -z, w)
        t = _rotate(conj, self.xyz)
        return Pose((-t[0], -t[1], -t[2]), conj)

    def distance(self, other: "Pose") -> tuple[float, float]:
        """Translation (m) and rotation (rad) between two poses."""
        a, b = self.xyz, other.xyz
        dt = math.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2)
        x, y, z, w = _unit(self.quat)
        r = _qmul((-x, -y, -z, w), _unit(other.quat))
        # From the sine and the cosine of the half angle, as rotation_angle does.
        return dt, 2 * math.atan2(math.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2), abs(r[3]))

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


def quat_matrix(q) -> np.ndarray:
    """The 3x3 rotation matrix of the quaternion ``q = (x, y, z, w)``.

    ``q`` is normalised first: a :class:`Pose` keeps its quaternion rounded to 6 digits,
    so its length is off 1 by up to ~1e-6, and the matrix of an unnormalised quaternion
    is not quite a rotation (DART rejects such a transform).
    """
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def yaw_quat(yaw: float) -> tuple[float, float, float, float]:
    """The quaternion ``(x, y, z, w)`` of a rotation by ``yaw`` about world z."""
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def rotation_angle(r) -> float:
    """The angle (rad, in [0, pi]) of the rotation matrix ``r``; of ``a.T @ b``, the
    angle between two orientations.

    From both the sine and the cosine: ``acos`` of the trace alone loses half the digits
    near 0 (a 1e-8 rad rotation comes out as 0 or 1.5e-8), where the relation checks
    compare against 1e-4.
    """
    r = np.asarray(r, dtype=float)
    s = float(np.linalg.norm([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])) / 2
    c = (float(np.trace(r)) - 1) / 2
    return math.atan2(s, c)


def rotation_vector(r) -> np.ndarray:
    """The axis-angle vector (unit axis times angle) of the rotation matrix ``r``; at a
    half turn, where the skew part vanishes, the axis is r's eigenvector for eigenvalue 1."""
    r = np.asarray(r, dtype=float)
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    angle = rotation_angle(r)
    s = float(np.linalg.norm(v))
    if s < 1e-9:
        if angle < 1e-6:
            return np.zeros(3)
        w, vecs = np.linalg.eigh((r + r.T) / 2)
        return vecs[:, int(np.argmax(w))] * angle
    return v / s * angle


def wrap_angle(a: float) -> float:
    """``a`` moved by whole turns into [-pi, pi).

    The interval is OMPL's for an SE(2) yaw (pi itself is out of its bounds). The float
    arithmetic can land on pi for an ``a`` just below -pi; that is folded too.
    """
    w = (a + math.pi) % (2 * math.pi) - math.pi
    return -math.pi if w >= math.pi else w


def resting_height(top: float, height: float) -> float:
    """The centre height of an upright object ``height`` tall resting on a plane whose
    top is at ``top``: :data:`RESTING_CLEARANCE` above it."""
    return top + height / 2 + RESTING_CLEARANCE
