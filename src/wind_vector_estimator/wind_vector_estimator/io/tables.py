"""Numeric tables: estimates out (exact round trip), any numeric table in.

Formats, by the file's name (:func:`table_format`): CSV (``.csv``, read also as
``.csv.gz``), and two binary columnar formats of Apache Arrow, for long logs: Arrow IPC
/ Feather v2 (``.arrow``, ``.feather``; uncompressed) and Parquet (``.parquet``; plain
encoding, uncompressed). A binary table stores each column as float64 (integer columns,
e.g. statuses, as int64): every value reads back bit for bit, and reading or writing it
is a copy, with no text to parse or format.

CSV in both directions uses pyarrow's CSV writer and reader (C++, multi-threaded
reading). The writer formats a double as the shortest decimal that reads back as the
same double (``0.1``, ``1e-07``, ``-0``, ``inf``, ``nan``): every double round-trips
exactly, through pyarrow, Python's ``float`` or numpy alike (test/io/test_tables.py).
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


#: Binary table formats by file suffix.
BINARY_FORMATS = {".arrow": "arrow", ".feather": "arrow", ".parquet": "parquet"}


def table_format(path: str | Path) -> str:
    """``"arrow"``, ``"parquet"`` (by the suffix, :data:`BINARY_FORMATS`) or ``"csv"``
    (any other name)."""
    return BINARY_FORMATS.get(Path(path).suffix.lower(), "csv")


def csv_modules():
    """pyarrow's ``pyarrow`` and ``pyarrow.csv`` (imported on first use)."""
    import pyarrow
    import pyarrow.csv

    return pyarrow, pyarrow.csv


def write_table(path: str | Path, header: Sequence[str], columns: Sequence[np.ndarray],
                integer: Sequence[str] = ()) -> None:
    """Columns as CSV (a header row, then one row per element); doubles in their
    shortest exact form, ``integer`` columns (e.g. statuses) as integers. A binary
    table by the suffix (:func:`table_format`)."""
    with TableWriter(path, header, integer) as writer:
        writer.write(columns)


class TableWriter:
    """A table written in parts (a long log's estimates, chunk after chunk, in bounded
    memory): the file of :func:`write_table` on every part's columns joined, the same
    values (CSV: the same bytes; Arrow IPC: one record batch per part; Parquet: one row
    group per part). Use as a context manager, or call :meth:`close`."""

    def __init__(self, path: str | Path, header: Sequence[str], integer: Sequence[str] = ()):
        self.pa, self._pacsv = csv_modules()
        self.names = list(header)
        self.kind = table_format(path)
        if self.kind != "csv" and len(set(self.names)) != len(self.names):
            raise ValueError(f"repeated column names in {self.names}")
        integer = set(integer)
        self._integer = [name in integer for name in self.names]
        pa = self.pa
        self.schema = pa.schema([(name, pa.int64() if i else pa.float64())
                                 for name, i in zip(self.names, self._integer, strict=True)])
        self._file = None
        self._writer = None
        if self.kind == "csv":
            self._file = Path(path).open("wb")  # noqa: SIM115 (closed by close())
            self._file.write((",".join(self.names) + "\n").encode())
        elif self.kind == "arrow":
            import pyarrow.ipc

            self._writer = pyarrow.ipc.new_file(str(path), self.schema)
        else:
            import pyarrow.parquet

            self._writer = pyarrow.parquet.ParquetWriter(
                str(path), self.schema, compression="none", use_dictionary=False,
                write_statistics=False)
        self._empty = self.kind != "csv"  # a binary table gets its schema's empty batch

    def write(self, columns: Sequence[np.ndarray]) -> None:
        """The next rows: one array per column of the header, of equal lengths."""
        pa = self.pa
        if len(columns) != len(self.names):
            raise ValueError(f"{len(self.names)} names for {len(columns)} columns")
        arrays = [pa.array(np.asarray(c).astype(np.int64)) if i else
                  pa.array(np.asarray(c).astype(float, copy=False))
                  for c, i in zip(columns, self._integer, strict=True)]
        rows = len(arrays[0]) if arrays else 0
        if self.kind == "csv":
            if rows:
                table = pa.Table.from_arrays(arrays, names=[f"c{k}" for k in range(len(arrays))])
                for part in _formatted(self._pacsv, table):
                    self._file.write(part)
            return
        if rows or self._empty:
            batch = pa.record_batch(arrays, schema=self.schema)
            if self.kind == "arrow":
                self._writer.write_batch(batch)
            else:
                self._writer.write_table(pa.Table.from_batches([batch]))
            self._empty = False

    def close(self) -> None:
        """Finish the file (a binary table with no rows gets its header only)."""
        if self._file is not None:
            self._file.close()
            self._file = None
        if self._writer is not None:
            if self._empty:
                self.write([np.zeros(0)] * len(self.names))
            self._writer.close()
            self._writer = None

    def __enter__(self) -> TableWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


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
    """Every column of a numeric table (CSV or binary) as a float array (empty cells,
    nulls, as NaN)."""
    if table_format(path) != "csv":
        names = binary_header(path)
        return read_binary_columns(path, names)[0]
    with Path(path).open() as f:
        header = f.readline().rstrip("\r\n").split(",")
    return read_columns(path, header, header)[0]


def binary_header(path: str | Path) -> list[str]:
    """The column names of a binary table (its schema, no data read)."""
    if table_format(path) == "arrow":
        import pyarrow.ipc

        with pyarrow.memory_map(str(path)) as source:
            return list(pyarrow.ipc.open_file(source).schema.names)
    import pyarrow.parquet

    return list(pyarrow.parquet.read_schema(str(path)).names)


def read_binary_columns(path: str | Path, names: Sequence[str], writable: bool = True
                        ) -> tuple[dict[str, np.ndarray], int]:
    """Columns ``names`` of a binary table as float arrays (nulls as NaN) and the number
    of nulls. Raises ``TypeError`` naming a column that is not numeric. ``writable``
    false: pyarrow's read-only arrays, no copy (a float64 column of an Arrow IPC file
    without nulls is a view of the memory-mapped file, read as it is used)."""
    pa, _ = csv_modules()
    names = list(names)
    if table_format(path) == "arrow":
        import pyarrow.feather

        table = pyarrow.feather.read_table(str(path), columns=names, memory_map=True)
    else:
        import pyarrow.parquet

        table = pyarrow.parquet.read_table(str(path), columns=names, use_threads=True)
    out, empty = {}, 0
    for n in names:
        column = table.column(n)
        kind = column.type
        if not (pa.types.is_floating(kind) or pa.types.is_integer(kind)
                or pa.types.is_boolean(kind)):
            raise TypeError(f"column {n} is {kind}, not a number")
        if column.null_count:
            empty += column.null_count
        values = column.cast(pa.float64()) if kind != pa.float64() else column
        if column.null_count:
            values = values.fill_null(np.nan)
        values = values.to_numpy()  # read-only, of the map where it can be
        out[n] = np.array(values) if writable else values
    return out, empty
