import math

import numpy as np
import pytest

from wind_vector_estimator.core.calibration.fits import (
    fit_angular_sensitivity,
    fit_torque_coefficient,
)

D, RHO = 0.2, 1.2
KNOTS = np.array([0.0, 0.2, 0.4, 0.5, 0.6, 0.8, 1.0])
TRUE = np.array([0.0130, 0.0120, 0.0115, 0.0105, 0.0092, 0.0062, 0.0025])


def samples(n_samples, noise, rng, rpm=3000.0, scale=1.0):
    n = np.full(n_samples, rpm / 60)
    J = rng.uniform(0, 1.0, n_samples)
    cq = scale * np.interp(J, KNOTS, TRUE) + rng.normal(0, noise, n_samples)
    return n, cq * RHO * n**2 * D**5, J * n * D


def test_recovers_a_known_table_exactly_without_noise():
    rng = np.random.default_rng(0)
    fit = fit_torque_coefficient(*samples(500, 0.0, rng), D, RHO, KNOTS)
    np.testing.assert_allclose(fit.torque_coefficient, TRUE, atol=1e-12)
    assert fit.rms < 1e-14
    assert fit.table.evaluate_scalar(0.5)[0] == pytest.approx(0.0105, abs=1e-12)


def test_residuals_reflect_the_measurement_noise():
    rng = np.random.default_rng(1)
    fit = fit_torque_coefficient(*samples(5000, 1e-4, rng), D, RHO, KNOTS)
    assert fit.rms == pytest.approx(1e-4, rel=0.05)
    np.testing.assert_allclose(fit.torque_coefficient, TRUE, atol=3e-5)


def test_fits_one_curve_per_speed():
    rng = np.random.default_rng(2)
    a = samples(800, 0.0, rng, rpm=3000.0)
    b = samples(800, 0.0, rng, rpm=6000.0, scale=1.04)
    fit = fit_torque_coefficient(*(np.concatenate(x) for x in zip(a, b, strict=True)), D, RHO,
                                 KNOTS, rpm_levels=[3000.0, 6000.0])
    assert fit.table.speed_dependent
    assert fit.table.evaluate_scalar(0.5, 6000.0)[0] == pytest.approx(0.0105 * 1.04, abs=1e-12)


def test_refuses_knots_without_data():
    rng = np.random.default_rng(3)
    n, q, v = samples(200, 0.0, rng)
    keep = v / (n * D) < 0.55
    with pytest.raises(ValueError, match="knots without data"):
        fit_torque_coefficient(n[keep], q[keep], v[keep], D, RHO, KNOTS)


def test_angular_sensitivity_is_recovered():
    a = np.radians(np.linspace(0, 70, 15))
    fit = fit_angular_sensitivity(a, np.cos(0.9 * a + 0.05))
    assert fit.gain == pytest.approx(0.9, abs=1e-6)
    assert fit.phase == pytest.approx(0.05, abs=1e-6)
    assert fit.rms < 1e-9
    noisy = fit_angular_sensitivity(a, np.cos(0.9 * a + 0.05)
                                    + np.random.default_rng(4).normal(0, 0.01, len(a)))
    assert noisy.rms == pytest.approx(0.01, rel=0.6)
    assert abs(noisy.gain - 0.9) < 0.1


def test_angular_sensitivity_needs_distinct_angles():
    with pytest.raises(ValueError, match="different angles"):
        fit_angular_sensitivity([0.3, 0.3, 0.3], [0.9, 0.9, 0.9])
    assert math.isfinite(fit_angular_sensitivity([0.0, 0.5, 1.0], [1.0, 0.88, 0.54]).gain)
