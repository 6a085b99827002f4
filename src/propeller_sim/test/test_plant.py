import math

import pytest

from propeller_sim.plant import PropellerModel, RotorPlant
from wind_vector_estimator.config.build import load_torque_coefficient
from wind_vector_estimator.core.rotor.observer import MotorParameters

MOTOR = MotorParameters(7.2e-5, 6.0e-6, 1.5e-3, 30.2e-3)


@pytest.fixture(scope="module")
def propeller():
    cq = load_torque_coefficient("package://wind_vector_estimator/data/apce_9x7.5_uiuc.csv",
                                 "table")
    return PropellerModel(0.2, 1.2, cq)


def test_steady_state_satisfies_the_motor_equation(propeller):
    omega0, vp = 2500 * 2 * math.pi / 60, 4.5
    q = propeller.torque(omega0, vp)
    current = (q + MOTOR.viscous_friction * omega0 + MOTOR.coulomb_friction) / 30.2e-3
    plant = RotorPlant(MOTOR, propeller, omega0, substeps=4)
    for _ in range(2000):
        plant.step(current, lambda s: vp, 1e-3)
    residual = (MOTOR.torque_constant * current - propeller.torque(plant.omega, vp)
                - MOTOR.viscous_friction * plant.omega - MOTOR.coulomb_friction)
    assert abs(residual) < 1e-9 * MOTOR.torque_constant * current
    assert plant.omega == pytest.approx(omega0, rel=1e-9)
    assert plant.angle == pytest.approx(omega0 * 2.0, rel=1e-9)


def test_acceleration_follows_eq_1(propeller):
    plant = RotorPlant(MOTOR, propeller)
    omega, current, vp = 200.0, 0.5, 3.0
    expected = (MOTOR.torque_constant * current - propeller.torque(omega, vp)
                - MOTOR.viscous_friction * omega - MOTOR.coulomb_friction) / MOTOR.inertia
    assert plant.acceleration(omega, current, vp) == pytest.approx(expected, rel=1e-12)


def test_airflow_from_behind_and_a_stopped_rotor_do_not_break_the_plant(propeller):
    plant = RotorPlant(MOTOR, propeller, 261.8)
    for _ in range(500):
        plant.step(0.3, lambda s: -6.0, 1e-3)  # reverse flow
    assert math.isfinite(plant.omega) and plant.omega > 0
    for _ in range(20000):
        plant.step(0.0, lambda s: 0.0, 1e-3)   # power off in still air: spins down, stops
    assert plant.omega == 0.0
    for _ in range(100):
        plant.step(0.04, lambda s: 0.0, 1e-3)  # 1.2 mN m < T_c: stiction holds it
    assert plant.omega == 0.0
    q, f, J = propeller.loads(0.0, 5.0)
    assert (q, f, J) == (0.0, 0.0, 0.0)


def test_coefficients_continue_beyond_the_table(propeller):
    """Air from behind raises the torque above the static one; beyond the table's end the
    torque keeps falling (windmilling drives the rotor): never a clamped in-range value."""
    lo, hi = propeller.torque_coefficient.domain(2500.0)
    omega = 2500 * 2 * math.pi / 60
    nD = omega / (2 * math.pi) * 0.2
    static = propeller.torque(omega, lo * nD)
    assert propeller.torque(omega, -2.0) > static
    assert propeller.torque(omega, -4.0) > propeller.torque(omega, -2.0)
    end = propeller.torque(omega, hi * nD)
    assert propeller.torque(omega, 1.2 * hi * nD) < end
    # continuous at both ends
    assert propeller.torque(omega, lo * nD - 1e-9) == pytest.approx(static, rel=1e-6)
    assert propeller.torque(omega, hi * nD + 1e-9) == pytest.approx(end, rel=1e-6)


def test_a_rotor_without_power_windmills_in_the_wind(propeller):
    plant = RotorPlant(MOTOR, propeller, 261.8)
    for _ in range(20000):
        plant.step(0.0, lambda s: 8.0, 1e-3)
    assert plant.omega > 10.0  # driven by the air, held up against its friction


def test_the_compiled_step_is_the_rk4_of_acceleration(propeller):
    """RotorPlant.step (compiled) gives bit for bit the classical RK4 of the Python
    acceleration() (eq. 1 with the continued C_Q: _step_python), through reverse flow,
    windmilling, a speed-dependent map's blend, a map shifted by a constant (the Monte
    Carlo's plants) and a spin-down."""
    from propeller_sim.evaluation import OffsetMap

    cq = propeller.torque_coefficient
    blended = cq.__class__.from_arrays(
        "torque_coefficient", [0.0, 0.3, 0.6, 0.9] * 2,
        [0.012, 0.011, 0.008, 0.004, 0.0125, 0.0113, 0.0083, 0.0042],
        rpm=[2000.0] * 4 + [6000.0] * 4)
    for cmap in (cq, blended, OffsetMap(cq, 4e-4)):
        prop = PropellerModel(0.2, 1.2, cmap)
        plant, reference = RotorPlant(MOTOR, prop, 300.0), RotorPlant(MOTOR, prop, 300.0)
        for k in range(10000):
            on = k < 2000                              # then power off in still air
            current = 0.9 if on else 0.0
            vp = 12.0 * math.sin(k * 2e-3) - 2.0 if on else 0.0  # from behind, windmilling
            slope = 100.0 if on else 0.0
            plant.step(current, lambda s, _v=vp, _a=slope: _v + _a * s, 1e-3)
            reference._inflow[:] = plant._inflow  # noqa: SLF001 - the same sub-step inflows
            reference._step_python(current, 1e-3)  # noqa: SLF001 - the Python reference
            assert (plant.omega, plant.angle) == (reference.omega, reference.angle), k
        assert abs(plant.omega) < 1e-2   # spun down by the friction
