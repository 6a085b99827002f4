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

Variances: the V_p errors are the observer's noise (AR(1), short memory, which the
RLS averages) and the C_Q model's (persistent, which it does not);
:class:`PaperRlsFusion` propagates both through the RLS exactly (its docstring), then
through eqs. 28-29 and into the velocity's covariance with every cross term.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.fusion.base import (
    EMPTY_SAMPLE,
    UNOBSERVED_COVARIANCE,
    WindSample,
    add_direction,
    direction,
    first_order,
    hold_batch,
    last_sample,
)
from wind_vector_estimator.core.fusion.base import held as held_sample
from wind_vector_estimator.core.recursion import recursion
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
    model_correlation : float
        Correlation r of the two rotors' C_Q model errors [-]; in [0, 1]. Default 0
        (independent propellers; 1: one error common to both, e.g. the table's).
    """

    geometry: TwoRotorGeometry
    forgetting_factor: float = 0.995
    dead_zone: float = 0.5
    sensitivity_gain: float = 1.0
    sensitivity_phase: float = 0.0
    initial_covariance: float = 100.0
    min_cosine: float = 0.1
    model_correlation: float = 0.0

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "model_correlation": (v.Interval(0.0, 1.0), ""),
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
    """RLS fusion, per sample (:meth:`update`) and over arrays (:meth:`update_batch`).

    Besides theta and P (eqs. 25-27) it carries the variance of theta's error with the
    rotors' V_p errors as they are: an AR(1) noise part (variance sigma_i^2, coefficient
    rho_i) and a persistent model part mu_i (RotorAirflow's fields). With the regression
    error e = g_1 dV_p1 + g_2 dV_p2, g_1 = -(cos b + theta sin b), g_2 = cos b - theta
    sin b, and b_i = eta g_i (theta before the update), per accepted sample::

        R    = lambda R + eta^2                                       (R = 1 / P)
        V_S  = lambda^2 V_S + 2 lambda sum_i rho_i (b_i s_i) c_i + sum_i (b_i s_i)^2
        c_i  = lambda rho_i c_i + b_i s_i                (s_i = sigma_i)
        m_i  = lambda m_i + b_i mu_i

    and on a skipped sample c_i <- rho_i c_i (the noise moves on, the RLS holds). Then
    Var theta = (V_S + m_1^2 + m_2^2 + 2 r m_1 m_2) / R^2 (V_S starts at 1 / P[0], the
    prior's) and Cov(theta, dV_p,j) = (s_j c_j + mu_j (m_j + r m_other)) / R, exact for
    AR(1) noise. (For white noise a forgetting-factor average is (1 + lambda) /
    (1 - lambda) times smaller than the fully correlated sigma_e^2 P / (1 - lambda).)
    Eq. 29's variance then has every covariance term, and so has the velocity's.
    """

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
        self._r = config.model_correlation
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
        # Error-variance recursion: V_S, c_1, c_2, m_1, m_2 (V_S from the prior P[0]).
        self.error_state = [1.0 / self.config.initial_covariance, 0.0, 0.0, 0.0, 0.0]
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

    def update(self, estimates) -> WindSample:
        """Fuse the two rotors' estimates (RotorEstimate) of one stamp."""
        e1, e2 = estimates
        status = (e1.status, e2.status)
        rho = (e1.inflow_velocity_correlation, e2.inflow_velocity_correlation)
        if status[0] in _UNUSABLE or status[1] in _UNUSABLE:
            self._skip(rho)
            self.last = self.held(WindStatus.INVALID)
            return self.last
        vp1, vp2 = e1.inflow_velocity, e2.inflow_velocity
        Y = (vp2 - vp1) * self._cos_b
        eta = (vp1 + vp2) * self._sin_b
        in_dead_zone = not abs(eta) > self.config.dead_zone
        sd = (math.sqrt(e1.inflow_velocity_noise_variance),
              math.sqrt(e2.inflow_velocity_noise_variance))
        mu = (e1.inflow_velocity_model_error, e2.inflow_velocity_model_error)
        if in_dead_zone:
            self._skip(rho)
        else:
            if status[0] not in _MEASURED or status[1] not in _MEASURED:
                self._skip(rho)
                self.last = self.held(WindStatus.DEGRADED)
                return self.last
            th, cb, sb, lam = self.theta, self._cos_b, self._sin_b, self._lam
            b1, b2 = -eta * (cb + th * sb), eta * (cb - th * sb)
            x1, x2 = b1 * sd[0], b2 * sd[1]
            VS, c1, c2, m1, m2 = self.error_state
            self.error_state = [
                lam * lam * VS + (2.0 * lam * (rho[0] * x1 * c1 + rho[1] * x2 * c2)
                                  + x1 * x1 + x2 * x2),
                lam * rho[0] * c1 + x1, lam * rho[1] * c2 + x2,
                lam * m1 + b1 * mu[0], lam * m2 + b2 * mu[1]]
            P = self.P
            eps = Y - eta * self.theta                                   # (25)
            self.theta = self.theta + P * eta * eps / (lam + P * eta * eta)  # (26)
            self.P = (P - P * P * eta * eta / (lam + P * eta * eta)) / lam  # (27)
            self.updated = True
        speed, alpha, var_v, var_a, vel, cov, ok = self._outputs(
            vp1, vp2, (e1.inflow_velocity_variance, e2.inflow_velocity_variance), sd, mu,
            self.theta, self.P, self.error_state)
        if not ok:
            wind_status = WindStatus.INVALID
        elif in_dead_zone:
            wind_status = WindStatus.NO_AIRFLOW
        else:
            wind_status = WindStatus.OK
        if not self.updated:
            var_a = UNOBSERVED_VARIANCE
        az, el, var_az, var_el = direction(vel, cov)
        self.last = WindSample(int(wind_status), speed, alpha, vel, cov, var_v, var_a,
                               az, el, var_az, var_el, 3 if ok else 0)
        return self.last

    def _skip(self, rho) -> None:
        """A sample the RLS does not use: its noise moves on (c_i <- rho_i c_i)."""
        s = self.error_state
        s[1], s[2] = rho[0] * s[1], rho[1] * s[2]

    def _outputs(self, vp1, vp2, var, sd, mu, theta, P, state):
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
        r = self._r
        VS, cs1, cs2, m1, m2 = state
        R = 1.0 / P
        dth = 1.0 / (w * (1.0 + theta * theta))                         # d alpha / d theta
        var_a = min((VS + m1 * m1 + m2 * m2 + 2.0 * r * m1 * m2) / (R * R) * dth * dth,
                    UNOBSERVED_VARIANCE)
        cov_a1 = (sd[0] * cs1 + mu[0] * (m1 + r * m2)) / R * dth        # Cov(alpha, dV_p1)
        cov_a2 = (sd[1] * cs2 + mu[1] * (m2 + r * m1)) / R * dth
        var_v = min(d1 * d1 * var[0] + d2 * d2 * var[1] + 2.0 * d1 * d2 * r * mu[0] * mu[1]
                    + da * da * var_a + 2.0 * da * (d1 * cov_a1 + d2 * cov_a2),
                    UNOBSERVED_VARIANCE)
        cov_va = d1 * cov_a1 + d2 * cov_a2 + da * var_a                 # Cov(V, alpha)
        ca, sa = math.cos(alpha), math.sin(alpha)
        vel = self.velocity(speed, alpha)
        # v = -V (cos a, sin a) in (b, p): its covariance from that of (V, alpha)
        k, x = var_a * speed * speed, cov_va * speed
        c_bb = ca * ca * var_v - 2.0 * ca * sa * x + sa * sa * k
        c_bp = ca * sa * var_v + (ca * ca - sa * sa) * x - sa * ca * k
        c_pp = sa * sa * var_v + 2.0 * sa * ca * x + ca * ca * k
        cov = tuple(c_bb * bb + c_bp * bp + c_pp * pp + un for (bb, bp, pp), un in
                    zip(self._basis_rows, self._unobserved_list, strict=True))
        return speed, alpha, var_v, var_a, vel, cov, True

    # ----------------------------------------------------------------------- batch
    def update_batch(self, estimates) -> dict[str, np.ndarray]:
        """:meth:`update` over arrays (continuing from the current state).

        ``estimates``: the two rotors' dicts of arrays named as RotorEstimate. Returns a
        dict of arrays named as :class:`WindSample`; ``velocity`` is (N, 3) and
        ``velocity_covariance`` (N, 9).
        """
        f1, f2 = estimates
        vp1 = np.asarray(f1["inflow_velocity"], dtype=float)
        vp2 = np.asarray(f2["inflow_velocity"], dtype=float)
        st1, st2 = np.asarray(f1["status"]), np.asarray(f2["status"])
        rho = [np.asarray(f["inflow_velocity_correlation"], dtype=float) for f in estimates]
        sd = [np.sqrt(np.asarray(f["inflow_velocity_noise_variance"], dtype=float))
              for f in estimates]
        mu = [np.asarray(f["inflow_velocity_model_error"], dtype=float) for f in estimates]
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
        R_acc = recursion(lam, e_a * e_a, R0)
        S_acc = recursion(lam, e_a * y_a, S0)
        # Index of the latest accepted sample at or before each sample (-1: none yet).
        pos = np.where(accept, np.cumsum(accept) - 1, -1)
        pos = np.maximum.accumulate(pos) if n else pos
        R = np.where(pos >= 0, R_acc[np.maximum(pos, 0)] if len(R_acc) else R0, R0)
        S = np.where(pos >= 0, S_acc[np.maximum(pos, 0)] if len(S_acc) else S0, S0)
        theta = S / R
        P = 1.0 / R
        updated = self.updated | (pos >= 0)
        # The error-variance recursion (see the class docstring).
        theta_before = np.concatenate(([self.theta], theta[:-1]))
        cb, sb = self._cos_b, self._sin_b
        b = (np.where(accept, -eta * (cb + theta_before * sb), 0.0),
             np.where(accept, eta * (cb - theta_before * sb), 0.0))
        x = (b[0] * sd[0], b[1] * sd[1])
        VS0, c10, c20, m10, m20 = self.error_state
        c = [first_order(np.where(accept, lam * rho[i], rho[i]), x[i], start)
             for i, start in ((0, c10), (1, c20))]
        m = [first_order(np.where(accept, lam, 1.0), b[i] * mu[i], start)
             for i, start in ((0, m10), (1, m20))]
        prev_c = [np.concatenate(([c10], c[0][:-1])), np.concatenate(([c20], c[1][:-1]))]
        drive = 2.0 * lam * (rho[0] * x[0] * prev_c[0] + rho[1] * x[1] * prev_c[1]) \
            + x[0] * x[0] + x[1] * x[1]
        VS = first_order(np.where(accept, lam * lam, 1.0), np.where(accept, drive, 0.0), VS0)
        state = (VS, c[0], c[1], m[0], m[1])
        var = (np.asarray(f1["inflow_velocity_variance"], dtype=float),
               np.asarray(f2["inflow_velocity_variance"], dtype=float))
        out = self._outputs_batch(vp1, vp2, var, sd, mu, theta, P, state)
        ok = out.pop("ok")
        status = np.select([~ok, dead], [WindStatus.INVALID, WindStatus.NO_AIRFLOW],
                           WindStatus.OK)
        out["angle_variance"] = np.where(updated, out["angle_variance"], UNOBSERVED_VARIANCE)
        out["status"] = status.astype(np.uint8)
        out["rotors_used"] = np.where(ok, 3, 0).astype(np.uint32)
        add_direction(out)
        held_rows = unusable | unmeasured
        if held_rows.any():  # the last numbers, INVALID or DEGRADED
            hold_batch(out, held_rows, np.where(unusable, WindStatus.INVALID,
                                                WindStatus.DEGRADED).astype(np.uint8), self.last)
        if n:
            self.theta, self.P = float(theta[-1]), float(P[-1])
            self.updated = bool(updated[-1])
            self.error_state = [float(a[-1]) for a in state]
            self.last = last_sample(out)
        return out

    def _outputs_batch(self, vp1, vp2, var, sd, mu, theta, P, state) -> dict[str, np.ndarray]:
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
        r = self._r
        VS, cs1, cs2, m1, m2 = state
        R = 1.0 / P
        dth = 1.0 / (w * (1.0 + theta * theta))
        var_a = np.minimum((VS + m1 * m1 + m2 * m2 + 2.0 * r * m1 * m2) / (R * R) * dth * dth,
                           UNOBSERVED_VARIANCE)
        cov_a1 = (sd[0] * cs1 + mu[0] * (m1 + r * m2)) / R * dth
        cov_a2 = (sd[1] * cs2 + mu[1] * (m2 + r * m1)) / R * dth
        var_v = np.minimum(d1 * d1 * var[0] + d2 * d2 * var[1]
                           + 2.0 * d1 * d2 * r * mu[0] * mu[1] + da * da * var_a
                           + 2.0 * da * (d1 * cov_a1 + d2 * cov_a2), UNOBSERVED_VARIANCE)
        cov_va = d1 * cov_a1 + d2 * cov_a2 + da * var_a
        var_a = np.where(ok, var_a, UNOBSERVED_VARIANCE)
        var_v = np.where(ok, var_v, UNOBSERVED_VARIANCE)
        ca, sa = np.cos(alpha), np.sin(alpha)
        vel = self.velocity_batch(speed, alpha)
        k, x = var_a * speed * speed, cov_va * speed
        c_bb = ca * ca * var_v - 2.0 * ca * sa * x + sa * sa * k
        c_bp = ca * sa * var_v + (ca * ca - sa * sa) * x - sa * ca * k
        c_pp = sa * sa * var_v + 2.0 * sa * ca * x + ca * ca * k
        cov = np.column_stack((c_bb, c_bp, c_pp)) @ self._basis + self._unobserved
        cov[~ok] = UNOBSERVED_COVARIANCE
        return {"speed": speed, "angle": alpha, "velocity": vel,
                "velocity_covariance": cov,
                "speed_variance": var_v, "angle_variance": var_a, "ok": ok}
