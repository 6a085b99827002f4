"""Fixtures of the package's tests (which read no file outside the package)."""

import os
import tempfile
from pathlib import Path

import numpy as np
import pytest

# DDS discovery stays on loopback, also for code that runs before the session fixture.
os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
# The propeller fits' cache (core.propeller.fit_cache) in a directory of this test run,
# never the user's ~/.cache/windvec (WINDVEC_CACHE_DIR=off: no cache); the processes the
# tests start inherit it.
_cache = os.environ.get("WINDVEC_CACHE_DIR", "")
if _cache.strip().lower() != "off" and "windvec-test-cache-" not in _cache:
    _FIT_CACHE = tempfile.TemporaryDirectory(prefix="windvec-test-cache-")
    os.environ["WINDVEC_CACHE_DIR"] = _FIT_CACHE.name
# Import, not pytest_plugins: works from the repo root and from colcon test.
from wind_vector_estimator.testing.fixtures import ros_domain_id  # noqa: E402,F401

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


@pytest.fixture
def paper_params(tmp_path):
    """The paper's rig and scenario as a params file (wind_vector_estimator.testing.rigs)."""
    from wind_vector_estimator.testing.rigs import write_paper_params

    return write_paper_params(tmp_path)


@pytest.fixture(scope="session")
def simulate_motor():
    """The independent test plant (see :func:`_simulate_motor`)."""
    return _simulate_motor


def _simulate_motor(motor, current, load, omega0, T, substeps=50, angle0=0.0):
    """Independent plant for tests: eq. 1 by RK4 with ZOH current and load.

    Returns (omega, angle) at the sample instants 0..N-1 (omega0 at 0)."""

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


def assert_twins(per_sample, batch, fields, rtol=1e-11, atol=1e-12, exact=("status",)):
    """The one equality pattern for an algorithm's per-sample and batch paths.

    ``per_sample``: a list of NamedTuples (one per sample); ``batch``: a dict of arrays
    named as their fields. Integer fields (``exact``) must be equal, the others within
    ``rtol``/``atol``; every number must be finite.
    """
    for name in fields:
        want = np.array([getattr(r, name) for r in per_sample])
        got = np.asarray(batch[name])
        assert got.shape == want.shape, name
        assert np.all(np.isfinite(got)), name
        if name in exact:
            np.testing.assert_array_equal(got, want, err_msg=name)
        else:
            np.testing.assert_allclose(got, want, rtol=rtol, atol=atol, err_msg=name)


@pytest.fixture(scope="session")
def twins():
    return assert_twins
