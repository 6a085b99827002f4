"""Wind vector from two tilted rotors: RLS on the airflow angle (method eqs. 18-29).

Geometry. Rotor axes a1, a2 (unit thrust directions, body frame) enclose the angle
sigma = arccos(a1 . a2). With the bisector b = (a1 + a2)/|a1 + a2|, the normal
nu = a1 x a2 / |a1 x a2| and p = nu x b (in the plane, towards a2), the air comes
*from* the direction u = cos(alpha) b + sin(alpha) p, so rotor 1 sees the angle
sigma/2 + alpha and rotor 2 sees sigma/2 - alpha, and the air velocity relative to
the body is v = -V u.

Angular sensitivity (eq. 18): V_p / V = cos(w a + psi). With beta = w sigma/2 + psi,
eqs. 19-20 give the linear regression Y = eta theta (eqs. 21-24)::

    Y     = (V_p2 - V_p1) cos(beta)       (22)
    eta   = (V_p1 + V_p2) sin(beta)       (23, corrected: the paper prints sin(1/2 + psi))
    theta = tan(w alpha)                  (24)

solved by recursive least squares with forgetting factor lambda, skipped while
|eta| <= delta (eqs. 25-27)::

    eps   = Y - eta theta[k-1]
    theta = theta[k-1] + P eta eps / (lambda + P eta^2)
    P     = (P - P^2 eta^2 / (lambda + P eta^2)) / lambda

then alpha = arctan(theta) / w (28) and
V = 1/2 [V_p1 / cos(w(sigma/2 + alpha) + psi) + V_p2 / cos(w(sigma/2 - alpha) + psi)] (29),
using one rotor alone where the other's cosine is below ``min_cosine``.

Which samples update the estimate: a rotor estimate that carries no information
(STALLED, INVALID_INPUT, CONVERGING) makes the sample INVALID; inside the dead zone
the sample is NO_AIRFLOW (alpha held, V from eq. 29 with the held alpha); otherwise
both rotors must be measured (status OK, :data:`ROTOR_MEASURED`): a clamped V_p
(REVERSE_FLOW, OUT_OF_RANGE) or a SATURATED one is no measurement, so neither the RLS
nor eq. 29 use it, and the sample is DEGRADED: the last numbers, held, with unobserved
variances (two rotors are needed for the angle, and the angle for the speed).

The batch path uses the information form of the same RLS: with R = 1/P,
R[k] = lambda R[k-1] + eta^2 and S[k] = lambda S[k-1] + eta Y, theta = S / R,
which is algebraically identical to eqs. 25-27 and runs as two linear filters.

Variances (first order): the regression residual has variance
sigma_e^2 = (cos b + theta sin b)^2 Var V_p1 + (cos b - theta sin b)^2 Var V_p2;
Var theta = sigma_e^2 P / (1 - lambda) (i.e. sigma_e^2 / eta^2 in steady state, larger
while the RLS converges); Var alpha = Var theta / (w (1 + theta^2))^2; Var V from the
partial derivatives of eq. 29.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from scipy.signal import lfilter

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.fusion.base import (
    EMPTY_SAMPLE,
    UNOBSERVED_COVARIANCE,
    WindSample,
    hold_batch,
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


@dataclass(frozen=True)
class TwoRotorGeometry:
    """Axes of the two rotors in the body frame and what follows from them.

    ``names`` label the rotors in error messages (e.g. ``("rotor1", "rotor2")``).
    """

    axis_1: tuple[float, float, float]
    axis_2: tuple[float, float, float]
    names: tuple[str, str] = ("rotor 1", "rotor 2")

    def __post_init__(self):
        a1 = np.array(v.unit_vector(f"{self.names[0]}.axis", self.axis_1))
        a2 = np.array(v.unit_vector(f"{self.names[1]}.axis", self.axis_2))
        sigma = math.acos(float(np.clip(a1 @ a2, -1.0, 1.0)))
        if not 1e-3 < sigma < math.pi - 1e-3:
            raise v.ConfigError(
                f"the axes of {self.names[0]} {a1.round(4).tolist()} and {self.names[1]} "
                f"{a2.round(4).tolist()} enclose {math.degrees(sigma):.2f} deg: the "
                "two-rotor fusion needs an angle in (0, 180) deg")
        object.__setattr__(self, "axis_1", tuple(a1.tolist()))
        object.__setattr__(self, "axis_2", tuple(a2.tolist()))

    @property
    def sigma(self) -> float:
        """Angle between the rotor axes [rad]."""
        return math.acos(float(np.clip(np.dot(self.axis_1, self.axis_2), -1.0, 1.0)))

    def frame(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(b, p, nu): bisector, in-plane perpendicular towards axis 2, plane normal."""
        a1, a2 = np.array(self.axis_1), np.array(self.axis_2)
        b = (a1 + a2) / np.linalg.norm(a1 + a2)
        nu = np.cross(a1, a2)
        nu /= np.linalg.norm(nu)
        return b, np.cross(nu, b), nu

    def angle_of(self, velocity) -> float:
        """alpha of an air velocity (body frame) [rad]: the angle, in the rotors' plane,
        from the bisector to the direction the air comes from (that is -velocity),
        positive about nu; 0 for no airflow. The definition of WindEstimate.angle, for
        the truth of a simulation."""
        b, p, _ = self.frame()
        u = -np.asarray(velocity, dtype=float)
        return float(math.atan2(u @ p, u @ b)) if np.any(u) else 0.0


