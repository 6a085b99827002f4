"""The observability prediction against the vector fusion and the inflow model it uses."""

import math

import numpy as np
import pytest

from wind_vector_estimator.core.fusion.observability import (
    ObservabilityModel,
    air_direction,
    azimuth_elevation,
    continued,
    fibonacci_directions,
    horizontal_directions,
    summarise,
    usable_bands,
)
from wind_vector_estimator.core.fusion.vector import VectorConfig, VectorFusion
from wind_vector_estimator.core.rotor.inflow import InflowConfig, InflowModel
from wind_vector_estimator.core.rotor.observer import ObserverConfig, ObserverModel
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus, WindStatus
from wind_vector_estimator.testing.estimates import inflow_arrays

LAMBDA = 0.995
#: A canted hexarotor: tilted +-30 deg about the arm, canted 20 deg, alternating.
HEX = tuple(
    (math.sin(t) * math.cos(a + math.pi / 2) + math.sin(c) * math.cos(a),
     math.sin(t) * math.sin(a + math.pi / 2) + math.sin(c) * math.sin(a),
     math.cos(t) * math.cos(c))
    for a, t, c in ((k * math.pi / 3, (-1) ** k * math.radians(30), math.radians(20))
                    for k in range(6)))
ORTHOGONAL = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


@pytest.fixture(scope="module")
def inflow(apce_9x75, table1_motor):
    """Table 1's rotor 1 with the angle observer (4096 counts, 5 mA) on the APC 9x7.5E."""
    observer = ObserverConfig(table1_motor, 1e-3, None, "angle", 0.0, 0.005, 4096)
    stats = ObserverModel.from_config(observer).error_statistics(LAMBDA)
    cq = apce_9x75[0]
    return InflowConfig(cq, torque_coefficient_std=cq.scatter, observer_error=stats)


def model_for(axes, inflow, **kwargs):
    names = tuple(f"r{i}" for i in range(len(axes)))
    return ObservabilityModel(VectorConfig(axes, names, LAMBDA, **kwargs),
                              [inflow] * len(axes))


def converge(config, p, k=0, samples=12000):
    """VectorFusion.update_batch fed operating point k of prediction p, held constant."""
    fusion = VectorFusion(config)
    rotors = [inflow_arrays(np.full(samples, p.measured_inflow_velocity[k, i]),
                            p.inflow_velocity_variance[k, i],
                            np.full(samples, p.rotor_status[k, i]),
                            p.inflow_velocity_noise_variance[k, i],
                            p.inflow_velocity_model_error[k, i],
                            p.inflow_velocity_correlation[k, i])
              for i in range(len(config.axes))]
    return fusion.update_batch(rotors)


@pytest.mark.parametrize("speed,az,el,rpm,correlation", [
    (10.0, 30.0, 45.0, 3200.0, 0.0),     # the hexarotor's default scenario: full
    (10.0, 30.0, 75.0, 3500.0, 0.5),     # all six usable, correlated C_Q errors
    (10.0, 30.0, 15.0, 3500.0, 0.0),     # two usable: PARTIAL
    (6.0, -120.0, 60.0, (2500.0, 3000.0, 1800.0, 2200.0, 4000.0, 2600.0), 1.0),
])
def test_the_closed_form_is_the_fusion_run_to_convergence(inflow, speed, az, el, rpm,
                                                          correlation):
    model = model_for(HEX, inflow, model_correlation=correlation)
    p = model.predict(speed, math.radians(az), math.radians(el), rpm)
    out = converge(model.config, p)
    got = out["velocity_covariance"][-1].reshape(3, 3)
    np.testing.assert_allclose(p.covariance[0], got, rtol=1e-6,
                               atol=1e-6 * np.abs(got).max())
    np.testing.assert_allclose(p.estimate[0], out["velocity"][-1], rtol=1e-6, atol=1e-9)
    assert p.status[0] == out["status"][-1]
    assert p.rotors_used[0] == out["rotors_used"][-1]
    # (in PARTIAL both say the speed is unobserved: 2 sigma = 2000 m/s)
    want = 2.0 * math.sqrt(out["speed_variance"][-1])
    assert p.speed_two_sigma[0] == pytest.approx(want, rel=1e-6)


def test_the_closed_form_holds_for_the_nonlinear_sensitivity(inflow):
    """w != 1, psi != 0: the fusion linearises eq. 18 at its estimate (Gauss-Newton)."""
    gains, phases = (0.9, 1.1, 0.95, 1.05, 1.0, 0.85), (0.05, -0.05, 0.0, 0.1, -0.1, 0.0)
    model = model_for(HEX, inflow, sensitivity_gain=gains, sensitivity_phase=phases)
    p = model.predict(10.0, math.radians(30.0), math.radians(60.0), 3500.0)
    assert p.status[0] == WindStatus.OK
    out = converge(model.config, p, samples=4000)  # a per-sample loop: fewer samples
    got = out["velocity_covariance"][-1].reshape(3, 3)
    np.testing.assert_allclose(p.covariance[0], got, rtol=1e-6,
                               atol=1e-6 * np.abs(got).max())
    # noise-free and model-matched: the estimate is the truth (less the prior's pull)
    np.testing.assert_allclose(out["velocity"][-1], p.velocity[0], atol=1e-3)


