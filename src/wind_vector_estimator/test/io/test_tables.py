import csv

import numpy as np

from wind_vector_estimator.io.tables import read_table, write_table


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
