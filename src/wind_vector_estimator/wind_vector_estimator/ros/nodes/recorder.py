"""A node that records the estimator's outputs and writes them as CSV files.

Subscribes (relative names) ``wind`` and, with ``airflow=True``, ``<rotor>/airflow`` and
``<rotor>/airflow/batch`` (each sample of a batch as one RotorAirflow);
:meth:`write` produces

* ``airflow.csv``: ``time``, per rotor i ``counter_torque_i`` (Q_hat [N m]),
  ``inflow_velocity_i`` (V_p_hat [m/s]), ``inflow_velocity_variance_i`` [m^2/s^2],
  ``status_i``, ``thrust_i`` [N], ``thrust_variance_i`` [N^2];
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

* with ``vehicle=True``, the fusion's vehicle outputs, one row per message, with
  wind_replay's column names: ``wrench.csv`` (``propulsion_wrench/estimate``): ``time``,
  ``propulsion_status``, ``propulsion_force_x``, ``_y``, ``_z`` [N],
  ``propulsion_torque_x``, ``_y``, ``_z`` [N m], the covariance's diagonal
  ``propulsion_force_variance_x``.. [N^2], ``propulsion_torque_variance_x``.. [N^2 m^2];
  ``wind_force.csv`` (``wind/force/estimate``): ``time``, ``wind_force_status``,
  ``wind_force_x``, ``_y``, ``_z`` [N], the covariance's upper triangle
  ``wind_force_covariance_xx``, ``_xy``, ``_xz``, ``_yy``, ``_yz``, ``_zz`` [N^2];
* with ``truth=True``, the simulator's truth of them (:mod:`propeller_sim.truth_topics`),
  ``truth.csv``, one row per truth stamp: ``time``, ``true_thrust_i`` [N] per rotor
  (``<rotor>/airflow_truth``), ``true_propulsion_force_x``.. [N],
  ``true_propulsion_torque_x``.. [N m] (``propulsion_wrench_truth``),
  ``true_wind_force_x``.. [N] (``wind/force_truth``), ``true_contact_force_x``.. [N],
  ``true_contact_torque_x``.. [N m] (``contact_force_truth``, wall mode) and
  ``true_wind_world_x``.. [m/s] (``wind/world_truth``); a topic not published leaves its
  cells NaN (``nan``).

With ``bag=True`` it also keeps every message it receives as CDR bytes, with the wall
time of arrival [ns], and subscribes ``<rotor>/motor_state`` too (raw: the bytes are
not decoded) and ``<rotor>/motor_state/batch`` (kept as they came, counted by sample),
so that :meth:`write_bag` writes an MCAP (or sqlite3) bag of the run:
``<rotor>/motor_state`` (and ``<rotor>/motor_state/batch``), ``wind``, with
``airflow=True`` ``<rotor>/airflow`` (and ``<rotor>/airflow/batch``), with
``world=True`` ``wind/world``, and the topics of ``vehicle`` and ``truth`` (wind_replay
replays such a bag as it replays the simulator's CSV log).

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
from geometry_msgs.msg import TwistWithCovarianceStamped, WrenchStamped
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message

from wind_msgs.msg import (
    ForceEstimate,
    MotorState,
    MotorStateBatch,
    RotorAirflow,
    RotorAirflowBatch,
    WindEstimate,
    WrenchEstimate,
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
#: The columns of wrench.csv and wind_force.csv (wind_replay's names).
WRENCH_COLUMNS = ("time", "propulsion_status",
                  *(f"propulsion_{q}_{c}" for q in ("force", "torque") for c in "xyz"),
                  *(f"propulsion_{q}_variance_{c}" for q in ("force", "torque") for c in "xyz"))
FORCE_COLUMNS = ("time", "wind_force_status", *(f"wind_force_{c}" for c in "xyz"),
                 *(f"wind_force_covariance_{c}" for c in COVARIANCE_COLUMNS))
#: The truth topics (relative name, type, truth.csv column prefix and components).
TRUTH_TOPICS = (
    ("propulsion_wrench_truth", WrenchStamped,
     [f"true_propulsion_{q}_{c}" for q in ("force", "torque") for c in "xyz"]),
    ("wind/force_truth", WrenchStamped, [f"true_wind_force_{c}" for c in "xyz"]),
    ("contact_force_truth", WrenchStamped,
     [f"true_contact_{q}_{c}" for q in ("force", "torque") for c in "xyz"]),
    ("wind/world_truth", TwistWithCovarianceStamped, [f"true_wind_world_{c}" for c in "xyz"]),
)
#: Indices of a row-major 3x3 covariance's upper triangle (COVARIANCE_COLUMNS' order).
_UPPER = (0, 1, 2, 4, 5, 8)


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
                 world: bool = False, bag: bool = False, vehicle: bool = False,
                 truth: bool = False, **kwargs):
        super().__init__("recorder", **kwargs)
        self.rotors = rotors
        self.record_airflow = airflow
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                         reliability=ReliabilityPolicy.RELIABLE)
        self.airflow = {r: Columns(6) for r in rotors}
        self.wind = Columns(len(WIND_COLUMNS) - 1)
        #: With ``bag``: (topic index, arrival wall time [ns], CDR bytes) per message.
        self.bag = [] if bag else None
        self.bag_topics: list[tuple[str, str]] = []  # (relative name, type)
        self._optional_topics: set[int] = set()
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
        self.wrench = Columns(len(WRENCH_COLUMNS) - 1) if vehicle else None
        self.force = Columns(len(FORCE_COLUMNS) - 1) if vehicle else None
        if vehicle:
            self._subscribe("propulsion_wrench/estimate", WrenchEstimate, self.on_wrench, qos)
            self._subscribe("wind/force/estimate", ForceEstimate, self.on_force, qos)
        self.truth = {name: Columns(len(cols)) for name, _, cols in TRUTH_TOPICS} \
            if truth else None
        self.thrust_truth = {r: Columns(1) for r in rotors} if truth else None
        if truth:
            for name, kind, _ in TRUTH_TOPICS:
                self._subscribe(name, kind, lambda m, _n=name: self.on_truth(_n, m), qos)
            for r in rotors:
                self._subscribe(f"{r}/airflow_truth", RotorAirflow,
                                lambda m, _r=r: self.on_thrust_truth(_r, m), qos)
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
            batch = {r: self._bag_topic(f"{r}/motor_state/batch", MotorStateBatch, True)
                     for r in rotors}
            self.subs += [self.create_subscription(
                MotorStateBatch, f"{r}/motor_state/batch",
                lambda m, _r=r: self.on_motor_batch(_r, batch[_r], m), qos) for r in rotors]
            self._airflow_batch_topic = {
                r: self._bag_topic(f"{r}/airflow/batch", RotorAirflowBatch, True)
                for r in rotors if airflow}

    def _subscribe(self, name: str, kind, callback, qos) -> None:
        """A subscription whose messages also go to the bag (``bag=True``)."""
        if self.bag is None:
            self.subs.append(self.create_subscription(kind, name, callback, qos))
            return
        topic = self._bag_topic(name, kind)

        def recorded(m):
            self.bag.append((topic, time.time_ns(), serialize_message(m)))
            callback(m)

        self.subs.append(self.create_subscription(kind, name, recorded, qos))

    def on_wrench(self, m: WrenchEstimate) -> None:
        f, t, c = m.wrench.force, m.wrench.torque, m.covariance
        self.wrench.append(stamp_ns(m.header), m.status, f.x, f.y, f.z, t.x, t.y, t.z,
                           *(c[7 * k] for k in range(6)))

    def on_force(self, m: ForceEstimate) -> None:
        f, c = m.force, m.force_covariance
        self.force.append(stamp_ns(m.header), m.status, f.x, f.y, f.z,
                          *(c[k] for k in _UPPER))

    def on_truth(self, name: str, m) -> None:
        if isinstance(m, WrenchStamped):
            f, t = m.wrench.force, m.wrench.torque
            values = (f.x, f.y, f.z) if name == "wind/force_truth" else \
                (f.x, f.y, f.z, t.x, t.y, t.z)
        else:
            v = m.twist.twist.linear
            values = (v.x, v.y, v.z)
        self.truth[name].append(stamp_ns(m.header), *values)

    def on_thrust_truth(self, rotor: str, m: RotorAirflow) -> None:
        self.thrust_truth[rotor].append(stamp_ns(m.header), m.thrust)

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

    def _bag_topic(self, name: str, msg_type, optional: bool = False) -> int:
        """The index of a topic of the bag; ``optional``: in the bag only if a message
        came (the batch forms: a run has either the per-sample or the batch topics)."""
        self.bag_topics.append((name, msg_type.__module__.split(".")[0] + "/msg/"
                                + msg_type.__name__))
        if optional:
            self._optional_topics.add(len(self.bag_topics) - 1)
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
        for ns, est, (thrust, thrust_variance, _) in samples:
            column.append(ns, est.counter_torque, est.inflow_velocity,
                          est.inflow_velocity_variance, est.status, thrust, thrust_variance)
        if self.bag is not None:
            self.bag.append((self._airflow_batch_topic[rotor], time.time_ns(),
                             serialize_message(m)))

    def on_airflow(self, rotor: str, m: RotorAirflow) -> None:
        self.airflow[rotor].append(stamp_ns(m.header), m.counter_torque, m.inflow_velocity,
                                   m.inflow_velocity_variance, m.status, m.thrust,
                                   m.thrust_variance)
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

    @staticmethod
    def last_stamp(columns: Columns | None) -> int | None:
        """The stamp [ns] of the last row of ``columns`` (None: no row, or not recorded)."""
        return columns.stamps[-1] if columns is not None and len(columns) else None

    @property
    def last_truth_stamp(self) -> int | None:
        """The newest stamp [ns] of every recorded rotor's thrust truth (the oldest of
        them: all rotors' truth up to it arrived)."""
        if not self.thrust_truth:
            return None
        stamps = [self.last_stamp(c) for c in self.thrust_truth.values()]
        return None if None in stamps else min(stamps)

    def truth_table(self) -> tuple[list[str], list[np.ndarray]]:
        """The columns of truth.csv (module docstring): rows by stamp, NaN where missing."""
        groups = [([f"true_thrust_{i}"], self.thrust_truth[r])
                  for i, r in enumerate(self.rotors, start=1)]
        groups += [(cols, self.truth[name]) for name, _, cols in TRUTH_TOPICS]
        stamps = np.unique(np.concatenate([np.asarray(c.stamps, dtype=np.int64)
                                           for _, c in groups]))
        header, columns = ["time"], [np.array([seconds_from_ns(int(s)) for s in stamps])]
        for names, c in groups:
            rows = np.searchsorted(stamps, np.asarray(c.stamps, dtype=np.int64))
            for name, values in zip(names, c.values, strict=True):
                column = np.full(len(stamps), np.nan)
                column[rows] = np.asarray(values, dtype=float)
                header.append(name)
                columns.append(column)
        return header, columns

    def write_bag(self, path: Path) -> int:
        """The recorded messages as a bag (``.mcap`` or ``.db3``); returns their number."""
        from wind_vector_estimator.io.bag import BagWriter, topic_name

        names = [(topic_name(self.get_namespace(), n), t) for n, t in self.bag_topics]
        used = {k for k, _, _ in self.bag}
        with BagWriter(path) as bag:
            for k, (topic, msg_type) in enumerate(names):
                if k in used or k not in self._optional_topics:
                    bag.connection(topic, msg_type)  # even one without messages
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
        if self.wrench is not None:
            files["wrench"] = directory / "wrench.csv"
            _write_columns(files["wrench"], WRENCH_COLUMNS, self.wrench, ("propulsion_status",))
            files["wind_force"] = directory / "wind_force.csv"
            _write_columns(files["wind_force"], FORCE_COLUMNS, self.force,
                           ("wind_force_status",))
        if self.truth is not None:
            files["truth"] = directory / "truth.csv"
            write_table(files["truth"], *self.truth_table())
        if self.record_airflow:
            files["airflow"] = directory / "airflow.csv"
            est = [{s: (*row[:3], int(row[3]), *row[4:]) for s, *row in self.airflow[r].rows()}
                   for r in self.rotors]
            stamps = sorted(set().union(*(e.keys() for e in est)))
            with files["airflow"].open("w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["time"] + [f"{c}_{i}" for i in range(1, len(self.rotors) + 1)
                                       for c in ("counter_torque", "inflow_velocity",
                                                 "inflow_velocity_variance", "status",
                                                 "thrust", "thrust_variance")])
                for s in stamps:
                    row = [repr(seconds_from_ns(s))]
                    for e in est:
                        row += ["" if x == "" else repr(x) for x in e.get(s, ("",) * 6)]
                    w.writerow(row)
        return files
