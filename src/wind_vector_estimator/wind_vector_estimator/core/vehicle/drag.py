"""The aerodynamic force of the air on the body, from the fused air velocity.

With v the air velocity relative to the body (body frame, where the air goes; the
fusion's ``velocity``) and per-axis drag areas c = (C_d A)_x,y,z [m^2] (drag
coefficient times the area the air meets along that body axis)::

    D_k = 1/2 rho c_k |v| v_k                                   (eq. D1)

quadratic in the air speed, along the air's motion for equal areas. Its covariance from
the velocity's covariance S: g(v) = |v| v is not smooth at v = 0, where a first-order
(J S J^T, J -> 0) or second-order propagation claims a force known exactly; so the
covariance is the mean square error of D(v_hat) over a fixed set of points spread as
N(v_hat, S) (deterministic: the same numbers online and offline)::

    v_s = v_hat + S^(1/2) z_s,   s = 1..M                        (eq. D2)
    Cov D = K [1/M sum_s (g(v_s) - g(v_hat)) (g(v_s) - g(v_hat))^T] K,  K = diag(rho c / 2)

with z_s :data:`POINTS` antithetic quasi-random standard normal points whose sample covariance is
exactly I (so a linear function's covariance is exact, and where |v| >> sigma this is
J S J^T). At v_hat = 0 it gives E|v|^2 v_k^2 (5 sigma^4 per axis for S = sigma^2 I).
It is capped at the unobserved variance (1e6 N^2) per component (an unobserved
direction of v gives an unobserved force), correlations kept.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from scipy.stats import norm, qmc

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.vehicle.covariance import capped

#: Number of points of eq. D2 (a power of 2).
POINTS = 1024
#: Rows per chunk of a batch (bounds the memory: CHUNK x POINTS x 3 doubles).
CHUNK = 128


def _standard_points(m: int = POINTS) -> np.ndarray:
    """m antithetic points (m/2 pairs +-z of a scrambled Sobol sequence mapped to the
    normal) with sample mean 0 and covariance I exactly."""
    z = norm.ppf(qmc.Sobol(3, scramble=True, seed=0).random(m // 2))
    z = np.concatenate([z, -z])
    L = np.linalg.cholesky(z.T @ z / len(z))
    return z @ np.linalg.inv(L).T


_Z = _standard_points()


@dataclass(frozen=True)
class DragConfig:
    """Drag model of the body.

    Attributes
    ----------
    drag_areas : tuple of 3 floats
        (C_d A) along body x, y, z [m^2], each in [0, 100].
    air_density : float
        rho [kg/m^3]; in (0, 10].
    """

    drag_areas: tuple[float, float, float]
    air_density: float = 1.2

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "air_density": (v.Interval(0.0, 10.0, low_open=True), "kg/m^3"),
    }

    def __post_init__(self):
        if len(self.drag_areas) != 3:
            raise v.ConfigError(f"drag_areas = {list(self.drag_areas)}: give the three "
                                "(C_d A)_x, _y, _z [m^2]")
        for k, c in enumerate(self.drag_areas):
            v.in_range(f"drag_areas[{k}]", c, 0.0, 100.0, "m^2")
        v.check_ranges(self, self.RANGES)


class DragModel:
    """Eqs. D1-D2 over rows of air velocities."""

    def __init__(self, config: DragConfig):
        self.config = config
        self.k = 0.5 * config.air_density * np.asarray(config.drag_areas, dtype=float)

    def force(self, velocity, velocity_covariance) -> tuple[np.ndarray, np.ndarray]:
        """(force (M, 3) [N], covariance (M, 3, 3) [N^2]) of velocities (M, 3) [m/s] and
        their covariances (M, 9) row-major or (M, 3, 3) [m^2/s^2]."""
        vel = np.atleast_2d(np.asarray(velocity, dtype=float))
        S = np.asarray(velocity_covariance, dtype=float).reshape(len(vel), 3, 3)
        k = self.k
        g0 = np.linalg.norm(vel, axis=1)[:, None] * vel
        cov = np.empty((len(vel), 3, 3))
        for start in range(0, len(vel), CHUNK):
            rows = slice(start, start + CHUNK)
            vals, vecs = np.linalg.eigh(0.5 * (S[rows] + np.swapaxes(S[rows], 1, 2)))
            root = vecs * np.sqrt(np.maximum(vals, 0.0))[:, None, :]  # S^(1/2) (one root)
            pts = vel[rows, None, :] + _Z @ np.swapaxes(root, 1, 2)  # (m, s, 3)
            d = np.sqrt(np.sum(pts * pts, axis=2))[:, :, None] * pts - g0[rows, None, :]
            cov[rows] = np.swapaxes(d, 1, 2) @ d / len(_Z)
        cov = cov * k[None, :, None] * k[None, None, :]
        return k * g0, capped(cov)

    def force_one(self, velocity, velocity_covariance) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`force` of one sample: (force (3,), covariance (3, 3))."""
        f, cov = self.force(np.asarray(velocity, float)[None],
                            np.asarray(velocity_covariance, float)[None])
        return f[0], cov[0]
