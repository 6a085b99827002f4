"""Unit tests of the pure estimation core (no ROS graph needed)."""

from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="session")
def apce_9x75():
    """(C_Q map, C_F map) of the shipped APC 9x7.5E UIUC data."""
    from wind_vector_estimator.core.propeller.uiuc import load_uiuc

    return load_uiuc(DATA / "apce_9x7.5_uiuc.csv")


@pytest.fixture(scope="session")
def table1_motor():
    """Rotor 1 of the paper's Table 1."""
    from wind_vector_estimator.core.rotor.observer import MotorParameters

    return MotorParameters(inertia=7.2e-5, viscous_friction=6.0e-6, coulomb_friction=1.5e-3,
                           torque_constant=30.2e-3)


@pytest.fixture(scope="session")
def simulate_motor():
    """The independent test plant (see :func:`_simulate_motor`)."""
    return _simulate_motor


def _simulate_motor(motor, current, load, omega0, T, substeps=50, angle0=0.0):
    """Independent plant for tests: eq. 1 by RK4 with ZOH current and load.

    Returns (omega, angle) at the sample instants 0..N-1 (omega0 at 0)."""
    import numpy as np

    def f(w, i, q):
        sign = np.sign(w)
        return (motor.torque_constant * i - q - motor.viscous_friction * w
                - motor.coulomb_friction * sign) / motor.inertia

    n = len(current)
    omega, angle = np.empty(n), np.empty(n)
    w, th = omega0, angle0
    h = T / substeps
    for k in range(n):
        omega[k], angle[k] = w, th
        for _ in range(substeps):
            k1 = f(w, current[k], load[k])
            k2 = f(w + 0.5 * h * k1, current[k], load[k])
            k3 = f(w + 0.5 * h * k2, current[k], load[k])
            k4 = f(w + h * k3, current[k], load[k])
            th += h * (w + h * (k1 + k2 + k3) / 6.0)
            w += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
    return omega, angle
