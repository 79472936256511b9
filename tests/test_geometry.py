import math

import numpy as np
import pytest

from skelcsp.schemas.geometry import Pose


def test_q_and_minus_q_are_one_pose():
    assert Pose((0, 0, 0), (0, 0, -1, 0)) == Pose((0, 0, 0), (0, 0, 1, 0))
    assert Pose.from_xy_yaw(0, 0, math.pi) == Pose.from_xy_yaw(0, 0, -math.pi)
    assert hash(Pose.from_xy_yaw(1, 2, 0.3)) == hash(Pose.from_xy_yaw(1, 2, 0.3 + 2 * math.pi))


def test_compose_and_inverse():
    a = Pose.from_axis_angle((1, 2, 3), 0.7, xyz=(0.1, -0.2, 0.3))
    b = Pose.from_xy_yaw(1.0, 0.5, 1.2, z=0.4)
    ident = a * a.inverse()
    assert ident.distance(Pose())[0] < 1e-5 and ident.distance(Pose())[1] < 1e-3
    assert np.allclose((a * b).matrix(), a.matrix() @ b.matrix(), atol=1e-5)


def test_matrix_round_trip_for_every_branch():
    for axis, angle in [((1, 0, 0), 3.1), ((0, 1, 0), 3.1), ((0, 0, 1), 3.1), ((1, 1, 0), 0.2)]:
        p = Pose.from_axis_angle(axis, angle)
        assert Pose.from_matrix(p.matrix()).distance(p)[1] < 1e-3


def test_yaw():
    assert Pose.from_xy_yaw(0, 0, 0.5).yaw == pytest.approx(0.5, abs=1e-5)


def test_zero_quaternion_is_rejected():
    with pytest.raises(ValueError):
        Pose((0, 0, 0), (0, 0, 0, 0))
