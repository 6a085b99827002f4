"""A node that records the estimator's outputs and writes them as CSV files.

Subscribes (relative names) ``wind`` and, with ``airflow=True``, ``<rotor>/airflow`` and
``<rotor>/airflow/batch`` (each sample of a batch as one RotorAirflow);
:meth:`write` produces

* ``airflow.csv``: ``time``, per rotor Q_hat, V_p_hat, its variance, status;
* ``wind.csv``: the wind estimate, one row per message: ``time`` [s] (its stamp),
  ``wind_speed`` [m/s], ``airflow_angle`` [rad], ``velocity_x``, ``velocity_y``,
  ``velocity_z`` [m/s], ``wind_speed_variance`` [m^2/s^2], ``airflow_angle_variance``
  [rad^2], ``status``, ``azimuth``, ``elevation`` [rad], ``arrival_wall_time`` [s] (wall
  clock when it arrived here), then ``azimuth_variance``, ``elevation_variance``
  [rad^2], the velocity covariance's upper triangle ``velocity_covariance_xx``, ``_xy``,
  ``_xz``, ``_yy``, ``_yz``, ``_zz`` [m^2/s^2], and ``rotors_used`` (bit mask), as in
  wind_msgs/WindEstimate.

* ``wind_world.csv`` (with ``world=True``): ``wind/world`` (the wind over the ground,
  odom frame), one row per message: ``time`` [s], ``world_velocity_x``, ``_y``, ``_z``
  [m/s], the covariance's upper triangle ``world_velocity_covariance_xx``, ``_xy``,
  ``_xz``, ``_yy``, ``_yz``, ``_zz`` [m^2/s^2] (1e6 on the diagonal: STALE), ``frame_id``
  is not recorded.

With ``bag=True`` it also keeps every message it receives as CDR bytes, with the wall
time of arrival [ns], and subscribes ``<rotor>/motor_state`` too (raw: the bytes are
not decoded) and ``<rotor>/motor_state/batch`` (kept as they came, counted by sample),
so that :meth:`write_bag` writes an MCAP (or sqlite3) bag of the run:
``<rotor>/motor_state`` (and ``<rotor>/motor_state/batch``), ``wind``, with
``airflow=True`` ``<rotor>/airflow`` (and ``<rotor>/airflow/batch``) and with
``world=True`` ``wind/world`` (wind_replay replays such a bag as it replays the
simulator's CSV log).

Otherwise the motor samples and the truth are logged by the simulator itself (its
``log_file``), not received here: every extra subscription at 1 kHz costs CPU.
Callbacks only append numbers to ``array.array`` columns (which the garbage collector
does not track, so a long recording does not slow down collections); everything else
happens in :meth:`write`.
"""

from __future__ import annotations

import csv
import time
from array import array
from pathlib import Path

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistWithCovarianceStamped
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message

from wind_msgs.msg import (
    MotorState,
    MotorStateBatch,
    RotorAirflow,
    RotorAirflowBatch,
    WindEstimate,
)
from wind_vector_estimator.core.timebase import seconds_from_ns
from wind_vector_estimator.io.tables import COVARIANCE_COLUMNS, write_table
from wind_vector_estimator.ros.conversions import MalformedBatchError, batch_estimates, stamp_ns
from wind_vector_estimator.ros.diagnostics import MATCHED

#: The columns of wind.csv, in order (see the module docstring).
WIND_COLUMNS = ("time", "wind_speed", "airflow_angle", "velocity_x", "velocity_y",
                "velocity_z", "wind_speed_variance", "airflow_angle_variance", "status",
                "azimuth", "elevation", "arrival_wall_time", "azimuth_variance",
                "elevation_variance", "velocity_covariance_xx", "velocity_covariance_xy",
                "velocity_covariance_xz", "velocity_covariance_yy", "velocity_covariance_yz",
                "velocity_covariance_zz", "rotors_used")
#: The columns of wind_world.csv, in order (see the module docstring).
WORLD_COLUMNS = ("time", "world_velocity_x", "world_velocity_y", "world_velocity_z",
                 *(f"world_velocity_covariance_{c}" for c in COVARIANCE_COLUMNS))


