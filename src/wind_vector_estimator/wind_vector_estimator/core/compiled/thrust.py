"""A rotor's thrust and its variance over arrays (method eqs. 2, T1, T2), compiled.

Per estimate, as ``ThrustModel.loads_batch``: n = |omega_hat| / (2 pi) (0 if not
finite), J clamped to the C_F map's domain at the rpm (0 where the rotor is stalled),

    F = C_F(J, rpm) rho n^2 D^4                          (eq. 2)
    dF/dV_p = (dC_F/dJ) rho n^2 D^4 / (n D)              (eq. T1)
    Var F = (dF/dV_p)^2 Var V_p + (rho n^2 D^4 sigma_CF)^2  (eq. T2)

at least the static thrust squared for a bounded V_p (OUT_OF_RANGE, REVERSE_FLOW), at
most the unobserved variance; a stalled rotor's variance is F^2.
"""

from __future__ import annotations

import math

import numba

from wind_vector_estimator.core.compiled.coefficients import (
    NO_REFCOUNT_JIT,
    _blend,
    _bracket,
    _max,
    _min,
)

_OUT_OF_RANGE, _REVERSE_FLOW = 2, 5


@numba.njit(**NO_REFCOUNT_JIT)
def thrust_kernel(angular_velocity, advance_ratio, inflow_velocity_variance, status,
                  use_status, constants, levels, cubic, cubic_off, own, pair, hints, out):
    """ThrustModel.loads_batch into ``out`` (3, n): thrust, its variance, C_F.

    ``constants``: rho D^4, D, sigma_CF, min_speed, unobserved variance; ``status`` is
    used where ``use_status`` (else the V_p is taken as unbounded)."""
    scale, D, std, min_speed, unobserved = (constants[0], constants[1], constants[2],
                                            constants[3], constants[4])
    two_pi = 2.0 * math.pi
    for k in range(len(angular_velocity)):
        w = angular_velocity[k]
        w = abs(w) if math.isfinite(w) else 0.0
        n = w / two_pi
        rpm = 60.0 * n
        dyn = scale * n * n
        stalled = not w >= min_speed
        i, t = _bracket(levels, rpm)
        if t == 0.0:
            lo, hi = own[i, 0], own[i, 3]
        else:
            lo, hi = pair[i, 0], pair[i, 3]
        J = _min(_max(0.0 if stalled else advance_ratio[k], lo), hi)
        cf, slope = _blend(cubic, cubic_off, i, t, J, hints, 0)
        dfdv = slope * dyn / (1.0 if stalled else n * D)
        model = dyn * std
        var = dfdv * dfdv * inflow_velocity_variance[k] + model * model
        if use_status and status[k] in (_OUT_OF_RANGE, _REVERSE_FLOW):
            static = _blend(cubic, cubic_off, i, t, _min(_max(0.0, lo), hi), hints, 0)[0] * dyn
            var = _max(var, static * static)
        var = _min(var, unobserved)
        f = cf * dyn
        out[0, k] = f
        out[1, k] = f * f if stalled else var
        out[2, k] = cf
