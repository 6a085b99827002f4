"""wind_observability: the map, one operating point, a scenario's point, bad arguments."""

import math

import numpy as np
import pytest

from wind_vector_estimator.cli.observability import (
    load_vehicle,
    main,
    scenario_prediction,
    survey,
)
from wind_vector_estimator.core.fusion.observability import fibonacci_directions, summarise
from wind_vector_estimator.core.status import RotorStatus, WindStatus
from wind_vector_estimator.testing.rigs import PAPER_PARAMS

ROTOR = """\
      inertia: 7.2e-5
      viscous_friction: 6.0e-6
      coulomb_friction: 1.5e-3
      torque_constant: 30.2e-3
      diameter: 0.2
      torque_coefficient_table: "package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv"
      encoder_counts_per_revolution: 4096
      current_noise_std: 0.005
"""


def orthogonal_params(directory, sim=""):
    """Three rotors on the body axes x, y, z and a scenario block."""
    text = ["/**:", "  ros__parameters:", "    sample_period: 0.001",
            '    rotor_names: ["rx", "ry", "rz"]']
    for name, axis in (("rx", "[1.0, 0.0, 0.0]"), ("ry", "[0.0, 1.0, 0.0]"),
                       ("rz", "[0.0, 0.0, 1.0]")):
        text += [f"    {name}:", f"      axis: {axis}", ROTOR.rstrip("\n")]
    path = directory / "orthogonal.yaml"
    path.write_text("\n".join(text) + "\n" + sim)
    return path


SCENARIO = """\
/**/propeller_sim:
  ros__parameters:
    duration: 6.0
    wind:
      speed: {times: [0.0, 1.0, 3.0], values: [0.0, 6.0, 12.0], interpolation: "linear"}
      angle: {times: [0.0], values: [0.7853981633974483]}
      elevation: {times: [0.0], values: [0.6154797086703874]}
    speed_command: {times: [0.0], values: [3000.0]}
    rz:
      speed_command: {times: [0.0, 2.0], values: [2500.0, 3500.0]}
"""


@pytest.fixture
def paper(paper_params):
    return str(paper_params)


