"""The counter-torque observer's regular-run recursion (method eqs. 13-15), compiled.

In the triangular coordinates s of :class:`~..rotor.observer.CounterTorqueObserver`
(prior r = W s), one sample k with input u[k] and measurement y[k] gives

    innovation = y[k] - (W s[k])_0
    omega_hat  = (W s[k])_{n-2} + M_{n-2} innovation,   Q_hat = (W s[k])_{n-1} + M_{n-1} innovation
    s_i[k+1]   = (h_u,i u[k] + h_y,i y[k]) + sum_{j > i} T_ij s_j[k] + T_ii s_i[k]

with the operations in the order of ``CounterTorqueObserver.update``, so the results are
the per-sample path's bit for bit.
"""

from __future__ import annotations

import numba
import numpy as np

from wind_vector_estimator.core.compiled.coefficients import JIT


@numba.njit(**JIT)
def _row(W, j, s):
    value = W[j, 0] * s[0]
    for i in range(1, len(s)):
        value = value + W[j, i] * s[i]
    return value


@numba.njit(**JIT)
def observer_kernel(u, y, s, T, hu, hy, W, M, out):
    """Run the recursion over the samples (u[k], y[k]) from the state ``s`` (updated in
    place to the state after the last sample); ``out`` (3, n) receives omega_hat, Q_hat
    and the predicted speed (W s[k])_{n-2} before each sample."""
    order = len(s)
    new = np.empty(order)
    m_w, m_q = M[order - 2], M[order - 1]
    for k in range(len(u)):
        innovation = y[k] - _row(W, 0, s)
        prior_speed = _row(W, order - 2, s)
        out[0, k] = prior_speed + m_w * innovation
        out[1, k] = _row(W, order - 1, s) + m_q * innovation
        out[2, k] = prior_speed
        for i in range(order - 1, -1, -1):
            drive = hu[i] * u[k] + hy[i] * y[k]
            for j in range(i + 1, order):
                drive = drive + T[i, j] * s[j]
            new[i] = drive + T[i, i] * s[i]
        for i in range(order):
            s[i] = new[i]
