"""Motor logs: the input of wind_replay and wind_player (CSV).

Columns: ``time`` [s] and, for each rotor i = 1..N (the order of ``rotor_names``),
``current_i`` [A] and ``omega_i`` [rad/s], optionally ``angle_i`` [rad]; other columns
(e.g. the simulator's ``true_*``) are ignored. Bad cells (non-numeric or empty) are
read as NaN and counted, so that the estimator flags their rows.
"""

from __future__ import annotations

import csv
import math
import warnings
from pathlib import Path

import numpy as np


class LogError(Exception):
    """A log that cannot be read; the message says what and where."""


def read_motor_log(path: Path, n_rotors: int, need_angle: bool
                   ) -> tuple[dict[str, np.ndarray], int]:
    """Columns as float arrays (bad cells as NaN) and the number of bad cells."""
    path = Path(path)
    if not path.is_file():
        raise LogError(f"input file not found: {path}")
    with path.open(newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if not header:
            raise LogError(f"{path}: empty file (a header row is required)")
        header = [h.strip() for h in header]
        required = ["time"] + [f"{c}_{i}" for i in range(1, n_rotors + 1)
                               for c in ("current", "omega")]
        if need_angle:
            required += [f"angle_{i}" for i in range(1, n_rotors + 1)]
        missing = [c for c in required if c not in header]
        if missing:
            raise LogError(f"{path}: missing column(s) {', '.join(missing)} "
                           f"(the params give {n_rotors} rotors; found: {', '.join(header)})")
        wanted = [c for c in header if c in required or c.startswith("angle_")]
        index = {c: header.index(c) for c in wanted}
    try:  # fast path: numpy's C parser, for a clean file
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # an empty file body is not a clean file
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2,
                              usecols=[index[c] for c in wanted])
        if data.shape[1] == len(wanted):
            return {c: data[:, k] for k, c in enumerate(wanted)}, 0
    except (ValueError, UserWarning):
        pass
    with path.open(newline="") as f:  # slow path: cell by cell, bad cells become NaN
        reader = csv.reader(f)
        next(reader)
        rows: list[list[float]] = []
        bad = 0
        for row in reader:
            if not row or all(not cell.strip() for cell in row):
                continue
            values = []
            for c in wanted:
                cell = row[index[c]] if index[c] < len(row) else ""
                try:
                    values.append(float(cell))
                except ValueError:
                    values.append(math.nan)
                    bad += 1
            rows.append(values)
    data = np.array(rows, dtype=float).reshape(len(rows), len(wanted))
    return {c: data[:, k] for k, c in enumerate(wanted)}, bad
