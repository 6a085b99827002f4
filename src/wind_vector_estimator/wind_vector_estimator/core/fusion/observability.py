"""Observability of the air velocity: what the vector fusion reports at an operating point.

For an operating point (air from the unit direction u at speed V, q = V u, each rotor
at its speed) this predicts, without simulating, the steady state of the estimator:

1. **Per rotor.** The true inflow V_p,i = V cos(w_i theta_i + psi_i) (eq. 18, = a_i . q
   for w = 1, psi = 0), the advance ratio J = V_p / (n D) (eq. 4) and the counter-torque
   Q = C_Q(J, rpm) rho n^2 D^5 (eq. 3) the propeller produces there; beyond the table's
   J range C_Q is continued as the simulator's plant continues it (:func:`continued`).
   That noise-free torque goes through the rotor's own
   :class:`~wind_vector_estimator.core.rotor.inflow.InflowModel` (eqs. 16-17), which
   gives the status (OK / SATURATED / OUT_OF_RANGE / REVERSE_FLOW / STALLED), the V_p
   it would report and the parts of its variance (AR(1) noise sigma_i, rho_i from the
   observer's error statistics, C_Q model error mu_i). So the map and the estimator
   cannot disagree on where a rotor measures.
2. **The fusion.** The closed form of the vector fusion's recursions
   (:mod:`~wind_vector_estimator.core.fusion.vector`) for inputs held constant, each
   usable rotor weighted by w_i = 1 / Var V_p,i, b_i = w_i H_i, x_i = sigma_i b_i,
   H_i = dh_i/dq at q (= a_i in the linear case)::

       R   = sum_i w_i H_i H_i' / (1 - lambda) + eps I          (eps = 1 / initial_covariance)
       V_S = sum_i x_i x_i' (1 + lambda rho_i) / ((1 - lambda^2) (1 - lambda rho_i))
       m_i = mu_i b_i / (1 - lambda)
       Cov q = R^-1 (V_S + M R_m M') R^-1                       (R_m: the model correlation)

   restricted to the directions the usable rotors' axes span, with the unobserved
   variance 1e6 in the others (:func:`~wind_vector_estimator.core.fusion.vector.span`
   and :func:`~wind_vector_estimator.core.fusion.vector.with_unobserved`, the fusion's
   own). The status is the fusion's: OK when the usable axes span what the fused axes
   span, PARTIAL when fewer, DEGRADED when no rotor is usable (INVALID when none has any
   information), NO_AIRFLOW at most ``dead_zone``.
3. **Summaries.** The 2-sigma of the vector in its worst observed direction,
   2 sqrt(max eigenvalue of Cov q over the observed directions), and of the speed,
   2 sqrt(u' Cov q u); over many directions (:func:`fibonacci_directions`,
   :func:`horizontal_directions`) the share fully observed / partial / none, the share
   fully observed to 3 % of V (2-sigma), and the median and 90th percentile 2-sigma
   (:func:`summarise`).

Everything is vectorised over operating points (leading axis of the arrays).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from wind_vector_estimator.core.fusion.vector import (
    MIN_VARIANCE,
    VectorConfig,
    span,
    with_unobserved,
)
from wind_vector_estimator.core.propeller.characteristic import CoefficientMap
from wind_vector_estimator.core.rotor.inflow import InflowConfig, InflowModel
from wind_vector_estimator.core.status import (
    ROTOR_MEASURED,
    ROTOR_UNUSABLE,
    UNOBSERVED_VARIANCE,
    RotorStatus,
    WindStatus,
)

TWO_PI = 2.0 * math.pi
#: Below the table's low-J end (air from behind) C_Q is continued with the mean slope
#: over this width of J above it [-], as the simulator's plant does
#: (``propeller_sim.plant.REVERSE_SECANT``).
REVERSE_SECANT = 0.3
_MEASURED = tuple(int(s) for s in ROTOR_MEASURED)
_UNUSABLE = tuple(int(s) for s in ROTOR_UNUSABLE)


def continued(cmap: CoefficientMap, advance_ratio, rpm) -> np.ndarray:
    """C_Q at (J, rpm), continued linearly beyond the table's J range as the simulator's
    plant continues it: below (air from behind, J < 0) with the mean slope of the first
    :data:`REVERSE_SECANT` of the curve, above (windmilling) with the slope at the end,
    so the torque rises with air from behind and falls further past the table's end."""
    J, rpm = np.broadcast_arrays(np.asarray(advance_ratio, dtype=float),
                                 np.asarray(rpm, dtype=float))
    lo, hi = cmap.domain_arrays(rpm)
    c, _ = cmap.evaluate(np.clip(J, lo, hi), rpm)
    ref = np.minimum(lo + REVERSE_SECANT, hi)
    c_lo = cmap.evaluate(lo, rpm)[0]
    c_ref = cmap.evaluate(ref, rpm)[0]
    c_hi, s_hi = cmap.evaluate(hi, rpm)
    secant = np.minimum((c_ref - c_lo) / np.where(ref > lo, ref - lo, 1.0), 0.0)
    c = np.where(J < lo, c_lo + secant * (J - lo), c)
    return np.where(J > hi, c_hi + np.minimum(s_hi, 0.0) * (J - hi), c).reshape(J.shape)