@dataclass(frozen=True)
class PaperRlsConfig:
    """Settings of the two-rotor RLS fusion (the paper's method).

    Attributes
    ----------
    geometry : TwoRotorGeometry
    forgetting_factor : float
        lambda of eqs. 25-27 [-], in (0, 1). Default 0.995 (Table 1, 1 ms sampling).
    dead_zone : float
        delta: the RLS skips samples with |eta| <= delta [m/s]; in [0, 1000]. Default 0.5.
    sensitivity_gain : float
        w of eq. 18 [-]; in (0, 10]. Default 1 (pure cosine).
    sensitivity_phase : float
        psi of eq. 18 [rad]; in [-pi/2, pi/2]. Default 0.
    initial_covariance : float
        P[0] of the RLS [-]; in (0, 1e12]. Default 100.
    min_cosine : float
        A rotor whose cos(w a + psi) in eq. 29 is below this is left out of the
        speed [-]; in (0, 1). Default 0.1.
    """

    geometry: TwoRotorGeometry
    forgetting_factor: float = 0.995
    dead_zone: float = 0.5
    sensitivity_gain: float = 1.0
    sensitivity_phase: float = 0.0
    initial_covariance: float = 100.0
    min_cosine: float = 0.1

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "forgetting_factor": (v.OPEN_UNIT, ""),
        "dead_zone": (v.Interval(0.0, 1e3), "m/s"),
        "sensitivity_gain": (v.Interval(0.0, 10.0, low_open=True), ""),
        "sensitivity_phase": (v.Interval(-math.pi / 2, math.pi / 2), "rad"),
        "initial_covariance": (v.Interval(0.0, 1e12, low_open=True), ""),
        "min_cosine": (v.OPEN_UNIT, ""),
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)


