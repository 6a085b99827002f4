"""Numeric CSV tables: estimates out (exact round trip), any numeric CSV in."""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np


def write_table(path: str | Path, header: Sequence[str], columns: Sequence[np.ndarray],
                integer: Sequence[str] = ()) -> None:
    """Columns as CSV; ``%.17g`` round-trips every double exactly, ``integer`` columns
    (e.g. statuses) are written as integers."""
    fmt = ",".join("%d" if h in integer else "%.17g" for h in header) + "\n"
    table = np.column_stack([np.asarray(c, dtype=float) for c in columns]) if columns else \
        np.zeros((0, 0))
    with Path(path).open("w") as f:
        f.write(",".join(header) + "\n")
        f.writelines(fmt % tuple(row) for row in table.tolist())


def read_table(path: str | Path) -> dict[str, np.ndarray]:
    """Every column of a numeric CSV as a float array (empty cells as NaN)."""
    with Path(path).open(newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: np.array([float(r[k]) if k < len(r) and r[k] != "" else np.nan
                            for r in body]) for k, name in enumerate(header)}
