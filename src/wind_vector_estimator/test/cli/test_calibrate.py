"""wind_calibrate on a synthetic wind-tunnel log (testing.tunnel: an ESC-driven DC motor
and a propeller of known C_Q), then wind_replay with the overlay it writes."""

import math
import re

import numpy as np
import pytest

from wind_vector_estimator.cli.calibrate import calibrate, main
from wind_vector_estimator.cli.replay import replay
from wind_vector_estimator.config.loading import load_params_file
from wind_vector_estimator.core.calibration.segments import segment_mask
from wind_vector_estimator.io.tables import read_table
from wind_vector_estimator.testing.tunnel import TunnelRig, tunnel_log, tunnel_params, write_log

RIG = TunnelRig()
DUTIES = (0.5, 0.65, 0.8, 0.95)


@pytest.fixture(scope="module")
def tunnel(tmp_path_factory):
    root = tmp_path_factory.mktemp("tunnel")
    columns = tunnel_log(RIG, duties=DUTIES, step_time=3.0)
    log = write_log(root / "log.csv", columns)
    params = tunnel_params(root / "rig.yaml", RIG)
    out = root / "cal"
    cal = calibrate([str(params)], str(log), str(out))
    return cal, columns, log, params, out


def test_calibration_recovers_the_propeller_and_the_inertia(tunnel):
    cal, columns, log, params, out = tunnel
    for name in ("torque_coefficient.csv", "calibrated.yaml", "report.md",
                 "torque_coefficient.png", "residuals.png"):
        assert (out / name).stat().st_size > 0, name
    table = read_table(out / "torque_coefficient.csv")
    values = load_params_file([params, out / "calibrated.yaml"], "/rotor1/observer")
    assert values["rotor1.torque_coefficient_table"] == str((out / "torque_coefficient.csv")
                                                            .resolve())
    assert values["rotor1.inertia"] == pytest.approx(RIG.inertia, rel=0.06)  # was 3e-5
    assert 0.0 < values["torque_coefficient_std"] < 2e-4
    # the data's J range, with 0.1 of extrapolation either side
    J, cq = table["advance_ratio"], table["torque_coefficient"]
    lo, hi = cal.fit.advance_ratio_range
    used = [s for s in cal.segments if s.used]
    assert len(used) == 12 and lo == pytest.approx(min(s.advance_ratio for s in used), 0.01)
    assert J[0] == pytest.approx(lo - 0.1) and J[-1] == pytest.approx(hi + 0.1)
    inside = (J >= lo) & (J <= hi)
    assert np.max(np.abs(cq[inside] / RIG.torque_coefficient(J[inside]) - 1.0)) < 5e-3
    report = (out / "report.md").read_text()
    assert "## Residuals per operating point" in report and "no: " not in report


def test_the_overlay_makes_wind_replay_estimate_the_tunnel_airspeed(tunnel, tmp_path):
    """The Done-when log: time, current_1, voltage_1, omega_1 at 500 Hz."""
    cal, columns, log, params, out = tunnel
    plain = write_log(tmp_path / "plain.csv", columns, drop=("airspeed",))
    assert plain.read_text().splitlines()[0] == "time,current_1,voltage_1,omega_1"
    est = tmp_path / "est.csv"
    replay([str(params), str(out / "calibrated.yaml")], str(plain), str(est))
    e = read_table(est)
    assert {"inflow_velocity_1", "status_1"} <= set(e)
    steady = segment_mask(cal.segments, len(e["time"]))
    err = (e["inflow_velocity_1"] - columns["airspeed"])[steady]
    assert math.sqrt(np.mean(err ** 2)) < 0.3 and abs(np.mean(err)) < 0.1
    assert np.all(e["status_1"][steady] == 0)
    # one rotor: the fusion gives the axial airspeed, OK, and no angle (variance 1e6)
    late = steady & (np.arange(len(steady)) % 1500 > 1000)  # the RLS settled
    assert np.all(e["status"][late] == 0) and np.all(e["rotors_used"][late] == 1)
    assert np.allclose(e["wind_speed"][late], columns["airspeed"][late], atol=0.4)
    assert np.all(e["airflow_angle_variance"][steady] == 1e6)
    assert np.all(e["airflow_angle"][steady] == 0.0)
    assert np.all(e["azimuth_variance"][late] > 1e3) and np.all(e["velocity_y"] == 0.0)


