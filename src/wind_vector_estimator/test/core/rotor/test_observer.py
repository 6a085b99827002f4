import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wind_vector_estimator.core.rotor.observer import (
    CounterTorqueObserver,
    ObserverConfig,
    ObserverModel,
    encoder_noise_std,
)
from wind_vector_estimator.core.validation import ConfigError

T = 1e-3


@pytest.mark.parametrize("measurement,poles", [("speed", (12.0, 105.0)), ("speed", (3.0, 400.0)),
                                               ("angle", (12.0, 105.0, 400.0)),
                                               ("angle", (20.0, 60.0, 200.0))])
def test_discrete_poles_equal_exp_minus_p_times_period(table1_motor, measurement, poles):
    model = ObserverModel.from_config(ObserverConfig(table1_motor, T, poles, measurement))
    eig = np.sort(np.linalg.eigvals(model.error_dynamics).real)
    np.testing.assert_allclose(eig, np.sort(np.exp(-np.array(poles) * T)), rtol=0, atol=1e-12)


def test_zero_order_hold_is_exact(table1_motor):
    m = table1_motor
    model = ObserverModel.from_config(ObserverConfig(m, T))
    a = math.exp(-m.viscous_friction / m.inertia * T)
    assert model.Ad[0, 0] == pytest.approx(a, rel=1e-14)
    assert model.Bd[0] == pytest.approx((1 - a) / m.viscous_friction, rel=1e-12)
    assert model.Ad[0, 1] == pytest.approx(-(1 - a) / m.viscous_friction, rel=1e-12)


@pytest.mark.parametrize("measurement", ["speed", "angle"])
def test_recovers_a_constant_load_on_a_noiseless_plant(table1_motor, measurement,
                                                       simulate_motor):
    """Q_hat -> Q: the error decays with the slowest pole (e^-5 after five time
    constants) and is below 1e-6 (relative) after 14 time constants."""
    m, Q, w0 = table1_motor, 0.020, 261.8
    I_ss = (Q + m.viscous_friction * w0 + m.coulomb_friction) / m.torque_constant
    config = ObserverConfig(m, T, measurement=measurement)
    slowest = min(config.poles)
    n = int(14 / slowest / T) + 1
    omega, angle = simulate_motor(m, np.full(n, I_ss), np.full(n, Q), w0, T, substeps=4)
    obs = CounterTorqueObserver(config)
    obs.update(I_ss, omega[0], angle[0])
    prior = obs.prior
    prior[-1] = 0.0  # start from Q_hat = 0 instead of the torque balance
    obs.prior = prior
    q = np.array([obs.update(I_ss, w, a)[1] for w, a in zip(omega[1:], angle[1:], strict=True)])
    err = np.abs(q - Q) / Q
    five_tau = int(5 / slowest / T)
    assert 0.3 * math.exp(-5) < err[five_tau] < 3.0 * math.exp(-5)
    assert err[-1] < 1e-6


def test_torque_balance_start_is_exact_in_steady_state(table1_motor):
    m, Q, w0 = table1_motor, 0.020, 261.8
    I_ss = (Q + m.viscous_friction * w0 + m.coulomb_friction) / m.torque_constant
    obs = CounterTorqueObserver(ObserverConfig(m, T))
    q = [obs.update(I_ss, w0)[1] for _ in range(int(5 / 12 / T))]
    assert abs(q[-1] - Q) / Q < 1e-6


@pytest.mark.parametrize("measurement", ["speed", "angle"])
def test_tracks_a_load_step_through_an_independent_plant(table1_motor, measurement,
                                                         simulate_motor):
    m, w0 = table1_motor, 261.8
    n = 2000
    load = np.where(np.arange(n) < 500, 0.015, 0.022)
    I_ss = (0.015 + m.viscous_friction * w0 + m.coulomb_friction) / m.torque_constant
    current = np.full(n, I_ss)
    current[500:] += 0.007 / m.torque_constant  # hold the speed roughly
    omega, angle = simulate_motor(m, current, load, w0, T, substeps=4)
    obs = CounterTorqueObserver(ObserverConfig(m, T, measurement=measurement))
    q = np.array([obs.update(i, w, a)[1] for i, w, a in zip(current, omega, angle, strict=True)])
    assert abs(q[499] - 0.015) < 1e-7
    assert abs(q[-1] - 0.022) / 0.022 < 1e-4  # 1.5 s after the step, 18 time constants


