import math

import numpy as np
import pytest

from wind_vector_estimator.core.frames import rotation


def test_matrix_of_a_yaw_turns_body_x_to_odom_y():
    q = rotation.from_euler(0.0, 0.0, math.pi / 2)
    np.testing.assert_allclose(rotation.matrix(q) @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0],
                               atol=1e-15)
    np.testing.assert_allclose(q, [0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)], atol=1e-15)


def test_euler_order_is_yaw_pitch_roll_about_fixed_axes():
    r, p, y = 0.3, -0.2, 1.1
    Rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    Rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    np.testing.assert_allclose(rotation.matrix(rotation.from_euler(r, p, y)), Rz @ Ry @ Rx,
                               atol=1e-14)


def test_multiply_composes_matrices():
    a, b = rotation.from_euler(0.1, 0.2, 0.3), rotation.from_euler(-0.4, 0.5, 2.0)
    np.testing.assert_allclose(rotation.matrix(rotation.multiply(a, b)),
                               rotation.matrix(a) @ rotation.matrix(b), atol=1e-14)


def test_slerp_turns_at_a_constant_rate_the_short_way():
    a = rotation.from_euler(0.0, 0.0, math.radians(170.0))
    b = rotation.from_euler(0.0, 0.0, math.radians(-170.0))  # 20 deg further, across +-180
    for f in (0.0, 0.25, 0.5, 1.0):
        R = rotation.matrix(rotation.slerp(a, b, f))
        yaw = math.degrees(math.atan2(R[1, 0], R[0, 0]))
        assert (yaw - (170.0 + 20.0 * f) + 180.0) % 360.0 - 180.0 == pytest.approx(0.0,
                                                                                 abs=1e-9)
    # -b is the same rotation: the same result
    np.testing.assert_allclose(rotation.matrix(rotation.slerp(a, -b, 0.3)),
                               rotation.matrix(rotation.slerp(a, b, 0.3)), atol=1e-14)


def test_not_a_rotation_is_refused():
    with pytest.raises(ValueError, match="not a rotation"):
        rotation.normalized([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="not a rotation"):
        rotation.normalized([math.nan, 0.0, 0.0, 1.0])
