"""The aerodynamic force of the air on the body, from the fused air velocity.

With v the air velocity relative to the body (body frame, where the air goes; the
fusion's ``velocity``) and per-axis drag areas c = (C_d A)_x,y,z [m^2] (drag
coefficient times the area the air meets along that body axis)::

    D_k = 1/2 rho c_k |v| v_k                                   (eq. D1)

quadratic in the air speed, along the air's motion for equal areas. Its covariance is
the mean square error of D(v_hat) for v ~ N(v_hat, S), S the velocity's covariance
(the bias of the quadratic model included). g(v) = |v| v is not smooth at v = 0, where a
first-order propagation (J S J^T, J -> 0) claims a force known exactly; so, with
K = diag(rho c / 2):

* where |v_hat|^2 >= :data:`ANALYTIC_RATIO` tr S (the speed well above its noise): second
  order, exact for Gaussian v up to terms (sigma / |v|)^2 smaller::

    MSE = K (J S J^T + 1/2 [tr(H_k S H_l S)]_kl + b b^T) K,  b_k = 1/2 tr(H_k S)   (eq. D2)

  with J_kj = d(|v| v_k)/dv_j = |v| delta_kj + v_k v_j / |v| and H_k = d^2(|v| v_k)/dv^2
  = (v e_k^T + e_k v^T) / |v| + v_k (I / |v| - v v^T / |v|^3);
* else the mean over a fixed set of points spread as N(v_hat, S) (deterministic: the
  same numbers online and offline)::

    v_s = v_hat + S^(1/2) z_s,  MSE = K [1/M sum_s (g(v_s) - g(v_hat))(...)^T] K   (eq. D3)

  with z_s :data:`POINTS` antithetic quasi-random standard normal points whose sample
  covariance is exactly I, and S^(1/2) = V diag(sqrt(max(lambda, 0))) V^T the symmetric
  root of S = V diag(lambda) V^T: unlike V diag(sqrt(lambda)) (any root R R^T = S gives
  points of covariance S), it is unique, whatever the eigenvectors' signs or the basis
  of a repeated eigenvalue (S = sigma^2 I), which depend on the eigen-solver (LAPACK's
  build, or the kernel's Jacobi rotations); so the points, and the covariance, are the
  same online, offline and on any machine. At v_hat = 0 it gives E|v|^2 v_k^2
  (5 sigma^4 per axis for S = sigma^2 I).

The result is capped at the unobserved variance (1e6 N^2) per component (an unobserved
direction of v gives an unobserved force), correlations kept.

:meth:`DragModel.force` and :meth:`DragModel.force_one` run the compiled kernel
(:mod:`..compiled.drag`, row by row); :func:`_force_numpy` is the same in numpy array
operations, the reference the tests compare the kernel with.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.compiled.coefficients import kernel_array
from wind_vector_estimator.core.compiled.drag import PAIR_ROWS, WORK_SHAPE, drag_kernel
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE
from wind_vector_estimator.core.vehicle.covariance import capped
from wind_vector_estimator.core.vehicle.drag_points import SOBOL_NORMAL

#: Eq. D2 where |v|^2 >= this times tr S, else eq. D3.
ANALYTIC_RATIO = 25.0
#: Number of points of eq. D3 (a power of 2).
POINTS = 1024
#: Rows per chunk of a batch (bounds the memory: CHUNK x POINTS x 3 doubles).
CHUNK = 128


def _standard_points(m: int = POINTS) -> np.ndarray:
    """m antithetic points (m/2 pairs +-z of a scrambled Sobol sequence mapped to the
    normal: :data:`.drag_points.SOBOL_NORMAL`) with sample mean 0 and covariance I
    exactly."""
    z = np.array(SOBOL_NORMAL[:m // 2])
    z = np.concatenate([z, -z])
    L = np.linalg.cholesky(z.T @ z / len(z))
    return z @ np.linalg.inv(L).T


_Z = _standard_points()
#: The first half of the points (the second is its negative), component-major (3, M/2).
_HALF = np.ascontiguousarray(_Z[:POINTS // 2].T)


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
    """Eqs. D1-D3 over rows of air velocities."""

    def __init__(self, config: DragConfig):
        self.config = config
        self.k = 0.5 * config.air_density * np.asarray(config.drag_areas, dtype=float)

    def force(self, velocity, velocity_covariance) -> tuple[np.ndarray, np.ndarray]:
        """(force (M, 3) [N], covariance (M, 3, 3) [N^2]) of velocities (M, 3) [m/s] and
        their covariances (M, 9) row-major or (M, 3, 3) [m^2/s^2] (compiled:
        :func:`..compiled.drag.drag_kernel`, the arithmetic of :func:`_force_numpy` row
        by row)."""
        vel = np.asarray(velocity, dtype=float)
        if vel.ndim == 1:
            vel = vel.reshape(1, -1)
        if vel.ndim != 2 or vel.shape[1] != 3:
            raise ValueError(f"velocity of shape {np.shape(velocity)}: give (M, 3) [m/s]")
        # the kernel's array type (C, writeable): copies only when needed
        return self._kernel(kernel_array(vel).reshape(len(vel), 3),
                            kernel_array(velocity_covariance).reshape(len(vel), 9))

    def force_one(self, velocity, velocity_covariance) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`force` of one sample: (force (3,), covariance (3, 3))."""
        f, cov = self._kernel(np.array(velocity, dtype=float).reshape(1, 3),
                              np.array(velocity_covariance, dtype=float).reshape(1, 9))
        return f[0], cov[0]

    def _kernel(self, vel: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The kernel on C arrays (M, 3) and (M, 9). Numbers that are not finite (the
        fusion gives none) give no NaN out: a row whose force is not finite gets 0 N, and
        it or a row whose covariance is not finite the unobserved variance (1e6 N^2)."""
        f = np.empty((len(vel), 3))
        cov = np.empty((len(vel), 3, 3))
        drag_kernel(vel, S, self.k, _HALF, ANALYTIC_RATIO, UNOBSERVED_VARIANCE,
                    np.empty(WORK_SHAPE), np.empty((PAIR_ROWS, POINTS // 2)), f, cov)
        return f, cov


def _force_numpy(k: np.ndarray, velocity, velocity_covariance
                 ) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`DragModel.force` in numpy array operations, ``k`` = rho c / 2 (the
    reference of the compiled kernel, which the tests compare it with)."""
    vel = np.atleast_2d(np.asarray(velocity, dtype=float))
    S = np.asarray(velocity_covariance, dtype=float).reshape(len(vel), 3, 3)
    speed2 = np.sum(vel * vel, axis=1)
    g0 = np.sqrt(speed2)[:, None] * vel
    analytic = speed2 >= ANALYTIC_RATIO * np.trace(S, axis1=1, axis2=2)
    analytic &= speed2 > 0.0
    mse = np.empty((len(vel), 3, 3))
    if analytic.any():
        mse[analytic] = _second_order(vel[analytic], S[analytic])
    rest = np.flatnonzero(~analytic)
    for start in range(0, len(rest), CHUNK):
        rows = rest[start:start + CHUNK]
        mse[rows] = _over_points(vel[rows], S[rows], g0[rows])
    mse = mse * k[None, :, None] * k[None, None, :]
    return k * g0, capped(mse)


def _symmetric_root(S: np.ndarray) -> np.ndarray:
    """S^(1/2) = V diag(sqrt(max(lambda, 0))) V' of the symmetric parts of S (m, 3, 3)
    (LAPACK's eigh): the unique symmetric positive semi-definite root, whatever the
    eigenvectors' signs or the basis of a repeated eigenvalue."""
    vals, vecs = np.linalg.eigh(0.5 * (S + np.swapaxes(S, 1, 2)))
    return (vecs * np.sqrt(np.maximum(vals, 0.0))[:, None, :]) @ np.swapaxes(vecs, 1, 2)


def _second_order(vel: np.ndarray, S: np.ndarray) -> np.ndarray:
    """Eq. D2 without K, rows (m, 3) and (m, 3, 3)."""
    s = np.sqrt(np.sum(vel * vel, axis=1))[:, None, None]
    eye = np.eye(3)
    outer = vel[:, :, None] * vel[:, None, :]
    J = s * eye + outer / s
    # H[m, k, i, j] = (v_i d_jk + v_j d_ik) / s + v_k (d_ij / s - v_i v_j / s^3)
    H = (vel[:, None, :, None] * eye[None, :, None, :]
         + vel[:, None, None, :] * eye[None, :, :, None]) / s[:, :, :, None] \
        + vel[:, :, None, None] * (eye / s - outer / s ** 3)[:, None, :, :]
    HS = H @ S[:, None, :, :]                                    # (m, k, 3, 3)
    second = 0.5 * np.einsum("mkij,mlji->mkl", HS, HS)
    b = 0.5 * np.trace(HS, axis1=2, axis2=3)                     # (m, k)
    return J @ S @ np.swapaxes(J, 1, 2) + second + b[:, :, None] * b[:, None, :]


def _over_points(vel: np.ndarray, S: np.ndarray, g0: np.ndarray) -> np.ndarray:
    """Eq. D3 without K, rows (m, 3), (m, 3, 3) and g(v_hat) (m, 3).

    The points come in pairs v +- w_s (w_s = S^(1/2) z_s, the set is antithetic), so with
    s_+- = |v +- w_s| the sum over the M points of (g(v_s) - g0)(...)' is, per row::

        A2 v v' - A1 (v g0' + g0 v') + M g0 g0' + (v B2' + B2 v') - (g0 B1' + B1 g0') + C
        A2 = sum (s+^2 + s-^2),  A1 = sum (s+ + s-),  B2 = sum (s+^2 - s-^2) w,
        B1 = sum (s+ - s-) w,    C = sum (s+^2 + s-^2) w w'

    over the M/2 pairs: one set of M/2 vectors w per row instead of M points (the same
    mean to rounding: the terms cancel by at most |v|^2 / tr S < 25 here)."""
    w = _symmetric_root(S) @ _HALF                               # (m, 3, M/2)
    vw = np.einsum("mk,mks->ms", vel, w)
    base = np.sum(vel * vel, axis=1)[:, None] + np.einsum("mks,mks->ms", w, w)
    plus2 = base + 2.0 * vw                                      # s+^2
    minus2 = np.maximum(base - 2.0 * vw, 0.0)                    # s-^2
    plus, minus = np.sqrt(plus2), np.sqrt(minus2)
    A2 = np.sum(plus2 + minus2, axis=1)[:, None, None]
    A1 = np.sum(plus + minus, axis=1)[:, None, None]
    B2 = np.einsum("ms,mks->mk", plus2 - minus2, w)
    B1 = np.einsum("ms,mks->mk", plus - minus, w)
    C = (w * (plus2 + minus2)[:, None, :]) @ np.swapaxes(w, 1, 2)

    def outer(a, b):
        return a[:, :, None] * b[:, None, :]

    vg = outer(vel, g0)
    total = (A2 * outer(vel, vel) - A1 * (vg + np.swapaxes(vg, 1, 2))
             + 2 * w.shape[2] * outer(g0, g0) + outer(vel, B2) + outer(B2, vel)
             - outer(g0, B1) - outer(B1, g0) + C)
    return total / (2 * w.shape[2])
