"""The fusion's check of a rotor's estimates (:func:`..fusion.base.checked_batches`),
compiled: one pass over its arrays, no temporaries.

A sample is usable when every number the fusion reads is finite and in range (the
comparisons of ``..fusion.base._good``: ``a <= b`` is false for NaN)::

    |V_p| <= max_vp,  0 <= Var V_p <= max_var,  0 <= sigma^2 <= max_var,
    |mu| <= max_vp,   |rho| < 1,               |omega| <= max_omega
"""

from __future__ import annotations

import numba

from wind_vector_estimator.core.compiled.coefficients import NO_REFCOUNT_JIT


@numba.njit(**NO_REFCOUNT_JIT)
def all_usable(vp, var, noise, mu, rho, omega, max_vp, max_var, max_omega):
    """Is every sample of the arrays (n,) usable (see the module docstring)? (Without
    branches, so that the compiler vectorises the loop.)"""
    good = True
    for k in range(vp.shape[0]):
        good &= ((abs(vp[k]) <= max_vp) & (var[k] >= 0.0) & (var[k] <= max_var)
                 & (noise[k] >= 0.0) & (noise[k] <= max_var) & (abs(mu[k]) <= max_vp)
                 & (abs(rho[k]) < 1.0) & (abs(omega[k]) <= max_omega))
    return good
