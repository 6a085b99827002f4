"""Rotor thrust from the estimated inflow (method eq. 2) and its uncertainty.

    F = C_F(J, rpm) rho n^2 D^4        (eq. 2), J = V_p / (n D) (eq. 4), n = omega_hat / (2 pi)

with J and n of the rotor's estimate (:class:`~estimator.RotorEstimate`) and C_F the
propeller table's thrust coefficient (a :class:`CoefficientMap`, evaluated only).

Uncertainty, first order at the estimated n (the observer's speed error, about 1e-4
relative, moves F by 2e-4 relative and is left out):

    dF/dV_p = (dC_F/dJ) rho n D^3                                 (eq. T1)
    Var F   = (dF/dV_p)^2 Var V_p + (rho n^2 D^4 sigma_CF)^2      (eq. T2)

Var V_p is the estimate's (observer noise + C_Q model error); sigma_CF is the C_F
model's standard deviation. Var F is capped at the unobserved variance (1e6 N^2).

Special cases (never a made-up number):

* a table without a thrust coefficient: thrust 0, variance 1e6 N^2,
  ``thrust_available`` False;
* a stalled rotor (or no estimate yet: omega_hat below ``min_speed``): the static
  thrust C_F(0) rho n^2 D^4 with a 100 % standard deviation;
* a V_p only bounded (OUT_OF_RANGE, REVERSE_FLOW: J clamped to the table's edge, the
  true J beyond it): the thrust at the edge, with a standard deviation of at least the
  static thrust (eq. T2 would claim the clamped J is known).

The reaction torque of the rotor on the body is the estimated counter-torque Q_hat; its
variance is the observer's steady-state error variance of Q_hat (``counter_torque_
variance``), also reported here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.compiled.coefficients import kernel_array, new_hints
from wind_vector_estimator.core.compiled.thrust import thrust_kernel
from wind_vector_estimator.core.propeller.characteristic import CoefficientMap
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus

TWO_PI = 2.0 * math.pi
#: Rotor statuses whose J is a clamp (the true J beyond the table's edge).
BOUNDED = (int(RotorStatus.OUT_OF_RANGE), int(RotorStatus.REVERSE_FLOW))


@dataclass(frozen=True)
class ThrustConfig:
    """Propeller constants of the thrust computation.

    Attributes
    ----------
    thrust_coefficient : CoefficientMap or None
        C_F(J[, rpm]) of the propeller; None when the table has none (thrust not
        available).
    diameter : float
        D_p [m]; in (0, 10].
    air_density : float
        rho [kg/m^3]; in (0, 10].
    thrust_coefficient_std : float
        sigma_CF, standard deviation of the C_F model [-]; in [0, 1]. Default 0.
    counter_torque_variance : float
        Variance of Q_hat (the observer's error) [N^2 m^2]; in [0, 1e6]. Default 0.
    min_speed : float
        Below this omega_hat the rotor counts as stalled [rad/s]; in [0, 1e4].
        Default 30.
    """

    thrust_coefficient: CoefficientMap | None
    diameter: float = 0.2
    air_density: float = 1.2
    thrust_coefficient_std: float = 0.0
    counter_torque_variance: float = 0.0
    min_speed: float = 30.0

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "diameter": (v.Interval(0.0, 10.0, low_open=True), "m"),
        "air_density": (v.Interval(0.0, 10.0, low_open=True), "kg/m^3"),
        "thrust_coefficient_std": (v.Interval(0.0, 1.0), ""),
        "counter_torque_variance": (v.Interval(0.0, UNOBSERVED_VARIANCE), "N^2 m^2"),
        "min_speed": (v.Interval(0.0, 1e4), "rad/s"),
    }

    def __post_init__(self):
        if self.thrust_coefficient is not None and \
                not isinstance(self.thrust_coefficient, CoefficientMap):
            raise v.ConfigError("thrust_coefficient: must be a C_F map or None")
        v.check_ranges(self, self.RANGES)


class RotorLoads(NamedTuple):
    """One sample's thrust and reaction torque uncertainty (fields of RotorAirflow)."""

    thrust: float                   # F [N]
    thrust_variance: float          # Var F [N^2]
    thrust_coefficient: float       # C_F at (J, rpm) [-]
    thrust_available: bool          # False: the table has no C_F
    counter_torque_variance: float  # Var Q_hat [N^2 m^2]


class ThrustModel:
    """Eqs. 2, T1, T2 per estimate (:meth:`loads`) and over arrays (:meth:`loads_batch`)."""

    def __init__(self, config: ThrustConfig):
        self.config = config
        self.cf = config.thrust_coefficient
        self._D = config.diameter
        self._scale = config.air_density * config.diameter ** 4  # rho D^4
        self._std = config.thrust_coefficient_std
        self._var_q = config.counter_torque_variance
        self.unavailable = RotorLoads(0.0, UNOBSERVED_VARIANCE, 0.0, False, self._var_q)
        self._constants = np.array([self._scale, self._D, self._std, config.min_speed,
                                    UNOBSERVED_VARIANCE])
        self._hints = None if self.cf is None else new_hints(len(self.cf.curves))

    def loads(self, angular_velocity: float, advance_ratio: float,
              inflow_velocity_variance: float, status: int = RotorStatus.OK) -> RotorLoads:
        """Thrust of one estimate (omega_hat [rad/s], J [-], Var V_p [m^2/s^2], its
        RotorStatus)."""
        if self.cf is None:
            return self.unavailable
        w = angular_velocity if math.isfinite(angular_velocity) else 0.0
        n = abs(w) / TWO_PI
        rpm = 60.0 * n
        dyn = self._scale * n * n  # rho n^2 D^4
        lo, hi = self.cf.domain(rpm)
        if not abs(w) >= self.config.min_speed:
            cf = self.cf.evaluate_scalar(min(max(0.0, lo), hi), rpm)[0]
            f = cf * dyn
            return RotorLoads(f, f * f, cf, True, self._var_q)
        J = advance_ratio
        cf, slope = self.cf.evaluate_scalar(min(max(J, lo), hi), rpm)
        dfdv = slope * dyn / (n * self._D)  # eq. T1
        model = dyn * self._std
        var = dfdv * dfdv * inflow_velocity_variance + model * model
        if status in BOUNDED:
            static = self.cf.evaluate_scalar(min(max(0.0, lo), hi), rpm)[0] * dyn
            var = max(var, static * static)
        return RotorLoads(cf * dyn, min(var, UNOBSERVED_VARIANCE), cf, True, self._var_q)

    def loads_batch(self, angular_velocity, advance_ratio, inflow_velocity_variance,
                    status=None) -> dict[str, np.ndarray]:
        """:meth:`loads` over arrays: a dict of arrays named as :class:`RotorLoads`
        (compiled: :func:`..compiled.thrust.thrust_kernel`, the arithmetic of
        :meth:`loads_numpy` element by element)."""
        w = kernel_array(angular_velocity)
        size = len(w)
        if self.cf is None:
            return self.loads_numpy(w, advance_ratio, inflow_velocity_variance, status)
        values = np.empty((3, size))
        p = self.cf.packed
        thrust_kernel(w, kernel_array(advance_ratio), kernel_array(inflow_velocity_variance),
                      np.zeros(size, dtype=np.int64) if status is None else
                      np.ascontiguousarray(status, dtype=np.int64).reshape(-1),
                      status is not None, self._constants, p.levels, p.cubic, p.cubic_off,
                      p.own, p.pair, self._hints, values)
        return {"thrust": values[0], "thrust_variance": values[1],
                "thrust_coefficient": values[2], "thrust_available": np.full(size, True),
                "counter_torque_variance": np.full(size, self._var_q)}

    def loads_numpy(self, angular_velocity, advance_ratio, inflow_velocity_variance,
                    status=None) -> dict[str, np.ndarray]:
        """:meth:`loads_batch` in numpy array operations (the reference of the compiled
        kernel, which the tests compare it with)."""
        w = np.asarray(angular_velocity, dtype=float)
        J = np.asarray(advance_ratio, dtype=float)
        var_vp = np.asarray(inflow_velocity_variance, dtype=float)
        size = len(w)
        out = {"thrust_available": np.full(size, self.cf is not None),
               "counter_torque_variance": np.full(size, self._var_q)}
        if self.cf is None:
            out.update(thrust=np.zeros(size), thrust_variance=np.full(size, UNOBSERVED_VARIANCE),
                       thrust_coefficient=np.zeros(size))
            return _ordered(out)
        w = np.where(np.isfinite(w), np.abs(w), 0.0)
        n = w / TWO_PI
        rpm = 60.0 * n
        dyn = self._scale * n * n
        stalled = ~(w >= self.config.min_speed)
        lo, hi = self.cf.domain_arrays(rpm)
        Jc = np.minimum(np.maximum(np.where(stalled, 0.0, J), lo), hi)
        cf, slope = self.cf.evaluate(Jc, rpm)
        with np.errstate(divide="ignore", invalid="ignore"):
            dfdv = slope * dyn / np.where(stalled, 1.0, n * self._D)
        model = dyn * self._std
        var = dfdv * dfdv * var_vp + model * model
        if status is not None:
            bounded = np.isin(np.asarray(status), BOUNDED)
            if bounded.any():
                static = self.cf.evaluate(np.minimum(np.maximum(0.0, lo), hi), rpm)[0] * dyn
                var = np.where(bounded, np.maximum(var, static * static), var)
        var = np.minimum(var, UNOBSERVED_VARIANCE)
        f = cf * dyn
        out.update(thrust=f, thrust_variance=np.where(stalled, f * f, var),
                   thrust_coefficient=cf)
        return _ordered(out)


def _ordered(out: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    return {name: out[name] for name in RotorLoads._fields}
