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


def test_wrap_angle_lands_in_minus_pi_to_pi():
    from skelcsp.schemas.geometry import wrap_angle

    for a in [0.0, math.pi, -math.pi, 3 * math.pi, -3 * math.pi, math.nextafter(-math.pi, -4), 7.5, -7.5]:
        w = wrap_angle(a)
        assert -math.pi <= w < math.pi
        assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-9)
        assert math.isclose(math.sin(w), math.sin(a), abs_tol=1e-9)


def test_quat_matrix_yaw_quat_and_rotation_angle_agree():
    from skelcsp.schemas.geometry import quat_matrix, rotation_angle, rotation_vector, yaw_quat

    r = quat_matrix(yaw_quat(0.8))
    assert np.allclose(r, [[math.cos(0.8), -math.sin(0.8), 0], [math.sin(0.8), math.cos(0.8), 0], [0, 0, 1]])
    assert rotation_angle(r) == pytest.approx(0.8)
    assert np.allclose(rotation_vector(r), [0, 0, 0.8])
    # an unnormalised quaternion is the same rotation
    assert np.allclose(quat_matrix((0, 0, 2 * math.sin(0.4), 2 * math.cos(0.4))), r)
    # near a half turn the angle stays exact
    assert rotation_angle(Pose.from_axis_angle((1, 0, 0), math.pi - 1e-4).rotation()) == pytest.approx(math.pi - 1e-4, abs=1e-5)


def test_resting_height_is_half_the_height_above_the_top_plus_clearance():
    from skelcsp.schemas.geometry import RESTING_CLEARANCE, resting_height

    assert resting_height(0.6, 0.12) == pytest.approx(0.66 + RESTING_CLEARANCE)
