import csv
import math
from pathlib import Path

import numpy as np
import pytest

from wind_vector_estimator.config.schema import fusion_setup, load_params_file, rotor_setup
from wind_vector_estimator.cli.replay import main, replay
from wind_vector_estimator.core.rotor.estimator import RotorEstimator
from wind_vector_estimator.core.status import RotorStatus
from wind_vector_estimator.core.fusion.pipeline import WindEstimator

PAPER = Path(__file__).resolve().parents[3] / "config" / "paper.yaml"
PARAMS = PAPER.read_text()


@pytest.fixture
def params(tmp_path):
    path = tmp_path / "params.yaml"
    path.write_text(PARAMS)
    return path


def write_log(path, n=3000, seed=0, angle=True):
    """A plausible motor log: 2500 rpm, currents for inflows of ~4 and ~4.8 m/s."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 1e-3
    omega = 2 * math.pi * 2500 / 60
    cols = {"time": t}
    for i, current in ((1, 0.33), (2, 0.31)):
        cols[f"current_{i}"] = current + rng.normal(0, 0.005, n)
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


def test_output_equals_the_per_sample_core(params, tmp_path):
    cols = write_log(tmp_path / "log.csv")
    assert main(["--params-file", str(params), "--input", str(tmp_path / "log.csv"),
                 "--output", str(tmp_path / "est.csv")]) == 0
    out = read(tmp_path / "est.csv")
    assert list(out)[:8] == ["time", "counter_torque_1", "inflow_velocity_1", "status_1",
                             "counter_torque_2", "inflow_velocity_2", "status_2", "wind_speed"]
    ests = []
    for name, i in (("rotor1", 1), ("rotor2", 2)):
        s = rotor_setup(load_params_file(params, f"/{name}/observer"), name)
        e = RotorEstimator(s.observer, s.inflow, s.limits)
        ests.append([e.process(*x) for x in zip(cols["time"], cols[f"current_{i}"],
                                                cols[f"omega_{i}"], cols[f"angle_{i}"],
                                                strict=True)])
    wind = WindEstimator(fusion_setup(load_params_file(params, "/fusion")))
    ref = [wind.update(a, b) for a, b in zip(*ests, strict=True)]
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


def test_cq_table_overrides_every_rotor(params, tmp_path):
    write_log(tmp_path / "log.csv", n=1500)
    table = tmp_path / "cq.csv"
    table.write_text("advance_ratio,torque_coefficient\n0.0,0.0140\n0.3,0.0125\n"
                     "0.6,0.0095\n0.9,0.0040\n")
    replay([str(params)], str(tmp_path / "log.csv"), str(tmp_path / "a.csv"))
    replay([str(params)], str(tmp_path / "log.csv"), str(tmp_path / "b.csv"), str(table))
    a, b = read(tmp_path / "a.csv"), read(tmp_path / "b.csv")
    assert np.array_equal(a["counter_torque_1"], b["counter_torque_1"])  # same observer
    assert not np.allclose(a["inflow_velocity_1"], b["inflow_velocity_1"])  # other C_Q
