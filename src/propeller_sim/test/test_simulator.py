import math

import numpy as np
import pytest

from propeller_sim.params import sim_config
from propeller_sim.simulator import Simulator
from wind_vector_estimator.core.validation import ConfigError

SIGMA = math.radians(51.3)


@pytest.fixture(scope="module")
def paper_run(paper_rig):
    cfg, _ = sim_config(paper_rig)
    return cfg, Simulator(cfg).run()


def test_publishes_every_sample_of_the_scenario(paper_run):
    cfg, samples = paper_run
    assert len(samples) == 10000 == cfg.samples
    assert [s.index for s in samples] == list(range(10000))
    assert samples[-1].time == pytest.approx(9.999)


def test_true_inflow_follows_eq_19_20(paper_run):
    _, samples = paper_run
    for k, alpha in ((4000, 10.0), (9000, 15.0)):
        s = samples[k]
        a = math.radians(alpha)
        assert s.rotors[0].true_inflow == pytest.approx(5 * math.cos(SIGMA / 2 + a), rel=1e-12)
        assert s.rotors[1].true_inflow == pytest.approx(5 * math.cos(SIGMA / 2 - a), rel=1e-12)
    assert samples[1000].rotors[0].true_inflow == 0.0  # no wind before 2 s


def test_speed_loop_holds_2500_rpm_in_5_m_s_wind(paper_run):
    _, samples = paper_run
    rpm = np.array([[r.true_angular_velocity for r in s.rotors] for s in samples[2500:]])
    rpm *= 60 / (2 * math.pi)
    assert np.all(np.abs(rpm - 2500.0) < 5.0)   # within 0.2 % once the wind has set in
    rpm_all = np.array([[r.true_angular_velocity for r in s.rotors] for s in samples])
    assert np.all(np.abs(rpm_all * 60 / (2 * math.pi) - 2500.0) < 15.0)  # incl. the wind step


def test_sensors_add_quantisation_and_noise(paper_run):
    _, samples = paper_run
    q = 2 * math.pi / 4096
    w = np.array([s.rotors[0].angular_velocity for s in samples])
    np.testing.assert_allclose(w / (q / 1e-3), np.round(w / (q / 1e-3)), atol=1e-9)


def test_same_seed_same_run_other_seed_other_noise(paper_rig):
    a = Simulator(sim_config(paper_rig)[0]).run(300)
    b = Simulator(sim_config(paper_rig)[0]).run(300)
    c = Simulator(sim_config({**paper_rig, "seed": 1})[0]).run(300)
    assert a == b
    assert [s.rotors[0].current for s in a] != [s.rotors[0].current for s in c]


def test_speed_schedule_2500_to_4800_rpm(paper_rig):
    cfg, _ = sim_config({**paper_rig, "duration": 3.0, "speed_command.times": [0.0, 1.0],
                         "speed_command.values": [2500.0, 4800.0],
                         "speed_command.interpolation": "linear", "current_limit": 20.0})
    samples = Simulator(cfg).run()
    rpm = samples[-1].rotors[0].true_angular_velocity * 60 / (2 * math.pi)
    assert rpm == pytest.approx(4800.0, abs=10.0)


def test_airflow_from_behind_gives_negative_inflow_and_keeps_running(paper_rig):
    cfg, _ = sim_config({**paper_rig, "duration": 2.0, "wind.speed.times": [0.0],
                         "wind.speed.values": [5.0], "wind.angle.times": [0.0],
                         "wind.angle.values": [math.pi]})
    samples = Simulator(cfg).run()
    assert samples[-1].rotors[0].true_inflow < 0
    assert all(math.isfinite(s.rotors[0].current) for s in samples)


def test_bad_simulator_parameters_are_refused_by_name(paper_rig):
    with pytest.raises(ConfigError, match=r"parameter 'duration' = -1.0"):
        sim_config({**paper_rig, "duration": -1.0})
    with pytest.raises(ConfigError, match=r"wind.speed.times = \[2.0, 1.0\]"):
        sim_config({**paper_rig, "wind.speed.times": [2.0, 1.0]})
    with pytest.raises(ConfigError, match=r"parameter 'wind.gust.amplitude' = -1.0"):
        sim_config({**paper_rig, "wind.gust.amplitude": -1.0})


def test_true_thrust_is_logged_and_follows_c_f(paper_run):
    """The plant's thrust (C_F of the UIUC table) is part of the truth: less than static
    with air flowing through the propeller."""
    cfg, samples = paper_run
    prop = cfg.rotors[0].propeller
    n = 2500 / 60
    static = prop.thrust_coefficient.evaluate_scalar(0.0, 2500.0)[0] * 1.2 * n * n * 0.2 ** 4
    before, after = samples[1500].rotors[0].true_thrust, samples[5000].rotors[0].true_thrust
    assert before == pytest.approx(static, rel=0.01)
    assert 0.5 * static < after < 0.95 * static
