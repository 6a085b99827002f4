"""Motor logs: the input of wind_replay and wind_player (CSV).

Columns: ``time`` [s] and, for each rotor i = 1..N (the order of ``rotor_names``),
``current_i`` [A] and ``omega_i`` [rad/s], optionally ``angle_i`` [rad] and
``voltage_i`` [V] (the bus voltage of an ESC that reports its battery-side current);
other columns (e.g. the simulator's ``true_*``) are ignored unless asked for as
``extra``. Bad cells (non-numeric or empty) are read as NaN and counted, so that the
estimator flags their rows. A file whose name ends in ``.gz`` is read as gzip. Rows
whose time goes backwards are kept as they are: the estimator flags them.

A binary table (``.arrow``, ``.feather``: Arrow IPC; ``.parquet``; see
:mod:`.tables`) has the same columns, numeric (read as float64: exactly the values
stored); a null is a bad cell (NaN, counted).

A clean file is parsed by pyarrow's CSV reader (:func:`.tables.read_columns`: C++,
multi-threaded, only the wanted columns converted); a file it refuses (a non-numeric
cell, a short row) or with empty cells in the wanted columns is read again cell by
cell, where every bad cell becomes NaN and a row with no cell at all is skipped.
"""

from __future__ import annotations

import csv
import gzip
import math
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from wind_vector_estimator.io.tables import (
    binary_header,
    csv_modules,
    read_binary_columns,
    read_columns,
    table_format,
)


class LogError(Exception):
    """A log that cannot be read; the message says what and where."""


def _open(path: Path):
    if path.suffix == ".gz":
        return gzip.open(path, "rt", newline="")
    return path.open(newline="")


def read_motor_log(path: Path, n_rotors: int, need_angle: bool,
                   need_voltage: Iterable[int] = (), extra: Iterable[str] = (),
                   need_extra: Iterable[str] = (), writable: bool = True
                   ) -> tuple[dict[str, np.ndarray], int]:
    """Columns as float arrays (bad cells as NaN) and the number of bad cells.

    ``need_voltage``: the rotors (1..N) whose ``voltage_i`` column is required; ``extra``:
    further columns read when present, ``need_extra``: further columns required;
    ``writable`` false: the arrays may be read-only views of a memory-mapped Arrow file
    (:func:`..tables.read_binary_columns`).
    """
    path = Path(path)
    if not path.is_file():
        raise LogError(f"input file not found: {path}")
    try:
        return _read(path, n_rotors, need_angle, need_voltage, extra, need_extra,
                     writable)
    except (OSError, EOFError, UnicodeDecodeError) as exc:
        raise LogError(f"{path}: cannot be read ({exc})") from None


def _read(path: Path, n_rotors: int, need_angle: bool, need_voltage: Iterable[int],
          extra: Iterable[str], need_extra: Iterable[str], writable: bool = True
          ) -> tuple[dict[str, np.ndarray], int]:
    need_extra = list(need_extra)
    optional = set(extra) | set(need_extra)
    binary = table_format(path) != "csv"
    header = _binary_header(path) if binary else _csv_header(path)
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
    if binary:
        try:
            return read_binary_columns(path, wanted, writable)
        except TypeError as exc:
            raise LogError(f"{path}: {exc}") from None
    pa, _ = csv_modules()
    try:  # fast path: pyarrow's parser, for a clean file
        columns, empty = read_columns(path, wanted, _unique(header))
        if not empty:
            return columns, 0
    except pa.ArrowInvalid:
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


def _csv_header(path: Path) -> list[str]:
    with _open(path) as f:
        header = next(csv.reader(f), None)
    if not header:
        raise LogError(f"{path}: empty file (a header row is required)")
    return [h.strip() for h in header]


def _binary_header(path: Path) -> list[str]:
    """The column names of a binary table; a file that is not one is a LogError."""
    pa, _ = csv_modules()
    try:
        return binary_header(path)
    except (pa.ArrowInvalid, pa.ArrowTypeError) as exc:
        raise LogError(f"{path}: not a readable {table_format(path)} table ({exc})") from None


def _unique(header: list[str]) -> list[str]:
    """The header with repeated names made distinct (the first one keeps its name, as
    ``header.index`` finds it)."""
    seen: dict[str, int] = {}
    out = []
    for h in header:
        out.append(h if h not in seen else f"{h}#{seen[h]}")
        seen[h] = seen.get(h, 0) + 1
    return out
