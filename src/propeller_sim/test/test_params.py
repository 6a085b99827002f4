"""The simulator's parameters: per-rotor speed schedules, and the stack's key check."""

import math

import pytest

from propeller_sim.params import SIM_ROTOR, sim_config, sim_parameters
from propeller_sim.simulator import Simulator
from wind_vector_estimator.config.loading import check_keys, read_params_files
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.ros.runtime.components import stack_nodes


def rpm(sample, i):
    return sample.rotors[i].true_angular_velocity * 60 / (2 * math.pi)


def test_a_rotor_with_its_own_schedule_follows_it_the_others_the_common_one(paper_rig):
    cfg, _ = sim_config({**paper_rig, "duration": 1.5, "speed_command.values": [2500.0],
                         "rotor2.speed_command.times": [0.0, 0.5],
                         "rotor2.speed_command.values": [3000.0, 3400.0],
                         "rotor2.speed_command.interpolation": "linear"})
    sc = cfg.scenario
    assert sc.speed_command[0](1.0) == 2500.0
    assert sc.speed_command[1](0.25) == pytest.approx(3200.0) and sc.speed_command[1](1.0) \
        == 3400.0
    samples = Simulator(cfg).run()
    assert rpm(samples[0], 1) == pytest.approx(3000.0, abs=1.0)  # starts at its own speed
    assert rpm(samples[-1], 0) == pytest.approx(2500.0, abs=5.0)
    assert rpm(samples[-1], 1) == pytest.approx(3400.0, abs=5.0)


def test_empty_per_rotor_schedule_is_the_common_one(paper_rig):
    cfg, _ = sim_config(paper_rig)
    assert cfg.scenario.speed_command[0] is cfg.scenario.speed_command[1]
    assert SIM_ROTOR["speed_command.times"].default == []
    assert SIM_ROTOR["speed_command.values"].unit == "rpm"


def test_a_bad_per_rotor_schedule_is_refused_by_name(paper_rig):
    with pytest.raises(ConfigError, match=r"rotor2.speed_command.times \(1\) and "
                                          r"rotor2.speed_command.values \(2\)"):
        sim_config({**paper_rig, "rotor2.speed_command.times": [0.0],
                    "rotor2.speed_command.values": [3000.0, 3100.0]})
    with pytest.raises(ConfigError, match=r"rotor2.speed_command.values \(0\)"):
        sim_config({**paper_rig, "rotor2.speed_command.times": [0.0]})
    with pytest.raises(ConfigError, match=r"parameter 'rotor1.speed_command.interpolation' = "
                                          r"'cubic': must be one of step, linear"):
        sim_config({**paper_rig, "rotor1.speed_command.interpolation": "cubic"})


def test_the_simulator_declares_them_per_rotor():
    specs = sim_parameters(["front", "back"])
    assert {"front.speed_command.times", "back.speed_command.values",
            "back.speed_command.interpolation"} <= set(specs)


def test_the_stacks_key_check_accepts_them_and_refuses_wrong_ones(tmp_path):
    nodes = stack_nodes("", ["rotor1", "rotor2"])
    path = tmp_path / "p.yaml"

    def check(text):
        path.write_text(text)
        check_keys(read_params_files(path), nodes)

    check("/**/propeller_sim:\n  ros__parameters:\n    rotor2:\n      speed_command: "
          "{times: [0.0], values: [3000.0]}\n")
    with pytest.raises(ConfigError, match=r"unknown parameter 'rotor2.speed_comand.times' .*"
                                          r"did you mean 'rotor2.speed_command.times'"):
        check("/**/propeller_sim:\n  ros__parameters:\n    rotor2:\n      speed_comand: "
              "{times: [0.0], values: [3000.0]}\n")
    with pytest.raises(ConfigError, match=r"unknown parameter 'rotor3.speed_command.times'"):
        check("/**/propeller_sim:\n  ros__parameters:\n    rotor3:\n      speed_command: "
              "{times: [0.0], values: [3000.0]}\n")
    with pytest.raises(ConfigError, match=r"unknown parameter 'rotor1.speed_command.times' in "
                                          r"block '/\*\*/observer'"):
        check("/**/observer:\n  ros__parameters:\n    rotor1:\n      speed_command: "
              "{times: [0.0], values: [3000.0]}\n")


def test_the_stack_check_refuses_unknown_truth_angle_rotors(paper_rig):
    from propeller_sim.params import check

    assert check({**paper_rig, "truth_angle_rotors": ["rotor2", "rotor1"]})["samples"] == 10000
    with pytest.raises(ConfigError, match=r"'truth_angle_rotors' = \['rotor1', 'rotor7'\]"):
        check({**paper_rig, "truth_angle_rotors": ["rotor1", "rotor7"]})
