import math

import pytest
import yaml

from wind_vector_estimator.config.build import pipeline_config, rotor_setup
from wind_vector_estimator.config.loading import load_params_file
from wind_vector_estimator.config.schema import RIG, with_defaults
from wind_vector_estimator.core.fusion.vector import VectorConfig
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.testing.rigs import PAPER_PARAMS

PAPER = PAPER_PARAMS + """
/**/observer:
  ros__parameters: {poles: [12.0, 105.0]}
/rotor2/observer:
  ros__parameters: {poles: [20.0, 100.0]}
fusion:
  ros__parameters: {dead_zone: 0.7}
"""


@pytest.fixture
def paper(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(PAPER)
    return path


def test_resolution_follows_rcl_wildcards_and_order(paper, tmp_path):
    r1 = load_params_file(paper, "/rotor1/observer")
    r2 = load_params_file(paper, "/rotor2/observer")
    f = load_params_file(paper, "/fusion")
    assert r1["poles"] == [12.0, 105.0] and r2["poles"] == [20.0, 100.0]
    assert r1["rotor2.inertia"] == 1.0e-4 and "poles" not in f
    assert f["dead_zone"] == 0.7 and "dead_zone" not in r1
    later = tmp_path / "later.yaml"
    later.write_text(yaml.safe_dump({"/**": {"ros__parameters": {"rotor2": {"inertia": 2e-4}}}}))
    assert load_params_file([paper, later], "/fusion")["rotor2.inertia"] == 2e-4
    assert load_params_file(paper, "/ns/rotor1/observer")["poles"] == [12.0, 105.0]


def test_paper_configuration_builds(paper):
    setup = rotor_setup(load_params_file(paper, "/rotor2/observer"), "rotor2")
    assert setup.measurement == "auto" and set(setup.models) == {"angle", "speed"}
    speed, inflow = setup.models["speed"]
    assert speed.poles == (20.0, 100.0) and setup.models["angle"][0].poles == (8.0, 80.0,
                                                                             300.0)
    assert speed.motor.inertia == 1.0e-4
    assert inflow.torque_coefficient.speed_dependent
    assert speed.encoder_counts == 4096 and speed.measurement_noise_std == 0.0
    # the C_Q model's standard deviation defaults to the scatter measured in the table
    assert inflow.torque_coefficient_std == inflow.torque_coefficient.scatter > 0
    values = load_params_file(paper, "/fusion")
    fusion = pipeline_config(values)
    assert isinstance(fusion.method, VectorConfig) and fusion.rotors == ("rotor1", "rotor2")
    assert fusion.method.dead_zone == 0.7 and fusion.method.forgetting_factor == 0.995
    paper_rls = pipeline_config({**values, "method": "paper_rls"}).method
    assert paper_rls.geometry.sigma == pytest.approx(math.radians(51.3))
    # no 'rotors': all of rotor_names, in their order
    assert pipeline_config({**values, "rotors": []}).rotors == ("rotor1", "rotor2")


def test_a_rotor_without_its_physical_description_is_refused(tmp_path, paper):
    only_axis = tmp_path / "front.yaml"
    only_axis.write_text(yaml.safe_dump({"/**": {"ros__parameters": {
        "rotor_names": ["front"], "front": {"axis": [1.0, 0.0, 0.0]}}}}))
    with pytest.raises(ConfigError, match=r"parameter 'front.inertia' is missing \(required, "
                                          r"no default\): J_w, propeller \+ rotor inertia"):
        rotor_setup(load_params_file(only_axis, "/front/observer"), "front")
    with pytest.raises(ConfigError, match=r"'rotor3.axis' is missing"):
        pipeline_config({**load_params_file(paper, "/fusion"),
                      "rotor_names": ["rotor1", "rotor2", "rotor3"],
                      "rotors": ["rotor1", "rotor3"]})


@pytest.mark.parametrize("name,value,match", [
    ("sample_period", 1, r"'sample_period' = 1 has the wrong type: expected double"),
    ("air_density", -1.0, r"'air_density' = -1.0: air density rho .* in \(0, 10\]"),
    ("rotor_names", "rotor1", r"'rotor_names' = 'rotor1' has the wrong type"),
])
def test_rig_values_are_checked_by_name(name, value, match):
    with pytest.raises(ConfigError, match=match):
        with_defaults(RIG, {name: value})


def test_rotor_and_observer_errors_name_the_parameter(paper):
    values = load_params_file(paper, "/rotor1/observer")
    with pytest.raises(ConfigError, match=r"parameter 'rotor1.inertia' = 0.0"):
        rotor_setup({**values, "rotor1.inertia": 0.0}, "rotor1")
    with pytest.raises(ConfigError, match=r"parameter 'angle_poles' = \[12.0, 105.0\]: "
                                          r"measurement 'angle' needs 3 poles"):
        rotor_setup({**values, "angle_poles": [12.0, 105.0]}, "rotor1")
    with pytest.raises(ConfigError, match=r"'rotor1.torque_coefficient_table' = '/nope.csv': "
                                          r"file not found"):
        rotor_setup({**values, "rotor1.torque_coefficient_table": "/nope.csv"}, "rotor1")
    with pytest.raises(ConfigError, match=r"rotor 'rotor3' is not in parameter 'rotor_names'"):
        rotor_setup(values, "rotor3")


def test_a_bad_table_file_is_refused_with_its_reason(paper, tmp_path):
    bad = tmp_path / "cq.csv"
    bad.write_text("advance_ratio,torque_coefficient\n0.0,0.010\n0.5,0.011\n")
    values = {**load_params_file(paper, "/rotor1/observer"),
              "rotor1.torque_coefficient_table": str(bad)}
    with pytest.raises(ConfigError, match=r"has 2 points: a measured curve needs 6 .* set "
                                          r"torque_coefficient_smoothing: none"):
        rotor_setup(values, "rotor1")
    with pytest.raises(ConfigError, match=r"no invertible branch"):
        rotor_setup({**values, "rotor1.torque_coefficient_smoothing": "none"}, "rotor1")
    bad.write_text("advance_ratio,torque_coefficient\n" + "".join(
        f"{0.1 * k:.1f},{0.010 + 0.001 * k:.3f}\n" for k in range(8)))
    with pytest.raises(ConfigError, match=r"never decreases: no invertible branch"):
        rotor_setup(values, "rotor1")


def test_fusion_errors(paper):
    values = load_params_file(paper, "/fusion")
    with pytest.raises(ConfigError, match=r"'rotors' = \['rotor1'\]: the two-rotor fusion"):
        pipeline_config({**values, "rotors": ["rotor1"], "method": "paper_rls"})
    assert pipeline_config({**values, "rotors": ["rotor1"]}).rotors == ("rotor1",)
    with pytest.raises(ConfigError, match=r"'rotors' = \['rotor1', 'rotor1'\]: a rotor is "
                                          r"fused once"):
        pipeline_config({**values, "rotors": ["rotor1", "rotor1"]})
    with pytest.raises(ConfigError, match=r"parameter 'rotor_sensitivity_gains' = \[1.0\]: "
                                          r"give one value per fused rotor"):
        pipeline_config({**values, "rotor_sensitivity_gains": [1.0]})
    with pytest.raises(ConfigError, match=r"parameter 'rotor_sensitivity_phases\[1\]' = 3: "
                                          r"allowed range \[-1.5708, 1.5708\]"):
        pipeline_config({**values, "rotor_sensitivity_phases": [0.0, 3.0]})
    with pytest.raises(ConfigError, match=r"'rotors': 'rotor9' is not in 'rotor_names'"):
        pipeline_config({**values, "rotors": ["rotor1", "rotor9"]})
    with pytest.raises(ConfigError, match=r"the axes of rotor1 .* and rotor2 .* enclose 0.00 deg"):
        pipeline_config({**values, "rotor2.axis": values["rotor1.axis"], "method": "paper_rls"})


def test_axis_errors_name_the_rotor(paper):
    """Defect: errors about axes named rotors[1].axis instead of rotor2.axis."""
    values = load_params_file(paper, "/fusion")
    with pytest.raises(ConfigError, match=r"parameter 'rotor2.axis' = \[0.0, 0.0, 0.0\]: must be "
                                          r"a non-zero vector"):
        pipeline_config({**values, "rotor2.axis": [0.0, 0.0, 0.0]})
    with pytest.raises(ConfigError, match=r"parameter 'rotor1.axis' = \[1.0, 0.0\]: must have 3"):
        rotor_setup({**load_params_file(paper, "/rotor1/observer"), "rotor1.axis": [1.0, 0.0]},
                    "rotor1")


def test_restart_jump_is_one_rig_parameter_for_observers_and_fusion(paper, tmp_path):
    """Defect: restart_jump was documented under /**/observer, but the fusion read its own
    copy (and replay ignored it)."""
    more = tmp_path / "more.yaml"
    more.write_text(yaml.safe_dump({"/**": {"ros__parameters": {"restart_jump": 2.0}}}))
    rotor = rotor_setup(load_params_file([paper, more], "/rotor1/observer"), "rotor1")
    fusion = pipeline_config(load_params_file([paper, more], "/fusion"))
    assert rotor.limits.restart_jump == fusion.restart_jump == 2.0


def test_the_torque_input_builds_the_drive_and_its_errors_name_the_parameter(paper):
    values = load_params_file(paper, "/rotor1/observer")
    assert rotor_setup(values, "rotor1").observer.drive.torque_input == "current"
    esc = {**values, "rotor1.torque_input": "electrical_power", "rotor1.efficiency": 0.9,
           "rotor1.winding_resistance": 0.2}
    setup = rotor_setup(esc, "rotor1")
    for observer, _ in setup.models.values():  # auto: both measurements, one drive
        assert (observer.drive.torque_input, observer.drive.efficiency,
                observer.drive.winding_resistance) == ("electrical_power", 0.9, 0.2)
    assert setup.estimator().needs_voltage
    with pytest.raises(ConfigError, match=r"parameter 'rotor1.efficiency' = 1.5: .*\(0, 1\]"):
        rotor_setup({**esc, "rotor1.efficiency": 1.5}, "rotor1")
    with pytest.raises(ConfigError, match=r"'rotor1.torque_input' = 'power': must be one of "
                                          r"current, electrical_power"):
        rotor_setup({**esc, "rotor1.torque_input": "power"}, "rotor1")
