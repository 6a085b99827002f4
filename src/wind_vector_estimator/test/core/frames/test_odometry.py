import math

import numpy as np
import pytest

from wind_vector_estimator.core.frames import rotation
from wind_vector_estimator.core.frames.odometry import make_odometry, odometry_at

MS = 1_000_000  # ns


def yawing(stamp_ms, yaw_deg, velocity_body=(3.0, 0.0, 0.0), rate=0.0, cov=0.0):
    return make_odometry(stamp_ms * MS, rotation.from_euler(0.0, 0.0, math.radians(yaw_deg)),
                         velocity_body, np.eye(3) * cov, (0.0, 0.0, rate))


def yaw_of(R):
    return math.degrees(math.atan2(R[1, 0], R[0, 0]))


def test_interpolation_slerps_attitude_and_is_linear_in_the_odom_frame_velocity():
    a, b = yawing(0, 0.0), yawing(10, 90.0)   # forward at 3 m/s in the body, turning
    f = odometry_at(4 * MS, a, b, max_gap=0.1, max_extrapolation=0.0)
    assert not f.extrapolated
    assert yaw_of(f.rotation) == pytest.approx(36.0, abs=1e-9)
    # the body velocity (3, 0, 0) is (3, 0, 0) in odom at a, (0, 3, 0) at b: linear between
    np.testing.assert_allclose(f.velocity, [0.6 * 3.0, 0.4 * 3.0, 0.0], atol=1e-12)


def test_at_a_sample_it_is_that_sample():
    a, b = yawing(0, 10.0), yawing(10, 20.0)
    assert yaw_of(odometry_at(0, a, b, 0.1, 0.0).rotation) == pytest.approx(10.0)
    assert yaw_of(odometry_at(10 * MS, a, b, 0.1, 0.0).rotation) == pytest.approx(20.0)
    same = odometry_at(10 * MS, b, b, 0.1, 0.0)
    assert yaw_of(same.rotation) == pytest.approx(20.0) and not same.extrapolated


def test_covariances_are_rotated_to_odom_and_interpolated():
    a = make_odometry(0, rotation.from_euler(0, 0, math.pi / 2), (0, 0, 0),
                      np.diag([1e-3, 4e-3, 9e-3]))
    f = odometry_at(0, a, a, 0.1, 0.0)
    np.testing.assert_allclose(f.velocity_covariance, np.diag([4e-3, 1e-3, 9e-3]), atol=1e-15)
    b = yawing(10, 0.0, cov=2e-3)
    g = odometry_at(5 * MS, yawing(0, 0.0, cov=0.0), b, 0.1, 0.0)
    np.testing.assert_allclose(g.velocity_covariance, np.eye(3) * 1e-3, atol=1e-15)


def test_extrapolation_turns_the_attitude_at_the_angular_velocity_within_the_limit():
    rate = math.radians(20.0)
    a = yawing(0, 30.0, rate=rate)
    f = odometry_at(15 * MS, a, None, max_gap=0.1, max_extrapolation=0.02)
    assert f.extrapolated
    assert yaw_of(f.rotation) == pytest.approx(30.0 + 20.0 * 0.015, abs=1e-9)
    assert odometry_at(21 * MS, a, None, 0.1, 0.02) is None          # beyond: none (STALE)
    assert odometry_at(21 * MS, None, None, 0.1, 0.02) is None
    # back from the first sample after (no sample before it)
    g = odometry_at(0, None, yawing(5, 30.0, rate=rate), 0.1, 0.02)
    assert yaw_of(g.rotation) == pytest.approx(30.0 - 20.0 * 0.005, abs=1e-9)


def test_a_gap_longer_than_max_gap_is_not_interpolated_across():
    a, b = yawing(0, 0.0), yawing(500, 90.0)
    near_a = odometry_at(10 * MS, a, b, max_gap=0.1, max_extrapolation=0.02)
    assert near_a.extrapolated and yaw_of(near_a.rotation) == pytest.approx(0.0)
    near_b = odometry_at(490 * MS, a, b, 0.1, 0.02)
    assert near_b.extrapolated and yaw_of(near_b.rotation) == pytest.approx(90.0)
    assert odometry_at(250 * MS, a, b, 0.1, 0.02) is None


@pytest.mark.parametrize("bad", [
    dict(orientation=(0, 0, 0, 0)), dict(velocity=(math.nan, 0, 0)),
    dict(velocity_covariance=-np.eye(3)),
    dict(orientation_covariance=np.diag([0.0, math.inf, 0.0]))])
def test_bad_odometry_is_refused(bad):
    args = dict(orientation=(0, 0, 0, 1), velocity=(0, 0, 0))
    args.update(bad)
    with pytest.raises(ValueError):
        make_odometry(0, **args)