class PaperRlsFusion:
    """RLS fusion, per sample (:meth:`update`) and over arrays (:meth:`update_batch`)."""

    def __init__(self, config: PaperRlsConfig):
        self.config = config
        g = config.geometry
        self.sigma = g.sigma
        self._w = config.sensitivity_gain
        self._psi = config.sensitivity_phase
        self._half = 0.5 * self.sigma
        beta = self._w * self._half + self._psi
        self._cos_b, self._sin_b = math.cos(beta), math.sin(beta)
        self._lam = config.forgetting_factor
        self._b, self._p, self._nu = g.frame()
        # Covariance = c_bb b b^T + c_bp (b p^T + p b^T) + c_pp p p^T + unobserved nu nu^T,
        # with (c_bb, c_bp, c_pp) the in-plane covariance in the (b, p) basis.
        b, p, nu = self._b, self._p, self._nu
        self._basis = np.array([np.outer(b, b).ravel(), (np.outer(b, p) + np.outer(p, b)).ravel(),
                                np.outer(p, p).ravel()])
        self._unobserved = (UNOBSERVED_VARIANCE * np.outer(nu, nu)).ravel()
        self._basis_rows = [tuple(col) for col in self._basis.T.tolist()]
        self._unobserved_list = self._unobserved.tolist()
        self._b_list, self._p_list = b.tolist(), p.tolist()
        self.reset()

    def reset(self) -> None:
        self.theta = 0.0
        self.P = self.config.initial_covariance
        self.updated = False  # has the RLS accepted a sample yet (alpha defined)?
        self.last = EMPTY_SAMPLE

    # ----------------------------------------------------------- the air velocity
    def velocity(self, speed: float, alpha: float) -> tuple[float, float, float]:
        """Air velocity in the body frame, v = -V (cos(alpha) b + sin(alpha) p) [m/s]."""
        ca, sa = math.cos(alpha), math.sin(alpha)
        return tuple(-speed * (ca * bi + sa * pi) for bi, pi in
                     zip(self._b_list, self._p_list, strict=True))

    def velocity_batch(self, speed: np.ndarray, alpha: np.ndarray) -> np.ndarray:
        """:meth:`velocity` over arrays: shape (N, 3)."""
        return np.outer(-speed * np.cos(alpha), self._b) + np.outer(-speed * np.sin(alpha),
                                                                     self._p)

    # ------------------------------------------------------------------ per sample
    def held(self, status: WindStatus) -> WindSample:
        """The last numbers with ``status`` and unobserved variances (not fresh)."""
        return held_sample(self.last, status)

    def update(self, inflow: tuple[float, float], variance: tuple[float, float],
               status: tuple[int, int]) -> WindSample:
        """Fuse one pair of rotor estimates (V_p [m/s], Var V_p [m^2/s^2], RotorStatus)."""
        if status[0] in _UNUSABLE or status[1] in _UNUSABLE:
            self.last = self.held(WindStatus.INVALID)
            return self.last
        vp1, vp2 = inflow
        Y = (vp2 - vp1) * self._cos_b
        eta = (vp1 + vp2) * self._sin_b
        in_dead_zone = not abs(eta) > self.config.dead_zone
        if not in_dead_zone:
            if status[0] not in _MEASURED or status[1] not in _MEASURED:
                self.last = self.held(WindStatus.DEGRADED)
                return self.last
            P, lam = self.P, self._lam
            eps = Y - eta * self.theta                                   # (25)
            self.theta = self.theta + P * eta * eps / (lam + P * eta * eta)  # (26)
            self.P = (P - P * P * eta * eta / (lam + P * eta * eta)) / lam  # (27)
            self.updated = True
        speed, alpha, var_v, var_a, vel, cov, ok = self._outputs(
            vp1, vp2, variance[0], variance[1], self.theta, self.P)
        if not ok:
            wind_status = WindStatus.INVALID
        elif in_dead_zone:
            wind_status = WindStatus.NO_AIRFLOW
        else:
            wind_status = WindStatus.OK
        if not self.updated:
            var_a = UNOBSERVED_VARIANCE
        self.last = WindSample(int(wind_status), speed, alpha, vel, cov, var_v, var_a)
        return self.last

    def _outputs(self, vp1, vp2, var1, var2, theta, P):
        """Eqs. 28-29, variances, vector and covariance for one sample (plain floats)."""
        w, psi, half, cmin = self._w, self._psi, self._half, self.config.min_cosine
        alpha = math.atan(theta) / w                                     # (28)
        g1, g2 = w * (half + alpha) + psi, w * (half - alpha) + psi
        c1, c2 = math.cos(g1), math.cos(g2)
        s1, s2 = math.sin(g1), math.sin(g2)
        use1, use2 = abs(c1) >= cmin, abs(c2) >= cmin
        if use1 and use2:                                                # (29)
            speed = 0.5 * (vp1 / c1 + vp2 / c2)
            d1, d2 = 0.5 / c1, 0.5 / c2
            da = 0.5 * w * (vp1 * s1 / (c1 * c1) - vp2 * s2 / (c2 * c2))
        elif use1:
            speed, d1, d2, da = vp1 / c1, 1.0 / c1, 0.0, w * vp1 * s1 / (c1 * c1)
        elif use2:
            speed, d1, d2, da = vp2 / c2, 0.0, 1.0 / c2, -w * vp2 * s2 / (c2 * c2)
        else:
            return 0.0, alpha, UNOBSERVED_VARIANCE, UNOBSERVED_VARIANCE, (0.0, 0.0, 0.0), \
                UNOBSERVED_COVARIANCE, False
        cb, sb = self._cos_b, self._sin_b
        var_e = (cb + theta * sb) ** 2 * var1 + (cb - theta * sb) ** 2 * var2
        var_theta = var_e * P / (1.0 - self._lam)
        dth = w * (1.0 + theta * theta)
        var_a = min(var_theta / (dth * dth), UNOBSERVED_VARIANCE)
        var_v = min(d1 * d1 * var1 + d2 * d2 * var2 + da * da * var_a, UNOBSERVED_VARIANCE)
        ca, sa = math.cos(alpha), math.sin(alpha)
        vel = self.velocity(speed, alpha)
        k = var_a * speed * speed  # angle variance mapped across the flow
        c_bb, c_bp, c_pp = var_v * ca * ca + k * sa * sa, (var_v - k) * ca * sa, \
            var_v * sa * sa + k * ca * ca
        cov = tuple(c_bb * x + c_bp * y + c_pp * z + w for (x, y, z), w in
                    zip(self._basis_rows, self._unobserved_list, strict=True))
        return speed, alpha, var_v, var_a, vel, cov, True

    # ----------------------------------------------------------------------- batch
    def update_batch(self, inflow, variance, status) -> dict[str, np.ndarray]:
        """:meth:`update` over arrays (continuing from the current state).

        ``inflow``, ``variance`` and ``status`` are pairs of arrays (rotor 1, rotor 2).
        Returns a dict of arrays named as :class:`WindSample`; ``velocity`` is (N, 3)
        and ``velocity_covariance`` (N, 9).
        """
        vp1, vp2 = (np.asarray(x, dtype=float) for x in inflow)
        var1, var2 = (np.asarray(x, dtype=float) for x in variance)
        st1, st2 = (np.asarray(x) for x in status)
        n = len(vp1)
        unusable = np.isin(st1, _UNUSABLE) | np.isin(st2, _UNUSABLE)
        Y = (vp2 - vp1) * self._cos_b
        eta = (vp1 + vp2) * self._sin_b
        dead = ~(np.abs(eta) > self.config.dead_zone)
        unmeasured = ~unusable & ~dead & ~(np.isin(st1, _MEASURED) & np.isin(st2, _MEASURED))
        accept = ~unusable & ~dead & ~unmeasured
        # Information-form RLS over the accepted samples, held elsewhere.
        lam = self._lam
        R0 = 1.0 / self.P
        S0 = self.theta * R0
        e_a, y_a = eta[accept], Y[accept]
        R_acc = lfilter([1.0], [1.0, -lam], e_a * e_a, zi=[lam * R0])[0]
        S_acc = lfilter([1.0], [1.0, -lam], e_a * y_a, zi=[lam * S0])[0]
        # Index of the latest accepted sample at or before each sample (-1: none yet).
        pos = np.where(accept, np.cumsum(accept) - 1, -1)
        pos = np.maximum.accumulate(pos) if n else pos
        R = np.where(pos >= 0, R_acc[np.maximum(pos, 0)] if len(R_acc) else R0, R0)
        S = np.where(pos >= 0, S_acc[np.maximum(pos, 0)] if len(S_acc) else S0, S0)
        theta = S / R
        P = 1.0 / R
        updated = self.updated | (pos >= 0)
        out = self._outputs_batch(vp1, vp2, var1, var2, theta, P)
        ok = out.pop("ok")
        status_out = np.select([~ok, dead], [WindStatus.INVALID, WindStatus.NO_AIRFLOW],
                               WindStatus.OK)
        out["angle_variance"] = np.where(updated, out["angle_variance"], UNOBSERVED_VARIANCE)
        out["status"] = status_out.astype(np.uint8)
        held = unusable | unmeasured
        if held.any():  # the last numbers, INVALID or DEGRADED
            hold_batch(out, held, np.where(unusable, WindStatus.INVALID,
                                           WindStatus.DEGRADED).astype(np.uint8), self.last)
        if n:
            self.theta, self.P = float(theta[-1]), float(P[-1])
            self.updated = bool(updated[-1])
            self.last = WindSample(int(out["status"][-1]), float(out["speed"][-1]),
                                   float(out["angle"][-1]), tuple(out["velocity"][-1].tolist()),
                                   tuple(out["velocity_covariance"][-1].tolist()),
                                   float(out["speed_variance"][-1]),
                                   float(out["angle_variance"][-1]))
        return out

    def _outputs_batch(self, vp1, vp2, var1, var2, theta, P) -> dict[str, np.ndarray]:
        w, psi, half, cmin = self._w, self._psi, self._half, self.config.min_cosine
        alpha = np.arctan(theta) / w
        g1, g2 = w * (half + alpha) + psi, w * (half - alpha) + psi
        c1, c2 = np.cos(g1), np.cos(g2)
        s1, s2 = np.sin(g1), np.sin(g2)
        use1, use2 = np.abs(c1) >= cmin, np.abs(c2) >= cmin
        both = use1 & use2
        only1 = use1 & ~use2
        only2 = use2 & ~use1
        ok = use1 | use2
        safe1, safe2 = np.where(use1, c1, 1.0), np.where(use2, c2, 1.0)
        speed = np.select([both, only1, only2],
                          [0.5 * (vp1 / safe1 + vp2 / safe2), vp1 / safe1, vp2 / safe2], 0.0)
        d1 = np.select([both, only1], [0.5 / safe1, 1.0 / safe1], 0.0)
        d2 = np.select([both, only2], [0.5 / safe2, 1.0 / safe2], 0.0)
        da = np.select([both, only1, only2],
                       [0.5 * w * (vp1 * s1 / (safe1 * safe1) - vp2 * s2 / (safe2 * safe2)),
                        w * vp1 * s1 / (safe1 * safe1), -w * vp2 * s2 / (safe2 * safe2)], 0.0)
        cb, sb = self._cos_b, self._sin_b
        var_e = (cb + theta * sb) ** 2 * var1 + (cb - theta * sb) ** 2 * var2
        var_theta = var_e * P / (1.0 - self._lam)
        dth = w * (1.0 + theta * theta)
        var_a = np.minimum(var_theta / (dth * dth), UNOBSERVED_VARIANCE)
        var_v = np.minimum(d1 * d1 * var1 + d2 * d2 * var2 + da * da * var_a,
                           UNOBSERVED_VARIANCE)
        var_a = np.where(ok, var_a, UNOBSERVED_VARIANCE)
        var_v = np.where(ok, var_v, UNOBSERVED_VARIANCE)
        ca, sa = np.cos(alpha), np.sin(alpha)
        vel = self.velocity_batch(speed, alpha)
        k = var_a * speed * speed
        c_bb, c_bp, c_pp = var_v * ca * ca + k * sa * sa, (var_v - k) * ca * sa, \
            var_v * sa * sa + k * ca * ca
        cov = np.column_stack((c_bb, c_bp, c_pp)) @ self._basis + self._unobserved
        cov[~ok] = UNOBSERVED_COVARIANCE
        return {"speed": speed, "angle": alpha, "velocity": vel,
                "velocity_covariance": cov,
                "speed_variance": var_v, "angle_variance": var_a, "ok": ok}
