"""The simulator's log: every published sample with its truth, as one CSV.

Columns: ``time`` [s]; per rotor i = 1..N (the order of rotor_names) ``current_i`` [A],
``omega_i`` [rad/s], ``angle_i`` [rad] (what the sensors gave: wind_replay's input),
then per rotor ``true_counter_torque_i`` [N m], ``true_inflow_velocity_i`` [m/s],
``true_thrust_i`` [N]; then the truth of the airflow in WindEstimate's definitions
(:mod:`propeller_sim.truth`): ``true_wind_speed`` [m/s], ``true_airflow_angle`` [rad],
``true_velocity_x``, ``true_velocity_y``, ``true_velocity_z`` [m/s] (air velocity
relative to the body, body frame), ``true_azimuth``, ``true_elevation`` [rad] (the
direction the air comes from); ``publish_wall_time`` [s] (wall clock when the
sample's last message went out: every rotor's MotorState, or the batches it is in; 0
offline); ``true_wind_world_x``, ``_y``, ``_z`` [m/s] (the wind over
the ground, world frame: in the vehicle motion mode, else the body frame of the stand
at rest); and with odometry, the published ``odom`` as wind_replay reads it
(:mod:`wind_vector_estimator.io.odometry_log`: ``odom_`` + its columns, empty on rows
without an odometry sample).
"""

from __future__ import annotations

import csv
from array import array
from pathlib import Path

from propeller_sim.odometry import OdometryReading
from propeller_sim.simulator import Sample
from propeller_sim.truth import Truth
from wind_vector_estimator.io.odometry_log import COLUMNS as ODOMETRY_COLUMNS

TRUTH_COLUMNS = ("true_wind_speed", "true_airflow_angle", "true_velocity_x", "true_velocity_y",
                 "true_velocity_z", "true_azimuth", "true_elevation")
WORLD_COLUMNS = ("true_wind_world_x", "true_wind_world_y", "true_wind_world_z")
NAN = float("nan")


class SampleLog:
    """Every sample, its truth and its publication wall time, in untracked ``array.array``
    columns (a long run must not slow down garbage collections)."""

    def __init__(self, rotors: int, odometry: bool = False):
        names = ["time"] + [f"{c}_{i}" for i in range(1, rotors + 1)
                            for c in ("current", "omega", "angle")]
        names += [f"{c}_{i}" for i in range(1, rotors + 1)
                  for c in ("true_counter_torque", "true_inflow_velocity", "true_thrust")]
        names += [*TRUTH_COLUMNS, "publish_wall_time", *WORLD_COLUMNS]
        self.odometry = odometry
        if odometry:
            names += [f"odom_{c}" for c in ODOMETRY_COLUMNS]
        self.names = names
        self.columns = [array("d") for _ in names]

    def append(self, t: float, sample: Sample, truth: Truth, wall: float = 0.0,
               odometry: OdometryReading | None = None) -> None:
        values = [t]
        values += [x for r in sample.rotors for x in (r.current, r.angular_velocity, r.angle)]
        values += [x for r in sample.rotors for x in (r.true_torque, r.true_inflow,
                                                       r.true_thrust)]
        values += [truth.speed, truth.angle, *truth.velocity, truth.azimuth, truth.elevation,
                   wall]
        values += sample.vehicle.wind_world if sample.vehicle is not None else truth.velocity
        if self.odometry:
            values += odometry_cells(odometry)
        for column, value in zip(self.columns, values, strict=True):
            column.append(value)

    def set_wall_time(self, rows: int, wall: float) -> None:
        """Set the publication wall time [s] of the last ``rows`` samples (those of a
        batch go out together, when it is full)."""
        column = self.columns[self.names.index("publish_wall_time")]
        for k in range(len(column) - rows, len(column)):
            column[k] = wall

    def write(self, path: str | Path) -> None:
        """As CSV (wind_replay's input columns first), complete or not at all."""
        target = Path(path)
        target.parent.mkdir(parents=True, exist_ok=True)
        partial = target.with_name(target.name + ".partial")
        with open(partial, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(self.names)
            for row in zip(*self.columns, strict=True):
                w.writerow(["" if x != x else repr(x) for x in row])  # NaN: empty
        partial.replace(target)


def odometry_cells(o: OdometryReading | None) -> list[float]:
    """The odometry columns of a row (NaN: no sample), in ODOMETRY_COLUMNS' order."""
    if o is None:
        return [NAN] * len(ODOMETRY_COLUMNS)
    diag = lambda x: [x, 0.0, 0.0, x, 0.0, x]  # noqa: E731 - upper triangle of x I
    return [*o.position, *o.orientation, *o.velocity, *o.angular_velocity,
            *diag(o.velocity_variance), *diag(o.attitude_variance)]


def sample_stamp_ns(index: int, period: float) -> int:
    """The stamp of sample ``index`` [ns], as the node publishes it (k T from 0)."""
    return index * int(round(period * 1e9))


def simulate_log(simulator, truth, samples: int | None = None, odometry=None) -> SampleLog:
    """Run ``simulator`` (a :class:`~propeller_sim.simulator.Simulator`) offline and log
    every sample as the node does (same stamps and truth, wall time 0); ``odometry``: an
    :class:`~propeller_sim.odometry.OdometrySchedule` (the motion mode's odom)."""
    from wind_vector_estimator.core.timebase import seconds_from_ns

    cfg = simulator.config
    log = SampleLog(len(cfg.rotors), odometry is not None)
    n = cfg.samples - simulator.index if samples is None else samples
    for _ in range(n):
        s = simulator.step()
        odom = None if odometry is None else odometry.reading(s.index, s.time, s.vehicle)
        log.append(seconds_from_ns(sample_stamp_ns(s.index, cfg.period)), s, truth(s),
                   0.0, odom)
    return log
