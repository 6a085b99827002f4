"""A node that records the estimator's outputs and writes them as CSV files.

Subscribes (relative names) ``wind`` and, with ``airflow=True``, ``<rotor>/airflow``;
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

The motor samples and the truth are logged by the simulator itself (its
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

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TwistWithCovarianceStamped
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from wind_msgs.msg import RotorAirflow, WindEstimate
from wind_vector_estimator.core.timebase import seconds_from_ns
from wind_vector_estimator.ros.conversions import stamp_ns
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
                 *(f"world_velocity_covariance_{c}" for c in ("xx", "xy", "xz", "yy", "yz",
                                                               "zz")))
#: Positions (after time) of the integer columns.
INTEGER_COLUMNS = tuple(WIND_COLUMNS.index(n) - 1 for n in ("status", "rotors_used"))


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
                 world: bool = False, **kwargs):
        super().__init__("recorder", **kwargs)
        self.rotors = rotors
        self.record_airflow = airflow
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                         reliability=ReliabilityPolicy.RELIABLE)
        self.airflow = {r: Columns(4) for r in rotors}
        self.wind = Columns(len(WIND_COLUMNS) - 1)
        self.subs = [self.create_subscription(
            RotorAirflow, f"{r}/airflow",
            lambda m, _r=r: self.airflow[_r].append(
                stamp_ns(m.header), m.counter_torque, m.inflow_velocity,
                m.inflow_velocity_variance, m.status), qos) for r in rotors if airflow]
        self.subs.append(self.create_subscription(WindEstimate, "wind", self.on_wind, qos))
        self.world = Columns(len(WORLD_COLUMNS) - 1) if world else None
        if world:
            self.subs.append(self.create_subscription(
                TwistWithCovarianceStamped, "wind/world", self.on_world, qos))
        #: The last ``matched subscribers`` each node reported on /diagnostics, by node name.
        self.matched: dict[str, int] = {}
        self.subs.append(self.create_subscription(DiagnosticArray, "/diagnostics",
                                                  self.on_diagnostics, 10))

    def on_world(self, m: TwistWithCovarianceStamped) -> None:
        c, v = m.twist.covariance, m.twist.twist.linear
        self.world.append(stamp_ns(m.header), v.x, v.y, v.z, c[0], c[1], c[2], c[7], c[8],
                          c[14])

    def on_diagnostics(self, m: DiagnosticArray) -> None:
        for status in m.status:
            for kv in status.values:
                if kv.key == MATCHED:
                    self.matched[status.hardware_id] = int(kv.value)

    def on_wind(self, m: WindEstimate) -> None:
        c = m.velocity_covariance
        self.wind.append(stamp_ns(m.header), m.speed, m.angle, m.velocity.x, m.velocity.y,
                         m.velocity.z, m.speed_variance, m.angle_variance, m.status,
                         m.azimuth, m.elevation, time.time(), m.azimuth_variance,
                         m.elevation_variance, c[0], c[1], c[2], c[4], c[5], c[8],
                         m.rotors_used)

    @property
    def last_wind_stamp(self) -> int | None:
        return self.wind.stamps[-1] if len(self.wind) else None

    def write(self, directory: Path) -> dict[str, Path]:
        directory.mkdir(parents=True, exist_ok=True)
        files = {"wind": directory / "wind.csv"}
        with files["wind"].open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(WIND_COLUMNS)
            for s, *row in self.wind.rows():
                for k in INTEGER_COLUMNS:
                    row[k] = int(row[k])
                w.writerow([repr(seconds_from_ns(s))] + [repr(x) for x in row])
        if self.world is not None:
            files["world"] = directory / "wind_world.csv"
            with files["world"].open("w", newline="") as f:
                w = csv.writer(f)
                w.writerow(WORLD_COLUMNS)
                for s, *row in self.world.rows():
                    w.writerow([repr(seconds_from_ns(s))] + [repr(x) for x in row])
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
