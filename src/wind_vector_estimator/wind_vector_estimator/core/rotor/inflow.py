"""Axial inflow velocity of one rotor from its counter-torque (method eqs. 16-17).

    c      = Q_hat / (rho n^2 D^5)          measured torque coefficient (eq. 3)
    J      = C_Q^{-1}(c)                     on the invertible branch (eq. 17)
    V_p    = n D J                           (eq. 16), n = omega_hat / (2 pi)

Variance: with sigma_c^2 = Var(Q_hat) / (rho n^2 D^5)^2 + sigma_CQ^2 (observer noise
plus the uncertainty of the C_Q model), to first order

    Var(V_p) = (n D)^2 sigma_c^2 / (dC_Q/dJ)^2

so a flat C_Q (the paper's "saturation") shows up as a large variance. The slope is
floored at ``SLOPE_FLOOR`` so the variance stays finite. The estimate is SATURATED where
|dC_Q/dJ| < max(saturation_slope, 2 sd(dC_Q/dJ)), with the slope and its standard
deviation of the map's flatness (for a measured table, its smoothing fit): flatter than
the threshold, or not distinguishable from flat given the table's own uncertainty.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.propeller.characteristic import CoefficientMap, Inversion
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus

#: |dC_Q/dJ| floor in the variance formula [-].
SLOPE_FLOOR = 1e-6
#: SATURATED also where the slope is within this many of its standard deviations of
#: zero (the table does not tell it from flat).
SATURATION_CONFIDENCE = 2.0
TWO_PI = 2.0 * math.pi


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
    counter_torque_variance : float
        Var(Q_hat) of the observer [N^2 m^2]; >= 0. Default 0.
    """

    torque_coefficient: CoefficientMap
    diameter: float = 0.2
    air_density: float = 1.2
    min_speed: float = 30.0
    saturation_slope: float = 0.002
    torque_coefficient_std: float = 1e-4
    counter_torque_variance: float = 0.0

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "diameter": (v.Interval(0.0, 10.0, low_open=True), "m"),
        "air_density": (v.Interval(0.0, 10.0, low_open=True), "kg/m^3"),
        "min_speed": (v.Interval(0.0, 1e4), "rad/s"),
        "saturation_slope": (v.Interval(0.0, 1.0), ""),
        "torque_coefficient_std": (v.Interval(0.0, 1.0), ""),
        "counter_torque_variance": (v.NON_NEGATIVE, "N^2 m^2"),
    }

    def __post_init__(self):
        if not isinstance(self.torque_coefficient, CoefficientMap) or \
                not self.torque_coefficient.invertible:
            raise v.ConfigError("torque_coefficient: must be an invertible C_Q map")
        v.check_ranges(self, self.RANGES)


class InflowModel:
    """Eqs. 16-17 per sample (plain floats) and over arrays (same arithmetic)."""

    def __init__(self, config: InflowConfig):
        self.config = config
        self.cq = config.torque_coefficient
        self._D = config.diameter
        self._scale = config.air_density * config.diameter ** 5  # rho D^5
        self._var_q = config.counter_torque_variance
        self._var_cq = config.torque_coefficient_std ** 2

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

    def inflow(self, angular_velocity: float, counter_torque: float):
        """(status, V_p [m/s], Var V_p [m^2/s^2], J, c, dC_Q/dJ) for one sample."""
        if not angular_velocity >= self.config.min_speed:  # also catches NaN
            return RotorStatus.STALLED, 0.0, UNOBSERVED_VARIANCE, 0.0, 0.0, 0.0
        n = angular_velocity / TWO_PI
        dyn = self._scale * n * n
        c = counter_torque / dyn
        rpm = 60.0 * n
        J, outcome = self.cq.invert_scalar(c, rpm)
        slope = self.cq.evaluate_scalar(J, rpm)[1]
        nD = n * self._D
        var_c = self._var_q / (dyn * dyn) + self._var_cq
        s = max(abs(slope), SLOPE_FLOOR)
        var = min(nD * nD * var_c / (s * s), UNOBSERVED_VARIANCE)
        status = self._status(outcome, J, rpm, self.cq.domain(rpm)[0])
        return status, nD * J, var, J, c, slope

    def inflow_batch(self, angular_velocity: np.ndarray, counter_torque: np.ndarray):
        """Vectorised :meth:`inflow`: arrays (status, V_p, var, J, c, slope)."""
        w = np.asarray(angular_velocity, dtype=float)
        q = np.asarray(counter_torque, dtype=float)
        stalled = ~(w >= self.config.min_speed)
        n = np.where(stalled, 1.0, w) / TWO_PI
        dyn = self._scale * n * n
        c = q / dyn
        rpm = 60.0 * n
        J, outcome = self.cq.invert(c, rpm)
        slope = self.cq.evaluate(J, rpm)[1]
        nD = n * self._D
        var_c = self._var_q / (dyn * dyn) + self._var_cq
        s = np.maximum(np.abs(slope), SLOPE_FLOOR)
        var = np.minimum(nD * nD * var_c / (s * s), UNOBSERVED_VARIANCE)
        jmin = self.cq.domain_arrays(rpm)[0]
        flat_slope, flat_std = self.cq.flatness(J, rpm)
        status = np.select(
            [outcome == Inversion.ABOVE, outcome == Inversion.BELOW,
             (outcome == Inversion.FLAT) | (np.abs(flat_slope) < np.maximum(
                 self.config.saturation_slope, SATURATION_CONFIDENCE * flat_std))],
            [np.where(jmin <= 0.0, RotorStatus.REVERSE_FLOW, RotorStatus.OUT_OF_RANGE),
             RotorStatus.OUT_OF_RANGE, RotorStatus.SATURATED], RotorStatus.OK)
        status = np.where(stalled, RotorStatus.STALLED, status)
        zero = np.zeros_like(w)
        return (status, np.where(stalled, zero, nD * J),
                np.where(stalled, UNOBSERVED_VARIANCE, var), np.where(stalled, zero, J),
                np.where(stalled, zero, c), np.where(stalled, zero, slope))
