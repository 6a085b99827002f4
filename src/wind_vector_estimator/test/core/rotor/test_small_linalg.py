"""The observer design's matrix exponential and discrete Lyapunov solution, against
scipy.linalg (which the core no longer imports at start-up)."""

import numpy as np
import pytest
import scipy.linalg

from wind_vector_estimator.core.rotor.observer import ObserverConfig, ObserverModel
from wind_vector_estimator.core.rotor.small_linalg import discrete_lyapunov, matrix_exponential


def test_the_observer_design_matrices_are_scipys(table1_motor):
    """The zero-order-hold matrices of both measurements (an augmented 3x3 / 4x4 with
    entries of the order of T) and the error statistics agree with scipy's to 1e-14."""
    for measurement in ("speed", "angle"):
        config = ObserverConfig(motor=table1_motor, sample_period=1e-3,
                                measurement=measurement, encoder_counts=4096)
        model = ObserverModel.from_config(config)
        n = len(model.Bd_scaled)
        a = -table1_motor.viscous_friction / table1_motor.inertia
        A = np.array([[a, -1.0], [0.0, 0.0]]) if measurement == "speed" else \
            np.array([[0.0, 1.0, 0.0], [0.0, a, -1.0], [0.0, 0.0, 0.0]])
        aug = np.zeros((n + 1, n + 1))
        aug[:n, :n] = A * 1e-3
        aug[:n, n] = np.eye(n)[1 if measurement == "angle" else 0] * 1e-3
        mine, theirs = matrix_exponential(aug), scipy.linalg.expm(aug)
        assert np.allclose(mine, theirs, rtol=1e-14, atol=1e-18)
        F = model.scaled_error_dynamics
        Q = np.diag(np.arange(1.0, n + 1))
        X = discrete_lyapunov(F, Q)
        assert np.allclose(X, scipy.linalg.solve_discrete_lyapunov(F, Q), rtol=1e-12)
        assert np.allclose(X, F @ X @ F.T + Q, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("scale", [1e-6, 0.3, 3.0, 40.0])
def test_random_matrices_of_any_norm(scale):
    """Scaling and squaring: from a tiny norm to one that needs 7 squarings."""
    rng = np.random.default_rng(int(scale * 10))
    for n in (1, 2, 3, 4):
        A = rng.normal(size=(n, n)) * scale / n
        expected = scipy.linalg.expm(A)
        assert np.allclose(matrix_exponential(A), expected, rtol=1e-12,
                           atol=1e-14 * np.abs(expected).max())
    assert np.array_equal(matrix_exponential(np.zeros((3, 3))), np.eye(3))


def test_stable_random_lyapunov():
    rng = np.random.default_rng(3)
    for n in (2, 3, 4):
        A = rng.normal(size=(n, n))
        A *= 0.9 / np.abs(np.linalg.eigvals(A)).max()
        G = rng.normal(size=(n, n))
        Q = G @ G.T
        X = discrete_lyapunov(A, Q)
        assert np.allclose(X, A @ X @ A.T + Q, rtol=1e-11, atol=1e-12)
        assert np.allclose(X, X.T, rtol=1e-11, atol=1e-12)


def test_bad_matrices_are_clear_errors():
    with pytest.raises(ValueError, match="square"):
        matrix_exponential(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="non-finite"):
        matrix_exponential(np.array([[np.nan]]))
