import math

import numpy as np
import pytest

from wind_vector_estimator.io.motor_log import LogError, read_motor_log
from wind_vector_estimator.io.tables import read_table, write_table


def test_clean_and_dirty_logs_read_the_same_columns(tmp_path):
    clean = tmp_path / "clean.csv"
    clean.write_text("time,current_1,omega_1,angle_1,true_x\n0.0,0.3,261.8,0.0,9\n"
                     "0.001,0.31,261.9,0.26,9\n")
    cols, bad = read_motor_log(clean, 1, need_angle=True)
    assert bad == 0 and cols["omega_1"].tolist() == [261.8, 261.9] and "true_x" not in cols
    dirty = tmp_path / "dirty.csv"
    dirty.write_text("time,current_1,omega_1\n0.0,oops,261.8\n0.001,,261.9\n\n")
    cols, bad = read_motor_log(dirty, 1, need_angle=False)
    assert bad == 2 and math.isnan(cols["current_1"][0]) and len(cols["time"]) == 2


@pytest.mark.parametrize("content,need_angle,match", [
    ("time,current_1\n0,1\n", False, r"missing column\(s\) omega_1"),
    ("time,current_1,omega_1\n0,1,2\n", True, r"missing column\(s\) angle_1"),
    ("", False, "empty file"),
])
def test_unusable_logs_are_clear_errors(tmp_path, content, need_angle, match):
    path = tmp_path / "log.csv"
    path.write_text(content)
    with pytest.raises(LogError, match=match):
        read_motor_log(path, 1, need_angle)
    with pytest.raises(LogError, match="not found"):
        read_motor_log(tmp_path / "none.csv", 1, False)


def test_voltage_and_extra_columns_and_gzip(tmp_path):
    import gzip

    text = ("time,current_1,voltage_1,omega_1,airspeed,note\n"
            "0.0,1.5,15.2,900.0,10.0,7\n0.002,1.6,15.1,901.0,10.0,7\n")
    plain = tmp_path / "log.csv"
    plain.write_text(text)
    packed = tmp_path / "log.csv.gz"
    with gzip.open(packed, "wt") as f:
        f.write(text)
    for path in (plain, packed):
        cols, bad = read_motor_log(path, 1, False, need_voltage=[1], need_extra=["airspeed"])
        assert bad == 0 and cols["voltage_1"].tolist() == [15.2, 15.1]
        assert cols["airspeed"].tolist() == [10.0, 10.0] and "note" not in cols
    cols, _ = read_motor_log(plain, 1, False)  # voltage read when present, not required
    assert "voltage_1" in cols and "airspeed" not in cols
    with pytest.raises(LogError, match=r"missing column\(s\) current_2, omega_2, voltage_2"):
        read_motor_log(plain, 2, False, need_voltage=[2])
    with pytest.raises(LogError, match=r"missing column\(s\) airflow"):
        read_motor_log(plain, 1, False, need_extra=["airflow"])
    broken = tmp_path / "broken.csv.gz"
    broken.write_bytes(b"not gzip")
    with pytest.raises(LogError, match="cannot be read"):
        read_motor_log(broken, 1, False)


def test_tables_round_trip_every_double_exactly(tmp_path):
    rng = np.random.default_rng(0)
    x = rng.normal(size=100) * 10.0 ** rng.integers(-300, 300, 100)
    status = rng.integers(0, 7, 100)
    write_table(tmp_path / "t.csv", ["x", "status"], [x, status], integer=["status"])
    back = read_table(tmp_path / "t.csv")
    assert np.array_equal(back["x"], x) and np.array_equal(back["status"], status)


