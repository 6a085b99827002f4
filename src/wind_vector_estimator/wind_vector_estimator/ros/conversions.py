"""Messages <-> the core's numbers (the thin layer of the nodes)."""

from __future__ import annotations

import math

from geometry_msgs.msg import TwistWithCovarianceStamped

from wind_msgs.msg import RotorAirflow, WindEstimate
from wind_vector_estimator.core.fusion.base import WindSample
from wind_vector_estimator.core.rotor.estimator import RotorEstimate
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE
from wind_vector_estimator.core.timebase import NS_PER_S


def stamp_ns(header) -> int:
    return header.stamp.sec * NS_PER_S + header.stamp.nanosec


def set_stamp(header, ns: int) -> None:
    header.stamp.sec, header.stamp.nanosec = divmod(ns, NS_PER_S)


def motor_sample(msg) -> tuple[float, float, float, float]:
    """(current [A], angular velocity [rad/s], angle [rad], bus voltage [V]) of a
    MotorState, as RotorEstimator.process takes them (a voltage of 0 is unknown: NaN)."""
    voltage = msg.voltage if msg.voltage != 0.0 else math.nan
    return msg.current, msg.angular_velocity, msg.angle, voltage


def airflow_msg(est: RotorEstimate, header, sequence: int) -> RotorAirflow:
    return RotorAirflow(header=header, sequence=sequence, **est._asdict())


def rotor_estimate(msg: RotorAirflow) -> RotorEstimate:
    return RotorEstimate(*(getattr(msg, name) for name in RotorEstimate._fields))


def wind_msg(sample: WindSample, ns: int, frame_id: str) -> WindEstimate:
    fields = sample._asdict()
    velocity = fields.pop("velocity")
    fields["velocity_covariance"] = list(fields["velocity_covariance"])
    msg = WindEstimate(**fields)
    msg.velocity.x, msg.velocity.y, msg.velocity.z = velocity
    set_stamp(msg.header, ns)
    msg.header.frame_id = frame_id
    return msg


def twist_msg(sample: WindSample, ns: int, frame_id: str) -> TwistWithCovarianceStamped:
    """The airflow velocity as a TwistWithCovarianceStamped (linear part; angular unknown)."""
    msg = TwistWithCovarianceStamped()
    set_stamp(msg.header, ns)
    msg.header.frame_id = frame_id
    lin = msg.twist.twist.linear
    lin.x, lin.y, lin.z = sample.velocity
    cov = [0.0] * 36
    for i in range(3):
        for j in range(3):
            cov[6 * i + j] = sample.velocity_covariance[3 * i + j]
        cov[6 * (i + 3) + i + 3] = UNOBSERVED_VARIANCE
    msg.twist.covariance = cov
    return msg
