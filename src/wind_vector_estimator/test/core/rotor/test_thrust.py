"""Rotor thrust from the estimate (eqs. 2, T1, T2): values, variance, special cases."""

import math

import numpy as np
import pytest

from wind_vector_estimator.core.propeller.characteristic import CoefficientMap
from wind_vector_estimator.core.rotor.thrust import ThrustConfig, ThrustModel
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus
from wind_vector_estimator.core.validation import ConfigError

D, RHO = 0.2, 1.2


def linear_cf():
    """C_F = 0.12 - 0.1 J on [0, 1] (exact through the points)."""
    J = np.linspace(0.0, 1.0, 11)
    return CoefficientMap.from_arrays("thrust_coefficient", J, 0.12 - 0.1 * J, invertible=False)


def test_thrust_is_eq_2_at_the_estimated_j_and_speed():
    model = ThrustModel(ThrustConfig(linear_cf(), D, RHO))
    omega = 2.0 * math.pi * 50.0  # n = 50 rev/s
    loads = model.loads(omega, 0.4, 0.0)
    assert loads.thrust_available
    assert loads.thrust_coefficient == pytest.approx(0.08, rel=1e-12)
    assert loads.thrust == pytest.approx(0.08 * RHO * 50.0 ** 2 * D ** 4, rel=1e-12)
    assert loads.thrust_variance == 0.0


def test_variance_is_first_order_in_v_p_plus_the_c_f_model():
    std_cf, var_vp = 2e-3, 0.04
    model = ThrustModel(ThrustConfig(linear_cf(), D, RHO, thrust_coefficient_std=std_cf))
    n = 50.0
    loads = model.loads(2.0 * math.pi * n, 0.4, var_vp)
    dfdv = -0.1 * RHO * n * D ** 3                                   # eq. T1
    expected = dfdv ** 2 * var_vp + (RHO * n * n * D ** 4 * std_cf) ** 2  # eq. T2
    assert loads.thrust_variance == pytest.approx(expected, rel=1e-9)
    # Monte Carlo over V_p (C_F linear: first order is exact)
    rng = np.random.default_rng(1)
    vp = 0.4 * n * D + math.sqrt(var_vp) * rng.standard_normal(20000)
    f = np.array([model.loads(2.0 * math.pi * n, v / (n * D), 0.0).thrust for v in vp])
    assert np.var(f) == pytest.approx(dfdv ** 2 * var_vp, rel=0.05)


def test_table_without_thrust_coefficient_gives_no_thrust_flagged():
    model = ThrustModel(ThrustConfig(None, D, RHO))
    loads = model.loads(300.0, 0.4, 0.01)
    assert not loads.thrust_available
    assert loads.thrust == 0.0 and loads.thrust_variance == UNOBSERVED_VARIANCE
    batch = model.loads_batch(np.array([300.0, 0.0]), np.array([0.4, 0.0]), np.zeros(2))
    assert not batch["thrust_available"].any()
    assert np.all(batch["thrust_variance"] == UNOBSERVED_VARIANCE)


def test_stalled_rotor_gives_the_static_thrust_with_100_percent_sigma():
    model = ThrustModel(ThrustConfig(linear_cf(), D, RHO, min_speed=30.0))
    loads = model.loads(20.0, 0.7, UNOBSERVED_VARIANCE)
    n = 20.0 / (2.0 * math.pi)
    assert loads.thrust == pytest.approx(0.12 * RHO * n * n * D ** 4, rel=1e-12)
    assert loads.thrust_variance == pytest.approx(loads.thrust ** 2, rel=1e-12)
    assert model.loads(0.0, 0.0, UNOBSERVED_VARIANCE).thrust == 0.0
    assert model.loads(math.nan, 0.0, 1.0).thrust == 0.0


def test_batch_equals_per_sample_on_the_measured_table(apce_9x75):
    _, cf = apce_9x75
    model = ThrustModel(ThrustConfig(cf, D, RHO, 5e-4, 1e-8))
    rng = np.random.default_rng(2)
    w = np.concatenate([rng.uniform(250.0, 650.0, 200), [10.0, 0.0, np.nan]])
    J = np.concatenate([rng.uniform(-0.1, 1.1, 200), [0.0, 0.0, 0.0]])
    var = np.concatenate([rng.uniform(0.0, 2.0, 200), [UNOBSERVED_VARIANCE] * 3])
    status = rng.choice([RotorStatus.OK, RotorStatus.SATURATED, RotorStatus.OUT_OF_RANGE,
                         RotorStatus.REVERSE_FLOW], len(w))
    batch = model.loads_batch(w, J, var, status)
    for k in range(len(w)):
        one = model.loads(float(w[k]), float(J[k]), float(var[k]), int(status[k]))
        for name, value in one._asdict().items():
            assert batch[name][k] == value, (name, k)
    assert np.all(np.isfinite(batch["thrust"])) and np.all(batch["thrust_variance"] >= 0.0)
    assert np.all(batch["thrust_variance"] <= UNOBSERVED_VARIANCE)


def test_c_f_of_the_apc_table_is_lower_in_airflow(apce_9x75):
    """The issue's example: at J = 0.45 the APC 9x7.5E gives about 20 % less thrust."""
    _, cf = apce_9x75
    model = ThrustModel(ThrustConfig(cf, D, RHO))
    omega = 4000.0 * 2.0 * math.pi / 60.0
    ratio = model.loads(omega, 0.45, 0.0).thrust / model.loads(omega, 0.0, 0.0).thrust
    assert 0.7 < ratio < 0.85


@pytest.mark.parametrize("field, value", [("diameter", 0.0), ("thrust_coefficient_std", -1.0),
                                          ("counter_torque_variance", -1.0)])
def test_bad_configuration_names_the_field(field, value):
    with pytest.raises(ConfigError, match=field):
        ThrustConfig(linear_cf(), **{field: value})


@pytest.mark.parametrize("status", [RotorStatus.OUT_OF_RANGE, RotorStatus.REVERSE_FLOW])
def test_a_clamped_j_gives_at_least_the_static_thrust_as_sigma(status):
    model = ThrustModel(ThrustConfig(linear_cf(), D, RHO))
    omega = 2.0 * math.pi * 50.0
    ok = model.loads(omega, 1.0, 1e-4)
    bounded = model.loads(omega, 1.0, 1e-4, status)
    static = 0.12 * RHO * 50.0 ** 2 * D ** 4
    assert bounded.thrust == ok.thrust
    assert ok.thrust_variance < 1e-4 * static ** 2
    assert bounded.thrust_variance == pytest.approx(static ** 2, rel=1e-12)
