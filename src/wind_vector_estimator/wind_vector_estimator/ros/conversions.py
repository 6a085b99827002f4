"""Messages <-> the core's numbers (the thin layer of the nodes)."""

from __future__ import annotations

import math
from array import array
from collections.abc import Iterator
from typing import NamedTuple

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
from wind_vector_estimator.core.timebase import NS_PER_S, seconds_from_ns_array
from wind_vector_estimator.io.bag import twist_covariance


def stamp_ns(header) -> int:
    return header.stamp.sec * NS_PER_S + header.stamp.nanosec


def set_stamp(header, ns: int) -> None:
    header.stamp.sec, header.stamp.nanosec = divmod(ns, NS_PER_S)


def bus_voltage(value):
    """A message's bus voltage [V] as the estimator takes it: 0 is unknown (NaN). A float,
    or an array of them."""
    if isinstance(value, float):  # a MotorState's field (the per-sample path: kept cheap)
        return value if value != 0.0 else math.nan
    return np.where(np.asarray(value, dtype=float) != 0.0, value, math.nan)


def motor_sample(msg) -> tuple[float, float, float, float]:
    """(current [A], angular velocity [rad/s], angle [rad], bus voltage [V]) of a
    MotorState, as RotorEstimator.process takes them (a voltage of 0 is unknown: NaN)."""
    return msg.current, msg.angular_velocity, msg.angle, bus_voltage(msg.voltage)


class MalformedBatchError(ValueError):
    """A batch message whose arrays do not have one element per sample."""


class EstimateBatch(NamedTuple):
    """One rotor's estimates of a batch of samples, as arrays (what a composed observer
    hands the fusion, and what a RotorAirflowBatch carries)."""

    stamps: np.ndarray                 # [ns], int64
    estimates: dict[str, np.ndarray]   # named as RotorEstimate
    loads: dict[str, np.ndarray]       # named as RotorLoads


def _check_lengths(n: int, lengths: dict[str, int], note: str = "") -> None:
    wrong = {k: v for k, v in lengths.items() if v != n}
    if wrong:
        raise MalformedBatchError(f"{n} stamp offsets but " + ", ".join(
            f"{v} {k}" for k, v in wrong.items()) + note)


def motor_batch_arrays(msg) -> tuple[np.ndarray, ...]:
    """The samples of a MotorStateBatch as arrays: (stamps [ns] int64, t [s] as the
    observer takes it, current [A], angular velocity [rad/s], angle [rad] (NaN without),
    voltage [V] (NaN if 0 or unknown)). t is computed exactly as for a MotorState, so
    a batch gives the numbers its samples would give one by one.

    Raises :class:`MalformedBatchError` if the arrays' lengths disagree."""
    n = len(msg.stamp_offset)
    angle, voltage = msg.angle, msg.voltage
    if not (len(msg.current) == len(msg.angular_velocity) == n
            and len(angle) in (0, n) and len(voltage) in (0, n)):
        _check_lengths(n, {"current": len(msg.current),
                           "angular_velocity": len(msg.angular_velocity),
                           "angle": len(angle) or n, "voltage": len(voltage) or n},
                       " (angle and voltage may be empty)")
    stamps = stamp_ns(msg.header) + np.asarray(msg.stamp_offset, dtype=np.int64)
    return (stamps, seconds_from_ns_array(stamps), np.asarray(msg.current, dtype=float),
            np.asarray(msg.angular_velocity, dtype=float),
            np.asarray(angle, dtype=float) if len(angle) else np.full(n, math.nan),
            bus_voltage(np.asarray(voltage, dtype=float)) if len(voltage) else
            np.full(n, math.nan))


def batch_samples(msg) -> list[tuple[int, float, float, float, float, float]]:
    """:func:`motor_batch_arrays` per sample, oldest first: (stamp [ns], t [s], current
    [A], angular velocity [rad/s], angle [rad], voltage [V])."""
    return list(zip(*(a.tolist() for a in motor_batch_arrays(msg)), strict=True))


def airflow_batch_msg(header, sequence: int, stamp_offset, batch: EstimateBatch
                      ) -> RotorAirflowBatch:
    """The estimates (and loads) of a MotorStateBatch's samples as a RotorAirflowBatch."""
    msg = RotorAirflowBatch(header=header, sequence=sequence)
    msg.stamp_offset = array("q", stamp_offset)
    msg.status = array("B", np.asarray(batch.estimates["status"], dtype=np.uint8).tobytes())
    for name in RotorEstimate._fields[1:]:
        setattr(msg, name, array("d", np.asarray(batch.estimates[name], dtype=float).tobytes()))
    for name in RotorLoads._fields:
        column = np.asarray(batch.loads[name])
        if name == "thrust_available":
            msg.thrust_available = bool(column[0]) if len(column) else False
        else:
            setattr(msg, name, array("d", column.astype(float).tobytes()))
    return msg


def estimate_batch(msg: RotorAirflowBatch) -> EstimateBatch:
    """The arrays of a RotorAirflowBatch. Raises :class:`MalformedBatchError` if their
    lengths disagree."""
    n = len(msg.stamp_offset)
    columns = {name: getattr(msg, name) for name in (*RotorEstimate._fields, "thrust",
                                                      "thrust_variance", "thrust_coefficient",
                                                      "counter_torque_variance")}
    _check_lengths(n, {k: len(v) for k, v in columns.items()})
    estimates = {name: np.asarray(columns[name], dtype=float)
                 for name in RotorEstimate._fields[1:]}
    estimates = {"status": np.asarray(columns["status"], dtype=np.uint8), **estimates}
    loads = {name: np.asarray(columns[name], dtype=float) for name in RotorLoads._fields
             if name != "thrust_available"}
    loads["thrust_available"] = np.full(n, bool(msg.thrust_available))
    stamps = stamp_ns(msg.header) + np.asarray(msg.stamp_offset, dtype=np.int64)
    return EstimateBatch(stamps, estimates, loads)


def batch_rows(batch: EstimateBatch) -> Iterator[tuple[int, RotorEstimate, tuple]]:
    """Per sample of an :class:`EstimateBatch`: (stamp [ns], RotorEstimate, (thrust,
    thrust_variance, counter_torque_variance))."""
    e, loads = batch.estimates, batch.loads
    columns = [e[name].tolist() for name in RotorEstimate._fields]
    load_columns = [loads[name].tolist() for name in ("thrust", "thrust_variance",
                                                       "counter_torque_variance")]
    for ns, row, f, vf, vq in zip(batch.stamps.tolist(), zip(*columns, strict=True),
                                  *load_columns, strict=True):
        yield ns, RotorEstimate(*row), (f, vf, vq)


def batch_estimates(msg: RotorAirflowBatch) -> Iterator[tuple[int, RotorEstimate, tuple]]:
    """Per sample of a RotorAirflowBatch: (stamp [ns], RotorEstimate, (thrust,
    thrust_variance, counter_torque_variance)). Raises :class:`MalformedBatchError` if the
    arrays' lengths disagree."""
    return batch_rows(estimate_batch(msg))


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
