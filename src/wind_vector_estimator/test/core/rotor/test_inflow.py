import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wind_vector_estimator.core.rotor.inflow import InflowConfig, InflowModel
from wind_vector_estimator.core.rotor.observer import ErrorStatistics
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus
from wind_vector_estimator.core.validation import ConfigError

D, RHO = 0.2, 1.2


def torque_noise(variance, x=0.0):
    """White (x = 0) counter-torque error of ``variance`` [N^2 m^2]."""
    return ErrorStatistics(np.diag([0.0, variance]), np.diag([0.0, x]), 0.995)


@pytest.fixture(scope="module")
def model(apce_9x75):
    return InflowModel(InflowConfig(apce_9x75[0], D, RHO, observer_error=torque_noise(1e-8)))


def torque_for(cq, V_p, omega):
    n = omega / (2 * math.pi)
    return cq.evaluate_scalar(V_p / (n * D), 60 * n)[0] * RHO * n * n * D**5


@given(st.floats(0.48, 0.95), st.floats(200.0, 320.0))
@settings(max_examples=200, deadline=None)
def test_round_trip_of_eqs_16_17(apce_9x75, J_true, omega):
    V_p = J_true * omega / (2 * math.pi) * D
    m = InflowModel(InflowConfig(apce_9x75[0], D, RHO))
    out = m.inflow(omega, torque_for(apce_9x75[0], V_p, omega))
    assert out.status == RotorStatus.OK
    assert abs(out.inflow_velocity - V_p) < 1e-9
    assert pytest.approx(V_p / (omega / (2 * math.pi) * D), rel=1e-9) == out.advance_ratio
    assert out.slope < -0.002


def test_batch_is_identical_to_per_sample(model, apce_9x75):
    rng = np.random.default_rng(0)
    omega = np.concatenate([rng.uniform(150, 700, 3000), [0.0, 10.0, np.nan, -300.0]])
    q = rng.uniform(0.0, 0.08, len(omega))
    batch = model.inflow_batch(omega, q)
    for k in range(len(omega)):
        assert tuple(x[k] for x in batch) == model.inflow(float(omega[k]), float(q[k]))
    assert all(np.all(np.isfinite(x)) for x in batch)


@pytest.mark.parametrize("omega", [0.0, 29.0, -261.8, float("nan")])
def test_stalled_rotor_gives_zero_with_unobserved_variance(model, omega):
    out = model.inflow(omega, 0.01)
    assert (out.status, out.inflow_velocity, out.variance, out.noise_variance) == \
        (RotorStatus.STALLED, 0.0, UNOBSERVED_VARIANCE, UNOBSERVED_VARIANCE)


def test_torque_above_static_is_reverse_flow(model, apce_9x75):
    omega = 261.8
    q = 1.2 * torque_for(apce_9x75[0], 0.0, omega)  # more torque than with no inflow
    out = model.inflow(omega, q)
    assert (out.status, out.inflow_velocity, out.advance_ratio) == \
        (RotorStatus.REVERSE_FLOW, 0.0, 0.0)


def test_torque_below_table_is_out_of_range_and_clamped(model, apce_9x75):
    out = model.inflow(261.8, 0.0)
    lo, hi = apce_9x75[0].domain(2500.0)
    assert out.status == RotorStatus.OUT_OF_RANGE and hi == out.advance_ratio
    assert out.inflow_velocity == pytest.approx(261.8 / (2 * math.pi) * D * hi)


def test_flat_region_is_saturated_with_larger_variance(model, apce_9x75):
    omega = 4800 / 60 * 2 * math.pi  # the paper's failing case: 4800 rpm
    sat = model.inflow(omega, torque_for(apce_9x75[0], 0.30 * omega / (2 * math.pi) * D, omega))
    ok = model.inflow(omega, torque_for(apce_9x75[0], 0.62 * omega / (2 * math.pi) * D, omega))
    assert sat[0] == RotorStatus.SATURATED and ok[0] == RotorStatus.OK
    assert sat[2] > 20 * ok[2]


def test_variance_matches_the_spread_from_torque_noise(apce_9x75):
    sigma_q = 1e-4
    m = InflowModel(InflowConfig(apce_9x75[0], D, RHO, torque_coefficient_std=0.0,
                                 observer_error=torque_noise(sigma_q**2)))
    omega, V_p = 261.8, 4.8
    q0 = torque_for(apce_9x75[0], V_p, omega)
    q = q0 + np.random.default_rng(1).normal(0, sigma_q, 20000)
    spread = np.std(m.inflow_batch(np.full(len(q), omega), q)[1])
    out = m.inflow(omega, q0)
    assert math.sqrt(out.variance) == pytest.approx(spread, rel=0.1)
    assert out.noise_variance == out.variance and out.model_error == 0.0


def test_model_error_is_the_inflow_shift_of_one_torque_coefficient_sigma(apce_9x75):
    """mu: the V_p that a C_Q higher by torque_coefficient_std gives, minus V_p (signed;
    C_Q falls with J, so a higher C_Q means a lower V_p)."""
    cq_std = 2e-4
    m = InflowModel(InflowConfig(apce_9x75[0], D, RHO, torque_coefficient_std=cq_std))
    omega, V_p = 261.8, 4.8
    q0 = torque_for(apce_9x75[0], V_p, omega)
    n = omega / (2 * math.pi)
    shifted = m.inflow(omega, q0 + cq_std * RHO * n * n * D**5)
    out = m.inflow(omega, q0)
    assert out.model_error < 0.0
    assert out.model_error == pytest.approx(shifted.inflow_velocity - V_p, rel=0.05)
    assert out.variance == pytest.approx(out.noise_variance + out.model_error**2, rel=1e-12)


@pytest.mark.parametrize("x,rho", [(0.0, 0.0), (9.0, 0.9 / 0.995)])
def test_noise_correlation_is_the_observer_errors(apce_9x75, x, rho):
    """rho from the discounted sum X: 1 / (1 - lambda rho) = 1 + X / C."""
    m = InflowModel(InflowConfig(apce_9x75[0], D, RHO, observer_error=torque_noise(1.0, x)))
    out = m.inflow(261.8, torque_for(apce_9x75[0], 4.8, 261.8))
    assert out.correlation == pytest.approx(min(rho, 0.999999), abs=1e-9)


@pytest.mark.parametrize("field,value,match", [
    ("diameter", 0.0, r"diameter = 0: allowed range \(0, 10\] \[m\]"),
    ("air_density", -1.2, r"air_density = -1.2"),
    ("saturation_slope", -1.0, r"saturation_slope = -1"),
])
def test_invalid_settings_are_refused_by_name(apce_9x75, field, value, match):
    with pytest.raises(ConfigError, match=match):
        InflowConfig(apce_9x75[0], **{field: value})