def air_direction(azimuth, elevation) -> np.ndarray:
    """Unit vectors (..., 3) the air comes from: azimuth about body z from body x,
    elevation towards body z [rad] (the simulator's and WindEstimate's convention)."""
    az, el = np.broadcast_arrays(np.asarray(azimuth, dtype=float),
                                 np.asarray(elevation, dtype=float))
    ce = np.cos(el)
    return np.stack([ce * np.cos(az), ce * np.sin(az), np.sin(el)], axis=-1)


def azimuth_elevation(u) -> tuple[np.ndarray, np.ndarray]:
    """(azimuth, elevation) [rad] of direction vectors (..., 3)."""
    u = np.asarray(u, dtype=float)
    return np.arctan2(u[..., 1], u[..., 0]), np.arctan2(u[..., 2], np.hypot(u[..., 0],
                                                                            u[..., 1]))


def fibonacci_directions(count: int) -> np.ndarray:
    """``count`` nearly uniform unit vectors on the sphere (each stands for the same
    area, so shares over them are shares of the sphere)."""
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    phi = math.pi * (3.0 - math.sqrt(5.0)) * k
    r = np.sqrt(1.0 - z * z)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def horizontal_directions(count: int) -> np.ndarray:
    """``count`` unit vectors evenly spaced in azimuth at elevation 0."""
    return air_direction(np.arange(count) * TWO_PI / count, 0.0)


class Prediction(NamedTuple):
    """The predicted steady state at n operating points (N fused rotors).

    Per rotor (n, N): ``inflow_velocity`` true V_p [m/s], ``advance_ratio`` true J [-],
    ``rotor_status`` (:class:`RotorStatus`), ``measured_inflow_velocity`` the V_p the
    inflow model reports [m/s], ``inflow_velocity_variance`` its variance (noise + model)
    [m^2/s^2], ``inflow_velocity_noise_variance`` sigma^2 [m^2/s^2],
    ``inflow_velocity_model_error`` mu [m/s], ``inflow_velocity_correlation`` rho [-].
    Fused (n, ...): ``velocity`` the true air velocity -q (3) [m/s], ``estimate`` the
    steady-state estimate of the velocity (3) [m/s], ``covariance`` of the velocity
    (3x3, the unobserved directions at 1e6) [m^2/s^2], ``rotors_used`` (bit i: rotor i
    usable), ``rank`` of the usable axes, ``status`` (:class:`WindStatus`),
    ``vector_two_sigma`` 2 sqrt of the largest variance over the observed directions
    [m/s], ``speed_two_sigma`` 2 sqrt(u' Cov u) along the estimate's direction u, as
    the fusion reports it (at most 2e3) [m/s].
    """

    inflow_velocity: np.ndarray
    advance_ratio: np.ndarray
    rotor_status: np.ndarray
    measured_inflow_velocity: np.ndarray
    inflow_velocity_variance: np.ndarray
    inflow_velocity_noise_variance: np.ndarray
    inflow_velocity_model_error: np.ndarray
    inflow_velocity_correlation: np.ndarray
    velocity: np.ndarray
    estimate: np.ndarray
    covariance: np.ndarray
    rotors_used: np.ndarray
    rank: np.ndarray
    status: np.ndarray
    vector_two_sigma: np.ndarray
    speed_two_sigma: np.ndarray

    def row(self, k: int) -> Prediction:
        """Operating point ``k`` alone (leading axis of length 1)."""
        return Prediction(*(np.asarray(x)[k:k + 1] for x in self))