def test_statuses_and_inflows_are_the_inflow_models(inflow):
    """Per rotor, the InflowModel (per sample) at the table's torque at the true J."""
    model = model_for(HEX, inflow)
    rng = np.random.default_rng(3)
    u = fibonacci_directions(200)
    speeds = rng.uniform(0.0, 14.0, 200)
    rpm = rng.uniform(200.0, 6500.0, (200, 6))
    p = model.predict_vector(speeds[:, None] * u, rpm)
    per_sample = InflowModel(inflow)
    cq = inflow.torque_coefficient
    seen = set()
    for k in range(200):
        for i in range(6):
            J = p.advance_ratio[k, i]
            n = rpm[k, i] / 60.0
            assert J == pytest.approx(speeds[k] * (u[k] @ model.A[i]) / (n * 0.2),
                                      rel=1e-12, abs=1e-12)
            c = float(continued(cq, J, rpm[k, i]))
            if cq.domain(rpm[k, i])[0] <= J <= cq.domain(rpm[k, i])[1]:
                assert c == pytest.approx(cq.evaluate_scalar(J, rpm[k, i])[0], rel=1e-12)
            f = per_sample.inflow(2.0 * math.pi * n, c * 1.2 * n * n * 0.2 ** 5)
            assert p.rotor_status[k, i] == f.status
            seen.add(int(f.status))
            assert p.measured_inflow_velocity[k, i] == pytest.approx(f.inflow_velocity,
                                                                     rel=1e-9, abs=1e-9)
            assert p.inflow_velocity_variance[k, i] == pytest.approx(f.variance, rel=1e-9)
    # the sample covers what a rotor can be: measured, flat, beyond the table, from behind
    assert {RotorStatus.OK, RotorStatus.SATURATED, RotorStatus.OUT_OF_RANGE,
            RotorStatus.REVERSE_FLOW, RotorStatus.STALLED} <= seen


def test_three_orthogonal_rotors_give_the_analytic_covariance(inflow):
    """Axes x, y, z: R is diagonal and each variance is the forgetting-factor average
    of one rotor's V_p error: sigma^2 (1 - l)(1 + l rho) / ((1 + l)(1 - l rho)) + mu^2."""
    for correlation in (0.0, 1.0):
        model = model_for(ORTHOGONAL, inflow, model_correlation=correlation)
        u = np.array([1.0, 1.0, 1.0]) / math.sqrt(3.0)
        p = model.predict_vector(12.0 * u, 3000.0)  # J = 0.69 for every rotor
        assert p.status[0] == WindStatus.OK and p.rank[0] == 3
        sigma2 = p.inflow_velocity_noise_variance[0]
        mu = p.inflow_velocity_model_error[0]
        rho = p.inflow_velocity_correlation[0]
        lam = LAMBDA
        noise = sigma2 * (1 - lam) * (1 + lam * rho) / ((1 + lam) * (1 - lam * rho))
        want = np.diag(noise) + (np.outer(mu, mu) if correlation else np.diag(mu * mu))
        np.testing.assert_allclose(p.covariance[0], want, rtol=1e-6, atol=1e-12)
        # the estimate of a model-matched plant is the truth, less eps / (w / (1 - l))
        np.testing.assert_allclose(p.estimate[0], -12.0 * u, rtol=1e-6)
        assert p.vector_two_sigma[0] == pytest.approx(
            2.0 * math.sqrt(np.linalg.eigvalsh(want)[-1]), rel=1e-6)


def test_two_usable_rotors_are_partial_with_the_normal_unobserved(inflow):
    model = model_for(ORTHOGONAL, inflow)
    # air from (1, 1, 0)/sqrt2 at 16 m/s, 6000 rpm: J = 0.57 on x and y; the z rotor sees
    # V_p = 0, where C_Q is flat at this speed (SATURATED)
    u = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    p = model.predict_vector(16.0 * u, 6000.0)
    assert list(p.rotor_status[0]) == [RotorStatus.OK, RotorStatus.OK, RotorStatus.SATURATED]
    assert p.status[0] == WindStatus.PARTIAL and p.rank[0] == 2
    assert p.covariance[0][2, 2] == pytest.approx(UNOBSERVED_VARIANCE)
    assert p.covariance[0][0, 2] == 0.0 and p.covariance[0][1, 2] == 0.0
    assert p.vector_two_sigma[0] < 1.0  # over the observed plane
    # the speed hangs on the unseen z component (here 0, but nothing says so)
    assert p.speed_two_sigma[0] == pytest.approx(2000.0)
    # the two-rotor geometry (rank 2) is OK with the same two rotors
    plane = model_for(ORTHOGONAL[:2], inflow).predict_vector(16.0 * u, 6000.0)
    assert plane.status[0] == WindStatus.OK
    np.testing.assert_allclose(plane.covariance[0], p.covariance[0], rtol=1e-12)


