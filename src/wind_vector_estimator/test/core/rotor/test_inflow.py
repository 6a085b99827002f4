import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wind_vector_estimator.core.rotor.inflow import InflowConfig, InflowModel
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus
from wind_vector_estimator.core.validation import ConfigError

D, RHO = 0.2, 1.2


@pytest.fixture(scope="module")
def model(apce_9x75):
    return InflowModel(InflowConfig(apce_9x75[0], D, RHO, counter_torque_variance=1e-8))


def torque_for(cq, V_p, omega):
    n = omega / (2 * math.pi)
    return cq.evaluate_scalar(V_p / (n * D), 60 * n)[0] * RHO * n * n * D**5


@given(st.floats(0.48, 0.95), st.floats(200.0, 320.0))
@settings(max_examples=200, deadline=None)
def test_round_trip_of_eqs_16_17(apce_9x75, J_true, omega):
    V_p = J_true * omega / (2 * math.pi) * D
    m = InflowModel(InflowConfig(apce_9x75[0], D, RHO))
    status, vp, var, J, c, slope = m.inflow(omega, torque_for(apce_9x75[0], V_p, omega))
    assert status == RotorStatus.OK
    assert abs(vp - V_p) < 1e-9
    assert pytest.approx(V_p / (omega / (2 * math.pi) * D), rel=1e-9) == J
    assert slope < -0.002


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
    status, vp, var, *_ = model.inflow(omega, 0.01)
    assert (status, vp, var) == (RotorStatus.STALLED, 0.0, UNOBSERVED_VARIANCE)


def test_torque_above_static_is_reverse_flow(model, apce_9x75):
    omega = 261.8
    q = 1.2 * torque_for(apce_9x75[0], 0.0, omega)  # more torque than with no inflow
    status, vp, var, J, *_ = model.inflow(omega, q)
    assert (status, vp, J) == (RotorStatus.REVERSE_FLOW, 0.0, 0.0)


def test_torque_below_table_is_out_of_range_and_clamped(model, apce_9x75):
    status, vp, _, J, *_ = model.inflow(261.8, 0.0)
    lo, hi = apce_9x75[0].domain(2500.0)
    assert status == RotorStatus.OUT_OF_RANGE and hi == J
    assert vp == pytest.approx(261.8 / (2 * math.pi) * D * hi)


def test_flat_region_is_saturated_with_larger_variance(model, apce_9x75):
    omega = 4800 / 60 * 2 * math.pi  # the paper's failing case: 4800 rpm
    sat = model.inflow(omega, torque_for(apce_9x75[0], 0.30 * omega / (2 * math.pi) * D, omega))
    ok = model.inflow(omega, torque_for(apce_9x75[0], 0.62 * omega / (2 * math.pi) * D, omega))
    assert sat[0] == RotorStatus.SATURATED and ok[0] == RotorStatus.OK
    assert sat[2] > 20 * ok[2]


def test_variance_matches_the_spread_from_torque_noise(apce_9x75):
    sigma_q = 1e-4
    m = InflowModel(InflowConfig(apce_9x75[0], D, RHO, torque_coefficient_std=0.0,
                                 counter_torque_variance=sigma_q**2))
    omega, V_p = 261.8, 4.8
    q0 = torque_for(apce_9x75[0], V_p, omega)
    q = q0 + np.random.default_rng(1).normal(0, sigma_q, 20000)
    spread = np.std(m.inflow_batch(np.full(len(q), omega), q)[1])
    assert math.sqrt(m.inflow(omega, q0)[2]) == pytest.approx(spread, rel=0.1)


@pytest.mark.parametrize("field,value,match", [
    ("diameter", 0.0, r"diameter = 0: allowed range \(0, 10\] \[m\]"),
    ("air_density", -1.2, r"air_density = -1.2"),
    ("saturation_slope", -1.0, r"saturation_slope = -1"),
])
def test_invalid_settings_are_refused_by_name(apce_9x75, field, value, match):
    with pytest.raises(ConfigError, match=match):
        InflowConfig(apce_9x75[0], **{field: value})
