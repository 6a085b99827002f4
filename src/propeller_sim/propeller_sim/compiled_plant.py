"""One sample period of a rotor plant (eq. 1, RK4 with the current held), compiled.

The arithmetic of :meth:`propeller_sim.plant.RotorPlant.step` and
:meth:`~propeller_sim.plant.RotorPlant.acceleration`, with the aerodynamic torque of
:meth:`~propeller_sim.plant.PropellerModel.torque` (the C_Q map continued beyond its J
range as :func:`propeller_sim.plant.extended`), on the map's packed curves
(:mod:`wind_vector_estimator.core.compiled.coefficients`). The inflow comes from the
caller: ``inflow[3 k + m]`` at s = k h + (0, h / 2, h)[m] of sub-step k, the points
RotorPlant.step asks for.
"""

from __future__ import annotations

import math

import numba

from wind_vector_estimator.core.compiled.coefficients import NO_REFCOUNT_JIT, _blend, _bracket

#: as propeller_sim.plant.REVERSE_SECANT
REVERSE_SECANT = 0.3


@numba.njit(**NO_REFCOUNT_JIT)
def extended(J, rpm, offset, levels, cubic, cubic_off, own, pair, hints):
    """propeller_sim.plant.extended: the coefficient (+ ``offset``, a map shifted by a
    constant: evaluation.OffsetMap) at (J, rpm), continued linearly beyond the map's J
    range."""
    i, t = _bracket(levels, rpm)
    if t == 0.0:
        lo, hi = own[i, 0], own[i, 3]
    else:
        lo, hi = pair[i, 0], pair[i, 3]
    if J < lo:
        ref = min(lo + REVERSE_SECANT, hi)
        c_lo = _blend(cubic, cubic_off, i, t, lo, hints, 0)[0] + offset
        c_ref = _blend(cubic, cubic_off, i, t, ref, hints, 0)[0] + offset
        return c_lo + min((c_ref - c_lo) / (ref - lo), 0.0) * (J - lo)
    if J > hi:
        c_hi, s_hi = _blend(cubic, cubic_off, i, t, hi, hints, 0)
        return c_hi + offset + min(s_hi, 0.0) * (J - hi)
    return _blend(cubic, cubic_off, i, t, J, hints, 0)[0] + offset


@numba.njit(**NO_REFCOUNT_JIT)
def acceleration(w, current, vp, motor, propeller, levels, cubic, cubic_off, own, pair,
                 hints):
    """RotorPlant.acceleration: d(omega)/dt [rad/s^2]; ``motor`` = (inertia, viscous
    friction, Coulomb friction, torque constant), ``propeller`` = (diameter, air density,
    diameter^5 as Python computes it, the C_Q map's offset)."""
    inertia, viscous, coulomb, kt = motor[0], motor[1], motor[2], motor[3]
    D, rho, D5, offset = propeller[0], propeller[1], propeller[2], propeller[3]
    n = w / (2.0 * math.pi)
    q = 0.0
    if n != 0.0:
        J = vp / (abs(n) * D)
        q = extended(J, 60.0 * abs(n), offset, levels, cubic, cubic_off, own, pair, hints) \
            * rho * n * abs(n) * D5
    drive = kt * current - q - viscous * w
    if w == 0.0:
        if abs(drive) <= coulomb:
            return 0.0
        return (drive - math.copysign(coulomb, drive)) / inertia
    return (drive - math.copysign(coulomb, w)) / inertia


@numba.njit(**NO_REFCOUNT_JIT)
def step(w, th, current, inflow, period, substeps, motor, propeller, levels, cubic,
         cubic_off, own, pair, hints):
    """RotorPlant.step: (omega, angle) after one period [rad/s, rad]."""
    h = period / substeps
    for k in range(substeps):
        v0, vm, v1 = inflow[3 * k], inflow[3 * k + 1], inflow[3 * k + 2]
        k1 = acceleration(w, current, v0, motor, propeller, levels, cubic, cubic_off, own,
                          pair, hints)
        k2 = acceleration(w + 0.5 * h * k1, current, vm, motor, propeller, levels, cubic,
                          cubic_off, own, pair, hints)
        k3 = acceleration(w + 0.5 * h * k2, current, vm, motor, propeller, levels, cubic,
                          cubic_off, own, pair, hints)
        k4 = acceleration(w + h * k3, current, v1, motor, propeller, levels, cubic,
                          cubic_off, own, pair, hints)
        w_new = w + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0
        th += h * (w + h * (k1 + k2 + k3) / 6.0)
        if w != 0.0 and w_new * w < 0.0:  # stopping: Coulomb friction holds it at rest
            w_new = 0.0
        w = w_new
    return w, th
