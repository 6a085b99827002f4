"""The air velocity vector from N rotors in any directions (beyond the paper's two).

Model. The air arrives from the unit direction u at speed V; q = V u, and the air
velocity relative to the body is v = -q. Rotor i (unit thrust axis a_i) sees the angle
theta_i = arccos(u . a_i) and, by eq. 18 with its own w_i and psi_i,

    V_p,i = h_i(q) = |q| cos(w_i theta_i + psi_i)        (= a_i . q for w = 1, psi = 0)

Estimate. A forgetting-factor weighted least squares in q (the paper's lambda), in
information form, over the rotors whose V_p is a measurement at this sample (status OK:
a clamped, saturated or stalled rotor gives no value), each weighted by 1 / Var V_p::

    R = lambda R + (1 - lambda) eps I + sum_i w_i H_i' H_i
    S = lambda S + sum_i w_i H_i' (z_i - h_i(q_prev) + H_i q_prev)        q = R^-1 S

with H_i = dh_i/dq at the previous estimate (= a_i in the linear case, where this is
the plain weighted RLS; else one Gauss-Newton / EKF step per sample), and eps =
1 / initial_covariance a prior of no wind that keeps R invertible: a direction that no
rotor sees any more relaxes to 0 within about 1 / (1 - lambda) samples.

Uncertainty. As in the paper's RLS, each rotor's V_p error is an AR(1) noise part (sigma_i,
rho_i) plus a persistent model part mu_i; with b_i = w_i H_i and x_i = sigma_i b_i::

    V_S = lambda^2 V_S + lambda sum_i rho_i (x_i c_i' + c_i x_i') + sum_i x_i x_i'
    c_i = lambda rho_i c_i + x_i            m_i = lambda m_i + mu_i b_i
    Cov q = R^-1 (V_S + M R_m M') R^-1      (M = [m_1 .. m_N], R_m: model correlation)

Lag. The model above holds for a steady air velocity; when the air changes faster than
the estimate follows (a step, a gust, a turning wind) the estimate lags, and the lag is
no part of Cov q. The innovations r_i = z_i - h_i(q_prev) carry it: averaged as S is,
D = lambda D + sum_i w_i H_i' r_i, the vector d = R^-1 D is the lag (for a ramp of rate
q', d -> q' / (1 - lambda), the lag of the average) plus noise about as large as the
estimate's own. Where d is beyond that noise (d' (2 Cov q)^-1 d > LAG_GATE, a 3-sigma
test for three degrees of freedom) the published covariance is Cov q + d d'.

Observability. The rotors used at this sample span the observed directions of q; in
the others (no usable rotor sees them now, or the geometry never does) the published
covariance has the unobserved variance 1e6. The status is OK when the usable axes span
every direction the fused rotors' axes span (:attr:`VectorFusion.geometry_rank`: 3 for
a fully actuated vehicle; 2 for the paper's two rotors, whose plane normal is never
observed), PARTIAL when they span fewer (some rotors give no measurement now),
DEGRADED (numbers held) when no rotor is usable, INVALID when none has any information;
NO_AIRFLOW when the speed is at most ``dead_zone`` (the direction is undefined). In
PARTIAL the speed is not observed either (|q| depends on the unseen components to
second order, so no first-order variance shows it): its variance is 1e6.

Outputs: V = |q|, the velocity -q (its components in unobserved directions set to 0:
the state keeps them, relaxing to 0, but they are no estimate) and its 3x3 covariance,
the azimuth and elevation of u
(body frame), and ``angle``: the angle alpha in the plane of the first two fused rotors'
axes, defined as the paper's (0 with the unobserved variance if they are parallel).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.compiled import vector as compiled_vector
from wind_vector_estimator.core.fusion.base import (
    EMPTY_SAMPLE,
    WindSample,
    direction,
    last_sample,
    sample_at,
)
from wind_vector_estimator.core.fusion.base import held as held_sample
from wind_vector_estimator.core.status import (
    ROTOR_MEASURED,
    ROTOR_UNUSABLE,
    UNOBSERVED_VARIANCE,
    WindStatus,
)

_MEASURED = tuple(int(s) for s in ROTOR_MEASURED)
_UNUSABLE = tuple(int(s) for s in ROTOR_UNUSABLE)
#: Is a status (0-255) a measurement / unusable? (the compiled recursion's tables)
_MEASURED_TABLE = np.isin(np.arange(256), _MEASURED)
_UNUSABLE_TABLE = np.isin(np.arange(256), _UNUSABLE)
#: The estimate's fields the recursion reads.
_KERNEL_FIELDS = ("status", "inflow_velocity", "inflow_velocity_variance",
                  "inflow_velocity_noise_variance", "inflow_velocity_model_error",
                  "inflow_velocity_correlation")
#: A direction of q is observed when its information is at least this fraction of the
#: best observed direction's (the rotors' axes span it well enough).
RANK_TOLERANCE = 1e-2
#: The lag d enters the covariance where d' (2 Cov q)^-1 d exceeds this (chi-square of 3
#: degrees of freedom: 14 is its 0.3 % tail).
LAG_GATE = 14.0
#: update_batch keeps its stacked inputs' memory for calls of this many samples and more,
#: up to KEPT_ROWS.
KEPT_MIN_ROWS, KEPT_ROWS = 1024, 1 << 17
#: Least variance used as a weight [m^2/s^2].
MIN_VARIANCE = 1e-8
#: Added to 2 Cov q in the lag test, so that a noiseless run does not divide by 0.
_FLOOR = MIN_VARIANCE * np.eye(3)


@dataclass(frozen=True)
class VectorConfig:
    """Settings of the N-rotor vector fusion.

    Attributes
    ----------
    axes : tuple of 3-tuples
        Unit thrust axes of the fused rotors, body frame.
    names : tuple of str
        The rotors' names (messages).
    forgetting_factor : float
        lambda [-], in (0, 1). Default 0.995 (the paper's, 1 ms).
    dead_zone : float
        At most this speed [m/s] the direction is undefined (NO_AIRFLOW); in [0, 1000].
    sensitivity_gain, sensitivity_phase : tuple of float
        w_i [-] in (0, 10] and psi_i [rad] in [-pi/2, pi/2] of eq. 18, per rotor.
    initial_covariance : float
        Prior variance of each component of q [m^2/s^2]; in (0, 1e12]. Default 100.
    model_correlation : float
        Correlation of the rotors' C_Q model errors [-]; in [0, 1]. Default 0.
    """

    axes: tuple[tuple[float, float, float], ...]
    names: tuple[str, ...]
    forgetting_factor: float = 0.995
    dead_zone: float = 0.5
    sensitivity_gain: tuple[float, ...] = ()
    sensitivity_phase: tuple[float, ...] = ()
    initial_covariance: float = 100.0
    model_correlation: float = 0.0

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "forgetting_factor": (v.OPEN_UNIT, ""),
        "dead_zone": (v.Interval(0.0, 1e3), "m/s"),
        "initial_covariance": (v.Interval(0.0, 1e12, low_open=True), ""),
        "model_correlation": (v.Interval(0.0, 1.0), ""),
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)
        if not self.axes or len(self.axes) != len(self.names):
            raise v.ConfigError(f"rotors = {list(self.names)}: give one or more rotors, each "
                                "with its axis")
        object.__setattr__(self, "axes", tuple(
            v.unit_vector(f"{name}.axis", a) for name, a in zip(self.names, self.axes,
                                                                 strict=True)))
        n = len(self.axes)
        for field, default, interval in (
                ("sensitivity_gain", 1.0, v.Interval(0.0, 10.0, low_open=True)),
                ("sensitivity_phase", 0.0, v.Interval(-math.pi / 2, math.pi / 2))):
            values = tuple(getattr(self, field)) or (default,) * n
            if len(values) != n:
                raise v.ConfigError(f"{field} = {list(values)}: give one value per fused "
                                    f"rotor ({n}), or none")
            object.__setattr__(self, field, tuple(
                interval.check(f"{field}[{i}]", x) for i, x in enumerate(values)))

    @property
    def linear(self) -> bool:
        """Is V_p = a . q for every rotor (w = 1, psi = 0)?"""
        return all(w == 1.0 for w in self.sensitivity_gain) and \
            all(p == 0.0 for p in self.sensitivity_phase)


def span(axes: np.ndarray) -> tuple[int, np.ndarray]:
    """(rank, orthonormal basis of the complement) of the rows of ``axes``: the number
    of directions of q the rotors with these axes observe, and the unobserved ones
    (rows). Shared with :mod:`observability`, so the map and the fusion agree."""
    if len(axes) == 0:
        return 0, np.eye(3)
    _, s, vt = np.linalg.svd(np.asarray(axes), full_matrices=True)
    rank = int(np.sum(s > math.sqrt(RANK_TOLERANCE) * s[0])) if s[0] > 0 else 0
    return rank, vt[rank:]


def with_unobserved(cov_q: np.ndarray, unobserved: np.ndarray) -> np.ndarray:
    """The published covariance: ``cov_q`` (3x3, or stacked (..., 3, 3)) restricted to
    the observed directions, :data:`UNOBSERVED_VARIANCE` in the ``unobserved`` ones
    (rows of an orthonormal basis, as :func:`span` gives them)."""
    if len(unobserved) == 0:
        return cov_q
    U = unobserved.T @ unobserved
    P = np.eye(3) - U
    return P @ cov_q @ P + UNOBSERVED_VARIANCE * U


class VectorFusion:
    """The vector fusion per sample (:meth:`update`) and over arrays (:meth:`update_batch`)."""

    def __init__(self, config: VectorConfig):
        self.config = config
        self.A = np.array(config.axes)
        self.n = len(self.A)
        self._lam = config.forgetting_factor
        self._eps = 1.0 / config.initial_covariance
        r = config.model_correlation
        self._Rm = (1.0 - r) * np.eye(self.n) + r * np.ones((self.n, self.n))
        self._w = np.array(config.sensitivity_gain)
        self._psi = np.array(config.sensitivity_phase)
        self.geometry_rank = span(self.A)[0]
        # The angle's plane: the first two rotors' (as the paper's alpha), if any.
        self._plane = None
        if self.n >= 2:
            a1, a2 = self.A[0], self.A[1]
            nu = np.cross(a1, a2)
            if np.linalg.norm(nu) > 1e-6 and np.linalg.norm(a1 + a2) > 1e-6:
                b = (a1 + a2) / np.linalg.norm(a1 + a2)
                nu = nu / np.linalg.norm(nu)
                self._plane = (b, np.cross(nu, b))
        self._nullspace_cache: dict[int, tuple[int, np.ndarray]] = {}
        self._bits = (1 << np.arange(self.n)).astype(np.int64)
        self._plane_rows = np.array(self._plane) if self._plane is not None else \
            np.zeros((0, 3))
        self._linear = config.linear
        # the compiled recursion's table of masks of used rotors (:meth:`_add_mask`) and
        # its scratch
        self._known = np.zeros(8, np.int64)
        self._ranks = np.zeros(8, np.int64)
        self._projectors = np.zeros((8, 3, 3))
        self._count = 0
        self._float_buffer = np.empty(0)   # update_batch's stacked inputs (:meth:`_stacked`)
        self._status_buffer = np.empty(0, dtype=np.uint8)
        self._scratch = (np.empty((compiled_vector.WORK_MATRICES, 3, 3)),
                         np.empty((compiled_vector.WORK_VECTORS, 3)),
                         np.empty((compiled_vector.WORK_ROTOR_ROWS, self.n)),
                         np.empty(self.n, dtype=np.bool_))
        self.reset()

    @property
    def sigma(self) -> float:
        """Angle between the first two rotors' axes [rad] (0 for one rotor)."""
        if self.n < 2:
            return 0.0
        return math.acos(float(np.clip(self.A[0] @ self.A[1], -1.0, 1.0)))

    def reset(self) -> None:
        eps = self._eps
        self.q = np.zeros(3)
        self.R = eps * np.eye(3)
        self.S = np.zeros(3)
        self.VS = eps * np.eye(3)  # Var of S from the prior: Cov q[0] = 1 / eps
        self.c = np.zeros((self.n, 3))
        self.m = np.zeros((self.n, 3))
        self.D = np.zeros(3)        # the innovations, averaged as S (the lag d = R^-1 D)
        self.last = EMPTY_SAMPLE

    def held(self, status: WindStatus) -> WindSample:
        return held_sample(self.last, status)

    # -------------------------------------------------------------- the measurement
    def _jacobian(self, q: np.ndarray, i: int) -> tuple[np.ndarray, float]:
        """(H_i, h_i(q)) of eq. 18 for rotor i at q."""
        a = self.A[i]
        w, psi = self._w[i], self._psi[i]
        if w == 1.0 and psi == 0.0:
            return a, float(a @ q)
        norm = float(np.linalg.norm(q))
        if norm < 1e-9:
            return math.cos(psi) * a, 0.0
        u = q / norm
        ct = float(np.clip(u @ a, -1.0, 1.0))
        theta = math.acos(ct)
        phi = w * theta + psi
        st = math.sin(theta)
        H = math.cos(phi) * u
        if st > 1e-9:
            H = H + w * math.sin(phi) * (a - ct * u) / st
        return H, norm * math.cos(phi)

    def _observed(self, mask: int) -> tuple[int, np.ndarray]:
        """(rank, complement basis) of the rotors in ``mask`` (bit i: rotor i)."""
        if mask not in self._nullspace_cache:
            rows = [self.A[i] for i in range(self.n) if mask >> i & 1]
            self._nullspace_cache[mask] = span(np.array(rows) if rows else np.zeros((0, 3)))
        return self._nullspace_cache[mask]

    def _publish(self, q, cov_q, mask: int, status: WindStatus) -> WindSample:
        """The wind sample of estimate q with covariance cov_q, rotors ``mask`` used.

        Variances of functions of q are taken from the observed part of the covariance
        and the unobserved part (1e6 U) separately and added: through the published
        covariance they would be small differences of entries near 1e6."""
        rank, unobserved = self._observed(mask)
        hidden = np.zeros((3, 3))
        if rank < 3:
            U = unobserved.T @ unobserved
            P = np.eye(3) - U
            cov_q = P @ cov_q @ P
            hidden = UNOBSERVED_VARIANCE * U
            q = q - U @ q  # the unseen components: 0
        cov = tuple((cov_q + hidden).ravel().tolist())
        speed = float(np.linalg.norm(q))
        vel = tuple((-q).tolist())
        if speed > 0.0:
            u = q / speed
            var_v = min(float(u @ cov_q @ u + u @ hidden @ u), UNOBSERVED_VARIANCE)
        else:
            var_v = UNOBSERVED_VARIANCE
        alpha, var_a = self._angle(q, cov_q, hidden)
        az, el, var_az, var_el = direction(vel, tuple(cov_q.ravel().tolist()))
        if rank < 3:
            _, _, hid_az, hid_el = direction(vel, tuple(hidden.ravel().tolist()))
            var_az = min(var_az + hid_az, UNOBSERVED_VARIANCE)
            var_el = min(var_el + hid_el, UNOBSERVED_VARIANCE)
        if status == WindStatus.OK and rank < self.geometry_rank:
            # |q| hangs on the unseen components (to second order: no first-order
            # variance shows it), so the speed is not observed
            status, var_v = WindStatus.PARTIAL, UNOBSERVED_VARIANCE
        elif status == WindStatus.OK and speed <= self.config.dead_zone:
            status = WindStatus.NO_AIRFLOW
            var_a = var_az = var_el = UNOBSERVED_VARIANCE
        return WindSample(int(status), speed, alpha, vel, cov, var_v, var_a, az, el, var_az,
                          var_el, mask)

    def _angle(self, q, cov_q, hidden) -> tuple[float, float]:
        if self._plane is None:
            return 0.0, UNOBSERVED_VARIANCE
        b, p = self._plane
        x, y = float(q @ b), float(q @ p)
        r2 = x * x + y * y
        if r2 < 1e-12:
            return 0.0, UNOBSERVED_VARIANCE
        g = (-y * b + x * p) / r2
        return math.atan2(y, x), min(float(g @ cov_q @ g + g @ hidden @ g),
                                     UNOBSERVED_VARIANCE)

    # ------------------------------------------------------------------ per sample
    def update(self, estimates) -> WindSample:
        """Fuse the fused rotors' estimates (RotorEstimate, in the configured order)."""
        if self._linear:  # the compiled recursion, one sample (as update_batch)
            rows = {name: np.array([[getattr(e, name)] for e in estimates]) for name in
                    _KERNEL_FIELDS}
            rows["status"] = rows["status"].astype(np.uint8)
            self.last = sample_at(self._run_linear(rows), 0)
            return self.last
        lam = self._lam
        rho = np.array([e.inflow_velocity_correlation for e in estimates])
        use = [e.status in _MEASURED for e in estimates]
        if not any(use):
            self.c = rho[:, None] * self.c  # the noise moves on; nothing is averaged
            if all(e.status in _UNUSABLE for e in estimates):
                self.last = self.held(WindStatus.INVALID)
            else:
                self.last = self.held(WindStatus.DEGRADED)
            return self.last
        q_prev = self.q
        used = [i for i in range(self.n) if use[i]]
        # the used rotors' rows: H_i, h_i(q), weight 1 / Var V_p_i (eq. 18 linearised)
        if self._linear:
            H = self.A[used]
            h = H @ q_prev
        else:
            rows = [self._jacobian(q_prev, i) for i in used]
            H = np.array([r[0] for r in rows])
            h = np.array([r[1] for r in rows])
        vp = np.array([estimates[i].inflow_velocity for i in used])
        w = 1.0 / np.maximum([estimates[i].inflow_velocity_variance for i in used],
                             MIN_VARIANCE)
        wH = w[:, None] * H
        R = lam * self.R + (1.0 - lam) * self._eps * np.eye(3) + wH.T @ H
        S = lam * self.S + wH.T @ (vp - h + H @ q_prev)
        D = lam * self.D + wH.T @ (vp - h)
        B = np.zeros((self.n, 3))
        B[used] = wH
        sd = np.zeros(self.n)
        sd[used] = np.sqrt([estimates[i].inflow_velocity_noise_variance for i in used])
        mu = np.zeros(self.n)
        mu[used] = [estimates[i].inflow_velocity_model_error for i in used]
        mask = sum(1 << i for i in used)
        X = sd[:, None] * B
        cross = (rho[:, None] * self.c).T @ X
        self.VS = lam * lam * self.VS + lam * (cross + cross.T) + X.T @ X
        self.c = lam * rho[:, None] * self.c + X
        self.m = lam * self.m + mu[:, None] * B
        self.R, self.S = R, S
        self.q = np.linalg.solve(R, S)
        Rinv = np.linalg.inv(R)
        M = self.m.T
        cov_q = Rinv @ (self.VS + M @ self._Rm @ M.T) @ Rinv
        cov_q = 0.5 * (cov_q + cov_q.T)
        self.D = D
        lag = Rinv @ D
        if float(lag @ np.linalg.solve(2.0 * cov_q + _FLOOR, lag)) > LAG_GATE:
            cov_q = cov_q + np.outer(lag, lag)
        self.last = self._publish(self.q, cov_q, mask, WindStatus.OK)
        return self.last

    # ----------------------------------------------------------------------- batch
    def update_batch(self, estimates) -> dict[str, np.ndarray]:
        """:meth:`update` over arrays (the rotors' dicts named as RotorEstimate): in the
        linear case the compiled recursion of :mod:`..compiled.vector`, sample after
        sample (the same as :meth:`update`, which runs it on one sample), else
        :meth:`update` per sample."""
        if not self.config.linear:  # one Gauss-Newton step per sample: no vectorised form
            return self._update_loop(estimates)
        out = self._run_linear(self._stacked(estimates))
        if len(out["status"]):
            self.last = last_sample(out)
        return out

    def _stacked(self, estimates) -> dict[str, np.ndarray]:
        """The kernel's fields of the rotors' arrays as (N, n) C arrays (one row per rotor,
        its samples); for :data:`KEPT_MIN_ROWS` to :data:`KEPT_ROWS` samples in buffers
        kept from call to call (fresh memory costs a page fault per 4 kB)."""
        n = len(np.asarray(estimates[0]["status"]))
        if n < KEPT_MIN_ROWS:   # small: fresh arrays cost nothing more
            rows = {name: np.array([f[name] for f in estimates], dtype=float)
                    for name in _KERNEL_FIELDS[1:]}
            rows["status"] = np.array([f["status"] for f in estimates], dtype=np.uint8)
            return rows
        size = self.n * n
        if n <= KEPT_ROWS and len(self._status_buffer) < size:
            self._float_buffer = np.empty((len(_KERNEL_FIELDS) - 1) * size)
            self._status_buffer = np.empty(size, dtype=np.uint8)
        kept = len(self._status_buffer) >= size
        rows = {}
        for j, name in enumerate(_KERNEL_FIELDS):
            if name == "status":
                out = self._status_buffer[:size] if kept else np.empty(size, np.uint8)
            else:
                out = self._float_buffer[(j - 1) * size:j * size] if kept else np.empty(size)
            rows[name] = np.stack([f[name] for f in estimates], out=out.reshape(self.n, n),
                                  casting="unsafe")
        return rows

    def _run_linear(self, rows: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The compiled linear recursion (:mod:`..compiled.vector`) over arrays (N, n) named
        as RotorEstimate; the state updated; the outputs named as WindSample. The kernel
        reads each sample's unobserved directions from the table of the masks of used
        rotors met so far (:meth:`_add_mask`), and stops at a mask not in it."""
        status = rows["status"]
        n = status.shape[1]
        last = self.last
        held = np.array([last.speed, last.angle, *last.velocity, last.azimuth,
                         last.elevation])
        out = {"status": np.empty(n, dtype=np.uint8), "rotors_used": np.empty(n, np.uint32),
               "velocity": np.empty((n, 3)), "velocity_covariance": np.empty((n, 9))}
        for name in ("speed", "angle", "speed_variance", "angle_variance", "azimuth",
                     "elevation", "azimuth_variance", "elevation_variance"):
            out[name] = np.empty(n)
        args = (status, rows["inflow_velocity"], rows["inflow_velocity_variance"],
                rows["inflow_velocity_noise_variance"], rows["inflow_velocity_model_error"],
                rows["inflow_velocity_correlation"], _MEASURED_TABLE, _UNUSABLE_TABLE,
                self.A, float(self.config.model_correlation), self._lam, self._eps, self.q,
                self.R, self.S, self.VS, self.c, self.m, self.D)
        tail = (self.geometry_rank, float(self.config.dead_zone), self._plane_rows, held,
                *self._scratch, out["status"], out["rotors_used"], out["speed"],
                out["angle"], out["velocity"], out["velocity_covariance"],
                out["speed_variance"], out["angle_variance"], out["azimuth"],
                out["elevation"], out["azimuth_variance"], out["elevation_variance"])
        start = 0
        while start < n:
            start = compiled_vector.run(start, *args, self._known, self._ranks,
                                        self._projectors, self._count, *tail)
            if start < n:
                self._add_mask(int(self._bits @ _MEASURED_TABLE[status[:, start]]))
        return out

    def _add_mask(self, mask: int) -> None:
        """Put the mask of used rotors ``mask`` (bit i: rotor i), its rank and projector
        on its unobserved directions (:meth:`_projector`) in the kernel's table."""
        if self._count == len(self._known):
            grow = len(self._known)
            self._known = np.concatenate((self._known, np.zeros(grow, np.int64)))
            self._ranks = np.concatenate((self._ranks, np.zeros(grow, np.int64)))
            self._projectors = np.concatenate((self._projectors, np.zeros((grow, 3, 3))))
        rank, U = self._projector(mask)
        self._known[self._count] = mask
        self._ranks[self._count] = rank
        self._projectors[self._count] = U
        self._count += 1

    def _projector(self, mask: int) -> tuple[int, np.ndarray]:
        """(rank, U = projector on the unobserved directions) of the rotors in ``mask``."""
        rank, unobserved = self._observed(mask)
        return rank, (unobserved.T @ unobserved if rank < 3 else np.zeros((3, 3)))

    def _update_loop(self, estimates) -> dict[str, np.ndarray]:
        from wind_vector_estimator.core.rotor.estimator import RotorEstimate

        n = len(np.asarray(estimates[0]["status"]))
        rows = [self.update([RotorEstimate(*(f[name][k].item() for name in
                                             RotorEstimate._fields)) for f in estimates])
                for k in range(n)]
        out = {}
        for name in WindSample._fields:
            values = [getattr(r, name) for r in rows]
            out[name] = np.array(values, dtype=np.uint8 if name == "status" else
                                 np.uint32 if name == "rotors_used" else float)
        if n == 0:
            out["velocity"] = np.zeros((0, 3))
            out["velocity_covariance"] = np.zeros((0, 9))
        return out

