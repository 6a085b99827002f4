"""Propulsion wrench (eqs. W1-W3): a quadrotor's forces, moments, reaction torques."""

import numpy as np
import pytest

from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.core.vehicle.wrench import (
    PropulsionWrench,
    RotorGeometry,
    WrenchStatus,
    wrench_status,
    wrench_status_columns,
    wrench_status_one,
)

L = 0.25
UP = (0.0, 0.0, 1.0)


def quad():
    """'+' quadrotor: front/back spin clockwise (-1), left/right counter-clockwise (+1)."""
    return RotorGeometry(((L, 0.0, 0.0), (0.0, L, 0.0), (-L, 0.0, 0.0), (0.0, -L, 0.0)),
                         (UP,) * 4, (-1, 1, -1, 1), ("front", "left", "back", "right"))


def test_hover_equal_rotors_lift_without_torque():
    w, cov = PropulsionWrench(quad()).compute_one([2.0] * 4, [0.0] * 4, [0.03] * 4, [0.0] * 4)
    np.testing.assert_allclose(w, [0.0, 0.0, 8.0, 0.0, 0.0, 0.0], atol=1e-15)
    assert np.all(cov == 0.0)


def test_moments_of_the_thrusts_and_reaction_torques_have_the_right_signs():
    wrench = PropulsionWrench(quad())
    # front rotor only: r x F = (L, 0, 0) x (0, 0, F) = (0, -L F, 0) (nose down);
    # it turns clockwise about +z, so the body gets +Q about z
    w, _ = wrench.compute_one([2.0, 0, 0, 0], [0] * 4, [0.03, 0, 0, 0], [0] * 4)
    np.testing.assert_allclose(w, [0.0, 0.0, 2.0, 0.0, -L * 2.0, 0.03], atol=1e-15)
    # left rotor, counter-clockwise: roll (0, L, 0) x (0, 0, F) = (L F, 0, 0), yaw -Q
    w, _ = wrench.compute_one([0, 2.0, 0, 0], [0] * 4, [0, 0.03, 0, 0], [0] * 4)
    np.testing.assert_allclose(w, [0.0, 0.0, 2.0, L * 2.0, 0.0, -0.03], atol=1e-15)


def test_tilted_axis_gives_a_horizontal_force():
    g = RotorGeometry(((0.0, 0.0, 0.0),), ((1.0, 0.0, 1.0),), (1,))
    w, _ = PropulsionWrench(g).compute_one([2.0], [0.0], [0.0], [0.0])
    np.testing.assert_allclose(w[:3], [np.sqrt(2.0), 0.0, np.sqrt(2.0)], rtol=1e-15)


def test_covariance_is_the_linear_propagation_and_matches_monte_carlo():
    wrench = PropulsionWrench(quad())
    var_f, var_q = np.array([0.01, 0.04, 0.02, 0.03]), np.array([1e-6, 2e-6, 1e-6, 3e-6])
    _, cov = wrench.compute_one([2.0] * 4, var_f, [0.03] * 4, var_q)
    rng = np.random.default_rng(3)
    f = 2.0 + np.sqrt(var_f) * rng.standard_normal((40000, 4))
    q = 0.03 + np.sqrt(var_q) * rng.standard_normal((40000, 4))
    w, _ = wrench.compute(f, np.zeros_like(f), q, np.zeros_like(q))
    np.testing.assert_allclose(np.cov(w.T), cov, rtol=0.05, atol=2e-5)
    assert cov[2, 2] == pytest.approx(var_f.sum(), rel=1e-12)


def test_unobserved_thrust_is_capped_and_stays_positive_semidefinite():
    _, cov = PropulsionWrench(quad()).compute_one([0.0] * 4, [UNOBSERVED_VARIANCE] * 4,
                                                  [0.0] * 4, [0.0] * 4)
    assert np.all(np.diag(cov) <= UNOBSERVED_VARIANCE)
    assert cov[2, 2] == UNOBSERVED_VARIANCE
    assert np.linalg.eigvalsh(cov).min() > -1e-6 * UNOBSERVED_VARIANCE


def test_status_is_the_worst_of_the_rotors():
    ok, sat, stalled = RotorStatus.OK, RotorStatus.SATURATED, RotorStatus.STALLED
    status = wrench_status(np.array([[ok, ok], [ok, sat], [sat, stalled], [ok, ok]]),
                           np.array([[1, 1], [1, 1], [1, 1], [1, 0]], dtype=bool))
    assert status.tolist() == [WrenchStatus.OK, WrenchStatus.DEGRADED, WrenchStatus.INVALID,
                               WrenchStatus.UNAVAILABLE]