@pytest.mark.parametrize("measurement", ["speed", "angle"])
def test_batch_and_per_sample_paths_are_identical(table1_motor, measurement):
    rng = np.random.default_rng(7)
    n = 60000
    cfg = ObserverConfig(table1_motor, T, measurement=measurement)
    current = 0.8 + 0.1 * np.sin(np.arange(n) * 0.003) + rng.normal(0, 0.005, n)
    omega = 261.8 + rng.normal(0, 0.6, n)
    angle = 1.0e5 + np.cumsum(omega) * T
    scalar = CounterTorqueObserver(cfg)
    ref = np.array([scalar.update(i, w, a) for i, w, a in
                    zip(current.tolist(), omega.tolist(), angle.tolist(), strict=True)])
    batch = CounterTorqueObserver(cfg)
    w1, q1 = batch.run_batch(current[:20000], omega[:20000], angle[:20000])
    w2, q2 = batch.run_batch(current[20000:], omega[20000:], angle[20000:])  # continues
    q = np.concatenate([q1, q2])
    w = np.concatenate([w1, w2])
    # The compiled recursion performs update()'s operations in its order: bit for bit,
    # over a batch of any length and across calls.
    assert np.array_equal(q, ref[:, 1]) and np.array_equal(w, ref[:, 0])
    assert batch.s == scalar.s and batch.last_input == scalar.last_input
    # and a short batch continuing the per-sample path's state
    small = CounterTorqueObserver(cfg)
    small.s, small.last_angle, small.last_input = list(scalar.s), scalar.last_angle, \
        scalar.last_input
    more = CounterTorqueObserver(cfg)
    more.s, more.last_angle, more.last_input = list(scalar.s), scalar.last_angle, \
        scalar.last_input
    w16, q16 = small.run_batch(current[:16], omega[:16], angle[-1] + np.cumsum(omega[:16]) * T)
    one = np.array([more.update(i, w, a) for i, w, a in zip(
        current[:16].tolist(), omega[:16].tolist(),
        (angle[-1] + np.cumsum(omega[:16]) * T).tolist(), strict=True)])
    assert np.array_equal(w16, one[:, 0]) and np.array_equal(q16, one[:, 1])


def test_predict_skips_the_correction(table1_motor):
    obs = CounterTorqueObserver(ObserverConfig(table1_motor, T))
    obs.update(0.8, 261.8)
    prior = list(obs.prior)
    est = obs.predict()
    assert est == (prior[0], prior[1])
    expected = obs.model.Ad @ prior + obs.model.Bd * obs.last_input
    np.testing.assert_allclose(obs.prior, expected, rtol=1e-12)


@pytest.mark.parametrize("measurement", ["speed", "angle"])
def test_reported_variance_matches_monte_carlo(table1_motor, measurement):
    m = table1_motor
    noise = encoder_noise_std(4096, T, measurement)
    cfg = ObserverConfig(m, T, measurement=measurement, measurement_noise_std=noise,
                         current_noise_std=0.005)
    rng = np.random.default_rng(3)
    n, w0, Q = 60000, 261.8, 0.02
    I_ss = (Q + m.viscous_friction * w0 + m.coulomb_friction) / m.torque_constant
    angle = w0 * T * np.arange(n) + (rng.normal(0, noise, n) if measurement == "angle" else 0)
    omega = w0 + (rng.normal(0, noise, n) if measurement == "speed" else 0)
    current = I_ss + rng.normal(0, 0.005, n)
    _, q = CounterTorqueObserver(cfg).run_batch(current, np.full(n, w0) if measurement ==
                                                "angle" else omega, angle)
    measured = np.std(q[5000:])
    predicted = math.sqrt(ObserverModel.from_config(cfg).counter_torque_variance())
    assert measured == pytest.approx(predicted, rel=0.15)


@given(st.floats(1.0, 300.0), st.floats(1.0, 300.0))
@settings(max_examples=50, deadline=None)
def test_any_pole_pair_is_placed_even_repeated_or_close(table1_motor, p1, p2):
    model = ObserverModel.from_config(ObserverConfig(table1_motor, T, (p1, p2)))
    eig = np.sort(np.linalg.eigvals(model.error_dynamics).real)
    # A repeated (defective) eigenvalue is sensitive to rounding: sqrt(eps) ~ 1e-8.
    np.testing.assert_allclose(eig, np.sort(np.exp(-np.array([p1, p2]) * T)), atol=1e-7)


def plain_state_space(obs, current, omega, angle):
    """Reference: the current-estimator recursion in physical coordinates (numpy)."""
    m, cfg = obs.model, obs.config
    angle_mode = cfg.measurement == "angle"
    x = None
    out = []
    for i, w, a in zip(current, omega, angle, strict=True):
        u = cfg.motor.torque_constant * i - cfg.motor.coulomb_friction * np.sign(w)
        y = a if angle_mode else w
        if x is None:
            q0 = u - cfg.motor.viscous_friction * w
            x = np.array([a, w, q0] if angle_mode else [w, q0])
        post = x + m.M * (y - x[0])
        out.append((post[-2], post[-1]))
        x = m.Ad @ post + m.Bd * u
    return np.array(out)


@pytest.mark.parametrize("measurement,poles", [
    ("speed", (12.0, 12.0)), ("speed", (12.0, 12.000001)), ("angle", (12.0, 12.0, 12.0)),
    ("angle", (12.0, 105.0, 105.0)), ("angle", (30.0, 30.0 + 1e-9, 400.0))])
