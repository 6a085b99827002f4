"""Counter-torque observer of one rotor (method eqs. 1 and 13-15).

Motor equation (eq. 1, with omega = 2 pi n)::

    J_w d(omega)/dt = K I - Q - B_w omega - T_c sign(omega)

The aerodynamic counter-torque Q is modelled as a constant disturbance and
estimated by a full-order observer of x = (omega, Q) (eq. 13)::

    A = [[-B_w/J_w, -1/J_w], [0, 0]],   B = [1/J_w, 0]^T,   y = omega

with the Coulomb friction a known input, u = K I - T_c sign(omega_meas). With
``drive.torque_input = "electrical_power"`` (ESC telemetry: battery-side current and
bus voltage) the drive torque K I is replaced by the motor model of :mod:`drive`. The
paper writes the output as n = omega / (2 pi) (C = [1/(2 pi), 0]); measuring omega instead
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
from typing import ClassVar

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.compiled.coefficients import kernel_array
from wind_vector_estimator.core.compiled.observer import observer_kernel
from wind_vector_estimator.core.rotor.drive import CURRENT_DRIVE, DriveConfig, DriveTorque

MEASUREMENTS = ("speed", "angle")


@dataclass(frozen=True)
class MotorParameters:
    """Motor and rotor constants (method Table 1).

    Attributes
    ----------
    inertia : float
        J_w, propeller + rotor inertia [kg m^2]; in [1e-8, 1].
    viscous_friction : float
        B_w [N m s/rad]; in [0, 1].
    coulomb_friction : float
        T_c [N m], acting against the rotation; in [0, 10].
    torque_constant : float
        K, motor torque per current (T* = K I) [N m/A]; in (0, 10]. For the electrical
        power input: K_e, the torque per phase current (60 / (2 pi Kv)).
    """

    inertia: float
    viscous_friction: float
    coulomb_friction: float
    torque_constant: float

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "inertia": (v.Interval(1e-8, 1.0), "kg m^2"),
        "viscous_friction": (v.Interval(0.0, 1.0), "N m s/rad"),
        "coulomb_friction": (v.Interval(0.0, 10.0), "N m"),
        "torque_constant": (v.Interval(0.0, 10.0, low_open=True), "N m/A"),
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)


#: Default continuous observer poles [rad/s] per measurement: the paper's 12 and 105
#: for the speed; the angle measurement adds a state and a third pole, and its less
#: noisy measurement affords slower poles: with 8, 80, 300 the alpha MAPE on the
#: paper's scenario from 1.5 s after each change is 0.71 / 0.86 % against 0.74 / 1.00 %
#: with 12, 105, 400 (6, 60, 300: 0.67 / 0.79 %, but 0.83 s of CONVERGING after every
#: restart instead of 0.63 s; README "Accuracy").
DEFAULT_POLES = {"speed": (12.0, 105.0), "angle": (8.0, 80.0, 300.0)}


@dataclass(frozen=True)
class ObserverConfig:
    """Settings of one rotor's counter-torque observer.

    Attributes
    ----------
    motor : MotorParameters
    sample_period : float
        T [s], default 1e-3 (the paper's 1 ms); in (0, 1].
    poles : tuple of float
        Continuous observer poles p_i [rad/s] (placed at -p_i), each in (0, pi/(2 T));
        repeated or close poles are allowed. Two for ``measurement="speed"``, three for
        ``"angle"``; default :data:`DEFAULT_POLES`.
    measurement : str
        ``"speed"`` (the paper: y = omega from the driver) or ``"angle"`` (y = the
        accumulated encoder angle).
    measurement_noise_std : float
        Standard deviation of white measurement noise besides the quantisation [rad/s
        for speed, rad for angle]; >= 0. Default 0.
    current_noise_std : float
        Standard deviation of the current measurement [A]; in [0, 100].
    encoder_counts : int
        Counts per revolution of the encoder whose quantisation the measurement carries
        (q = 2 pi / counts: the angle's error is uniform, variance q^2/12; the speed,
        a count difference over one period, has a differenced, zero-DC error); 0: none.
    drive : DriveConfig
        How the drive torque u is computed (default: K I from the phase current). The
        error statistics take the current noise through the gain K in both modes (for
        the electrical power input, K_e: exact at full duty, low by the duty otherwise).
    """

    motor: MotorParameters
    sample_period: float = 1e-3
    poles: tuple[float, ...] | None = None
    measurement: str = "speed"
    measurement_noise_std: float = 0.0
    current_noise_std: float = 0.0
    encoder_counts: int = 0
    drive: DriveConfig = CURRENT_DRIVE

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "sample_period": (v.Interval(0.0, 1.0, low_open=True), "s"),
        "measurement_noise_std": (v.NON_NEGATIVE, ""),
        "current_noise_std": (v.Interval(0.0, 100.0), "A"),
        "encoder_counts": (v.Interval(0, 1e7), "counts"),
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)
        m = self.motor
        if m.viscous_friction > 0.0 and m.inertia / m.viscous_friction < 2.0 * self.sample_period:
            raise v.ConfigError(
                f"viscous_friction = {m.viscous_friction:g} with inertia = {m.inertia:g}: the "
                f"rotor's time constant J_w/B_w = {m.inertia / m.viscous_friction:.3g} s is "
                f"shorter than two sample periods ({2.0 * self.sample_period:g} s); check both")
        v.one_of("measurement", self.measurement, MEASUREMENTS)
        if not isinstance(self.drive, DriveConfig):
            raise v.ConfigError(f"drive = {self.drive!r}: must be a DriveConfig")
        if self.poles is None:
            object.__setattr__(self, "poles", DEFAULT_POLES[self.measurement])
        poles = tuple(self.poles)
        order = len(DEFAULT_POLES[self.measurement])
        if len(poles) != order:
            raise v.ConfigError(f"poles = {list(poles)}: measurement '{self.measurement}' "
                                f"needs {order} poles [rad/s]")
        nyquist = v.Interval(0.0, 0.5 * math.pi / self.sample_period, low_open=True,
                             high_open=True)
        poles = tuple(nyquist.check(f"poles[{i}]", p, "rad/s") for i, p in enumerate(poles))
        object.__setattr__(self, "poles", poles)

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
    """Discrete matrices of the observer (derived from an ObserverConfig).

    The design runs in scaled coordinates, where the torque state is Q / J_w (an angular
    acceleration) and the input u / J_w: all entries are then of order one or of the
    poles, whatever the inertia (in physical units they span 1/J_w, ~1e4 to 1e7, which
    made pole placement and the variance ill-conditioned for small rotors). ``scale``
    maps them back: x = diag(scale) x_scaled. The physical matrices are properties.
    """

    config: ObserverConfig
    Ad_scaled: np.ndarray = field(repr=False)
    Bd_scaled: np.ndarray = field(repr=False)  # for the input u / J_w
    L_scaled: np.ndarray = field(repr=False)   # eig(Ad - L C) = exp(-p T)
    M_scaled: np.ndarray = field(repr=False)   # current-estimator gain, L = Ad M
    scale: np.ndarray = field(repr=False)

    @classmethod
    def from_config(cls, config: ObserverConfig) -> ObserverModel:
        from scipy.linalg import expm  # here: a node without observers skips scipy.linalg (0.1 s)

        m, T = config.motor, config.sample_period
        J = m.inertia
        a = -m.viscous_friction / J
        if config.measurement == "speed":
            A = np.array([[a, -1.0], [0.0, 0.0]])
            B = np.array([1.0, 0.0])
            scale = np.array([1.0, J])
        else:
            A = np.array([[0.0, 1.0, 0.0], [0.0, a, -1.0], [0.0, 0.0, 0.0]])
            B = np.array([0.0, 1.0, 0.0])
            scale = np.array([1.0, 1.0, J])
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
        return cls(config, Ad, Bd, L, M, scale)

    # ---------------------------------------------------------- physical matrices
    @property
    def Ad(self) -> np.ndarray:  # noqa: N802 - the method's symbol
        return self.Ad_scaled * self.scale[:, None] / self.scale[None, :]

    @property
    def Bd(self) -> np.ndarray:  # noqa: N802 - the method's symbol
        """For the input u = K I - T_c sign(omega) [N m]."""
        return self.Bd_scaled * self.scale / self.config.motor.inertia

    @property
    def L(self) -> np.ndarray:  # noqa: N802 - the method's symbol
        return self.L_scaled * self.scale

    @property
    def M(self) -> np.ndarray:  # noqa: N802 - the method's symbol
        return self.M_scaled * self.scale

    @property
    def error_dynamics(self) -> np.ndarray:
        """F = Ad - L C: the prior's error dynamics."""
        return self.scaled_error_dynamics * self.scale[:, None] / self.scale[None, :]

    @property
    def scaled_error_dynamics(self) -> np.ndarray:
        F = self.Ad_scaled.copy()
        F[:, 0] -= self.L_scaled
        return F

    def error_statistics(self, forgetting_factor: float) -> ErrorStatistics:
        """Steady-state statistics of the estimate's error z = (omega_hat - omega,
        Q_hat - Q) from the encoder quantisation, the current noise and any white
        measurement noise: its covariance C(0) and its lambda-discounted correlation sum
        X = sum_{m>=1} lambda^m C(m), with lambda the fusion's forgetting factor.

        Prior error e = x - x_prior: e[k+1] = F e[k] - L v[k] - Bd K eta[k], posterior
        z = [(I - M C) e - M v]. The angle measurement's quantisation error a is uniform,
        white, variance q^2/12 (v = -a); the speed measurement's is the count difference
        v = -(a[k] - a[k-1]) / T: an MA(1) with no power at DC (the observer's Q channel
        sees little of it), modelled by augmenting the state with a[k-1]. One discrete
        Lyapunov equation gives Sigma of the (augmented) state; C(0) = G Sigma G' + D D'
        var_a, C(m) = G Phi^(m-1) N, so X = lambda G (I - lambda Phi)^-1 N.
        """
        from scipy.linalg import solve_discrete_lyapunov

        cfg = self.config
        T, J = cfg.sample_period, cfg.motor.inertia
        n = len(self.M_scaled)
        F, L, M = self.scaled_error_dynamics, self.L_scaled, self.M_scaled
        IMC = np.eye(n)
        IMC[:, 0] -= M
        var_a = (2.0 * math.pi / cfg.encoder_counts) ** 2 / 12.0 if cfg.encoder_counts else 0.0
        var_w = cfg.measurement_noise_std ** 2
        var_i = cfg.current_noise_std ** 2
        input_noise = -self.Bd_scaled * cfg.motor.torque_constant / J  # scaled input K eta / J
        if cfg.measurement == "speed":  # augmented with the previous quantisation error
            Phi = np.zeros((n + 1, n + 1))
            Phi[:n, :n] = F
            Phi[:n, n] = -L / T
            G_a, D_a = np.append(L / T, 1.0), M / T
            G = np.hstack([IMC, (-M / T)[:, None]])
            G_i, G_w = np.append(input_noise, 0.0), np.append(-L, 0.0)
        else:
            Phi, G_a, D_a, G = F, L.copy(), M.copy(), IMC
            G_i, G_w = input_noise, -L
        D_w = -M
        Sigma = solve_discrete_lyapunov(Phi, var_a * np.outer(G_a, G_a)
                                        + var_i * np.outer(G_i, G_i)
                                        + var_w * np.outer(G_w, G_w))
        rows = slice(n - 2, n)  # (omega, Q) of the state
        G2, Da2, Dw2 = G[rows], D_a[rows], D_w[rows]
        C0 = G2 @ Sigma @ G2.T + var_a * np.outer(Da2, Da2) + var_w * np.outer(Dw2, Dw2)
        N = Phi @ Sigma @ G2.T + var_a * np.outer(G_a, Da2) + var_w * np.outer(G_w, Dw2)
        lam = forgetting_factor
        X = lam * G2 @ np.linalg.solve(np.eye(len(Phi)) - lam * Phi, N)
        scale = np.array([1.0, J])  # Q = J x (the scaled torque state)
        S = np.outer(scale, scale)
        return ErrorStatistics(C0 * S, X * S, lam)

    def counter_torque_variance(self) -> float:
        """Steady-state variance of Q_hat [N^2 m^2] (:meth:`error_statistics`)."""
        return float(self.error_statistics(0.995).covariance[1, 1])


@dataclass(frozen=True)
class ErrorStatistics:
    """Steady-state second-order statistics of an observer's estimation error
    z = (omega_hat - omega [rad/s], Q_hat - Q [N m]).

    Attributes
    ----------
    covariance : ndarray (2, 2)
        C(0) = Cov(z[k], z[k]).
    discounted : ndarray (2, 2)
        X = sum_{m >= 1} lambda^m Cov(z[k + m], z[k]) (symmetrised when used).
    forgetting_factor : float
        The lambda of ``discounted`` (the fusion's).
    """

    covariance: np.ndarray
    discounted: np.ndarray
    forgetting_factor: float

    def correlation(self) -> float:
        """Effective AR(1) coefficient rho of the torque error at lambda: the one whose
        lambda-discounted correlation sum equals the error's, 1 / (1 - lambda rho) =
        1 + X_QQ / C_QQ (what a forgetting-factor average of the errors sees)."""
        c, x = self.covariance[1, 1], self.discounted[1, 1]
        if not c > 0.0:
            return 0.0
        tau = 1.0 + x / c
        return float(min(max((1.0 - 1.0 / tau) / self.forgetting_factor, -0.999999),
                         0.999999))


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


def triangular_form(F: np.ndarray, eigenvalues) -> tuple[np.ndarray, np.ndarray]:
    """(U, T) with U orthogonal, T = U^T F U upper triangular, T_ii ~ ``eigenvalues``.

    A real Schur form for a matrix whose eigenvalues are known and real (the placed
    observer poles): each step takes the eigenvector of the next eigenvalue (the
    smallest right singular vector of F' - z I, well defined also for repeated,
    defective eigenvalues) and deflates with a Householder reflection. U is orthogonal,
    so the coordinates are as well conditioned as the physical ones however close the
    poles are (a modal form V diag V^-1 is not).
    """
    n = F.shape[0]
    U = np.eye(n)
    A = F.copy()
    for k, z in enumerate(eigenvalues[:-1]):
        sub = A[k:, k:]
        vec = np.linalg.svd(sub - z * np.eye(n - k))[2][-1]
        H = np.eye(n - k)
        e = np.zeros(n - k)
        e[0] = 1.0
        w = vec + math.copysign(1.0, vec[0] if vec[0] != 0.0 else 1.0) * e
        H -= 2.0 * np.outer(w, w) / (w @ w)
        Q = np.eye(n)
        Q[k:, k:] = H
        A = Q.T @ A @ Q
        U = U @ Q
    T = U.T @ F @ U
    return U, np.triu(T)


class CounterTorqueObserver:
    """Per-sample observer (plain floats) and a compiled batch path, the same numbers.

    Both run the prior recursion in triangular coordinates: with the scaled error
    dynamics F_s = U T U^T (U orthogonal, T upper triangular, :func:`triangular_form`)
    and r = W s, W = diag(scale) U, the coordinates evolve as
    s[k+1] = T s[k] + h_u u[k] + h_y y[k] (h_u = W^-1 Bd, h_y = W^-1 L, or
    W^-1 (L - e_1) on the angle increments in angle mode). Component i depends only on
    components j > i (well conditioned however close the poles are). :meth:`update`
    runs one sample in plain floats; the batch path runs the same operations in the
    same order over the samples (:func:`..compiled.observer.observer_kernel`), so the
    two give the same numbers bit for bit.
    """

    def __init__(self, config: ObserverConfig):
        self.config = config
        self.model = m = ObserverModel.from_config(config)
        poles = np.exp(-np.array(config.poles) * config.sample_period)
        # Triangular coordinates of the scaled model: r = W s with W = diag(scale) U.
        U, T = triangular_form(m.scaled_error_dynamics, np.sort(poles))
        self._W = m.scale[:, None] * U
        self._W_inv = U.T / m.scale[None, :]
        self._diag_arr = np.diag(T).copy()
        self._coupling_arr = T
        gain_y = m.L_scaled.copy()
        self._angle = config.measurement == "angle"
        if self._angle:
            gain_y[0] -= 1.0
        self._hu_arr = U.T @ m.Bd_scaled / config.motor.inertia
        self._hy_arr = U.T @ gain_y
        n = len(poles)
        self._order = range(n - 1, -1, -1)
        self._diag = self._diag_arr.tolist()
        self._coupling = [T[i, i + 1:].tolist() for i in range(n)]
        self._hu, self._hy = self._hu_arr.tolist(), self._hy_arr.tolist()
        self._Wl = self._W.tolist()
        self._open_loop = (U.T @ m.Ad_scaled @ U).tolist()  # Ad in these coordinates
        self._M_arr = np.ascontiguousarray(m.M, dtype=float)
        self._M = self._M_arr.tolist()
        self.drive = DriveTorque(config.drive, config.motor.torque_constant,
                                 config.motor.coulomb_friction)
        self._B = config.motor.viscous_friction
        self.s: list[float] | None = None
        self.last_angle = 0.0  # angle mode: the angle the prior's theta is relative to
        self.last_input = 0.0

    @property
    def initialized(self) -> bool:
        return self.s is not None

    @property
    def prior(self) -> list[float] | None:
        """The prior state r = W s (theta relative to ``last_angle`` in angle mode)."""
        return None if self.s is None else [self._row(j, self.s)
                                            for j in range(len(self.s))]

    @prior.setter
    def prior(self, r: list[float]) -> None:
        self.s = (self._W_inv @ np.asarray(r, dtype=float)).tolist()

    def _row(self, j: int, s: list[float]) -> float:
        row = self._Wl[j]
        value = row[0] * s[0]
        for i in range(1, len(s)):
            value = value + row[i] * s[i]
        return value

    def prior_speed(self) -> float:
        """The predicted angular velocity at the coming sample [rad/s]."""
        return self._row(len(self.s) - 2, self.s)

    def input_torque(self, current: float, angular_velocity: float,
                     voltage: float = math.nan) -> float:
        """u = K I - T_c sign(omega) [N m] (eq. 1 with Coulomb friction as known input), or
        its electrical-power form (:mod:`drive`; ``voltage`` the bus voltage [V])."""
        return self.drive.torque(current, angular_velocity, voltage)

    def _initialize(self, current: float, angular_velocity: float, angle: float,
                    voltage: float) -> None:
        """State at the first sample: measured speed (and angle), and Q from the torque
        balance of eq. 1 assuming a steady speed (Q = K I - B_w omega - T_c sign omega)."""
        q0 = self.input_torque(current, angular_velocity, voltage) - \
            self._B * angular_velocity
        self.prior = [0.0, angular_velocity, q0] if self._angle else [angular_velocity, q0]
        self.last_angle = angle

    def reset(self) -> None:
        """Forget the state; the next sample initialises it again."""
        self.s = None

    def update(self, current: float, angular_velocity: float,
               angle: float = 0.0, voltage: float = math.nan) -> tuple[float, float]:
        """Correct with sample k and predict k + 1; returns (omega_hat, Q_hat) at k."""
        if self.s is None:
            self._initialize(current, angular_velocity, angle, voltage)
        s, n = self.s, len(self.s)
        if self._angle:
            y = angle - self.last_angle
            self.last_angle = angle
        else:
            y = angular_velocity
        innovation = y - self._row(0, s)
        omega = self._row(n - 2, s) + self._M[-2] * innovation
        q = self._row(n - 1, s) + self._M[-1] * innovation
        u = self.input_torque(current, angular_velocity, voltage)
        self.last_input = u
        new = [0.0] * n
        for i in self._order:
            drive = self._hu[i] * u + self._hy[i] * y
            for j, t in enumerate(self._coupling[i], start=i + 1):
                drive = drive + t * s[j]
            new[i] = drive + self._diag[i] * s[i]
        self.s = new
        return omega, q

    def predict(self) -> tuple[float, float]:
        """Skip a sample (missing or invalid): no correction, the last input held.

        Returns the prior at this sample as the estimate and advances to the next."""
        s, n, u = self.s, len(self.s), self.last_input
        estimate = self._row(n - 2, s), self._row(n - 1, s)
        self.s = [sum(a * si for a, si in zip(row, s, strict=True)) + b * u
                  for row, b in zip(self._open_loop, self._hu, strict=True)]
        return estimate

    # ----------------------------------------------------------------------- batch
    def run_batch(self, current: np.ndarray, angular_velocity: np.ndarray,
                  angle: np.ndarray | None = None, voltage: np.ndarray | None = None
                  ) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised :meth:`update` over all-valid samples (continuing from the state).

        Returns (omega_hat, Q_hat) arrays and leaves the observer exactly where the
        per-sample path would be after the same samples.
        """
        omega, q, _ = self.run_batch_with_priors(current, angular_velocity, angle, voltage)
        return omega, q

    def run_batch_with_priors(self, current: np.ndarray, angular_velocity: np.ndarray,
                              angle: np.ndarray | None = None,
                              voltage: np.ndarray | None = None
                              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`run_batch`, also returning the predicted speed before each sample."""
        current = np.asarray(current, dtype=float)
        angular_velocity = np.asarray(angular_velocity, dtype=float)
        n = len(current)
        angle = np.zeros(n) if angle is None else np.asarray(angle, dtype=float)
        voltage = np.full(n, math.nan) if voltage is None else np.asarray(voltage, dtype=float)
        if n == 0:
            return np.zeros(0), np.zeros(0), np.zeros(0)
        if self.s is None:
            self._initialize(float(current[0]), float(angular_velocity[0]), float(angle[0]),
                             float(voltage[0]))
        u = self.drive.torque_batch(current, angular_velocity, voltage)
        if self._angle:
            y = np.diff(angle, prepend=self.last_angle)
            self.last_angle = float(angle[-1])
        else:
            y = angular_velocity
        s = np.array(self.s, dtype=float)
        out = np.empty((3, n))
        observer_kernel(kernel_array(u), kernel_array(y), s, self._coupling_arr, self._hu_arr,
                        self._hy_arr, self._W, self._M_arr, out, np.empty(len(s)))
        omega, q, prior_speed = out[0], out[1], out[2]
        self.s = s.tolist()
        self.last_input = float(u[-1])
        return omega, q, prior_speed
