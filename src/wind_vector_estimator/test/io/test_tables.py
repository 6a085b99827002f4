import csv

import numpy as np
import pytest

from wind_vector_estimator.io.tables import (
    binary_header,
    read_binary_columns,
    read_table,
    table_format,
    write_table,
)


def awkward_doubles(n=20000, seed=3):
    """Doubles of every magnitude and sign, with the edge cases of formatting: signed
    zeros, subnormals, the largest and smallest normals, integers beyond 2^53,
    infinities and NaN cells."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=n) * 10.0 ** rng.integers(-310, 308, n)
    bits = rng.integers(0, 2**63 - 1, n, dtype=np.int64).view(np.float64)  # any pattern
    special = np.array([0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308,
                        1.7976931348623157e308, np.inf, -np.inf, np.nan, 0.1, 1 / 3,
                        2.0**53 + 2, 1e22, 1e23, 123456789012345678.0, 1e-7, 100.0])
    return np.concatenate([x, bits[np.isfinite(bits)], special])


def test_every_double_round_trips_bit_for_bit(tmp_path):
    x = awkward_doubles()
    status = np.arange(len(x)) % 7
    write_table(tmp_path / "t.csv", ["x", "status"], [x, status], integer=["status"])
    back = read_table(tmp_path / "t.csv")
    # bit-identical: NaN cells stay NaN, -0 stays -0
    assert np.array_equal(back["x"].view(np.int64)[np.isfinite(x)],
                          x.view(np.int64)[np.isfinite(x)])
    assert np.array_equal(back["x"], x, equal_nan=True)
    assert np.array_equal(np.signbit(back["x"]), np.signbit(x))
    assert np.array_equal(back["status"], status)
    # the text reads back exactly through other readers too (Python's float, numpy)
    with (tmp_path / "t.csv").open(newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["x", "status"]
    cells = [r[0] for r in rows[1:]]
    assert np.array_equal(np.array([float(c) for c in cells]), x, equal_nan=True)
    assert all(r[1] == str(s) for r, s in zip(rows[1:], status, strict=True))
    assert np.array_equal(np.loadtxt(tmp_path / "t.csv", delimiter=",", skiprows=1)[:, 0],
                          x, equal_nan=True)


def test_shortest_form_is_written(tmp_path):
    write_table(tmp_path / "t.csv", ["x"], [np.array([0.1, 100.0, -0.0, np.nan, 1e-7])])
    assert (tmp_path / "t.csv").read_text().split() == ["x", "0.1", "100", "-0", "nan",
                                                        "1e-7"]


def test_empty_cells_read_as_nan_and_empty_tables(tmp_path):
    (tmp_path / "a.csv").write_text("time,a,b\n0.0,,1\n0.5,2,\n")
    back = read_table(tmp_path / "a.csv")
    assert back["time"].tolist() == [0.0, 0.5]
    assert np.isnan(back["a"][0]) and back["a"][1] == 2.0 and np.isnan(back["b"][1])
    write_table(tmp_path / "e.csv", ["time", "status"], [np.zeros(0), np.zeros(0)],
                integer=["status"])
    assert (tmp_path / "e.csv").read_text() == "time,status\n"
    assert {k: len(v) for k, v in read_table(tmp_path / "e.csv").items()} == {
        "time": 0, "status": 0}


def test_a_long_table_formatted_in_parts_is_the_same_text(tmp_path, monkeypatch):
    import wind_vector_estimator.io.tables as tables

    x = awkward_doubles(n=2000)
    write_table(tmp_path / "one.csv", ["x"], [x])
    monkeypatch.setattr(tables, "PART_ROWS", 300)
    write_table(tmp_path / "parts.csv", ["x"], [x])
    assert (tmp_path / "parts.csv").read_bytes() == (tmp_path / "one.csv").read_bytes()


@pytest.mark.parametrize("suffix", [".arrow", ".feather", ".parquet"])
def test_binary_tables_round_trip_every_double_and_integer_exactly(tmp_path, suffix):
    x = awkward_doubles()
    status = np.arange(len(x)) % 7
    path = tmp_path / f"t{suffix}"
    write_table(path, ["x", "status"], [x, status], integer=["status"])
    assert table_format(path) != "csv"
    assert binary_header(path) == ["x", "status"]
    back = read_table(path)
    assert list(back) == ["x", "status"]
    assert np.array_equal(back["x"].view(np.int64), x.view(np.int64))  # every bit, NaN too
    assert np.array_equal(back["status"], status)
    # the integer column is stored as an integer, the doubles as float64
    import pyarrow.feather
    import pyarrow.parquet

    schema = (pyarrow.parquet.read_schema(path) if suffix == ".parquet"
              else pyarrow.feather.read_table(path).schema)
    assert [str(t) for t in schema.types] == ["double", "int64"]


@pytest.mark.parametrize("suffix", [".arrow", ".parquet"])
def test_binary_and_csv_tables_read_back_the_same_numbers(tmp_path, suffix):
    x = awkward_doubles(n=3000)
    write_table(tmp_path / "t.csv", ["a", "b"], [x, x[::-1]])
    write_table(tmp_path / f"t{suffix}", ["a", "b"], [x, x[::-1]])
    csv_back, binary_back = read_table(tmp_path / "t.csv"), read_table(tmp_path / f"t{suffix}")
    for k in ("a", "b"):
        assert np.array_equal(csv_back[k], binary_back[k], equal_nan=True)


def test_binary_nulls_read_as_nan_and_are_counted_and_text_is_refused(tmp_path):
    import pyarrow as pa
    import pyarrow.feather

    pyarrow.feather.write_feather(pa.table({"a": pa.array([1.0, None, 3.0]),
                                            "i": pa.array([1, 2, None]),
                                            "s": pa.array(["x", "y", "z"])}),
                                  tmp_path / "n.arrow")
    cols, nulls = read_binary_columns(tmp_path / "n.arrow", ["a", "i"])
    assert nulls == 2
    assert cols["a"][0] == 1.0 and np.isnan(cols["a"][1]) and cols["i"].tolist()[:2] == [1, 2]
    assert np.isnan(cols["i"][2]) and cols["i"].dtype == np.float64
    with pytest.raises(TypeError, match="column s is string"):
        read_binary_columns(tmp_path / "n.arrow", ["s"])


def test_repeated_names_are_refused_in_a_binary_table(tmp_path):
    with pytest.raises(ValueError, match="repeated"):
        write_table(tmp_path / "t.parquet", ["a", "a"], [np.zeros(2), np.ones(2)])


@pytest.mark.parametrize("suffix", [".arrow", ".parquet"])
def test_read_only_columns_are_the_values_of_the_copies(tmp_path, suffix):
    """writable=False: pyarrow's own (read-only) buffers, of an Arrow file its map; the
    same values as the writable copies."""
    x = np.array([0.1, -0.0, np.inf, 1e-300, 5.0])
    path = tmp_path / f"t{suffix}"
    write_table(path, ["x", "status"], [x, np.arange(5)], integer=["status"])
    views, _ = read_binary_columns(path, ["x", "status"], writable=False)
    copies, _ = read_binary_columns(path, ["x", "status"])
    for name in ("x", "status"):
        assert np.array_equal(views[name].view(np.int64), copies[name].view(np.int64))
        assert copies[name].flags.writeable and not views[name].flags.writeable
