"""Numeric CSV tables: estimates out (exact round trip), any numeric CSV in.

Both directions use pyarrow's CSV writer and reader (C++, multi-threaded reading).
The writer formats a double as the shortest decimal that reads back as the same
double (``0.1``, ``1e-07``, ``-0``, ``inf``, ``nan``): every double round-trips exactly,
through pyarrow, Python's ``float`` or numpy alike (test/io/test_tables.py).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

#: A 3x3 covariance's upper triangle in a table: the column suffixes and the row-major
#: indices of those entries.
COVARIANCE_COLUMNS = ("xx", "xy", "xz", "yy", "yz", "zz")
COVARIANCE_INDEX = (0, 1, 2, 4, 5, 8)

#: Cells read as missing (NaN): only the empty cell; ``nan`` is a number (NaN).
NULL_VALUES = [""]


def csv_modules():
    """pyarrow's ``pyarrow`` and ``pyarrow.csv`` (imported on first use)."""
    import pyarrow
    import pyarrow.csv

    return pyarrow, pyarrow.csv


def write_table(path: str | Path, header: Sequence[str], columns: Sequence[np.ndarray],
                integer: Sequence[str] = ()) -> None:
    """Columns as CSV (a header row, then one row per element); doubles in their
    shortest exact form, ``integer`` columns (e.g. statuses) as integers."""
    pa, pacsv = csv_modules()
    names = list(header)
    if len(names) != len(columns):
        raise ValueError(f"{len(names)} names for {len(columns)} columns")
    arrays = []
    for name, c in zip(names, columns, strict=True):
        values = np.asarray(c)
        if name in integer:
            arrays.append(pa.array(values.astype(np.int64)))
        else:
            arrays.append(pa.array(values.astype(float, copy=False)))
    with Path(path).open("wb") as f:
        f.write((",".join(names) + "\n").encode())
        if arrays and len(arrays[0]):
            table = pa.Table.from_arrays(arrays, names=[f"c{k}" for k in range(len(names))])
            for part in _formatted(pacsv, table):
                f.write(part)


#: Rows per part formatted in parallel (pyarrow's writer is single-threaded and releases
#: the GIL: a long table is formatted in parts on the free cores, the same bytes).
PART_ROWS = 50_000


def _formatted(pacsv, table):
    """The CSV text of ``table`` (no header), in parts formatted by a thread pool."""
    import io
    import os
    from concurrent.futures import ThreadPoolExecutor

    options = pacsv.WriteOptions(include_header=False, quoting_style="none")
    workers = min(os.cpu_count() or 1, 4, -(-table.num_rows // PART_ROWS))
    step = -(-table.num_rows // workers)

    def part(start: int) -> bytes:
        buf = io.BytesIO()
        pacsv.write_csv(table.slice(start, step), buf, options)
        return buf.getvalue()

    if workers == 1:
        return [part(0)]
    with ThreadPoolExecutor(workers) as pool:
        return list(pool.map(part, range(0, table.num_rows, step)))


def read_columns(path: str | Path, names: Sequence[str], column_names: Sequence[str]
                 ) -> tuple[dict[str, np.ndarray], int]:
    """Columns ``names`` of the CSV ``path`` (its header row read as ``column_names``;
    ``.gz`` is decompressed) as float arrays, empty cells as NaN, and the number of
    empty cells. Raises ``pyarrow.ArrowInvalid`` if a cell is not a number or a row has
    too few cells."""
    pa, pacsv = csv_modules()
    table = pacsv.read_csv(
        path, read_options=pacsv.ReadOptions(skip_rows=1, column_names=list(column_names)),
        convert_options=pacsv.ConvertOptions(
            include_columns=list(names), column_types={n: pa.float64() for n in names},
            null_values=NULL_VALUES, strings_can_be_null=False))
    out, empty = {}, 0
    for n in names:
        column = table.column(n)
        if column.null_count:
            empty += column.null_count
            column = column.fill_null(np.nan)
        out[n] = column.to_numpy()
    return out, empty


def read_table(path: str | Path) -> dict[str, np.ndarray]:
    """Every column of a numeric CSV as a float array (empty cells as NaN)."""
    with Path(path).open() as f:
        header = f.readline().rstrip("\r\n").split(",")
    return read_columns(path, header, header)[0]
