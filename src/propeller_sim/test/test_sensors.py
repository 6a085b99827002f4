import math

import numpy as np
import pytest

from propeller_sim.sensors import CurrentSensor, IncrementalEncoder


def test_encoder_speed_is_quantised_to_one_count_per_sample():
    enc = IncrementalEncoder(4096, 1e-3)
    q = 2 * math.pi / 4096
    omega = 261.8
    enc.count = math.floor(-omega * 1e-3 / q)
    speeds, angles = [], []
    for k in range(2000):
        a, w = enc.read(omega * k * 1e-3)
        speeds.append(w)
        angles.append(a)
    steps = np.array(speeds) / (q / 1e-3)
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)
    assert set(np.round(steps).astype(int)) == {170, 171}  # 261.8 rad/s = 170.7 counts/ms
    assert np.mean(speeds) == pytest.approx(omega, rel=1e-3)
    true = omega * np.arange(2000) * 1e-3
    assert np.all((true - np.array(angles) >= 0) & (true - np.array(angles) < q))


def test_current_sensor_noise_has_the_given_spread():
    sensor = CurrentSensor(0.005, np.random.default_rng(0))
    x = np.array([sensor.read(1.0) for _ in range(20000)])
    assert np.std(x) == pytest.approx(0.005, rel=0.03)
    assert CurrentSensor(0.0, np.random.default_rng(0)).read(1.0) == 1.0
