import math

import numpy as np

from wind_msgs.msg import MotorState
from wind_vector_estimator.ros.conversions import motor_sample


def test_a_motor_state_gives_the_estimators_sample_with_an_unknown_voltage_as_nan():
    msg = MotorState(current=6.25, angular_velocity=900.5, angle=12.0, voltage=15.5)
    assert motor_sample(msg) == (6.25, 900.5, 12.0, 15.5)
    default = motor_sample(MotorState(current=0.5, angular_velocity=261.8))
    assert default[:3] == (0.5, 261.8, 0.0) and math.isnan(default[3])  # 0: unknown


def _batch(n=3, angle=True, voltage=(), offsets=None):
    from array import array

    from wind_msgs.msg import MotorStateBatch
    from wind_vector_estimator.ros.conversions import set_stamp

    msg = MotorStateBatch(sequence=7)
    set_stamp(msg.header, 1_999_000_000)
    msg.stamp_offset = array("q", offsets if offsets is not None else
                             [k * 1_000_000 for k in range(n)])
    msg.current = array("d", [0.5 + k for k in range(n)])
    msg.angular_velocity = array("d", [900.0 + k for k in range(n)])
    msg.angle = array("d", [1.0 + 0.9 * k for k in range(n)] if angle else [])
    msg.voltage = array("d", voltage)
    return msg


def test_a_batch_gives_each_sample_as_its_motor_state_would():
    """The stamps, the float time the observer takes, NaN for no angle and an unknown
    voltage (empty, or 0 as in MotorState)."""
    from wind_vector_estimator.core.timebase import seconds
    from wind_vector_estimator.ros.conversions import batch_samples

    samples = batch_samples(_batch(3, voltage=[15.0, 0.0, 14.5]))
    assert [s[0] for s in samples] == [1_999_000_000, 2_000_000_000, 2_001_000_000]
    # t as seconds(sec, nanosec) of each sample's own stamp: 1.999, 2.0, 2.001
    assert [s[1] for s in samples] == [seconds(1, 999_000_000), seconds(2, 0),
                                       seconds(2, 1_000_000)]
    assert samples[0][2:5] == (0.5, 900.0, 1.0) and samples[0][5] == 15.0
    assert math.isnan(samples[1][5]) and samples[2][5] == 14.5
    bare = batch_samples(_batch(2, angle=False))
    assert all(math.isnan(s[4]) and math.isnan(s[5]) for s in bare)


def test_a_batch_whose_arrays_disagree_is_refused_with_what_is_wrong():
    import pytest

    from wind_vector_estimator.ros.conversions import MalformedBatchError, batch_samples

    with pytest.raises(MalformedBatchError, match="3 stamp offsets but 2 angle"):
        batch_samples(_short_angle())
    with pytest.raises(MalformedBatchError, match="1 voltage"):
        batch_samples(_batch(3, voltage=[12.0]))


def _short_angle():
    from array import array

    msg = _batch(3)
    msg.angle = array("d", [0.0, 1.0])
    return msg


def test_estimates_round_trip_through_an_airflow_batch():
    """airflow_batch_msg then batch_estimates gives back each sample's estimate and loads."""
    from wind_vector_estimator.core.rotor.estimator import RotorEstimate
    from wind_vector_estimator.core.rotor.thrust import RotorLoads
    from wind_vector_estimator.ros.conversions import (
        EstimateBatch,
        airflow_batch_msg,
        batch_estimates,
    )

    header = _batch(2).header
    ests = [RotorEstimate(k, 0.01 * k, 900.0 + k, 4.0 + k, 0.01, 0.3, 0.005, -0.01, 0.005,
                          0.07, 0.9) for k in range(2)]
    loads = [RotorLoads(1.5 + k, 0.02, 0.1, True, 1e-8) for k in range(2)]
    batch = EstimateBatch(
        np.array([1_999_000_000, 2_000_000_000]),
        {name: np.array(column) for name, column in zip(
            RotorEstimate._fields, zip(*ests, strict=True), strict=True)},
        {name: np.array(column) for name, column in zip(
            RotorLoads._fields, zip(*loads, strict=True), strict=True)})
    msg = airflow_batch_msg(header, 7, [0, 1_000_000], batch)
    out = list(batch_estimates(msg))
    assert [o[0] for o in out] == [1_999_000_000, 2_000_000_000]
    assert [o[1] for o in out] == ests
    assert [o[2] for o in out] == [(1.5, 0.02, 1e-8), (2.5, 0.02, 1e-8)]
    assert msg.thrust_available and msg.sequence == 7
