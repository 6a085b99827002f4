"""wind_calibrate and wind_replay with config/tudelft.yaml on an excerpt of the real TU
Delft wind-tunnel log (read from ../shared/data at test time, never copied): the 15
and 18.02 m/s blocks' powered steps below 10 000 rpm (docs/validation.md has the whole
log, cross-validated)."""

import math
from pathlib import Path

import numpy as np
import pytest

from wind_vector_estimator.cli.calibrate import main
from wind_vector_estimator.cli.replay import replay
from wind_vector_estimator.config.loading import load_params_file
from wind_vector_estimator.io.motor_log import read_motor_log
from wind_vector_estimator.io.tables import read_table
from wind_vector_estimator.testing.shared import shared_data

ROOT = Path(__file__).resolve().parents[1]
DATA = shared_data(ROOT, "tudelft", "wind_tunnel.csv.gz")
RIG = ROOT / "config" / "tudelft.yaml"
WINDOWS = ((903.0, 935.0), (1138.0, 1170.0))  # 15 m/s and 18.02 m/s, steps 4-6 each


@pytest.fixture(scope="module")
def excerpt(tmp_path_factory):
    cols, _ = read_motor_log(DATA, 1, False, [1], need_extra=["airspeed"])
    keep = np.zeros(len(cols["time"]), bool)
    for a, b in WINDOWS:
        keep |= (cols["time"] >= a) & (cols["time"] < b)
    names = ["time", "current_1", "voltage_1", "omega_1", "airspeed"]
    path = tmp_path_factory.mktemp("tudelft") / "excerpt.csv"
    np.savetxt(path, np.column_stack([cols[n][keep] for n in names]), delimiter=",",
               header=",".join(names), comments="", fmt="%.6f")
    return path, {n: cols[n][keep] for n in names}


def test_the_real_log_calibrates_and_the_overlay_estimates_the_airspeed(excerpt, tmp_path,
                                                                        capsys):
    path, cols = excerpt
    out = tmp_path / "cal"
    assert main(["--params-file", str(RIG), "--input", str(path), "--output-dir",
                 str(out)]) == 0
    assert "6 of 6 steady segments used" in capsys.readouterr().out
    values = load_params_file([RIG, out / "calibrated.yaml"], "/rotor1/observer")
    # four spin-up steps; the whole log's seven give 2.19e-5 (docs/validation.md)
    assert 1.8e-5 < values["rotor1.inertia"] < 2.6e-5
    table = read_table(out / "torque_coefficient.csv")
    J = table["advance_ratio"]
    assert J[0] == pytest.approx(0.479 - 0.1, abs=0.01) and J[-1] == pytest.approx(
        0.727 + 0.1, abs=0.01)
    est = tmp_path / "est.csv"
    replay([str(RIG), str(out / "calibrated.yaml")], str(path), str(est))
    e = read_table(est)
    steady = np.zeros(len(e["time"]), bool)
    for a, b in WINDOWS:  # the plateaus, from 1.5 s after each step
        for start in np.arange(a + 1.5, b, 10.0):
            steady |= (e["time"] >= start) & (e["time"] < start + 8.0)
    err = (e["inflow_velocity_1"] - cols["airspeed"])[steady]
    # in-sample on two speeds: the per-step C_Q offsets of this log cost ~0.5 m/s
    assert math.sqrt(np.mean(err ** 2)) < 0.8 and abs(np.mean(err)) < 0.2
    assert np.mean(e["status_1"][steady] == 0) > 0.95
