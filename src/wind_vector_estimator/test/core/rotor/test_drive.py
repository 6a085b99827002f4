import math

import numpy as np
import pytest

from wind_vector_estimator.core.rotor.drive import DriveConfig, DriveTorque
from wind_vector_estimator.core.validation import ConfigError

K_E, R = 8.06e-3, 0.173   # the TU Delft motor's constants (Kv ~ 1185 rpm/V)


def dc_motor(duty, bus_voltage, omega, k_e=K_E, resistance=R):
    """An ESC (lossless buck converter) driving a DC-equivalent motor: the phase current
    from d U = K_e omega + R I_m, the battery current I = d I_m, the torque K_e I_m."""
    phase = (duty * bus_voltage - k_e * omega) / resistance
    return duty * phase, k_e * phase


def test_current_input_is_k_i_minus_coulomb_friction_bit_for_bit():
    drive = DriveTorque(DriveConfig(), 30.2e-3, 1.5e-3)
    rng = np.random.default_rng(1)
    current, omega = rng.normal(0.4, 0.3, 200), rng.normal(0.0, 300.0, 200)
    want = 30.2e-3 * current - 1.5e-3 * np.sign(omega)
    assert np.array_equal(drive.torque_batch(current, omega), want)
    assert [drive.torque(i, w) for i, w in zip(current, omega, strict=True)] == want.tolist()
    assert drive.torque(0.5, 100.0, voltage=math.nan) == 30.2e-3 * 0.5 - 1.5e-3


@pytest.mark.parametrize("duty", [0.3, 0.6, 1.0])
@pytest.mark.parametrize("speed_fraction", [0.5, 0.8, 0.95])
def test_electrical_power_gives_the_dc_motors_torque_from_battery_side_telemetry(
        duty, speed_fraction):
    """The power balance recovers the motor's torque from (U, I_batt, omega) without the
    duty, at every duty and speed (the constant-efficiency torque P / omega does not)."""
    U = 15.5
    omega = speed_fraction * duty * U / K_E  # a fraction of the no-load speed: motoring
    current, true_torque = dc_motor(duty, U, omega)
    drive = DriveTorque(DriveConfig("electrical_power", 1.0, R), K_E, 0.0)
    assert drive.torque(current, omega, U) == pytest.approx(true_torque, rel=1e-12)
    constant = DriveTorque(DriveConfig("electrical_power", 1.0, 0.0), K_E, 0.0)
    loss = 1.0 - constant.torque(current, omega, U) / true_torque
    assert loss < -0.01  # P / omega overstates the torque by the copper loss, > 1 % here


def test_electrical_power_details():
    drive = DriveTorque(DriveConfig("electrical_power", 0.9, R), K_E, 2e-3)
    r = R / K_E ** 2
    assert drive.loss_coefficient == pytest.approx(r)
    U, current, omega = 15.0, 6.0, 800.0
    q = drive.torque(current, omega, U) + 2e-3
    assert q * omega + r * q * q == pytest.approx(0.9 * U * current, rel=1e-12)  # balance
    # stopped or reversed rotor: the speed floored at min_speed (30 rad/s), finite
    for w in (0.0, -50.0):
        q = drive.torque(current, w, U) + 2e-3 * np.sign(w)
        assert q * 30.0 + r * q * q == pytest.approx(0.9 * U * current, rel=1e-12)
    assert drive.torque(0.0, -50.0, U) == 2e-3
    # regeneration: P / eta reaches the motor; the discriminant is floored at 0
    q = drive.torque(-1.0, omega, U) + 2e-3
    assert q < 0.0 and q * omega + r * q * q == pytest.approx(-U / 0.9, rel=1e-12)
    assert math.isfinite(drive.torque(-1e4, omega, U))
    # constant efficiency at low speed: the speed is floored at min_speed
    flat = DriveTorque(DriveConfig("electrical_power", 0.8, 0.0, min_speed=30.0), K_E, 0.0)
    assert flat.torque(1.0, 5.0, 10.0) == pytest.approx(0.8 * 10.0 / 30.0)
    assert flat.torque(1.0, 100.0, 10.0) == pytest.approx(0.8 * 10.0 / 100.0)


def test_per_sample_and_batch_give_the_same_numbers_bit_for_bit():
    rng = np.random.default_rng(2)
    n = 500
    current = rng.normal(3.0, 4.0, n)
    omega = rng.uniform(-50.0, 1200.0, n)
    voltage = rng.uniform(10.0, 17.0, n)
    for config in (DriveConfig("electrical_power", 0.87, R),
                   DriveConfig("electrical_power", 1.0, 0.0), DriveConfig()):
        drive = DriveTorque(config, K_E, 1e-3)
        batch = drive.torque_batch(current, omega, voltage)
        scalar = [drive.torque(i, w, u) for i, w, u in zip(current, omega, voltage,
                                                             strict=True)]
        assert batch.tolist() == scalar


@pytest.mark.parametrize("kwargs,match", [
    ({"torque_input": "power"}, "torque_input"),
    ({"efficiency": 0.0}, "efficiency"),
    ({"efficiency": 1.2}, "efficiency"),
    ({"winding_resistance": -0.1}, "winding_resistance"),
])
def test_invalid_drive_settings_name_the_field(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        DriveConfig(**kwargs)
