"""Counter-torque observer of one rotor (method eqs. 1 and 13-15).

Motor equation (eq. 1, with omega = 2 pi n)::

    J_w d(omega)/dt = K I - Q - B_w omega - T_c sign(omega)

The aerodynamic counter-torque Q is modelled as a constant disturbance and
estimated by a full-order observer of x = (omega, Q) (eq. 13)::

    A = [[-B_w/J_w, -1/J_w], [0, 0]],   B = [1/J_w, 0]^T,   y = omega

with the Coulomb friction a known input, u = K I - T_c sign(omega_meas). The paper
writes the output as n = omega / (2 pi) (C = [1/(2 pi), 0]); measuring omega instead
only rescales the gain, the observer and its poles are the same.

Option ``measurement="angle"`` (beyond the paper, see method.md section 7): the
state becomes x = (theta, omega, Q) and the output the accumulated encoder angle,
so the observer integrates the quantised position instead of differentiating it.

Discretisation is exact zero-order hold at the sample period T. The gain is placed
so the discrete error dynamics have eigenvalues exp(-p_i T) for the requested
continuous poles -p_i (default 12 and 105 rad/s, the paper's). The observer runs in
the *current estimator* form: the estimate at sample k uses the measurement of
sample k::

    x_post[k]  = x_prior[k] + M (y[k] - C x_prior[k])
    x_prior[k+1] = Ad x_post[k] + Bd u[k]

so that x_prior[k+1] = (Ad - L C) x_prior[k] + L y[k] + Bd u[k] with L = Ad M.

In angle mode the accumulated angle grows without bound, but the dynamics do not
depend on theta itself (the first column of Ad is e_1), so the angle state is kept
relative to the last measured angle, r = x_prior - e_1 y[k-1]. With dy[k] =
y[k] - y[k-1]:

    r[k+1] = (Ad - L C) r[k] + (L - e_1) dy[k] + Bd u[k]

which keeps every number small and the two paths in agreement over long runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import expm, solve_discrete_lyapunov
from scipy.signal import lfilter

from wind_vector_estimator import validation as v

MEASUREMENTS = ("speed", "angle")


@dataclass(frozen=True)
class MotorParameters:
    """Motor and rotor constants (method Table 1).

    Attributes
    ----------
    inertia : float
        J_w, propeller + rotor inertia [kg m^2]; > 0.
    viscous_friction : float
        B_w [N m s/rad]; >= 0.
    coulomb_friction : float
        T_c [N m], acting against the rotation; >= 0.
    torque_constant : float
        K, motor torque per current (T* = K I) [N m/A]; > 0.
    """

    inertia: float
    viscous_friction: float
    coulomb_friction: float
    torque_constant: float

    def __post_init__(self):
        v.positive("inertia", self.inertia, "kg m^2")
        v.non_negative("viscous_friction", self.viscous_friction, "N m s/rad")
        v.non_negative("coulomb_friction", self.coulomb_friction, "N m")
        v.positive("torque_constant", self.torque_constant, "N m/A")


@dataclass(frozen=True)
class ObserverConfig:
    """Settings of one rotor's counter-torque observer.

    Attributes
    ----------
    motor : MotorParameters
    sample_period : float
        T [s], default 1e-3 (the paper's 1 ms); in (0, 1].
    poles : tuple of float
        Continuous observer poles p_i [rad/s] (placed at -p_i), distinct and > 0;
        two for ``measurement="speed"`` (default 12, 105), three for ``"angle"``
        (default 12, 105, 400).
    measurement : str
        ``"speed"`` (the paper: y = omega from the driver) or ``"angle"`` (y = the
        accumulated encoder angle).
    measurement_noise_std : float
        Standard deviation of the measurement [rad/s for speed, rad for angle];
        sets the variance reported for Q_hat. >= 0.
    current_noise_std : float
        Standard deviation of the current measurement [A]; >= 0.
    """

    motor: MotorParameters
    sample_period: float = 1e-3
    poles: tuple[float, ...] | None = None
    measurement: str = "speed"
    measurement_noise_std: float = 0.0
    current_noise_std: float = 0.0

    def __post_init__(self):
        v.in_range("sample_period", self.sample_period, 0.0, 1.0, "s", low_open=True)
        v.one_of("measurement", self.measurement, MEASUREMENTS)
        if self.poles is None:
            default = (12.0, 105.0) if self.measurement == "speed" else (12.0, 105.0, 400.0)
            object.__setattr__(self, "poles", default)
        poles = tuple(self.poles)
        order = 2 if self.measurement == "speed" else 3
        if len(poles) != order:
            raise v.ConfigError(f"poles = {list(poles)}: measurement '{self.measurement}' "
                                f"needs {order} poles [rad/s]")
        for i, p in enumerate(poles):
            v.in_range(f"poles[{i}]", p, 0.0, 0.5 * math.pi / self.sample_period, "rad/s",
                       low_open=True)
        if len(set(poles)) != len(poles):
            raise v.ConfigError(f"poles = {list(poles)}: must be distinct [rad/s]")
        object.__setattr__(self, "poles", tuple(float(p) for p in poles))
        v.non_negative("measurement_noise_std", self.measurement_noise_std)
        v.non_negative("current_noise_std", self.current_noise_std, "A")

    @property
    def order(self) -> int:
        return len(self.poles)

    @property
    def settling_samples(self) -> int:
        """Samples in five time constants of the slowest pole."""
        return int(math.ceil(5.0 / (min(self.poles) * self.sample_period)))


def encoder_noise_std(counts_per_revolution: int, sample_period: float,
                      measurement: str) -> float:
    """Measurement noise of an incremental encoder of the given resolution.

    The angle quantisation error is uniform over one count q = 2 pi / counts, so its
    standard deviation is q / sqrt(12) [rad]; a speed from the count difference over
    one sample period has two such errors: sqrt(2) q / (sqrt(12) T) [rad/s].
    """
    q = 2.0 * math.pi / counts_per_revolution
    if measurement == "angle":
        return q / math.sqrt(12.0)
    return math.sqrt(2.0) * q / (math.sqrt(12.0) * sample_period)


@dataclass(frozen=True)
class ObserverModel:
    """Discrete matrices of the observer (derived from an ObserverConfig)."""

    config: ObserverConfig
    Ad: np.ndarray = field(repr=False)
    Bd: np.ndarray = field(repr=False)
    L: np.ndarray = field(repr=False)  # prediction-form gain, eig(Ad - L C) = exp(-p T)
    M: np.ndarray = field(repr=False)  # current-estimator gain, L = Ad M

    @classmethod
    def from_config(cls, config: ObserverConfig) -> ObserverModel:
        m, T = config.motor, config.sample_period
        a, b = -m.viscous_friction / m.inertia, -1.0 / m.inertia
        if config.measurement == "speed":
            A = np.array([[a, b], [0.0, 0.0]])
            B = np.array([1.0 / m.inertia, 0.0])
        else:
            A = np.array([[0.0, 1.0, 0.0], [0.0, a, b], [0.0, 0.0, 0.0]])
            B = np.array([0.0, 1.0 / m.inertia, 0.0])
        n = len(B)
        aug = np.zeros((n + 1, n + 1))
        aug[:n, :n] = A * T
        aug[:n, n] = B * T
        E = expm(aug)
        Ad, Bd = E[:n, :n], E[:n, n]
        if config.measurement == "angle":
            Ad[:, 0] = 0.0  # theta integrates: exactly e_1 (shift invariance in theta)
            Ad[0, 0] = 1.0
        L = _ackermann_observer_gain(Ad, np.exp(-np.array(config.poles) * T))
        M = np.linalg.solve(Ad, L)
        return cls(config, Ad, Bd, L, M)

    @property
    def error_dynamics(self) -> np.ndarray:
        """F = Ad - L C: the prior's error dynamics."""
        F = self.Ad.copy()
        F[:, 0] -= self.L
        return F

    def counter_torque_variance(self) -> float:
        """Steady-state variance of Q_hat [N^2 m^2] from measurement and current noise.

        Solves the discrete Lyapunov equation of the prior error
        e[k+1] = F e[k] + L v[k] + Bd K eta[k] and maps it to the posterior.
        """
        cfg = self.config
        R = cfg.measurement_noise_std ** 2
        W = (cfg.motor.torque_constant * cfg.current_noise_std) ** 2
        Qn = R * np.outer(self.L, self.L) + W * np.outer(self.Bd, self.Bd)
        P = solve_discrete_lyapunov(self.error_dynamics, Qn)
        IMC = np.eye(len(self.M))
        IMC[:, 0] -= self.M
        P_post = IMC @ P @ IMC.T + R * np.outer(self.M, self.M)
        return float(P_post[-1, -1])


def _ackermann_observer_gain(Ad: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Gain L with eig(Ad - L C) = z for C = e_1^T (Ackermann's formula, dual form)."""
    n = Ad.shape[0]
    C = np.zeros(n)
    C[0] = 1.0
    O = np.array([C @ np.linalg.matrix_power(Ad, k) for k in range(n)])  # noqa: E741
    coeffs = np.poly(z)  # characteristic polynomial with roots z
    phi = sum(c * np.linalg.matrix_power(Ad, n - k) for k, c in enumerate(coeffs))
    e_n = np.zeros(n)
    e_n[-1] = 1.0
    return phi @ np.linalg.solve(O, e_n)


class CounterTorqueObserver:
    """Per-sample observer (plain floats) with a matching vectorised batch path.

    The state is the prior x_prior[k] (angle relative to the last measured angle in
    angle mode); :meth:`update` returns the posterior (omega_hat, Q_hat) at sample k
    and advances the prior to k + 1.
    """

    def __init__(self, config: ObserverConfig):
        self.config = config
        self.model = ObserverModel.from_config(config)
        self._Ad = self.model.Ad.tolist()
        self._Bd = self.model.Bd.tolist()
        self._M = self.model.M.tolist()
        self._K = config.motor.torque_constant
        self._Tc = config.motor.coulomb_friction
        self._B = config.motor.viscous_friction
        self._angle = config.measurement == "angle"
        self.prior: list[float] | None = None
        self.last_angle = 0.0  # angle mode: the angle the prior's theta is relative to
        self.last_input = 0.0

    @property
    def initialized(self) -> bool:
        return self.prior is not None

    def input_torque(self, current: float, angular_velocity: float) -> float:
        """u = K I - T_c sign(omega) [N m] (eq. 1 with Coulomb friction as known input)."""
        sign = 1.0 if angular_velocity > 0.0 else (-1.0 if angular_velocity < 0.0 else 0.0)
        return self._K * current - self._Tc * sign

    def _initialize(self, current: float, angular_velocity: float, angle: float) -> None:
        """State at the first sample: measured speed (and angle), and Q from the torque
        balance of eq. 1 assuming a steady speed (Q = K I - B_w omega - T_c sign omega)."""
        q0 = self.input_torque(current, angular_velocity) - self._B * angular_velocity
        self.prior = [0.0, angular_velocity, q0] if self._angle else [angular_velocity, q0]
        self.last_angle = angle

    def reset(self) -> None:
        """Forget the state; the next sample initialises it again."""
        self.prior = None

    def _advance(self, post: list[float], u: float) -> None:
        self.prior = [sum(a * p for a, p in zip(row, post, strict=True)) + b * u
                      for row, b in zip(self._Ad, self._Bd, strict=True)]

    def update(self, current: float, angular_velocity: float,
               angle: float = 0.0) -> tuple[float, float]:
        """Correct with sample k and predict k + 1; returns (omega_hat, Q_hat) at k."""
        if self.prior is None:
            self._initialize(current, angular_velocity, angle)
        r, M = self.prior, self._M
        if self._angle:
            dy = angle - self.last_angle
            innovation = dy - r[0]
            post = [r[0] - dy + M[0] * innovation, r[1] + M[1] * innovation,
                    r[2] + M[2] * innovation]
            self.last_angle = angle
        else:
            innovation = angular_velocity - r[0]
            post = [r[0] + M[0] * innovation, r[1] + M[1] * innovation]
        u = self.input_torque(current, angular_velocity)
        self.last_input = u
        self._advance(post, u)
        return post[-2], post[-1]

    def predict(self) -> tuple[float, float]:
        """Skip a sample (missing or invalid): no correction, the last input held.

        Returns the prior at this sample as the estimate and advances to the next."""
        r = self.prior
        self._advance(r, self.last_input)
        return r[-2], r[-1]

    # ----------------------------------------------------------------------- batch
    def run_batch(self, current: np.ndarray, angular_velocity: np.ndarray,
                  angle: np.ndarray | None = None, valid: np.ndarray | None = None
                  ) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised :meth:`update` over a sequence (continuing from the current state).

        Samples with ``valid`` False are skipped as :meth:`predict` does. Returns
        (omega_hat, Q_hat) arrays and leaves the observer where the per-sample path
        would be after the same samples.
        """
        current = np.asarray(current, dtype=float)
        angular_velocity = np.asarray(angular_velocity, dtype=float)
        n = len(current)
        angle = np.zeros(n) if angle is None else np.asarray(angle, dtype=float)
        valid = np.ones(n, dtype=bool) if valid is None else np.asarray(valid, dtype=bool)
        omega_hat = np.zeros(n)
        q_hat = np.zeros(n)
        k = 0
        while k < n:
            if not valid[k]:
                if self.prior is not None:  # before the first valid sample: zeros
                    omega_hat[k], q_hat[k] = self.predict()
                k += 1
                continue
            rest = valid[k:]
            stop = n if rest.all() else k + int(np.argmin(rest))
            if self.prior is None:
                self._initialize(float(current[k]), float(angular_velocity[k]), float(angle[k]))
            seg = slice(k, stop)
            omega_hat[seg], q_hat[seg] = self._run_segment(
                current[seg], angular_velocity[seg], angle[seg])
            k = stop
        return omega_hat, q_hat

    def _run_segment(self, current, angular_velocity, angle):
        """All-valid segment by modal decomposition of the prior recursion (lfilter).

        With F = V diag(lambda) V^-1, each mode z_i = (V^-1 r)_i is a first-order filter
        driven by (V^-1 Bd)_i u + (V^-1 G)_i y, G = L (speed) or L - e_1 on dy (angle).
        """
        model = self.model
        lam, V = np.linalg.eig(model.error_dynamics)
        lam, V = lam.real, V.real  # distinct real poles: real eigen-decomposition
        Vinv = np.linalg.inv(V)
        u = self._K * current - self._Tc * np.sign(angular_velocity)
        if self._angle:
            y = np.diff(angle, prepend=self.last_angle)
            gain = model.L.copy()
            gain[0] -= 1.0
        else:
            y, gain = angular_velocity, model.L
        g_u, g_y = Vinv @ model.Bd, Vinv @ gain
        z0 = Vinv @ np.array(self.prior)
        n_modes, n = len(lam), len(u)
        z = np.empty((n_modes, n + 1))
        for i, li in enumerate(lam):
            z[i, 0] = z0[i]
            z[i, 1:] = lfilter([1.0], [1.0, -li], g_u[i] * u + g_y[i] * y,
                               zi=[li * z0[i]])[0]
        def prior_row(j, sl):  # noqa: E306 - row j of V z over the samples sl
            row = V[j, 0] * z[0, sl]
            for i in range(1, n_modes):
                row = row + V[j, i] * z[i, sl]
            return row
        body = slice(0, n)
        innovation = y - prior_row(0, body)
        M = model.M
        omega = prior_row(n_modes - 2, body) + M[-2] * innovation
        q = prior_row(n_modes - 1, body) + M[-1] * innovation
        if self._angle:
            self.last_angle = float(angle[-1])
        self.prior = [float(prior_row(j, slice(n, n + 1))[0]) for j in range(n_modes)]
        self.last_input = float(u[-1])
        return omega, q
