"""Rotor estimates made by hand, to drive a fusion method in a test.

:func:`inflow_estimate` is one :class:`RotorEstimate` with a given V_p and variance
(all of it noise, white, unless told); :func:`inflow_arrays` the same over arrays, as
:meth:`RotorEstimator.process_batch` returns them.
"""

from __future__ import annotations

import numpy as np

from wind_vector_estimator.core.rotor.estimator import RotorEstimate
from wind_vector_estimator.core.status import RotorStatus


def inflow_estimate(inflow_velocity: float, variance: float = 1e-4,
                    status: int = RotorStatus.OK, noise_variance: float | None = None,
                    model_error: float = 0.0, correlation: float = 0.0) -> RotorEstimate:
    """A rotor estimate of V_p [m/s] with variance [m^2/s^2]; its noise part
    ``noise_variance`` (default: all of it), model part ``model_error`` (signed 1 sigma
    [m/s]) and the noise's AR(1) coefficient ``correlation``. Other fields are 0."""
    noise = variance if noise_variance is None else noise_variance
    return RotorEstimate(int(status), 0.0, 0.0, float(inflow_velocity), float(variance), 0.0,
                         0.0, 0.0, float(noise), float(model_error), float(correlation))


def inflow_estimates(inflow_velocities, variances, statuses=None, **kwargs):
    """One :func:`inflow_estimate` per rotor (a tuple, for ``FusionMethod.update``)."""
    statuses = statuses or (RotorStatus.OK,) * len(inflow_velocities)
    return tuple(inflow_estimate(vp, var, st, **kwargs) for vp, var, st in
                 zip(inflow_velocities, variances, statuses, strict=True))


def inflow_arrays(inflow_velocity, variance, status=None, noise_variance=None,
                  model_error=0.0, correlation=0.0) -> dict[str, np.ndarray]:
    """:func:`inflow_estimate` over arrays: a dict named as RotorEstimate's fields."""
    vp = np.asarray(inflow_velocity, dtype=float)
    n = len(vp)

    def full(x):
        return np.broadcast_to(np.asarray(x, dtype=float), (n,)).copy()

    out = {name: np.zeros(n) for name in RotorEstimate._fields}
    out["status"] = np.full(n, RotorStatus.OK, dtype=np.uint8) if status is None else \
        np.asarray(status).astype(np.uint8)
    out["inflow_velocity"] = vp.copy()
    out["inflow_velocity_variance"] = full(variance)
    out["inflow_velocity_noise_variance"] = full(variance if noise_variance is None
                                                 else noise_variance)
    out["inflow_velocity_model_error"] = full(model_error)
    out["inflow_velocity_correlation"] = full(correlation)
    return out