def test_repeated_and_close_poles_run_like_the_plain_state_space_form(table1_motor,
                                                                      measurement, poles):
    """Defect: close or repeated poles were refused ("no real modal form")."""
    cfg = ObserverConfig(table1_motor, T, poles, measurement)
    rng = np.random.default_rng(1)
    n = 3000
    current = 0.85 + rng.normal(0, 0.005, n)
    omega = 261.8 + rng.normal(0, 0.6, n)
    angle = np.cumsum(omega) * T
    obs = CounterTorqueObserver(cfg)
    got = np.array([obs.update(i, w, a) for i, w, a in zip(current, omega, angle, strict=True)])
    want = plain_state_space(CounterTorqueObserver(cfg), current, omega, angle)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-10)
    batch = CounterTorqueObserver(cfg)
    w, q = batch.run_batch(current, omega, angle)
    np.testing.assert_allclose(w, got[:, 0], rtol=1e-12)
    np.testing.assert_allclose(q, got[:, 1], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("kwargs,match", [
    ({"poles": (12.0,)}, r"needs 2 poles"),
    ({"poles": (-12.0, 105.0)}, r"poles\[0\] = -12: allowed range \(0, "),
    ({"poles": (12.0, 5000.0)}, r"poles\[1\] = 5000"),
    ({"sample_period": 0.0}, r"sample_period = 0: allowed range \(0, 1\] \[s\]"),
    ({"measurement": "torque"}, r"measurement = 'torque': must be one of"),
    ({"current_noise_std": -1.0}, r"current_noise_std = -1"),
])
def test_invalid_settings_are_refused_by_name(table1_motor, kwargs, match):
    with pytest.raises(ConfigError, match=match):
        ObserverConfig(table1_motor, **kwargs)


def test_invalid_motor_parameters_are_refused_by_name():
    from wind_vector_estimator.core.rotor.observer import MotorParameters
    with pytest.raises(ConfigError, match=r"inertia = 0: allowed range \[1e-08, 1\] \[kg m\^2\]"):
        MotorParameters(0.0, 1e-6, 1e-3, 0.03)
    with pytest.raises(ConfigError, match=r"torque_constant = nan: must be finite"):
        MotorParameters(1e-4, 1e-6, 1e-3, float("nan"))


@pytest.mark.parametrize("inertia", [1e-8, 2e-7, 1e-5, 1.0])
@pytest.mark.parametrize("measurement", ["speed", "angle"])
def test_small_and_large_rotors_are_designed_without_ill_conditioning(inertia, measurement):
    """The design runs in scaled coordinates (torque / inertia): no LinAlgWarning (an
    error in this test suite) and the poles placed, from 1e-8 to 1 kg m^2."""
    from wind_vector_estimator.core.rotor.observer import MotorParameters

    cfg = ObserverConfig(MotorParameters(inertia, 1e-6, 1e-3, 0.01), T, measurement=measurement,
                         measurement_noise_std=1e-3, current_noise_std=0.005)
    model = ObserverModel.from_config(cfg)
    eig = np.sort(np.linalg.eigvals(model.scaled_error_dynamics).real)
    np.testing.assert_allclose(eig, np.sort(np.exp(-np.array(cfg.poles) * T)), atol=1e-9)
    assert model.counter_torque_variance() > 0.0
    CounterTorqueObserver(cfg).update(0.5, 300.0, 0.0)


def test_the_electrical_power_input_runs_batch_and_per_sample_alike():
    """ESC telemetry: battery current and bus voltage drive the observer through the DC
    motor model; both paths agree to rounding, and Q_hat settles at the motor's torque
    minus the inertia's share (here a constant speed: all of it)."""
    from wind_vector_estimator.core.rotor.drive import DriveConfig, DriveTorque
    from wind_vector_estimator.core.rotor.observer import MotorParameters

    motor = MotorParameters(2.2e-5, 0.0, 0.0, 8.06e-3)
    drive = DriveConfig("electrical_power", 1.0, 0.173)
    cfg = ObserverConfig(motor, 0.002, (15.0, 30.0), "speed", drive=drive)
    rng = np.random.default_rng(3)
    n = 5000
    current = 6.0 + rng.normal(0, 0.03, n)
    voltage = 15.5 + rng.normal(0, 0.05, n)
    omega = 900.0 + rng.normal(0, 5.0, n)
    scalar = CounterTorqueObserver(cfg)
    ref = np.array([scalar.update(i, w, 0.0, u) for i, w, u in
                    zip(current.tolist(), omega.tolist(), voltage.tolist(), strict=True)])
    batch = CounterTorqueObserver(cfg)
    w_b, q_b = batch.run_batch(current, omega, None, voltage)
    np.testing.assert_allclose(q_b, ref[:, 1], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(w_b, ref[:, 0], rtol=1e-12)
    torque = DriveTorque(drive, 8.06e-3, 0.0).torque(6.0, 900.0, 15.5)
    assert np.mean(q_b[2000:]) == pytest.approx(torque, rel=2e-3)