def _write_columns(path: Path, header: tuple[str, ...], columns: Columns,
                   integer: tuple[str, ...] = ()) -> None:
    """``columns`` as a CSV table (``time`` [s] from the stamps, then the values)."""
    times = np.array([seconds_from_ns(s) for s in columns.stamps], dtype=float)
    write_table(path, header, [times, *(np.array(c, dtype=float) for c in columns.values)],
                integer)


class Columns:
    """Rows of (stamp [ns], floats...) kept in untracked ``array.array`` columns."""

    def __init__(self, width: int):
        self.stamps = array("q")
        self.values = [array("d") for _ in range(width)]

    def append(self, stamp: int, *values: float) -> None:
        self.stamps.append(stamp)
        for column, value in zip(self.values, values, strict=True):
            column.append(value)

    def __len__(self) -> int:
        return len(self.stamps)

    def rows(self):
        return zip(self.stamps, *self.values, strict=True)


class Recorder(Node):
    def __init__(self, rotors: list[str], airflow: bool = False, depth: int = 10000,
                 world: bool = False, bag: bool = False, **kwargs):
        super().__init__("recorder", **kwargs)
        self.rotors = rotors
        self.record_airflow = airflow
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                         reliability=ReliabilityPolicy.RELIABLE)
        self.airflow = {r: Columns(4) for r in rotors}
        self.wind = Columns(len(WIND_COLUMNS) - 1)
        #: With ``bag``: (topic index, arrival wall time [ns], CDR bytes) per message.
        self.bag = [] if bag else None
        self.bag_topics: list[tuple[str, str]] = []  # (relative name, type)
        self.motor_samples = {r: 0 for r in rotors}
        self.subs = [self.create_subscription(
            RotorAirflow, f"{r}/airflow", lambda m, _r=r: self.on_airflow(_r, m), qos)
            for r in rotors if airflow]
        self.subs += [self.create_subscription(
            RotorAirflowBatch, f"{r}/airflow/batch",
            lambda m, _r=r: self.on_airflow_batch(_r, m), qos) for r in rotors if airflow]
        self.subs.append(self.create_subscription(WindEstimate, "wind", self.on_wind, qos))
        self.world = Columns(len(WORLD_COLUMNS) - 1) if world else None
        if world:
            self.subs.append(self.create_subscription(
                TwistWithCovarianceStamped, "wind/world", self.on_world, qos))
        #: The last ``matched subscribers`` each node reported on /diagnostics, by node name.
        self.matched: dict[str, int] = {}
        self.subs.append(self.create_subscription(DiagnosticArray, "/diagnostics",
                                                  self.on_diagnostics, 10))
        if bag:
            self._wind_topic = self._bag_topic("wind", WindEstimate)
            self._airflow_topic = {r: self._bag_topic(f"{r}/airflow", RotorAirflow)
                                   for r in rotors if airflow}
            self._world_topic = self._bag_topic("wind/world", TwistWithCovarianceStamped) \
                if world else None
            motor = {r: self._bag_topic(f"{r}/motor_state", MotorState) for r in rotors}
            self.subs += [self.create_subscription(
                MotorState, f"{r}/motor_state",
                lambda raw, _r=r: self.on_motor_state(_r, motor[_r], raw), qos, raw=True)
                for r in rotors]
            batch = {r: self._bag_topic(f"{r}/motor_state/batch", MotorStateBatch)
                     for r in rotors}
            self.subs += [self.create_subscription(
                MotorStateBatch, f"{r}/motor_state/batch",
                lambda m, _r=r: self.on_motor_batch(_r, batch[_r], m), qos) for r in rotors]
            self._airflow_batch_topic = {
                r: self._bag_topic(f"{r}/airflow/batch", RotorAirflowBatch)
                for r in rotors if airflow}

    def on_world(self, m: TwistWithCovarianceStamped) -> None:
        if self.bag is not None:
            self.bag.append((self._world_topic, time.time_ns(), serialize_message(m)))
        c, v = m.twist.covariance, m.twist.twist.linear
        self.world.append(stamp_ns(m.header), v.x, v.y, v.z, c[0], c[1], c[2], c[7], c[8],
                          c[14])

    def on_diagnostics(self, m: DiagnosticArray) -> None:
        for status in m.status:
            for kv in status.values:
                if kv.key == MATCHED:
                    self.matched[status.hardware_id] = int(kv.value)

    def _bag_topic(self, name: str, msg_type) -> int:
        self.bag_topics.append((name, msg_type.__module__.split(".")[0] + "/msg/"
                                + msg_type.__name__))
        return len(self.bag_topics) - 1

    def on_motor_state(self, rotor: str, topic: int, raw: bytes) -> None:
        self.motor_samples[rotor] += 1
        self.bag.append((topic, time.time_ns(), raw))

    def on_motor_batch(self, rotor: str, topic: int, m: MotorStateBatch) -> None:
        self.motor_samples[rotor] += len(m.stamp_offset)
        self.bag.append((topic, time.time_ns(), serialize_message(m)))

    def on_airflow_batch(self, rotor: str, m: RotorAirflowBatch) -> None:
        try:
            samples = list(batch_estimates(m))
        except MalformedBatchError as exc:
            self.get_logger().error(f"{rotor}/airflow/batch: {exc}", throttle_duration_sec=5.0)
            return
        column = self.airflow[rotor]
        for ns, est, _ in samples:
            column.append(ns, est.counter_torque, est.inflow_velocity,
                          est.inflow_velocity_variance, est.status)
        if self.bag is not None:
            self.bag.append((self._airflow_batch_topic[rotor], time.time_ns(),
                             serialize_message(m)))

    def on_airflow(self, rotor: str, m: RotorAirflow) -> None:
        self.airflow[rotor].append(stamp_ns(m.header), m.counter_torque, m.inflow_velocity,
                                   m.inflow_velocity_variance, m.status)
        if self.bag is not None:
            self.bag.append((self._airflow_topic[rotor], time.time_ns(),
                             serialize_message(m)))

    def on_wind(self, m: WindEstimate) -> None:
        if self.bag is not None:
            self.bag.append((self._wind_topic, time.time_ns(), serialize_message(m)))
        c = m.velocity_covariance
        self.wind.append(stamp_ns(m.header), m.speed, m.angle, m.velocity.x, m.velocity.y,
                         m.velocity.z, m.speed_variance, m.angle_variance, m.status,
                         m.azimuth, m.elevation, time.time(), m.azimuth_variance,
                         m.elevation_variance, c[0], c[1], c[2], c[4], c[5], c[8],
                         m.rotors_used)

    @property
    def last_wind_stamp(self) -> int | None:
        return self.wind.stamps[-1] if len(self.wind) else None

    def write_bag(self, path: Path) -> int:
        """The recorded messages as a bag (``.mcap`` or ``.db3``); returns their number."""
        from wind_vector_estimator.io.bag import BagWriter, topic_name

        names = [(topic_name(self.get_namespace(), n), t) for n, t in self.bag_topics]
        with BagWriter(path) as bag:
            for topic, msg_type in names:
                bag.connection(topic, msg_type)  # every topic, even one without messages
            for k, ns, raw in self.bag:
                bag.write_raw(names[k][0], names[k][1], ns, raw)
        return len(self.bag)

    def write(self, directory: Path) -> dict[str, Path]:
        directory.mkdir(parents=True, exist_ok=True)
        files = {"wind": directory / "wind.csv"}
        _write_columns(files["wind"], WIND_COLUMNS, self.wind, ("status", "rotors_used"))
        if self.world is not None:
            files["world"] = directory / "wind_world.csv"
            _write_columns(files["world"], WORLD_COLUMNS, self.world)
        if self.record_airflow:
            files["airflow"] = directory / "airflow.csv"
            est = [{s: (*row[:3], int(row[3])) for s, *row in self.airflow[r].rows()}
                   for r in self.rotors]
            stamps = sorted(set().union(*(e.keys() for e in est)))
            with files["airflow"].open("w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["time"] + [f"{c}_{i}" for i in range(1, len(self.rotors) + 1)
                                       for c in ("counter_torque", "inflow_velocity",
                                                 "inflow_velocity_variance", "status")])
                for s in stamps:
                    row = [repr(seconds_from_ns(s))]
                    for e in est:
                        row += ["" if x == "" else repr(x) for x in e.get(s, ("", "", "", ""))]
                    w.writerow(row)
        return files
