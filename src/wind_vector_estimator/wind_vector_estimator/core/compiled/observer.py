"""The counter-torque observer's regular-run recursion (method eqs. 13-15), compiled.

In the triangular coordinates s of :class:`~..rotor.observer.CounterTorqueObserver`
(prior r = W s), one sample k with input u[k] and measurement y[k] gives

    innovation = y[k] - (W s[k])_0
    omega_hat  = (W s[k])_{n-2} + M_{n-2} innovation,   Q_hat = (W s[k])_{n-1} + M_{n-1} innovation
    s_i[k+1]   = (h_u,i u[k] + h_y,i y[k]) + sum_{j > i} T_ij s_j[k] + T_ii s_i[k]

with the operations in the order of ``CounterTorqueObserver.update``, so the results are
the per-sample path's bit for bit. The drive torque u (eq. 1 with the Coulomb friction as
a known input, or its electrical-power form) is that of ``DriveTorque.torque``.
"""

from __future__ import annotations

import math

import numba

from wind_vector_estimator.core.compiled.coefficients import INLINE_JIT, NO_REFCOUNT_JIT


@numba.njit(**INLINE_JIT)
def row(W, j, s):
    """(W s)_j, summed as CounterTorqueObserver._row."""
    value = W[j, 0] * s[0]
    for i in range(1, len(s)):
        value = value + W[j, i] * s[i]
    return value


@numba.njit(**INLINE_JIT)
def drive_torque(current, angular_velocity, voltage, drive):
    """DriveTorque.torque: u [N m]; ``drive`` = (electrical power input 0/1, K, T_c, eta_e,
    r = R / K_e^2, min_speed)."""
    w = angular_velocity
    sign = 1.0 if w > 0.0 else (-1.0 if w < 0.0 else 0.0)
    if drive[0] == 0.0:
        return drive[1] * current - drive[2] * sign
    p = voltage * current
    p = p * drive[3] if p >= 0.0 else p / drive[3]
    w = w if w > drive[5] else drive[5]
    disc = w * w + 4.0 * drive[4] * p
    disc = disc if disc > 0.0 else 0.0
    return 2.0 * p / (w + math.sqrt(disc)) - drive[2] * sign


@numba.njit(**INLINE_JIT)
def update(s, new, u, y, T, hu, hy, W, M):
    """One sample of CounterTorqueObserver.update from the state ``s`` (advanced in place;
    ``new`` is scratch of its length): (omega_hat, Q_hat, predicted speed)."""
    order = len(s)
    innovation = y - row(W, 0, s)
    prior_speed = row(W, order - 2, s)
    omega = prior_speed + M[order - 2] * innovation
    q = row(W, order - 1, s) + M[order - 1] * innovation
    for i in range(order - 1, -1, -1):
        drive = hu[i] * u + hy[i] * y
        for j in range(i + 1, order):
            drive = drive + T[i, j] * s[j]
        new[i] = drive + T[i, i] * s[i]
    for i in range(order):
        s[i] = new[i]
    return omega, q, prior_speed


@numba.njit(**NO_REFCOUNT_JIT)
def observer_kernel(u, y, s, T, hu, hy, W, M, out, new):
    """Run the recursion over the samples (u[k], y[k]) from the state ``s`` (updated in
    place to the state after the last sample); ``out`` (3, n) receives omega_hat, Q_hat
    and the predicted speed (W s[k])_{n-2} before each sample; ``new`` is scratch of the
    length of ``s``."""
    for k in range(len(u)):
        out[0, k], out[1, k], out[2, k] = update(s, new, u[k], y[k], T, hu, hy, W, M)