def test_no_usable_rotor_gives_no_estimate(inflow):
    model = model_for(HEX, inflow)
    p = model.predict(1.0, 0.0, math.radians(-80.0), 3000.0)  # from below: all behind
    assert set(p.rotor_status[0]) == {RotorStatus.REVERSE_FLOW}
    assert p.status[0] == WindStatus.DEGRADED and p.rotors_used[0] == 0
    np.testing.assert_array_equal(p.covariance[0], UNOBSERVED_VARIANCE * np.eye(3))
    stalled = model.predict(5.0, 0.0, 0.0, 100.0)  # below min_speed
    assert set(stalled.rotor_status[0]) == {RotorStatus.STALLED}
    assert stalled.status[0] == WindStatus.INVALID
    # 0.3 m/s: J ~ 0.02, between the static point and the sweep, where the table says
    # nothing about the slope: no rotor measures
    calm = model.predict(0.3, 0.0, math.radians(60.0), 3000.0)
    assert set(calm.rotor_status[0]) == {RotorStatus.SATURATED}
    assert calm.status[0] == WindStatus.DEGRADED
    assert np.all(np.isfinite(p.vector_two_sigma)) and np.all(np.isfinite(p.estimate))


def test_a_plant_off_the_model_biases_the_estimate(inflow, apce_9x75):
    """The true C_Q 2 % above the model: every rotor reads a smaller J (larger torque);
    the predicted estimate shows it, the covariance is the model's."""
    from wind_vector_estimator.core.propeller.characteristic import CoefficientMap
    cq = inflow.torque_coefficient
    J = np.linspace(0.0, 0.965, 60)
    rpms = (3013.0, 4022.0)
    true = CoefficientMap.from_arrays(
        "torque_coefficient", np.tile(J, 2), np.concatenate([1.02 * cq.evaluate(J, r)[0]
                                                             for r in rpms]),
        np.repeat(rpms, len(J)))
    config = VectorConfig(ORTHOGONAL, ("x", "y", "z"), LAMBDA)
    u = np.array([1.0, 1.0, 1.0]) / math.sqrt(3.0)
    matched = ObservabilityModel(config, [inflow] * 3).predict_vector(12.0 * u, 3000.0)
    off = ObservabilityModel(config, [inflow] * 3, [true] * 3).predict_vector(12.0 * u, 3000.0)
    assert np.all(off.measured_inflow_velocity < matched.measured_inflow_velocity - 0.01)
    assert np.linalg.norm(off.estimate[0]) < np.linalg.norm(matched.estimate[0]) - 0.01
    np.testing.assert_allclose(off.inflow_velocity, matched.inflow_velocity)


def test_usable_bands_are_where_the_inflow_model_says_ok(inflow):
    for rpm in (1500.0, 3500.0, 6000.0):
        bands = usable_bands(inflow, rpm)
        assert bands, rpm
        top = max(bands, key=lambda b: b[1] - b[0])
        # the main band: from the knee of C_Q to the table's end
        assert 0.38 <= top[0] <= 0.56 and 0.9 <= top[1] <= 1.01, (rpm, bands)
        model = InflowModel(inflow)
        for lo, hi in bands:
            for J in (lo, 0.5 * (lo + hi), hi):
                n = rpm / 60.0
                c = float(continued(inflow.torque_coefficient, J, rpm))
                assert model.inflow(2 * math.pi * n, c * 1.2 * n * n * 0.2 ** 5).status == \
                    RotorStatus.OK


def test_directions_and_summary():
    u = fibonacci_directions(1000)
    np.testing.assert_allclose(np.linalg.norm(u, axis=1), 1.0)
    assert abs(u.mean(axis=0)).max() < 2e-3          # spread evenly over the sphere
    assert np.mean(u[:, 2] > 0.5) == pytest.approx(0.25, abs=2e-3)  # cap area 1/4
    h = horizontal_directions(8)
    np.testing.assert_allclose(h[2], [0.0, 1.0, 0.0], atol=1e-15)
    az, el = azimuth_elevation(air_direction(1.0, -0.4))
    assert az == pytest.approx(1.0) and el == pytest.approx(-0.4)


def test_summary_counts_what_the_fusion_would_report(inflow):
    model = model_for(HEX, inflow)
    u = fibonacci_directions(600)
    p = model.predict_vector(10.0 * u, 3000.0)
    s = summarise(p)
    assert s.full + s.partial + s.none + s.calm == pytest.approx(1.0)
    assert 0.05 < s.full < 0.6 and s.none > 0.2  # the hex never sees air from below
    full = p.status == WindStatus.OK
    assert s.median_two_sigma == pytest.approx(np.median(p.vector_two_sigma[full]))
    assert s.accurate == pytest.approx(np.mean(full & (p.vector_two_sigma <= 0.3)))
    assert 0.0 < s.accurate < s.full
    below = u[:, 2] < -0.6
    assert np.all(p.status[below] != WindStatus.OK)
