import csv
import math

import numpy as np
import pytest

from wind_vector_estimator.cli.replay import main, replay
from wind_vector_estimator.config.build import pipeline_config, rotor_setup
from wind_vector_estimator.config.loading import load_params_file
from wind_vector_estimator.core.fusion.pipeline import WindPipeline
from wind_vector_estimator.core.status import RotorStatus
from wind_vector_estimator.testing.rigs import PAPER_PARAMS as PARAMS


@pytest.fixture
def params(paper_params):
    return paper_params


def write_log(path, n=3000, seed=0, angle=True, restart_at=None):
    """A plausible motor log: 2500 rpm, currents for inflows of ~4 and ~4.8 m/s; with
    ``restart_at`` the clock starts again from 0 there (a simulator restart) and the
    inflows change (the angle of the second run differs)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 1e-3
    if restart_at is not None:
        t[restart_at:] -= t[restart_at]
    omega = 2 * math.pi * 2500 / 60
    cols = {"time": t}
    for i, current in ((1, 0.33), (2, 0.31)):
        cols[f"current_{i}"] = current + rng.normal(0, 0.005, n)
        if restart_at is not None:
            cols[f"current_{i}"][restart_at:] += 0.02 if i == 1 else -0.02
        cols[f"omega_{i}"] = omega + rng.normal(0, 0.5, n)
        if angle:
            cols[f"angle_{i}"] = omega * t
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for row in zip(*cols.values(), strict=True):
            w.writerow([repr(float(x)) for x in row])
    return cols


def read(path):
    with path.open() as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def node_path(params, cols):
    """What the observer and fusion nodes publish for the log's samples."""
    ests = []
    for name, i in (("rotor1", 1), ("rotor2", 2)):
        s = rotor_setup(load_params_file(params, f"/{name}/observer"), name)
        e = s.estimator()
        ests.append([e.process(*x) for x in zip(cols["time"], cols[f"current_{i}"],
                                                cols[f"omega_{i}"], cols[f"angle_{i}"],
                                                strict=True)])
    pipeline = WindPipeline(pipeline_config(load_params_file(params, "/fusion")))
    published = {}
    for k, (t, a, b) in enumerate(zip(cols["time"], *ests, strict=True)):
        stamp = int(round(t * 1e9))
        for rotor, est in (("rotor1", a), ("rotor2", b)):
            for _, sample in pipeline.on_estimate(rotor, stamp, est, 0.0):
                published[k] = sample
    return ests, published


