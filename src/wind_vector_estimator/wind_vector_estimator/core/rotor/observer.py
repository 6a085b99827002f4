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

from wind_vector_estimator.core import validation as v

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
    def settling_time(self) -> float:
        """Five time constants of the slowest pole [s] (estimates are CONVERGING until then)."""
        return 5.0 / min(self.poles)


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
    """Per-sample observer (plain floats) and a vectorised batch path, identical in numbers.

    Both run the prior recursion in modal coordinates: with
    F = Ad - L C = V diag(lambda) V^-1, the modes z = V^-1 r evolve independently,
    z[k+1] = lambda z[k] + g_u u[k] + g_y y[k] (g_u = V^-1 Bd, g_y = V^-1 L, or
    V^-1 (L - e_1) on the angle increments in angle mode), and the prior is r = V z.
    :meth:`update` performs exactly the floating-point operations of a first-order
    ``lfilter`` step, so the batch path gives the same numbers bit for bit.
    """

    def __init__(self, config: ObserverConfig):
        self.config = config
        self.model = m = ObserverModel.from_config(config)
        lam, V = np.linalg.eig(m.error_dynamics)
        if np.max(np.abs(lam.imag)) > 0 or np.max(np.abs(V.imag)) > 0:
            raise v.ConfigError(f"poles = {list(config.poles)}: the observer has no real "
                                "modal form; give distinct real poles [rad/s]")
        self._lam_arr, self._V = lam.real, V.real
        self._Vinv = np.linalg.inv(self._V)
        self._angle = config.measurement == "angle"
        gain_y = m.L.copy()
        if self._angle:
            gain_y[0] -= 1.0
        self._gu_arr, self._gy_arr = self._Vinv @ m.Bd, self._Vinv @ gain_y
        self._lam = self._lam_arr.tolist()
        self._gu, self._gy = self._gu_arr.tolist(), self._gy_arr.tolist()
        self._Vl = self._V.tolist()
        self._open_loop = (self._Vinv @ m.Ad @ self._V).tolist()  # modal Ad for predict()
        self._M = m.M.tolist()
        self._K = config.motor.torque_constant
        self._Tc = config.motor.coulomb_friction
        self._B = config.motor.viscous_friction
        self.z: list[float] | None = None
        self.last_angle = 0.0  # angle mode: the angle the prior's theta is relative to
        self.last_input = 0.0

    @property
    def initialized(self) -> bool:
        return self.z is not None

    @property
    def prior(self) -> list[float] | None:
        """The prior state r = V z (theta relative to ``last_angle`` in angle mode)."""
        return None if self.z is None else [self._row(j, self.z)
                                            for j in range(len(self.z))]

    @prior.setter
    def prior(self, r: list[float]) -> None:
        self.z = (self._Vinv @ np.asarray(r, dtype=float)).tolist()

    def _row(self, j: int, z: list[float]) -> float:
        row = self._Vl[j]
        value = row[0] * z[0]
        for i in range(1, len(z)):
            value = value + row[i] * z[i]
        return value

    def prior_speed(self) -> float:
        """The predicted angular velocity at the coming sample [rad/s]."""
        return self._row(len(self.z) - 2, self.z)

    def snapshot(self) -> tuple:
        return (None if self.z is None else list(self.z), self.last_angle, self.last_input)

    def restore(self, state: tuple) -> None:
        z, self.last_angle, self.last_input = state
        self.z = None if z is None else list(z)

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
        self.z = None

    def update(self, current: float, angular_velocity: float,
               angle: float = 0.0) -> tuple[float, float]:
        """Correct with sample k and predict k + 1; returns (omega_hat, Q_hat) at k."""
        if self.z is None:
            self._initialize(current, angular_velocity, angle)
        z, n = self.z, len(self.z)
        if self._angle:
            y = angle - self.last_angle
            self.last_angle = angle
        else:
            y = angular_velocity
        innovation = y - self._row(0, z)
        omega = self._row(n - 2, z) + self._M[-2] * innovation
        q = self._row(n - 1, z) + self._M[-1] * innovation
        u = self.input_torque(current, angular_velocity)
        self.last_input = u
        self.z = [gu * u + gy * y + lam * zi for gu, gy, lam, zi in
                  zip(self._gu, self._gy, self._lam, z, strict=True)]
        return omega, q

    def predict(self) -> tuple[float, float]:
        """Skip a sample (missing or invalid): no correction, the last input held.

        Returns the prior at this sample as the estimate and advances to the next."""
        z, n, u = self.z, len(self.z), self.last_input
        estimate = self._row(n - 2, z), self._row(n - 1, z)
        self.z = [sum(a * zi for a, zi in zip(row, z, strict=True)) + b * u
                  for row, b in zip(self._open_loop, self._gu, strict=True)]
        return estimate

    # ----------------------------------------------------------------------- batch
    def run_batch(self, current: np.ndarray, angular_velocity: np.ndarray,
                  angle: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised :meth:`update` over all-valid samples (continuing from the state).

        Returns (omega_hat, Q_hat) arrays and leaves the observer exactly where the
        per-sample path would be after the same samples.
        """
        omega, q, _ = self.run_batch_with_priors(current, angular_velocity, angle)
        return omega, q

    def run_batch_with_priors(self, current: np.ndarray, angular_velocity: np.ndarray,
                              angle: np.ndarray | None = None
                              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`run_batch`, also returning the predicted speed before each sample."""
        current = np.asarray(current, dtype=float)
        angular_velocity = np.asarray(angular_velocity, dtype=float)
        n = len(current)
        angle = np.zeros(n) if angle is None else np.asarray(angle, dtype=float)
        if n == 0:
            return np.zeros(0), np.zeros(0), np.zeros(0)
        if self.z is None:
            self._initialize(float(current[0]), float(angular_velocity[0]), float(angle[0]))
        u = self._K * current - self._Tc * np.sign(angular_velocity)
        if self._angle:
            y = np.diff(angle, prepend=self.last_angle)
            self.last_angle = float(angle[-1])
        else:
            y = angular_velocity
        modes = len(self._lam)
        z = np.empty((modes, n + 1))
        for i in range(modes):
            z[i, 0] = self.z[i]
            z[i, 1:] = lfilter([1.0], [1.0, -self._lam[i]],
                               self._gu_arr[i] * u + self._gy_arr[i] * y,
                               zi=[self._lam[i] * self.z[i]])[0]
        body = z[:, :n]

        def row(j):
            value = self._V[j, 0] * body[0]
            for i in range(1, modes):
                value = value + self._V[j, i] * body[i]
            return value

        innovation = y - row(0)
        prior_speed = row(modes - 2)
        omega = prior_speed + self._M[-2] * innovation
        q = row(modes - 1) + self._M[-1] * innovation
        self.z = z[:, n].tolist()
        self.last_input = float(u[-1])
        return omega, q, prior_speed
