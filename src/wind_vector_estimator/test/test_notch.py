import math

import numpy as np
import pytest

from wind_vector_estimator.core.fusion.notch import NotchConfig, TrackingNotch
from wind_vector_estimator.core.validation import ConfigError

T = 1e-3


def test_removes_rotation_and_blade_pass_and_keeps_dc():
    n = 2500 / 60  # rev/s
    k = np.arange(8000)
    x = 5.0 + 0.3 * np.sin(2 * math.pi * n * k * T) + 0.2 * np.sin(2 * math.pi * 2 * n * k * T)
    notch = TrackingNotch(NotchConfig(T, (1.0, 2.0), 4.0), sources=1)
    y = notch.run(x, np.full((len(k), 1), n))
    ripple = np.std(y[4000:])
    assert ripple < 0.01 * np.std(x[4000:])  # > 40 dB on the harmonics
    assert np.mean(y[4000:]) == pytest.approx(5.0, abs=1e-3)


def test_follows_a_changing_speed():
    k = np.arange(20000)
    n = np.linspace(2500, 4800, len(k)) / 60
    phase = 2 * math.pi * np.cumsum(n) * T
    x = 1.0 + 0.3 * np.sin(phase)
    y = TrackingNotch(NotchConfig(T, (1.0,), 4.0), sources=1).run(x, n[:, None])
    assert np.std(y[5000:]) < 0.05 * np.std(x[5000:])


def test_step_and_run_agree_and_dc_is_exact():
    cfg = NotchConfig(T)
    a, b = TrackingNotch(cfg, 2), TrackingNotch(cfg, 2)
    x = np.full(500, 3.0)
    f = np.full((500, 2), [41.7, 43.0])
    ya = a.run(x, f)
    yb = np.array([b.step(xi, fi) for xi, fi in zip(x, f.tolist(), strict=True)])
    assert np.array_equal(ya, yb)
    np.testing.assert_allclose(ya, 3.0, rtol=1e-12)


def test_out_of_band_notches_pass_through():
    y = TrackingNotch(NotchConfig(T), 1).run(np.arange(10.0), np.zeros((10, 1)))
    np.testing.assert_array_equal(y, np.arange(10.0))


def test_bad_settings_are_refused():
    with pytest.raises(ConfigError, match="notch_bandwidth = 0"):
        NotchConfig(T, bandwidth=0.0)
    with pytest.raises(ConfigError, match=r"notch_harmonics\[1\] = -2"):
        NotchConfig(T, harmonics=(1.0, -2.0))
