"""Messages <-> the core's numbers (the thin layer of the nodes)."""

from __future__ import annotations

import math
from array import array
from collections.abc import Iterator, Sequence

import numpy as np
from geometry_msgs.msg import TwistWithCovarianceStamped, WrenchStamped

from wind_msgs.msg import (
    ForceEstimate,
    RotorAirflow,
    RotorAirflowBatch,
    WindEstimate,
    WrenchEstimate,
)
from wind_vector_estimator.core.fusion.base import WindSample
from wind_vector_estimator.core.rotor.estimator import RotorEstimate
from wind_vector_estimator.core.rotor.thrust import RotorLoads
from wind_vector_estimator.core.timebase import NS_PER_S, seconds_from_ns
from wind_vector_estimator.io.bag import twist_covariance


def stamp_ns(header) -> int:
    return header.stamp.sec * NS_PER_S + header.stamp.nanosec


def set_stamp(header, ns: int) -> None:
    header.stamp.sec, header.stamp.nanosec = divmod(ns, NS_PER_S)


def bus_voltage(value: float) -> float:
    """A message's bus voltage [V] as the estimator takes it: 0 is unknown (NaN)."""
    return value if value != 0.0 else math.nan


def motor_sample(msg) -> tuple[float, float, float, float]:
    """(current [A], angular velocity [rad/s], angle [rad], bus voltage [V]) of a
    MotorState, as RotorEstimator.process takes them (a voltage of 0 is unknown: NaN)."""
    return msg.current, msg.angular_velocity, msg.angle, bus_voltage(msg.voltage)


class MalformedBatchError(ValueError):
    """A batch message whose arrays do not have one element per sample."""


def batch_samples(msg) -> list[tuple[int, float, float, float, float, float]]:
    """The samples of a MotorStateBatch, oldest first: (stamp [ns], t [s] as the observer
    takes it, current [A], angular velocity [rad/s], angle [rad] (NaN without),
    voltage [V] (NaN if 0 or unknown)). t is computed exactly as for a MotorState, so
    a batch gives the numbers its samples would give one by one.

    Raises :class:`MalformedBatchError` if the arrays' lengths disagree."""
    n = len(msg.stamp_offset)
    angle, voltage = msg.angle, msg.voltage
    lengths = {"current": len(msg.current), "angular_velocity": len(msg.angular_velocity),
               "angle": len(angle) or n, "voltage": len(voltage) or n}
    wrong = {k: v for k, v in lengths.items() if v != n}
    if wrong:
        raise MalformedBatchError(f"{n} stamp offsets but " + ", ".join(
            f"{v} {k}" for k, v in wrong.items()) + " (angle and voltage may be empty)")
    base = stamp_ns(msg.header)
    nan = math.nan
    angles = angle if len(angle) else [nan] * n
    volts = [bus_voltage(v) for v in voltage] if len(voltage) else [nan] * n
    return [(base + off, seconds_from_ns(base + off), c, w, a, v) for off, c, w, a, v in
            zip(msg.stamp_offset, msg.current, msg.angular_velocity, angles, volts,
                strict=True)]


def airflow_batch_msg(header, sequence: int, stamp_offset, estimates: Sequence[RotorEstimate],
                      loads: Sequence[RotorLoads]) -> RotorAirflowBatch:
    """The estimates (and loads) of a MotorStateBatch's samples as a RotorAirflowBatch."""
    msg = RotorAirflowBatch(header=header, sequence=sequence)
    msg.stamp_offset = array("q", stamp_offset)
    columns = list(zip(*estimates, strict=True)) if estimates else \
        [()] * len(RotorEstimate._fields)
    msg.status = array("B", columns[0])
    for name, column in zip(RotorEstimate._fields[1:], columns[1:], strict=True):
        setattr(msg, name, array("d", column))
    load_columns = list(zip(*loads, strict=True)) if loads else [()] * len(RotorLoads._fields)
    for name, column in zip(RotorLoads._fields, load_columns, strict=True):
        if name == "thrust_available":
            msg.thrust_available = bool(column[0]) if column else False
        else:
            setattr(msg, name, array("d", column))
    return msg


def batch_estimates(msg: RotorAirflowBatch) -> Iterator[tuple[int, RotorEstimate, tuple]]:
    """Per sample of a RotorAirflowBatch: (stamp [ns], RotorEstimate, (thrust,
    thrust_variance, counter_torque_variance)). Raises :class:`MalformedBatchError` if the
    arrays' lengths disagree."""
    n = len(msg.stamp_offset)
    fields = [getattr(msg, name) for name in RotorEstimate._fields]
    loads = [msg.thrust, msg.thrust_variance, msg.counter_torque_variance]
    wrong = [name for name, column in zip((*RotorEstimate._fields, "thrust", "thrust_variance",
                                           "counter_torque_variance"), fields + loads,
                                          strict=True) if len(column) != n]
    if wrong:
        raise MalformedBatchError(f"{n} stamp offsets but {', '.join(wrong)} of other lengths")
    base = stamp_ns(msg.header)
    for off, row, f, vf, vq in zip(msg.stamp_offset, zip(*fields, strict=True), *loads,
                                   strict=True):
        yield base + off, RotorEstimate(*row), (f, vf, vq)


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
