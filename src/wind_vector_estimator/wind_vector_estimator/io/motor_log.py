"""Motor logs: the input of wind_replay and wind_player (CSV).

Columns: ``time`` [s] and, for each rotor i = 1..N (the order of ``rotor_names``),
``current_i`` [A] and ``omega_i`` [rad/s], optionally ``angle_i`` [rad] and
``voltage_i`` [V] (the bus voltage of an ESC that reports its battery-side current);
other columns (e.g. the simulator's ``true_*``) are ignored unless asked for as
``extra``. Bad cells (non-numeric or empty) are read as NaN and counted, so that the
estimator flags their rows. A file whose name ends in ``.gz`` is read as gzip.
"""

from __future__ import annotations

import csv
import gzip
import math
import warnings
from collections.abc import Iterable
from pathlib import Path

import numpy as np


class LogError(Exception):
    """A log that cannot be read; the message says what and where."""


def _open(path: Path):
    if path.suffix == ".gz":
        return gzip.open(path, "rt", newline="")
    return path.open(newline="")


def read_motor_log(path: Path, n_rotors: int, need_angle: bool,
                   need_voltage: Iterable[int] = (), extra: Iterable[str] = (),
                   need_extra: Iterable[str] = ()) -> tuple[dict[str, np.ndarray], int]:
    """Columns as float arrays (bad cells as NaN) and the number of bad cells.

    ``need_voltage``: the rotors (1..N) whose ``voltage_i`` column is required; ``extra``:
    further columns read when present, ``need_extra``: further columns required.
    """
    path = Path(path)
    if not path.is_file():
        raise LogError(f"input file not found: {path}")
    try:
        return _read(path, n_rotors, need_angle, need_voltage, extra, need_extra)
    except (OSError, EOFError, UnicodeDecodeError) as exc:
        raise LogError(f"{path}: cannot be read ({exc})") from None


def _read(path: Path, n_rotors: int, need_angle: bool, need_voltage: Iterable[int],
          extra: Iterable[str], need_extra: Iterable[str]
          ) -> tuple[dict[str, np.ndarray], int]:
    need_extra = list(need_extra)
    optional = set(extra) | set(need_extra)
    with _open(path) as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if not header:
            raise LogError(f"{path}: empty file (a header row is required)")
        header = [h.strip() for h in header]
        required = ["time"] + [f"{c}_{i}" for i in range(1, n_rotors + 1)
                               for c in ("current", "omega")]
        if need_angle:
            required += [f"angle_{i}" for i in range(1, n_rotors + 1)]
        required += [f"voltage_{i}" for i in need_voltage]
        missing = [c for c in required + need_extra if c not in header]
        if missing:
            raise LogError(f"{path}: missing column(s) {', '.join(missing)} "
                           f"(the params give {n_rotors} rotors; found: {', '.join(header)})")
        rotor_columns = {f"{c}_{i}" for i in range(1, n_rotors + 1)
                         for c in ("angle", "voltage")}
        wanted = list(dict.fromkeys(c for c in header if c in required or c in rotor_columns
                                    or c in optional))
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
    with _open(path) as f:  # slow path: cell by cell, bad cells become NaN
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