class ObservabilityModel:
    """The steady state of the vector fusion of ``config`` with the rotors' inflow models.

    Parameters
    ----------
    config : VectorConfig
        The fusion (axes, forgetting factor, eq. 18's w and psi per rotor, prior,
        model correlation, dead zone).
    inflows : sequence of InflowConfig
        Each fused rotor's inflow model (with its observer's error statistics), in the
        order of ``config.axes``.
    plant_torque_coefficient : sequence of CoefficientMap, optional
        The C_Q the propellers really have (e.g. the simulator's table as measured);
        default each rotor's own model (a model-matched plant).
    plant_sensitivity : (gain, phase), optional
        The true w and psi of eq. 18 for every rotor; default the fusion's per rotor.
    """

    def __init__(self, config: VectorConfig, inflows: Sequence[InflowConfig],
                 plant_torque_coefficient: Sequence[CoefficientMap] | None = None,
                 plant_sensitivity: tuple[float, float] | None = None):
        if len(inflows) != len(config.axes):
            raise ValueError(f"{len(inflows)} inflow models for {len(config.axes)} rotors")
        self.config = config
        self.A = np.array(config.axes)
        self.n_rotors = len(self.A)
        self.inflows = tuple(inflows)
        self.models = tuple(InflowModel(c) for c in inflows)
        self.plant_maps = tuple(plant_torque_coefficient) if plant_torque_coefficient \
            is not None else tuple(c.torque_coefficient for c in inflows)
        if len(self.plant_maps) != self.n_rotors:
            raise ValueError("give one plant C_Q map per rotor")
        self.gain = np.array(config.sensitivity_gain)
        self.phase = np.array(config.sensitivity_phase)
        if plant_sensitivity is None:
            self.plant_gain, self.plant_phase = self.gain, self.phase
        else:
            self.plant_gain = np.full(self.n_rotors, float(plant_sensitivity[0]))
            self.plant_phase = np.full(self.n_rotors, float(plant_sensitivity[1]))
        self.geometry_rank = span(self.A)[0]
        r = config.model_correlation
        self._Rm = (1.0 - r) * np.eye(self.n_rotors) + r * np.ones((self.n_rotors,) * 2)
        self._spans: dict[int, tuple[int, np.ndarray]] = {}

    # ------------------------------------------------------------------ geometry
    def _observed(self, mask: int) -> tuple[int, np.ndarray]:
        if mask not in self._spans:
            rows = [self.A[i] for i in range(self.n_rotors) if mask >> i & 1]
            self._spans[mask] = span(np.array(rows) if rows else np.zeros((0, 3)))
        return self._spans[mask]

    @staticmethod
    def _eq18(q: np.ndarray, A: np.ndarray, gain: np.ndarray,
              phase: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(h (n, N), H (n, N, 3)): eq. 18's V_p = |q| cos(w theta + psi) and dV_p/dq."""
        n = len(q)
        if np.all(gain == 1.0) and np.all(phase == 0.0):
            return q @ A.T, np.broadcast_to(A, (n, *A.shape)).copy()
        V = np.linalg.norm(q, axis=1)
        u = q / np.where(V > 0.0, V, 1.0)[:, None]
        ct = np.clip(u @ A.T, -1.0, 1.0)
        theta = np.arccos(ct)
        phi = gain * theta + phase
        st = np.sin(theta)
        h = V[:, None] * np.cos(phi)
        H = np.cos(phi)[:, :, None] * u[:, None, :]
        side = np.where(st > 1e-9, gain * np.sin(phi) / np.where(st > 1e-9, st, 1.0), 0.0)
        H = H + side[:, :, None] * (A[None, :, :] - ct[:, :, None] * u[:, None, :])
        calm = V < 1e-9  # the fusion's H at q = 0: cos(psi) a
        H[calm] = (np.cos(phase)[:, None] * A)[None]
        return h, H

    # ---------------------------------------------------------------- prediction
    def predict(self, speed, azimuth, elevation, rpm) -> Prediction:
        """The steady state for air from (azimuth, elevation) [rad] at ``speed`` [m/s]
        (arrays broadcast to n points), each rotor at ``rpm`` (scalar, (N,) per rotor,
        or (n, N))."""
        speed = np.atleast_1d(np.asarray(speed, dtype=float))
        u = np.atleast_2d(air_direction(azimuth, elevation))
        n = max(len(speed), len(u))
        q = np.broadcast_to(speed, (n,))[:, None] * np.broadcast_to(u, (n, 3))
        return self.predict_vector(q, rpm)

    def predict_vector(self, q, rpm) -> Prediction:
        """The steady state for q = V u (n, 3) [m/s] (the air velocity is -q)."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        n, N = len(q), self.n_rotors
        rpm = np.broadcast_to(np.asarray(rpm, dtype=float), (n, N))
        vp_true, _ = self._eq18(q, self.A, self.plant_gain, self.plant_phase)
        omega = rpm * TWO_PI / 60.0
        fields = {k: np.empty((n, N)) for k in (
            "advance_ratio", "status", "z", "var", "noise", "mu", "rho")}
        for i, (cfg, model, plant) in enumerate(zip(self.inflows, self.models,
                                                    self.plant_maps, strict=True)):
            rev = np.where(rpm[:, i] > 0.0, rpm[:, i], 1.0) / 60.0
            J = np.where(rpm[:, i] > 0.0, vp_true[:, i] / (rev * cfg.diameter), 0.0)
            torque = continued(plant, J, rpm[:, i]) * cfg.air_density * rev * rev * \
                cfg.diameter ** 5
            f = model.inflow_batch(omega[:, i], torque)
            for key, value in (("advance_ratio", J), ("status", f.status),
                               ("z", f.inflow_velocity), ("var", f.variance),
                               ("noise", f.noise_variance), ("mu", f.model_error),
                               ("rho", f.correlation)):
                fields[key][:, i] = value
        status = fields["status"].astype(np.uint8)
        use = np.isin(status, _MEASURED)
        cov, q_hat = self._fusion(q, use, fields)
        masks = (use.astype(np.int64) << np.arange(N)).sum(axis=1)
        rank = np.zeros(n, dtype=int)
        two_sigma = np.empty(n)
        for mask in np.unique(masks):
            r, unobserved = self._observed(int(mask))
            sel = masks == mask
            rank[sel] = r
            cov[sel] = with_unobserved(cov[sel], unobserved)
            if r == 0:
                two_sigma[sel] = 2.0 * math.sqrt(UNOBSERVED_VARIANCE)
                continue
            P = np.eye(3) - unobserved.T @ unobserved  # onto the observed directions
            two_sigma[sel] = 2.0 * np.sqrt(np.maximum(
                np.linalg.eigvalsh(P @ cov[sel] @ P)[:, -1], 0.0))
        # The speed's variance along the estimate, as the fusion reports it; in PARTIAL
        # the speed hangs on the unseen components: unobserved, as the fusion says.
        V_hat = np.linalg.norm(q_hat, axis=1)
        u = q_hat / np.where(V_hat > 0.0, V_hat, 1.0)[:, None]
        partial = rank < self.geometry_rank
        var_v = np.where((V_hat > 0.0) & ~partial, np.minimum(
            np.einsum("ni,nij,nj->n", u, cov, u), UNOBSERVED_VARIANCE), UNOBSERVED_VARIANCE)
        none = ~use.any(axis=1)
        wind = np.where(partial, WindStatus.PARTIAL,
                        np.where(V_hat <= self.config.dead_zone, WindStatus.NO_AIRFLOW,
                                 WindStatus.OK))
        wind = np.where(none, np.where(np.isin(status, _UNUSABLE).all(axis=1),
                                       WindStatus.INVALID, WindStatus.DEGRADED), wind)
        return Prediction(vp_true, fields["advance_ratio"], status, fields["z"],
                          fields["var"], fields["noise"], fields["mu"], fields["rho"],
                          -q, -q_hat, cov, masks.astype(np.uint32), rank,
                          wind.astype(np.uint8), two_sigma, 2.0 * np.sqrt(var_v))

    def _fusion(self, q, use, f) -> tuple[np.ndarray, np.ndarray]:
        """(Cov q (n, 3, 3), the steady-state estimate of q (n, 3)): the closed form of
        the vector fusion's recursions for constant inputs (module docstring)."""
        lam = self.config.forgetting_factor
        eps = 1.0 / self.config.initial_covariance
        h, H = self._eq18(q, self.A, self.gain, self.phase)
        w = np.where(use, 1.0 / np.maximum(f["var"], MIN_VARIANCE), 0.0)      # (n, N)
        B = w[:, :, None] * H                                                  # (n, N, 3)
        R = np.einsum("nij,nik->njk", B, H) / (1.0 - lam) + eps * np.eye(3)
        rho = np.where(use, f["rho"], 0.0)
        X = np.sqrt(np.where(use, f["noise"], 0.0))[:, :, None] * B
        gain = (1.0 + lam * rho) / ((1.0 - lam * lam) * (1.0 - lam * rho))
        VS = np.einsum("ni,nij,nik->njk", gain, X, X)
        M = np.where(use, f["mu"], 0.0)[:, :, None] * B / (1.0 - lam)          # rows m_i
        MRM = np.einsum("nij,ik,nkl->njl", M, self._Rm, M)
        Rinv = np.linalg.inv(R)
        cov = np.einsum("nij,njk,nlk->nil", Rinv, VS + MRM, Rinv)
        cov = 0.5 * (cov + cov.transpose(0, 2, 1))
        # S = sum_i b_i (z_i - h_i + H_i q) / (1 - lambda) at the fixed point q_hat ~ q:
        # q_hat = q + R^-1 (sum_i b_i (z_i - h_i) / (1 - lambda) - eps q) (exact if linear).
        resid = np.where(use, f["z"] - h, 0.0)
        drive = np.einsum("ni,nij->nj", resid, B) / (1.0 - lam) - eps * q
        q_hat = q + np.einsum("nij,nj->ni", Rinv, drive)
        q_hat[~use.any(axis=1)] = 0.0  # nothing measured: no estimate (held numbers)
        return cov, q_hat


def usable_bands(inflow: InflowConfig, rpm: float, plant: CoefficientMap | None = None,
                 step: float = 1e-3, low: float = -0.2,
                 high: float = 1.3) -> list[tuple[float, float]]:
    """The advance-ratio intervals [J_lo, J_hi] in which the inflow model reports OK
    for the noise-free torque at ``rpm`` (where the rotor measures V_p), scanned from
    ``low`` to ``high`` in steps of ``step``."""
    J = np.arange(low, high + 0.5 * step, step)
    rev = rpm / 60.0
    torque = continued(plant or inflow.torque_coefficient, J, rpm) * inflow.air_density * \
        rev * rev * inflow.diameter ** 5
    ok = InflowModel(inflow).inflow_batch(np.full(J.shape, rpm * TWO_PI / 60.0),
                                          torque).status == RotorStatus.OK
    edges = np.flatnonzero(np.diff(np.concatenate(([0], ok.astype(int), [0]))))
    return [(float(J[a]), float(J[b - 1])) for a, b in zip(edges[::2], edges[1::2],
                                                           strict=True)]


#: The accuracy a direction must be observed to, to count as accurate: the vector's
#: 2-sigma at most this fraction of the speed [-] (the 3 % of the accuracy goal).
ACCURATE = 0.03


class Summary(NamedTuple):
    """Shares [-] of the operating points fully observed (status OK), partial (PARTIAL),
    none (no usable rotor) and calm (NO_AIRFLOW); ``accurate``: fully observed with the
    vector's 2-sigma at most ``tolerance`` of the speed; over the fully observed ones
    the median and 90th percentile of the vector's 2-sigma and the median of the
    speed's [m/s] (NaN when there is none); the mean number of usable rotors."""

    full: float
    partial: float
    none: float
    calm: float
    accurate: float
    median_two_sigma: float
    p90_two_sigma: float
    median_speed_two_sigma: float
    mean_usable: float


def summarise(p: Prediction, tolerance: float = ACCURATE) -> Summary:
    """The :class:`Summary` of a prediction over equally weighted operating points."""
    n = len(p.status)
    full = p.status == WindStatus.OK
    used = np.isin(p.rotor_status, _MEASURED).sum(axis=1)
    accurate = full & (p.vector_two_sigma <= tolerance * np.linalg.norm(p.velocity, axis=1))
    stats = (np.median(p.vector_two_sigma[full]), np.percentile(p.vector_two_sigma[full], 90),
             np.median(p.speed_two_sigma[full])) if full.any() else (math.nan,) * 3
    return Summary(float(full.mean()), float(np.mean(p.status == WindStatus.PARTIAL)),
                   float(np.isin(p.status, (WindStatus.DEGRADED, WindStatus.INVALID)).mean()),
                   float(np.mean(p.status == WindStatus.NO_AIRFLOW)), float(accurate.mean()),
                   *(float(x) for x in stats), float(used.mean()) if n else 0.0)
