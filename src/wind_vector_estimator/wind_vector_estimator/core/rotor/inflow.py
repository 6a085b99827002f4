"""Axial inflow velocity of one rotor from its counter-torque (method eqs. 16-17).

    c      = Q_hat / (rho n^2 D^5)          measured torque coefficient (eq. 3)
    J      = C_Q^{-1}(c)                     on the invertible branch (eq. 17)
    V_p    = n D J                           (eq. 16), n = omega_hat / (2 pi)

Uncertainty of V_p, in two parts that a fusion treats differently:

* **noise** (the observer's estimation error, short memory): with the sensitivities
  h_Q = dV_p/dQ_hat = n D / (s rho n^2 D^5) and
  h_w = dV_p/domega_hat = D [J - (2 c + 60 n dC_Q/drpm) / s] / (2 pi), s = dC_Q/dJ,
  and the observer's error covariance C(0) (``ObserverModel.error_statistics``):
  sigma^2 = h' C(0) h. Consecutive errors are correlated (the observer low-passes); the
  effective AR(1) coefficient rho reproduces the error's correlation as a forgetting-
  factor average with the fusion's lambda sees it (``ErrorStatistics.correlation``).
* **model** (the C_Q table's error, persistent over a run, not averaged by any
  fusion): mu = (n D / s) sigma_CQ, signed (the sign tells how two rotors' errors
  combine).

Var(V_p) = sigma^2 + mu^2. The slope is floored at ``SLOPE_FLOOR`` so the variance
stays finite; a flat C_Q (the paper's "saturation") shows up as a large variance. The
estimate is SATURATED where |dC_Q/dJ| < max(saturation_slope, 2 sd(dC_Q/dJ)), with the
slope and its standard deviation of the map's flatness (for a measured table, its
smoothing fit): flatter than the threshold, or not distinguishable from flat given the
table's own uncertainty.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.compiled.coefficients import (
    inflow_rows,
    new_hints,
)
from wind_vector_estimator.core.propeller.characteristic import (
    EDGE_TOLERANCE,
    INVERSE_MAX_ITERATIONS,
    INVERSE_TOLERANCE,
    CoefficientMap,
    Inversion,
)
from wind_vector_estimator.core.rotor.observer import ErrorStatistics
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus

#: |dC_Q/dJ| floor in the variance formula [-].
SLOPE_FLOOR = 1e-6
#: SATURATED also where the slope is within this many of its standard deviations of
#: zero (the table does not tell it from flat).
SATURATION_CONFIDENCE = 2.0
TWO_PI = 2.0 * math.pi
NO_NOISE = ErrorStatistics(np.zeros((2, 2)), np.zeros((2, 2)), 0.995)


@dataclass(frozen=True)
class InflowConfig:
    """Propeller constants and thresholds of the inflow inversion.

    Attributes
    ----------
    torque_coefficient : CoefficientMap
        C_Q(J[, rpm]) of the propeller (must be invertible).
    diameter : float
        D_p, propeller diameter [m]; in (0, 10]. Default 0.2 (Table 1).
    air_density : float
        rho [kg/m^3]; in (0, 10]. Default 1.2 (Table 1).
    min_speed : float
        Below this rotor speed the rotor counts as stalled (V_p unobservable)
        [rad/s]; in [0, 1e4]. Default 30.
    saturation_slope : float
        |dC_Q/dJ| below this flags SATURATED [-]; in [0, 1]. Default 0.002 (a C_Q error
        of 1e-4 then moves J by 0.05).
    torque_coefficient_std : float
        Standard deviation of the C_Q model [-]; in [0, 1]. Default 1e-4.
    observer_error : ErrorStatistics
        The observer's error statistics (default: none, a noiseless observer).
    recovery_time : float
        After a SATURATED, OUT_OF_RANGE or REVERSE_FLOW sample, OK samples keep that
        status for this long [s] (:mod:`recovery`); negative: three correlation times
        of the V_p noise. In [-1, 10]. Default -1.
    """

    torque_coefficient: CoefficientMap
    diameter: float = 0.2
    air_density: float = 1.2
    min_speed: float = 30.0
    saturation_slope: float = 0.002
    torque_coefficient_std: float = 1e-4
    observer_error: ErrorStatistics = NO_NOISE
    recovery_time: float = -1.0

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "diameter": (v.Interval(0.0, 10.0, low_open=True), "m"),
        "air_density": (v.Interval(0.0, 10.0, low_open=True), "kg/m^3"),
        "min_speed": (v.Interval(0.0, 1e4), "rad/s"),
        "saturation_slope": (v.Interval(0.0, 1.0), ""),
        "torque_coefficient_std": (v.Interval(0.0, 1.0), ""),
        "recovery_time": (v.Interval(-1.0, 10.0), "s"),
    }

    def __post_init__(self):
        if not isinstance(self.torque_coefficient, CoefficientMap) or \
                not self.torque_coefficient.invertible:
            raise v.ConfigError("torque_coefficient: must be an invertible C_Q map")
        v.check_ranges(self, self.RANGES)


class Inflow(NamedTuple):
    """One sample's inflow (eqs. 16-17) and its uncertainty."""

    status: int
    inflow_velocity: float     # V_p [m/s]
    variance: float            # Var V_p = noise_variance + model_error^2 [m^2/s^2]
    advance_ratio: float       # J [-]
    torque_coefficient: float  # c [-]
    slope: float               # dC_Q/dJ [-]
    noise_variance: float      # sigma^2 [m^2/s^2]
    model_error: float         # mu [m/s], signed
    correlation: float         # rho [-]


