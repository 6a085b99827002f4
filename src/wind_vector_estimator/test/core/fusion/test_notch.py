import math

import numpy as np
import pytest
from scipy.signal import lfilter

from wind_vector_estimator.core.fusion.notch import NotchConfig, TrackingNotch
from wind_vector_estimator.core.validation import ConfigError

T = 1e-3


def run(notch, x, freqs):
    return np.array([notch.step(xi, fi) for xi, fi in zip(x, np.asarray(freqs).tolist(),
                                                          strict=True)])


def reference_notch(x, f0, bandwidth, T):
    """Independent reference: the notch of the module docstring as a fixed-coefficient
    scipy filter, started from rest at the first value."""
    w0, r = 2 * math.pi * f0 * T, math.exp(-math.pi * bandwidth * T)
    c = math.cos(w0)
    g = (1 - 2 * r * c + r * r) / (2 - 2 * c)
    b, a = g * np.array([1.0, -2 * c, 1.0]), np.array([1.0, -2 * r * c, r * r])
    zi = np.array([x[0] * (b[1] + b[2] - a[1] - a[2]), x[0] * (b[2] - a[2])])
    return lfilter(b, a, x, zi=zi)[0]


def test_at_a_constant_speed_it_is_the_fixed_notch():
    n = 2500 / 60
    rng = np.random.default_rng(0)
    x = 5.0 + rng.normal(0, 0.3, 3000)
    y = run(TrackingNotch(NotchConfig(T, (1.0,), 4.0), sources=1), x, np.full((3000, 1), n))
    np.testing.assert_allclose(y, reference_notch(x, n, 4.0, T), rtol=1e-10, atol=1e-10)
    # two sources, two harmonics: the cascade of four fixed notches
    y = run(TrackingNotch(NotchConfig(T, (1.0, 2.0), 4.0), sources=2), x,
            np.full((3000, 2), [n, 1.1 * n]))
    want = x
    for f in (n, 2 * n, 1.1 * n, 2.2 * n):
        want = reference_notch(want, f, 4.0, T)
    np.testing.assert_allclose(y, want, rtol=1e-9, atol=1e-9)


def test_removes_rotation_and_blade_pass_and_keeps_dc():
    n = 2500 / 60  # rev/s
    k = np.arange(8000)
    x = 5.0 + 0.3 * np.sin(2 * math.pi * n * k * T) + 0.2 * np.sin(2 * math.pi * 2 * n * k * T)
    notch = TrackingNotch(NotchConfig(T, (1.0, 2.0), 4.0), sources=1)
    y = run(notch, x, np.full((len(k), 1), n))
    ripple = np.std(y[4000:])
    assert ripple < 0.01 * np.std(x[4000:])  # > 40 dB on the harmonics
    assert np.mean(y[4000:]) == pytest.approx(5.0, abs=1e-3)


def test_follows_a_changing_speed():
    k = np.arange(20000)
    n = np.linspace(2500, 4800, len(k)) / 60
    phase = 2 * math.pi * np.cumsum(n) * T
    x = 1.0 + 0.3 * np.sin(phase)
    y = run(TrackingNotch(NotchConfig(T, (1.0,), 4.0), sources=1), x, n[:, None])
    assert np.std(y[5000:]) < 0.05 * np.std(x[5000:])


def test_dc_is_exact_and_out_of_band_notches_pass_through():
    y = run(TrackingNotch(NotchConfig(T), 2), np.full(500, 3.0), np.full((500, 2), [41.7, 43.0]))
    np.testing.assert_allclose(y, 3.0, rtol=1e-12)
    y = run(TrackingNotch(NotchConfig(T), 1), np.arange(10.0), np.zeros((10, 1)))
    np.testing.assert_array_equal(y, np.arange(10.0))


def test_bad_settings_are_refused():
    with pytest.raises(ConfigError, match=r"bandwidth = 0: allowed range \(0, 1000\]"):
        NotchConfig(T, bandwidth=0.0)
    with pytest.raises(ConfigError, match=r"notch_harmonics\[1\] = -2"):
        NotchConfig(T, harmonics=(1.0, -2.0))