@pytest.mark.parametrize("positions, spins, match", [
    (((0.0, 0.0),), (1,), "position"),
    (((0.0, 0.0, 200.0),), (1,), r"position\[2\]"),
    (((0.0, 0.0, 0.0),), (0,), "spin"),
])
def test_bad_geometry_is_refused_naming_the_rotor(positions, spins, match):
    with pytest.raises(ConfigError, match=match):
        RotorGeometry(positions, (UP,), spins, ("rotor1",))


def test_one_stamp_status_follows_the_batch_rule():
    rng = np.random.default_rng(6)
    statuses = rng.integers(0, 7, (300, 3))
    available = rng.random((300, 3)) > 0.1
    batch = wrench_status(statuses, available)
    for k in range(300):
        assert wrench_status_one(statuses[k].tolist(), available[k].tolist()) == batch[k]


def test_the_columns_status_is_the_batch_rule():
    """wrench_status_columns (wind_replay's, one array per rotor) is wrench_status, for
    uint8 statuses and for any integers (beyond 0-255: not OK, not unusable)."""
    rng = np.random.default_rng(8)
    statuses = np.where(rng.random((500, 3)) < 0.8, 0, rng.integers(0, 7, (500, 3)))
    statuses[::17, 1] = 300
    statuses[::23, 2] = -1
    available = rng.random((500, 3)) > 0.1
    batch = wrench_status(statuses, available)
    columns = wrench_status_columns(list(statuses.T), list(available.T))
    assert columns.dtype == np.uint8 and np.array_equal(columns, batch)
    small = statuses.clip(0, 6).astype(np.uint8)
    assert np.array_equal(wrench_status_columns(list(small.T), list(available.T)),
                          wrench_status(small, available))
    assert len(set(batch.tolist())) == 4


def test_rows_of_loads_give_the_numbers_of_compute():
    """compute_rows (the loads as rows (2N, M)) gives compute's numbers bit for bit."""
    wrench = PropulsionWrench(quad())
    rng = np.random.default_rng(9)
    f, vf, q, vq = (rng.uniform(0.0, 2.0, (300, 4)) for _ in range(4))
    vf[3, 2] = 1e7
    for only in (False, True):
        w, cov = wrench.compute(f, vf, q, vq, only)
        w2, cov2 = wrench.compute_rows(np.vstack((f.T, q.T)), np.vstack((vf.T, vq.T)), only)
        assert np.array_equal(w, w2) and np.array_equal(cov, cov2)
        x, var = np.hstack((f, q)), np.hstack((vf, vq))
        assert np.array_equal(w, x @ wrench.G.T)
        if only:
            assert np.array_equal(cov, np.minimum(var @ (wrench.G ** 2).T, 1e6))


def test_one_stamp_equals_the_batch_row_to_rounding():
    wrench = PropulsionWrench(quad())
    rng = np.random.default_rng(7)
    f, vf, q, vq = (rng.uniform(0.0, 2.0, (50, 4)) for _ in range(4))
    w, cov = wrench.compute(f, vf, q, vq)
    for k in range(50):
        w1, c1 = wrench.compute_one(f[k], vf[k], q[k], vq[k])
        np.testing.assert_allclose(w1, w[k], rtol=1e-14, atol=1e-15)
        np.testing.assert_allclose(c1, cov[k], rtol=1e-14, atol=1e-15)


def test_variances_only_are_the_capped_covariances_diagonal():
    """compute(variances_only=True) (wind_replay's columns) is the diagonal of the full
    covariance, capped at 1e6 as it is."""
    from wind_vector_estimator.core.vehicle.wrench import PropulsionWrench, RotorGeometry

    geometry = RotorGeometry(((0.2, 0.0, 0.0), (-0.2, 0.0, 0.0), (0.0, 0.2, 0.0)),
                             ((0.0, 0.0, 1.0), (0.0, 0.1, 0.99), (0.1, 0.0, 0.99)),
                             (1, -1, 1), ("a", "b", "c"))
    wrench = PropulsionWrench(geometry)
    rng = np.random.default_rng(5)
    f, q = rng.uniform(1, 3, (50, 3)), rng.uniform(0.01, 0.03, (50, 3))
    var_f, var_q = rng.uniform(0, 0.1, (50, 3)), rng.uniform(0, 1e-4, (50, 3))
    var_f[7, 1] = 1e7   # beyond the cap
    w, cov = wrench.compute(f, var_f, q, var_q)
    w2, var = wrench.compute(f, var_f, q, var_q, variances_only=True)
    np.testing.assert_array_equal(w2, w)
    np.testing.assert_allclose(var, np.diagonal(cov, axis1=1, axis2=2), rtol=1e-14)
    assert var.max() == 1e6