class InflowModel:
    """Eqs. 16-17 per sample (plain floats) and over arrays (same arithmetic)."""

    def __init__(self, config: InflowConfig):
        self.config = config
        self.cq = config.torque_coefficient
        self._D = config.diameter
        self._scale = config.air_density * config.diameter ** 5  # rho D^5
        C = config.observer_error.covariance
        self._c_ww, self._c_wq, self._c_qq = float(C[0, 0]), float(C[0, 1]), float(C[1, 1])
        self._std_cq = config.torque_coefficient_std
        self.correlation = config.observer_error.correlation()
        # the compiled path's segment hints (a cache: they never change a number)
        self.hints = new_hints(len(self.cq.curves))
        self._constants = np.array([
            config.min_speed, self._scale, self._D, self._c_ww, self._c_wq, self._c_qq,
            self._std_cq, self.correlation, config.saturation_slope, SLOPE_FLOOR,
            SATURATION_CONFIDENCE, UNOBSERVED_VARIANCE])

    def _status(self, outcome: int, J: float, rpm: float, jmin: float) -> RotorStatus:
        if outcome == Inversion.ABOVE:
            return RotorStatus.REVERSE_FLOW if jmin <= 0.0 else RotorStatus.OUT_OF_RANGE
        if outcome == Inversion.BELOW:
            return RotorStatus.OUT_OF_RANGE
        slope, slope_std = self.cq.flatness_scalar(J, rpm)
        if outcome == Inversion.FLAT or abs(slope) < max(self.config.saturation_slope,
                                                         SATURATION_CONFIDENCE * slope_std):
            return RotorStatus.SATURATED
        return RotorStatus.OK

    def inflow(self, angular_velocity: float, counter_torque: float) -> Inflow:
        """The inflow of one sample (omega_hat [rad/s], Q_hat [N m])."""
        if not angular_velocity >= self.config.min_speed:  # also catches NaN
            return Inflow(RotorStatus.STALLED, 0.0, UNOBSERVED_VARIANCE, 0.0, 0.0, 0.0,
                          UNOBSERVED_VARIANCE, 0.0, 0.0)
        n = angular_velocity / TWO_PI
        dyn = self._scale * n * n
        c = counter_torque / dyn
        rpm = 60.0 * n
        J, outcome = self.cq.invert_scalar(c, rpm)
        _, slope, rpm_slope = self.cq.evaluate_rpm_slope_scalar(J, rpm)
        nD = n * self._D
        s = -SLOPE_FLOOR if -SLOPE_FLOOR < slope < SLOPE_FLOOR else slope
        h_q = nD / (s * dyn)
        h_w = self._D * (J - (2.0 * c + 60.0 * n * rpm_slope) / s) / TWO_PI
        noise = min(h_w * h_w * self._c_ww + 2.0 * h_w * h_q * self._c_wq
                    + h_q * h_q * self._c_qq, UNOBSERVED_VARIANCE)
        mu = max(min(nD * self._std_cq / s, 1e3), -1e3)
        status = self._status(outcome, J, rpm, self.cq.domain(rpm)[0])
        return Inflow(status, nD * J, min(noise + mu * mu, UNOBSERVED_VARIANCE), J, c, slope,
                      noise, mu, self.correlation)

    def inflow_batch(self, angular_velocity: np.ndarray, counter_torque: np.ndarray) -> Inflow:
        """Vectorised :meth:`inflow`: an :class:`Inflow` of arrays (compiled:
        :func:`..compiled.coefficients.inflow_rows`, the arithmetic of
        :meth:`inflow_numpy` element by element)."""
        w, q = np.broadcast_arrays(np.asarray(angular_velocity, dtype=float),
                                   np.asarray(counter_torque, dtype=float))
        shape = w.shape
        out = np.empty((10, w.size))  # the layout of inflow_rows: Q_hat, omega_hat, ...
        out[0], out[1] = q.reshape(-1), w.reshape(-1)
        status = np.empty(w.size, dtype=np.uint8)
        p = self.cq.packed
        inflow_rows(out, status, 0, w.size, self._constants, p.levels, p.cubic, p.cubic_off,
                    p.smooth, p.smooth_off, p.guess, p.guess_off, p.measured, p.measured_off,
                    p.own, p.pair, p.own_value, p.pair_value, p.smoothed, p.data_gap,
                    INVERSE_MAX_ITERATIONS, INVERSE_TOLERANCE, EDGE_TOLERANCE, self.hints)
        return Inflow(status.astype(np.int64).reshape(shape),
                      *(row.reshape(shape) for row in out[2:]))

    def inflow_numpy(self, angular_velocity: np.ndarray, counter_torque: np.ndarray) -> Inflow:
        """:meth:`inflow_batch` in numpy array operations (the reference of the compiled
        kernel, which the tests compare it with)."""
        w = np.asarray(angular_velocity, dtype=float)
        q = np.asarray(counter_torque, dtype=float)
        stalled = ~(w >= self.config.min_speed)
        n = np.where(stalled, 1.0, w) / TWO_PI
        dyn = self._scale * n * n
        c = q / dyn
        rpm = 60.0 * n
        J, outcome = self.cq.invert_numpy(c, rpm)
        slope = self.cq.evaluate(J, rpm)[1]
        nD = n * self._D
        s = np.where((-SLOPE_FLOOR < slope) & (slope < SLOPE_FLOOR), -SLOPE_FLOOR, slope)
        h_q = nD / (s * dyn)
        h_w = self._D * (J - (2.0 * c + 60.0 * n * self.cq.rpm_slope(J, rpm)) / s) / TWO_PI
        noise = np.minimum(h_w * h_w * self._c_ww + 2.0 * h_w * h_q * self._c_wq
                           + h_q * h_q * self._c_qq, UNOBSERVED_VARIANCE)
        mu = np.clip(nD * self._std_cq / s, -1e3, 1e3)
        jmin = self.cq.domain_arrays(rpm)[0]
        flat_slope, flat_std = self.cq.flatness(J, rpm)
        status = np.select(
            [outcome == Inversion.ABOVE, outcome == Inversion.BELOW,
             (outcome == Inversion.FLAT) | (np.abs(flat_slope) < np.maximum(
                 self.config.saturation_slope, SATURATION_CONFIDENCE * flat_std))],
            [np.where(jmin <= 0.0, RotorStatus.REVERSE_FLOW, RotorStatus.OUT_OF_RANGE),
             RotorStatus.OUT_OF_RANGE, RotorStatus.SATURATED], RotorStatus.OK)
        zero = np.zeros_like(w)
        total = np.minimum(noise + mu * mu, UNOBSERVED_VARIANCE)
        return Inflow(np.where(stalled, RotorStatus.STALLED, status),
                      np.where(stalled, zero, nD * J),
                      np.where(stalled, UNOBSERVED_VARIANCE, total),
                      np.where(stalled, zero, J), np.where(stalled, zero, c),
                      np.where(stalled, zero, slope),
                      np.where(stalled, UNOBSERVED_VARIANCE, noise),
                      np.where(stalled, zero, mu),
                      np.where(stalled, zero, np.full_like(w, self.correlation)))