def test_the_map_prints_tables_and_writes_the_figures(paper, tmp_path, capsys):
    out = tmp_path / "map"
    assert main(["--params-file", paper, "--speeds", "5,8", "--rpm", "1500,2500",
                 "--directions", "300", "--horizontal", "72", "--resolution", "10",
                 "--output-dir", str(out)]) == 0
    text = capsys.readouterr().out
    assert "| 5 | 1500 |" in text and "| 8 | 2500 |" in text
    assert "## Best rotor speed per wind speed" in text
    assert "spanning rank 2" in text  # two rotors: the plane of their axes
    assert (out / "observability.md").read_text().startswith("# Observability map: paper")
    for name in ("status.png", "two_sigma.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_map_cells_are_the_summaries_of_the_prediction(paper):
    vehicle = load_vehicle([paper])
    cells = survey(vehicle.model, [5.0], [np.array(2000.0)], sphere=400, horizontal=36)
    p = vehicle.model.predict_vector(5.0 * fibonacci_directions(400), 2000.0)
    assert cells[0].sphere == summarise(p)
    # the stand sees air from the front in the plane of its rotors, not from behind
    assert 0.02 < cells[0].horizontal.full < 0.5 and cells[0].horizontal.none > 0.3


def test_one_point_shows_each_rotor_and_the_fused_status(paper, capsys):
    # The paper's Fig. 7 after 6 s: 5 m/s at 15 deg, 2500 rpm (J = 0.46 and 0.59)
    assert main(["--params-file", paper, "--point", "5,15,0,2500"]) == 0
    text = capsys.readouterr().out
    assert "| rotor1 | 2500 | 3.794 | 0.455 | OK |" in text
    assert "| rotor2 | 2500 | 4.914 | 0.590 | OK |" in text
    assert "Status **OK**" in text and "1e+06" in text  # the plane's normal: unobserved
    assert main(["--params-file", paper, "--rpm", "2500", "--point", "5,-150,0"]) == 0
    assert "REVERSE_FLOW" in capsys.readouterr().out  # from behind


def test_a_partial_point_says_what_is_missing(tmp_path, capsys):
    # x and y measure (J = 0.57), z sees V_p = 0 where C_Q is flat at 6000 rpm
    params = str(orthogonal_params(tmp_path))
    assert main(["--params-file", params, "--point", "16,45,0,6000"]) == 0
    text = capsys.readouterr().out
    assert "| rz | 6000 | 0.000 | 0.000 | SATURATED |" in text
    assert "Status **PARTIAL**" in text and "span 2 of the 3" in text
    assert "the speed, which hangs on them, is reported as unobserved" in text


def test_a_scenario_point_is_the_simulator_block_at_that_time(tmp_path, capsys):
    params = str(orthogonal_params(tmp_path, SCENARIO))
    vehicle, point, p = scenario_prediction([params], 2.0)
    assert point.speed == pytest.approx(9.0)  # the linear ramp halfway
    assert math.degrees(point.azimuth) == pytest.approx(45.0)
    assert point.rpm == (3000.0, 3000.0, 3500.0)  # rz has its own schedule
    want = vehicle.model.predict(9.0, point.azimuth, point.elevation,
                                 np.array([3000.0, 3000.0, 3500.0]))
    for got, expected in zip(p, want, strict=True):
        np.testing.assert_array_equal(got, expected)
    # air from (1, 1, 1)/sqrt 3: V_p = 5.2 m/s on each, J = 0.52 / 0.45: all measure
    assert list(p.rotor_status[0]) == [RotorStatus.OK] * 3
    assert p.status[0] == WindStatus.OK
    np.testing.assert_allclose(p.velocity[0], -9.0 / math.sqrt(3.0) * np.ones(3), rtol=1e-9)
    # the plant: the table as measured (the simulator's default), not the smoothed one
    assert vehicle.model.plant_maps[0].smoothing == "none"
    assert vehicle.model.inflows[0].torque_coefficient.smoothing == "monotone"
    assert main(["--params-file", params, "--at", "0.5"]) == 0
    assert "at 3 m/s" in capsys.readouterr().out


def test_the_paper_scenario_point_uses_the_common_speed_command(paper):
    _, point, p = scenario_prediction([paper], 7.0)
    assert point.speed == 5.0 and point.elevation == 0.0
    assert math.degrees(point.azimuth) == pytest.approx(15.0)
    assert point.rpm == (2500.0, 2500.0)
    assert p.status[0] == WindStatus.OK
    assert 0.0 < p.vector_two_sigma[0] < 0.5


@pytest.mark.parametrize("args,message", [
    (["--speeds", "a,b"], "--speeds"),
    (["--speeds", "-1"], "--speeds"),
    (["--rpm", "1500/2500/3000"], "one per fused rotor (2)"),
    (["--rpm", "0"], "--rpm"),
    (["--point", "5,0"], "V,AZ_DEG,EL_DEG"),
    (["--point", "5,0,100,2500"], "elevation"),
    (["--point", "5,0,0,2500,2500,2500"], "one rotor speed or 2"),
    (["--point", "5,0,0"], "--rpm setting"),
    (["--point", "5,0,0,2500", "--at", "1"], "not both"),
    (["--resolution", "0"], "--resolution"),
    (["--at", "nan"], "--at"),
])
def test_bad_arguments_are_errors_with_exit_code_2(paper, args, message, capsys):
    assert main(["--params-file", paper, *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wind_observability: error:") and message in err


def test_bad_files_are_errors_with_exit_code_2(tmp_path, capsys):
    assert main(["--params-file", str(tmp_path / "missing.yaml")]) == 2
    assert "not found" in capsys.readouterr().err
    bad = tmp_path / "bad.yaml"
    bad.write_text(PAPER_PARAMS.replace("dead_zone: 0.5", "dead_zon: 0.5"))
    assert main(["--params-file", str(bad)]) == 2
    assert "did you mean 'dead_zone'" in capsys.readouterr().err
    broken = orthogonal_params(tmp_path, SCENARIO.replace("[0.0, 1.0, 3.0]", "[0.0, 3.0, 1.0]"))
    assert main(["--params-file", str(broken), "--at", "1.0"]) == 2
    assert "strictly increasing" in capsys.readouterr().err
