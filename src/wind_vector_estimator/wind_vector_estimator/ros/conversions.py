"""Messages <-> the core's numbers (the thin layer of the nodes)."""

from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import TwistWithCovarianceStamped, WrenchStamped

from wind_msgs.msg import ForceEstimate, RotorAirflow, WindEstimate, WrenchEstimate
from wind_vector_estimator.core.fusion.base import WindSample
from wind_vector_estimator.core.rotor.estimator import RotorEstimate
from wind_vector_estimator.core.rotor.thrust import RotorLoads
from wind_vector_estimator.core.timebase import NS_PER_S
from wind_vector_estimator.io.bag import twist_covariance


def stamp_ns(header) -> int:
    return header.stamp.sec * NS_PER_S + header.stamp.nanosec


def set_stamp(header, ns: int) -> None:
    header.stamp.sec, header.stamp.nanosec = divmod(ns, NS_PER_S)


def motor_sample(msg) -> tuple[float, float, float, float]:
    """(current [A], angular velocity [rad/s], angle [rad], bus voltage [V]) of a
    MotorState, as RotorEstimator.process takes them (a voltage of 0 is unknown: NaN)."""
    voltage = msg.voltage if msg.voltage != 0.0 else math.nan
    return msg.current, msg.angular_velocity, msg.angle, voltage


def airflow_msg(est: RotorEstimate, header, sequence: int,
                loads: RotorLoads | None = None) -> RotorAirflow:
    extra = loads._asdict() if loads is not None else {}
    return RotorAirflow(header=header, sequence=sequence, **est._asdict(), **extra)


def wrench_msgs(status: int, wrench: np.ndarray, covariance: np.ndarray, ns: int,
                frame_id: str) -> tuple[WrenchStamped, WrenchEstimate]:
    """The propulsion wrench as (geometry_msgs/WrenchStamped, wind_msgs/WrenchEstimate)."""
    std = WrenchStamped()
    set_stamp(std.header, ns)
    std.header.frame_id = frame_id
    f, t = std.wrench.force, std.wrench.torque
    f.x, f.y, f.z, t.x, t.y, t.z = (float(x) for x in wrench)
    est = WrenchEstimate(header=std.header, status=int(status), wrench=std.wrench,
                         covariance=[float(x) for x in np.ravel(covariance)])
    return std, est


def force_msgs(status: int, force: np.ndarray, covariance: np.ndarray, ns: int,
               frame_id: str) -> tuple[WrenchStamped, ForceEstimate]:
    """The wind force as (geometry_msgs/WrenchStamped (torque 0), wind_msgs/ForceEstimate)."""
    std = WrenchStamped()
    set_stamp(std.header, ns)
    std.header.frame_id = frame_id
    f = std.wrench.force
    f.x, f.y, f.z = (float(x) for x in force)
    est = ForceEstimate(header=std.header, status=int(status), force=f,
                        force_covariance=[float(x) for x in np.ravel(covariance)])
    return std, est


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
    """A velocity (``sample.velocity``, ``sample.velocity_covariance`` row-major: the
    airflow's WindSample or the wind over the ground's WorldWind) as a
    TwistWithCovarianceStamped (linear part; angular unknown)."""
    msg = TwistWithCovarianceStamped()
    set_stamp(msg.header, ns)
    msg.header.frame_id = frame_id
    lin = msg.twist.twist.linear
    lin.x, lin.y, lin.z = sample.velocity
    msg.twist.covariance = twist_covariance(sample.velocity_covariance)
    return msg
