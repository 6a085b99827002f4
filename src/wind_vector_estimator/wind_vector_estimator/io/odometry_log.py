"""Odometry logs: wind_replay's ``--odometry`` CSV, or the same columns in a motor log.

Columns (REP-105: the pose in the odom frame, the twist in the body frame):

* ``time`` [s] (the stamp);
* ``orientation_x``, ``orientation_y``, ``orientation_z``, ``orientation_w``: the
  attitude quaternion of the body in the odom frame (R(q): body -> odom) - required;
* ``velocity_x``, ``velocity_y``, ``velocity_z`` [m/s]: the body's velocity over the
  ground in the *body* frame (nav_msgs/Odometry's twist.linear) - required;
* ``position_x``, ``position_y``, ``position_z`` [m] (odom frame; not used, optional);
* ``angular_velocity_x``, ``_y``, ``_z`` [rad/s], body frame (extrapolates the attitude;
  optional, default 0);
* ``velocity_covariance_xx``, ``_xy``, ``_xz``, ``_yy``, ``_yz``, ``_zz`` [m^2/s^2], body
  frame, upper triangle (optional, default 0);
* ``orientation_covariance_xx`` ... ``_zz`` [rad^2], small rotations about the odom axes
  (the pose covariance's rotation block; optional, default 0).

In a motor log (``wind_replay --input``) the same columns prefixed ``odom_`` (e.g.
``odom_orientation_w``), with the row's ``time`` as the stamp; a row without an
odometry sample has empty cells there (the simulator's log in its motion mode). A row
with a bad or missing number, or a quaternion that is not a rotation, is skipped and
counted.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wind_vector_estimator.core.frames.odometry import Odometry, make_odometry
from wind_vector_estimator.core.timebase import NS_PER_S
from wind_vector_estimator.io.motor_log import LogError
from wind_vector_estimator.io.tables import COVARIANCE_COLUMNS, read_table

REQUIRED = ("orientation_x", "orientation_y", "orientation_z", "orientation_w",
            "velocity_x", "velocity_y", "velocity_z")
OPTIONAL = ("position_x", "position_y", "position_z", "angular_velocity_x",
            "angular_velocity_y", "angular_velocity_z",
            *(f"velocity_covariance_{c}" for c in COVARIANCE_COLUMNS),
            *(f"orientation_covariance_{c}" for c in COVARIANCE_COLUMNS))
#: Every column, in the order the simulator writes them (prefixed ``odom_`` in its log).
COLUMNS = (*OPTIONAL[:3], *REQUIRED, *OPTIONAL[3:])


def _symmetric(table, prefix: str, k: int) -> np.ndarray:
    upper = [table[f"{prefix}_{c}"][k] for c in COVARIANCE_COLUMNS]
    xx, xy, xz, yy, yz, zz = upper
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def odometry_samples(table: dict[str, np.ndarray], prefix: str = "",
                     source: str = "odometry") -> tuple[list[Odometry], int]:
    """The odometry samples of a table's columns (named ``prefix`` + the names above)
    and the number of rows skipped as bad. Rows whose every required cell is empty
    carry no sample (not counted)."""
    cols = {}
    for name in ("time", *REQUIRED):
        key = name if name == "time" else prefix + name
        if key not in table:
            raise LogError(f"{source}: missing column {key} (needed: time, "
                           f"{', '.join(prefix + c for c in REQUIRED)})")
        cols[name] = table[key]
    n = len(cols["time"])
    for name in OPTIONAL:
        cols[name] = table.get(prefix + name, np.zeros(n))
    samples, bad = [], 0
    for k in range(n):
        required = np.array([cols[c][k] for c in REQUIRED])
        if np.all(np.isnan(required)):
            continue
        try:
            if not np.isfinite(cols["time"][k]):
                raise ValueError("time is not a number")
            samples.append(make_odometry(
                int(np.rint(cols["time"][k] * NS_PER_S)), required[:4], required[4:],
                _symmetric(cols, "velocity_covariance", k),
                [cols[f"angular_velocity_{a}"][k] for a in "xyz"],
                _symmetric(cols, "orientation_covariance", k)))
        except ValueError:
            bad += 1
    return samples, bad


def read_odometry(path: str | Path) -> tuple[list[Odometry], int]:
    """The samples of an odometry CSV (columns above, no prefix) and the bad rows."""
    path = Path(path)
    if not path.is_file():
        raise LogError(f"odometry file not found: {path}")
    return odometry_samples(read_table(path), "", str(path))