def test_the_fast_reader_gives_the_numbers_pythons_float_gives(tmp_path):
    """pyarrow's parser against float() of every cell: doubles of every magnitude in
    repr, %.17g and short forms; empty cells NaN and counted; time going backwards
    kept as it is (the estimator flags it); columns in any order, extras ignored."""
    rng = np.random.default_rng(7)
    n = 3000
    values = rng.normal(size=(n, 3)) * 10.0 ** rng.integers(-300, 300, (n, 3))
    t = np.arange(n) * 1e-3
    t[1000], t[1001] = t[1001], t[1000]
    lines = ["true_x,omega_1,time,current_1"]
    for k in range(n):
        form = ("{!r}", "{:.17g}", "{:.6g}")[k % 3]
        cells = [form.format(float(x)) for x in values[k]]
        if k == 17:
            cells[0] = ""
        if k == 18:
            cells[1] = ""
        lines.append(",".join([cells[2], cells[0], repr(float(t[k])), cells[1]]))
    path = tmp_path / "log.csv"
    path.write_text("\n".join(lines) + "\n")
    cols, bad = read_motor_log(path, 1, need_angle=False)
    assert bad == 2 and set(cols) == {"time", "current_1", "omega_1"}
    rows = [line.split(",") for line in lines[1:]]
    for name, j in (("omega_1", 1), ("time", 2), ("current_1", 3)):
        want = np.array([float(r[j]) if r[j] else np.nan for r in rows])
        assert np.array_equal(cols[name], want, equal_nan=True), name
    assert np.isnan(cols["omega_1"][17]) and np.isnan(cols["current_1"][18])
    assert cols["time"][1000] > cols["time"][1001]


def test_a_row_of_empty_cells_is_skipped_and_cells_elsewhere_do_not_count(tmp_path):
    """As before pyarrow: a line of commas is no sample; empty cells in columns the
    replay does not read (the simulator's odom_ columns between odometry samples) are
    not bad cells."""
    path = tmp_path / "log.csv"
    path.write_text("time,current_1,omega_1,odom_x\n0.0,0.3,261.8,\n,,,\n0.001,0.31,261.9,1\n")
    cols, bad = read_motor_log(path, 1, need_angle=False)
    assert bad == 0 and cols["time"].tolist() == [0.0, 0.001]
    path.write_text("time,current_1,omega_1,odom_x\n0.0,0.3,261.8,\n0.001,0.31,261.9,1\n")
    cols, bad = read_motor_log(path, 1, need_angle=False)
    assert bad == 0 and cols["omega_1"].tolist() == [261.8, 261.9]


@pytest.mark.parametrize("suffix", [".arrow", ".parquet"])
def test_a_binary_log_reads_as_its_csv(tmp_path, suffix):
    rng = np.random.default_rng(1)
    names = ["time", "current_1", "omega_1", "angle_1", "voltage_1", "true_x"]
    cols = [np.arange(500) * 1e-3, *rng.normal(size=(5, 500)) * 10.0 ** rng.integers(
        -8, 8, (5, 1))]
    write_table(tmp_path / "log.csv", names, cols)
    write_table(tmp_path / f"log{suffix}", names, cols)
    a, bad_a = read_motor_log(tmp_path / "log.csv", 1, True, [1])
    b, bad_b = read_motor_log(tmp_path / f"log{suffix}", 1, True, [1])
    assert bad_a == bad_b == 0 and list(a) == list(b) == names[:5]
    for k in a:
        assert np.array_equal(a[k].view(np.int64), b[k].view(np.int64))


def test_a_binary_log_with_nulls_missing_columns_or_text_is_flagged_or_refused(tmp_path):
    import pyarrow as pa
    import pyarrow.feather

    pyarrow.feather.write_feather(pa.table({
        "time": [0.0, 0.001, 0.002], "current_1": pa.array([0.3, None, 0.31]),
        "omega_1": pa.array([261, 262, 263], pa.int32())}), tmp_path / "n.arrow")
    cols, bad = read_motor_log(tmp_path / "n.arrow", 1, False)
    assert bad == 1 and math.isnan(cols["current_1"][1])
    assert cols["omega_1"].tolist() == [261.0, 262.0, 263.0]
    with pytest.raises(LogError, match=r"missing column\(s\) angle_1"):
        read_motor_log(tmp_path / "n.arrow", 1, True)
    pyarrow.feather.write_feather(pa.table({"time": [0.0], "current_1": ["a"],
                                            "omega_1": [1.0]}), tmp_path / "s.arrow")
    with pytest.raises(LogError, match="current_1 is string, not a number"):
        read_motor_log(tmp_path / "s.arrow", 1, False)
    (tmp_path / "bad.parquet").write_text("time,current_1,omega_1\n0,1,2\n")
    with pytest.raises(LogError, match="not a readable parquet table"):
        read_motor_log(tmp_path / "bad.parquet", 1, False)