def test_without_the_overlay_the_placeholder_table_is_far_off(tunnel, tmp_path):
    _, columns, log, params, out = tunnel
    est = tmp_path / "est.csv"
    replay([str(params)], str(log), str(est))
    V = read_table(est)["inflow_velocity_1"][-500:]
    assert abs(np.mean(V) - columns["airspeed"][-1]) > 1.0


@pytest.mark.parametrize("case,match", [
    ("no airspeed", r"missing column\(s\) airspeed"),
    ("no voltage", r"missing column\(s\) voltage_1"),
    ("one airspeed", r"one airspeed only \(15 m/s\)"),
    ("no steady segment", r"no steady segment passes the selection \(\d+ steady segments "
                          r"found, refused for power: \d+\)"),
])
def test_logs_it_cannot_calibrate_from_are_refused(tunnel, tmp_path, capsys, case, match):
    _, columns, log, params, out = tunnel
    if case == "no airspeed":
        log = write_log(tmp_path / "log.csv", columns, drop=("airspeed",))
    elif case == "no voltage":
        log = write_log(tmp_path / "log.csv", columns, drop=("voltage_1",))
    elif case == "one airspeed":
        one = {k: v[np.isclose(columns["airspeed"], 15.0)] for k, v in columns.items()}
        log = write_log(tmp_path / "log.csv", one)
    else:
        params = tunnel_params(tmp_path / "rig.yaml", RIG, extra="""\
/**/wind_calibrate:
  ros__parameters:
    min_shaft_power: 5000.0
""")
    code = main(["--params-file", str(params), "--input", str(log), "--output-dir",
                 str(tmp_path / "cal")])
    err = capsys.readouterr().err
    assert not (tmp_path / "cal" / "calibrated.yaml").exists()
    assert code == 2 and err.startswith("wind_calibrate: error: ")
    assert re.search(match, err), err


def test_an_unknown_calibration_setting_is_refused_by_name(tunnel, tmp_path, capsys):
    _, columns, log, params, out = tunnel
    params = tunnel_params(tmp_path / "rig.yaml", RIG, extra="""\
/**/wind_calibrate:
  ros__parameters:
    min_shaft_powr: 5.0
""")
    assert main(["--params-file", str(params), "--input", str(log), "--output-dir",
                 str(tmp_path / "cal")]) == 2
    assert "unknown parameter 'min_shaft_powr'" in capsys.readouterr().err


def test_oblique_flow_calibrates_the_angular_sensitivity(tmp_path, capsys):
    """Axial runs at two speeds give C_Q; runs at 20 and 35 deg give w of eq. 18."""
    rig = TunnelRig(sensitivity_gain=1.15)
    columns = tunnel_log(rig, airspeeds=(10.0, 16.0, 16.0, 16.0),
                         angles=(0.0, 0.0, math.radians(20), math.radians(35)),
                         duties=(0.65, 0.8, 0.95), step_time=3.0)
    log = write_log(tmp_path / "log.csv", columns)
    params = tunnel_params(tmp_path / "rig.yaml", rig)
    assert main(["--params-file", str(params), "--input", str(log), "--output-dir",
                 str(tmp_path / "cal")]) == 0
    assert "12 of 12 steady segments used" in capsys.readouterr().out
    values = load_params_file([params, tmp_path / "cal" / "calibrated.yaml"], "/fusion")
    assert values["sensitivity_gain"] == pytest.approx(1.15, abs=0.05)
    assert abs(values["sensitivity_phase"]) < 0.05