@pytest.mark.parametrize("restart", [False, True])
def test_output_equals_the_nodes(params, tmp_path, restart):
    """Also across a restart (defect: replay did not restart its fusion when the stamps
    jumped back, the nodes did; it then differed from them by up to 20 deg)."""
    cols = write_log(tmp_path / "log.csv", n=4000, restart_at=2500 if restart else None)
    assert main(["--params-file", str(params), "--input", str(tmp_path / "log.csv"),
                 "--output", str(tmp_path / "est.csv")]) == 0
    out = read(tmp_path / "est.csv")
    assert list(out)[:8] == ["time", "counter_torque_1", "inflow_velocity_1", "status_1",
                             "counter_torque_2", "inflow_velocity_2", "status_2", "wind_speed"]
    ests, published = node_path(params, cols)
    assert list(published) == list(range(4000))
    ref = list(published.values())
    np.testing.assert_allclose(out["wind_speed"], [r.speed for r in ref], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(out["airflow_angle"], [r.angle for r in ref], atol=1e-9)
    np.testing.assert_array_equal(out["status"], [r.status for r in ref])
    np.testing.assert_allclose(out["inflow_velocity_1"], [e.inflow_velocity for e in ests[0]],
                               atol=1e-9)


def test_bad_cells_and_unsorted_time_are_flagged_not_fatal(params, tmp_path, capsys):
    write_log(tmp_path / "log.csv", n=1000)
    lines = (tmp_path / "log.csv").read_text().splitlines()
    cells = lines[600].split(",")
    cells[1] = "oops"
    lines[600] = ",".join(cells)
    lines[700], lines[701] = lines[701], lines[700]  # time goes backwards once
    lines[800] = lines[800].replace(lines[800].split(",")[2], "", 1)  # empty cell
    (tmp_path / "log.csv").write_text("\n".join(lines) + "\n")
    assert main(["--params-file", str(params), "--input", str(tmp_path / "log.csv"),
                 "--output", str(tmp_path / "est.csv")]) == 0
    assert "2 non-numeric cells flagged" in capsys.readouterr().out
    out = read(tmp_path / "est.csv")
    assert out["status_1"][599] == RotorStatus.INVALID_INPUT
    assert out["status_1"][700] == RotorStatus.INVALID_INPUT  # the sample that came late
    assert all(np.all(np.isfinite(v)) for v in out.values())


@pytest.mark.parametrize("content,match", [
    ("time,current_1,omega_1\n0,0.3,261\n", "missing column"),
    ("", "empty file"),
])
def test_bad_files_are_clear_errors(params, tmp_path, capsys, content, match):
    (tmp_path / "log.csv").write_text(content)
    assert main(["--params-file", str(params), "--input", str(tmp_path / "log.csv"),
                 "--output", str(tmp_path / "est.csv")]) == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err


def test_missing_input_and_bad_params_are_clear_errors(params, tmp_path, capsys):
    assert main(["--params-file", str(params), "--input", str(tmp_path / "nope.csv"),
                 "--output", str(tmp_path / "est.csv")]) == 2
    assert "input file not found" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text(PARAMS + "/**/fusion:\n  ros__parameters: {forgetting_factor: 1}\n")
    write_log(tmp_path / "log.csv", n=10)
    assert main(["--params-file", str(bad), "--input", str(tmp_path / "log.csv"),
                 "--output", str(tmp_path / "est.csv")]) == 2
    assert "'forgetting_factor' = 1 has the wrong type" in capsys.readouterr().err
    bad.write_text(PARAMS + "/**/fusion:\n  ros__parameters: {forgeting_factor: 0.99}\n")
    assert main(["--params-file", str(bad), "--input", str(tmp_path / "log.csv"),
                 "--output", str(tmp_path / "est.csv")]) == 2
    assert "unknown parameter 'forgeting_factor'" in capsys.readouterr().err


def test_cq_table_overrides_every_rotor(params, tmp_path):
    write_log(tmp_path / "log.csv", n=1500)
    table = tmp_path / "cq.csv"
    table.write_text("advance_ratio,torque_coefficient\n0.0,0.0140\n0.15,0.0135\n0.3,0.0125\n"
                     "0.45,0.0112\n0.6,0.0095\n0.75,0.0070\n0.9,0.0040\n")
    replay([str(params)], str(tmp_path / "log.csv"), str(tmp_path / "a.csv"))
    replay([str(params)], str(tmp_path / "log.csv"), str(tmp_path / "b.csv"), str(table))
    a, b = read(tmp_path / "a.csv"), read(tmp_path / "b.csv")
    assert np.array_equal(a["counter_torque_1"], b["counter_torque_1"])  # same observer
    assert not np.allclose(a["inflow_velocity_1"], b["inflow_velocity_1"])  # other C_Q


def bag_of(cols, path, namespace="", skip=()):
    """The log's samples as a bag of <rotor>/motor_state (what a recorder writes); the
    samples ``skip`` of rotor2 left out."""
    from wind_vector_estimator.io.bag import MOTOR_STATE, BagWriter, stamp, typestore

    store = typestore()
    make = store.types[MOTOR_STATE]
    with BagWriter(path) as bag:
        for k, t in enumerate(cols["time"]):
            ns = int(round(t * 1e9))
            for i, rotor in ((1, "rotor1"), (2, "rotor2")):
                if i == 2 and k in skip:
                    continue
                bag.write(f"{namespace}/{rotor}/motor_state", MOTOR_STATE, ns, make(
                    header=stamp(store, ns, rotor), sequence=k, current=cols[f"current_{i}"][k],
                    angular_velocity=cols[f"omega_{i}"][k], angle=cols[f"angle_{i}"][k],
                    voltage=0.0))


@pytest.mark.parametrize("suffix", [".mcap", ".db3"])
def test_a_bag_replays_as_its_csv(params, tmp_path, suffix):
    from rosbags.rosbag2 import Reader

    from wind_vector_estimator.core.timebase import seconds_from_ns
    from wind_vector_estimator.io.bag import typestore

    cols = write_log(tmp_path / "raw.csv", n=1500)
    # the CSV's time as the nodes convert the bag's stamps (the simulator writes it so)
    cols["time"] = np.array([seconds_from_ns(k * 1_000_000) for k in range(1500)])
    with (tmp_path / "log.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for row in zip(*cols.values(), strict=True):
            w.writerow([repr(float(x)) for x in row])
    bag_of(cols, tmp_path / f"run{suffix}", namespace="/uav")
    args = ["--params-file", str(params)]
    assert main([*args, "--input", str(tmp_path / "log.csv"), "--output",
                 str(tmp_path / "a.csv")]) == 0
    assert main([*args, "--input", str(tmp_path / f"run{suffix}"), "--namespace", "uav",
                 "--output", str(tmp_path / "b.csv")]) == 0
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()
    # estimates as a bag: the CSV's numbers, the nodes' topics, sequence and frames
    assert main([*args, "--input", str(tmp_path / "log.csv"), "--output",
                 str(tmp_path / f"est{suffix}")]) == 0
    store, out = typestore(), read(tmp_path / "a.csv")
    msgs: dict[str, list] = {}
    with Reader(tmp_path / f"est{suffix}") as reader:
        for conn, t, raw in reader.messages():
            msgs.setdefault(conn.topic, []).append((t, store.deserialize_cdr(raw,
                                                                            conn.msgtype)))
    assert sorted(msgs) == ["/rotor1/airflow", "/rotor2/airflow", "/wind", "/wind/twist"]
    airflow = [m for _, m in msgs["/rotor2/airflow"]]
    assert [m.sequence for m in airflow] == list(range(1500))
    assert [m.inflow_velocity for m in airflow] == out["inflow_velocity_2"].tolist()
    assert {m.header.frame_id for m in airflow} == {"rotor2"}
    wind = msgs["/wind"]
    assert [t for t, _ in wind] == [k * 1_000_000 for k in range(1500)]
    assert [m.speed for _, m in wind] == out["wind_speed"].tolist()
    assert [m.status for _, m in wind] == out["status"].tolist()
    assert [m.velocity_covariance[4] for _, m in wind] == \
        out["velocity_covariance_yy"].tolist()


def test_missing_samples_and_topics_of_a_bag(params, tmp_path, capsys):
    cols = write_log(tmp_path / "log.csv", n=1000)
    bag_of(cols, tmp_path / "run.mcap", skip=(500,))
    args = ["--params-file", str(params), "--output", str(tmp_path / "est.csv")]
    assert main([*args, "--input", str(tmp_path / "run.mcap")]) == 0
    assert "1000 samples -> " in (printed := capsys.readouterr().out)
    assert "1 rotor samples missing (flagged)" in printed
    out = read(tmp_path / "est.csv")
    assert out["status_2"][500] == RotorStatus.INVALID_INPUT
    assert all(np.all(np.isfinite(v)) for v in out.values())
    assert main([*args, "--input", str(tmp_path / "run.mcap"), "--namespace", "uav9"]) == 2
    err = capsys.readouterr().err
    assert "no topic /uav9/rotor1/motor_state" in err and "Traceback" not in err


@pytest.mark.parametrize("suffix", [".arrow", ".feather", ".parquet"])
def test_a_binary_log_gives_the_numbers_of_its_csv_and_binary_output_its_csv(
        params, tmp_path, suffix):
    from wind_vector_estimator.io.tables import read_table, write_table

    cols = write_log(tmp_path / "log.csv", n=2500)
    write_table(tmp_path / f"log{suffix}", list(cols), list(cols.values()))
    assert main(["--params-file", str(params), "--input", str(tmp_path / "log.csv"),
                 "--output", str(tmp_path / "est.csv")]) == 0
    assert main(["--params-file", str(params), "--input", str(tmp_path / f"log{suffix}"),
                 "--output", str(tmp_path / "est_b.csv")]) == 0
    # the same text: the same numbers to the bit
    assert (tmp_path / "est_b.csv").read_bytes() == (tmp_path / "est.csv").read_bytes()
    assert main(["--params-file", str(params), "--input", str(tmp_path / f"log{suffix}"),
                 "--output", str(tmp_path / f"est{suffix}")]) == 0
    text, binary = read_table(tmp_path / "est.csv"), read_table(tmp_path / f"est{suffix}")
    assert list(binary) == list(text)
    for k in text:
        assert np.array_equal(binary[k].view(np.int64), text[k].view(np.int64)), k


VEHICLE = """\
/**:
  ros__parameters:
    drag_areas: [0.02, 0.03, 0.05]
    rotor1: {position: [0.2, 0.05, 0.0], spin: 1}
    rotor2: {position: [-0.2, 0.05, 0.0], spin: -1}
"""


@pytest.mark.parametrize("suffix", [".csv", ".arrow", ".parquet"])
def test_any_chunk_size_gives_the_numbers_of_one_chunk(params, tmp_path, suffix):
    """The log estimated and written in chunks (the estimators' states carried from one
    to the next, the next chunk's rotors on threads while one is fused): every column bit
    for bit that of the whole log at once, the wrench and wind force too, across a
    restart and with bad cells."""
    from wind_vector_estimator.cli.replay import CHUNK_ROWS
    from wind_vector_estimator.io.tables import read_table, write_table

    cols = write_log(tmp_path / "log.csv", n=2300, restart_at=1500)
    cols["current_2"][700:705] = np.nan
    write_table(tmp_path / f"log{suffix}", list(cols), list(cols.values()))
    (tmp_path / "vehicle.yaml").write_text(VEHICLE)
    files = [str(params), str(tmp_path / "vehicle.yaml")]
    log = str(tmp_path / f"log{suffix}")
    outputs = {}
    for rows in (2300, 1, 7, 1000, CHUNK_ROWS):
        summary = replay(files, log, str(tmp_path / f"est{rows}{suffix}"), chunk_rows=rows)
        assert summary["rows"] == 2300
        outputs[rows] = read_table(tmp_path / f"est{rows}{suffix}")
    whole = outputs[2300]
    assert {"propulsion_force_x", "wind_force_covariance_zz", "thrust_2"} <= set(whole)
    assert (whole["status"] == 0).sum() > 1000
    assert (whole["status_2"][700:705] == RotorStatus.INVALID_INPUT).all()
    for rows, out in outputs.items():
        assert list(out) == list(whole), rows
        for k in whole:
            if k.startswith("propulsion_") and k != "propulsion_status":
                # the wrench's matrix product (BLAS) sums in an order that depends on the
                # rows per call: the last bit may differ
                assert np.allclose(out[k], whole[k], rtol=4e-16, atol=0.0), (rows, k)
                continue
            assert np.array_equal(out[k].view(np.int64), whole[k].view(np.int64)), (rows, k)


def test_the_stored_propeller_fits_give_the_numbers_of_fresh_fits(params, tmp_path,
                                                                  monkeypatch):
    """The C_Q fits from the cache (core.propeller.fit_cache): the same bytes out as
    without a cache, the first run storing them and the second reading them."""
    from wind_vector_estimator.config import build
    from wind_vector_estimator.core.propeller import smoothing

    write_log(tmp_path / "log.csv", n=400)
    cache = tmp_path / "cache"
    outs = []
    for run, where in enumerate(("off", str(cache), str(cache))):  # fresh, stored, read
        monkeypatch.setenv("WINDVEC_CACHE_DIR", where)
        monkeypatch.setattr(build, "_TABLE_CACHE", {})  # the maps of this process
        if run == 2:
            monkeypatch.setattr(smoothing, "fit_curve", None)  # no fit: read back
        replay([str(params)], str(tmp_path / "log.csv"), str(tmp_path / f"est{run}.csv"))
        outs.append((tmp_path / f"est{run}.csv").read_bytes())
    assert outs[0] == outs[1] == outs[2]
    assert len(list((cache / "curve-fits").glob("*.npz"))) == 1


def test_the_executable_ends_with_mains_exit_code_and_a_complete_output(params, tmp_path):
    """entry() (the wind_replay executable) skips the interpreter's teardown: the exit
    code is main's, the output file complete, the messages printed."""
    import subprocess
    import sys

    from wind_vector_estimator.io.tables import read_table

    write_log(tmp_path / "log.csv", n=500)
    run = [sys.executable, "-c", "from wind_vector_estimator.cli.replay import entry; entry()",
           "--params-file", str(params), "--input"]
    ok = subprocess.run([*run, str(tmp_path / "log.csv"), "--output", str(tmp_path / "e.arrow")],
                        capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0, ok.stderr
    assert "500 samples" in ok.stdout
    assert len(read_table(tmp_path / "e.arrow")["time"]) == 500
    bad = subprocess.run([*run, str(tmp_path / "none.csv"), "--output", str(tmp_path / "f.csv")],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "input file not found" in bad.stderr
