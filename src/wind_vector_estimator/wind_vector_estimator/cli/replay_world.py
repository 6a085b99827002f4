"""wind_replay's world-frame wind: the odometry of a log, the columns it adds.

Output columns (after the body-frame ones): ``world_status`` (WindStatus: STALE = 3
when no odometry was within the limits, else the wind's status),
``world_velocity_x``, ``world_velocity_y``, ``world_velocity_z`` [m/s] (the wind over
the ground in the odom frame, as ``wind/world``), ``world_extrapolated`` (1: the
odometry was extrapolated to the stamp), and the covariance's upper triangle
``world_velocity_covariance_xx`` ... ``_zz`` [m^2/s^2]. The parameters are the
``/wind_world`` node's.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from wind_vector_estimator.config.build import world_wind_config
from wind_vector_estimator.config.loading import merged
from wind_vector_estimator.core.frames.world import WorldWindTransform
from wind_vector_estimator.io.odometry_log import odometry_samples, read_odometry
from wind_vector_estimator.io.tables import (
    COVARIANCE_COLUMNS,
    COVARIANCE_INDEX,
    binary_header,
    read_table,
    table_format,
)

#: The motor log's column that says it carries odometry.
LOG_MARK = "odom_orientation_w"


def log_has_odometry(path: str | Path) -> bool:
    if table_format(path) != "csv":
        return LOG_MARK in binary_header(path)
    with Path(path).open(newline="") as f:
        return LOG_MARK in [h.strip() for h in next(csv.reader(f), [])]


def world_columns(blocks, stamps: np.ndarray, wind: dict, input_path: str,
                  odometry_path: str | None) -> tuple[list[str], list[np.ndarray], int] | None:
    """The world-frame columns (header, columns, bad odometry rows), or None when there is
    no odometry (no ``--odometry`` and no ``odom_`` columns in the log)."""
    if odometry_path is not None:
        odometry, bad = read_odometry(odometry_path)
    elif log_has_odometry(input_path):
        odometry, bad = odometry_samples(read_table(input_path), "odom_", str(input_path))
    else:
        return None
    transform = WorldWindTransform(world_wind_config(merged(blocks, "/wind_world")))
    world = transform.run_batch(stamps, wind["status"], wind["velocity"],
                                wind["velocity_covariance"], odometry)
    header = ["world_status", "world_velocity_x", "world_velocity_y", "world_velocity_z",
              "world_extrapolated",
              *(f"world_velocity_covariance_{c}" for c in COVARIANCE_COLUMNS)]
    cov = world["velocity_covariance"]
    cols = [world["status"], *world["velocity"].T, world["extrapolated"].astype(int),
            *(cov[:, k] for k in COVARIANCE_INDEX)]
    return header, cols, bad
