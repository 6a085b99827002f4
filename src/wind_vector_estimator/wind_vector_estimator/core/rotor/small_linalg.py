"""The two dense-matrix functions the observer's design needs, for its 2x2 to 4x4
matrices, in numpy (scipy.linalg's import costs every node and wind_replay 0.1-0.2 s at
start, for these two calls).

* :func:`matrix_exponential`: e^A by scaling and squaring of the Taylor series, used
  for the zero-order-hold discretisation [Ad Bd; 0 1] = exp([A B; 0 0] T) (method eq. 8);
* :func:`discrete_lyapunov`: the X with X = A X A' + Q (the steady-state covariance of
  x[k+1] = A x[k] + w[k], Cov w = Q), by the Kronecker form
  (I - A (x) A) vec X = vec Q.

Both agree with scipy.linalg's ``expm`` and ``solve_discrete_lyapunov`` to rounding
(test/core/rotor/test_small_linalg.py).
"""

from __future__ import annotations

import math

import numpy as np

#: The scaled matrix's norm bound: its Taylor series then converges within ~20 terms.
_TAYLOR_NORM = 0.5


def matrix_exponential(A: np.ndarray) -> np.ndarray:
    """e^A of a small square matrix: e^A = (e^(A / 2^s))^(2^s) with ||A|| / 2^s <= 1/2 and
    e^B = sum_k B^k / k! summed until a term no longer changes the sum."""
    A = np.asarray(A, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"matrix_exponential: a square matrix, got shape {A.shape}")
    if not np.isfinite(A).all():
        raise ValueError("matrix_exponential: the matrix has a non-finite entry")
    norm = float(np.abs(A).sum(axis=1).max()) if A.size else 0.0
    s = max(0, math.ceil(math.log2(norm / _TAYLOR_NORM))) if norm > _TAYLOR_NORM else 0
    B = A / 2.0 ** s
    E = np.eye(len(A))
    term = np.eye(len(A))
    for k in range(1, 40):
        term = term @ B / k
        if not np.any(np.abs(term) > np.finfo(float).eps * 0.5 * np.abs(E)):
            break
        E = E + term
    for _ in range(s):
        E = E @ E
    return E


def discrete_lyapunov(A: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """X with X = A X A' + Q (A stable: its eigenvalues inside the unit circle)."""
    A, Q = np.asarray(A, dtype=float), np.asarray(Q, dtype=float)
    n = len(A)
    lhs = np.eye(n * n) - np.kron(A, A)
    return np.linalg.solve(lhs, Q.reshape(-1)).reshape(n, n)
