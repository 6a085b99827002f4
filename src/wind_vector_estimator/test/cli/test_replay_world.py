"""wind_replay with odometry: a separate CSV or odom_ columns in the log, the same
world-frame columns; the world wind follows the core's transform of the body wind."""

import csv
import math

import numpy as np
import pytest

from wind_vector_estimator.cli.replay import main, replay
from wind_vector_estimator.config.build import world_wind_config
from wind_vector_estimator.core.frames import rotation
from wind_vector_estimator.core.frames.odometry import make_odometry
from wind_vector_estimator.core.frames.world import WorldWindTransform
from wind_vector_estimator.io.odometry_log import COLUMNS

YAW_RATE = math.radians(20.0)


def write_log(path, n=3000, seed=0):
    """A plausible motor log of the paper's rig (2500 rpm, inflows of about 4 m/s)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 1e-3
    omega = 2 * math.pi * 2500 / 60
    cols = {"time": t}
    for i, current in ((1, 0.33), (2, 0.31)):
        cols[f"current_{i}"] = current + rng.normal(0, 0.005, n)
        cols[f"omega_{i}"] = omega + rng.normal(0, 0.5, n)
        cols[f"angle_{i}"] = omega * t
    write_csv(path, list(cols), zip(*cols.values(), strict=True))
    return cols


def read(path):
    with path.open() as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def odometry_rows(n=3000, every=10):
    """A vehicle flying at 3 m/s along odom x, yawing at 20 deg/s, at 100 Hz."""
    rows = []
    for k in range(0, n, every):
        t = k * 1e-3
        q = rotation.from_euler(0.0, 0.0, YAW_RATE * t)
        v = rotation.matrix(q).T @ [3.0, 0.0, 0.0]
        rows.append({"time": t, "position_x": 3.0 * t, "position_y": 0.0, "position_z": 0.0,
                     **dict(zip(("orientation_x", "orientation_y", "orientation_z",
                                 "orientation_w"), q, strict=True)),
                     "velocity_x": v[0], "velocity_y": v[1], "velocity_z": v[2],
                     "angular_velocity_x": 0.0, "angular_velocity_y": 0.0,
                     "angular_velocity_z": YAW_RATE,
                     "velocity_covariance_xx": 4e-4, "velocity_covariance_xy": 0.0,
                     "velocity_covariance_xz": 0.0, "velocity_covariance_yy": 4e-4,
                     "velocity_covariance_yz": 0.0, "velocity_covariance_zz": 4e-4,
                     **{f"orientation_covariance_{c}": 0.0
                        for c in ("xx", "xy", "xz", "yy", "yz", "zz")}})
    return rows


def write_csv(path, header, rows):
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            w.writerow(["" if x is None else repr(float(x)) for x in r])


@pytest.fixture
def logs(tmp_path):
    """The same motor samples and odometry: once as two files, once as one log."""
    motor = write_log(tmp_path / "motor.csv")
    odo = odometry_rows()
    write_csv(tmp_path / "odom.csv", list(odo[0]), [r.values() for r in odo])
    by_time = {round(r["time"] * 1000): r for r in odo}
    header = list(motor) + [f"odom_{c}" for c in COLUMNS]
    rows = []
    for k in range(len(motor["time"])):
        o = by_time.get(k)
        rows.append([motor[c][k] for c in motor] +
                    [None if o is None else o[c] for c in COLUMNS])
    write_csv(tmp_path / "combined.csv", header, rows)
    return tmp_path


def test_separate_csv_and_log_columns_give_the_same_world_wind(paper_params, logs):
    summary = replay([paper_params], str(logs / "motor.csv"), str(logs / "a.csv"),
                     odometry=str(logs / "odom.csv"))
    assert summary["bad_odometry_rows"] == 0
    replay([paper_params], str(logs / "combined.csv"), str(logs / "b.csv"))
    a, b = read(logs / "a.csv"), read(logs / "b.csv")
    world = [k for k in a if k.startswith("world_")]
    assert world == ["world_status", "world_velocity_x", "world_velocity_y",
                     "world_velocity_z", "world_extrapolated",
                     *(f"world_velocity_covariance_{c}" for c in
                       ("xx", "xy", "xz", "yy", "yz", "zz"))]
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_world_columns_are_the_core_transform_of_the_body_wind(paper_params, logs):
    no_lag = logs / "no_lag.yaml"  # the odometry at the wind's stamps (default: 0.34 s before)
    no_lag.write_text("/**/wind_world:\n  ros__parameters:\n    estimate_lag: 0.0\n")
    replay([paper_params, str(no_lag)], str(logs / "motor.csv"), str(logs / "a.csv"),
           odometry=str(logs / "odom.csv"))
    a = read(logs / "a.csv")
    odo = [make_odometry(round(r["time"] * 1e9), [r[f"orientation_{c}"] for c in "xyzw"],
                         [r[f"velocity_{c}"] for c in "xyz"], np.eye(3) * 4e-4,
                         [0.0, 0.0, YAW_RATE]) for r in odometry_rows()]
    stamps = np.rint(a["time"] * 1e9).astype(np.int64)
    cov = np.zeros((len(stamps), 9))
    for c, j in (("xx", 0), ("xy", 1), ("xz", 2), ("yy", 4), ("yz", 5), ("zz", 8)):
        cov[:, j] = a[f"velocity_covariance_{c}"]
    for i, j in ((1, 3), (2, 6), (5, 7)):
        cov[:, j] = cov[:, i]
    body = np.c_[a["velocity_x"], a["velocity_y"], a["velocity_z"]]
    transform = WorldWindTransform(world_wind_config({"estimate_lag": 0.0}))
    core = transform.run_batch(stamps, a["status"], body, cov, odo)
    np.testing.assert_array_equal(a["world_status"], core["status"])
    got = np.c_[a["world_velocity_x"], a["world_velocity_y"], a["world_velocity_z"]]
    np.testing.assert_allclose(got, core["velocity"], rtol=1e-15, atol=1e-15)
    # the last 10 ms of wind are after the last odometry (at 2.99 s): extrapolated
    assert a["world_extrapolated"][-9:].tolist() == [1] * 9
    assert a["world_extrapolated"][-20:-10].tolist() == [0] * 10


def test_a_missing_odometry_column_is_an_error(paper_params, logs, capsys):
    with (logs / "odom.csv").open() as f:
        lines = f.read().splitlines()
    header = lines[0].split(",")
    k = header.index("orientation_w")
    (logs / "bad.csv").write_text("\n".join(",".join(c for i, c in enumerate(line.split(","))
                                                      if i != k) for line in lines))
    code = main(["--params-file", str(paper_params), "--input", str(logs / "motor.csv"),
                 "--output", str(logs / "x.csv"), "--odometry", str(logs / "bad.csv")])
    assert code == 2
    assert "missing column orientation_w" in capsys.readouterr().err


def test_without_odometry_there_are_no_world_columns(paper_params, logs):
    replay([paper_params], str(logs / "motor.csv"), str(logs / "c.csv"))
    assert not any(k.startswith("world_") for k in read(logs / "c.csv"))
