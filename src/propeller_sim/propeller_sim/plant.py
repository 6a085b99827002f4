"""Plant of one rotor: motor (eq. 1) with viscous and Coulomb friction, propeller loads.

    J_w d(omega)/dt = K I - Q(omega, V_p) - B_w omega - T_c sign(omega)     (eq. 1)
    Q = C_Q(J, rpm) rho n|n| D^5,   F = C_F(J, rpm) rho n|n| D^4,   J = V_p / (n D)

integrated by classical Runge-Kutta with a fixed step finer than the sample period,
the current held constant over a sample (zero-order hold, as a motor driver does).

Outside the table's advance-ratio range the coefficients are continued linearly
(airflow from behind, V_p < 0: torque and thrust rise; a windmilling rotor: they fall
further); with n -> 0 the loads go to 0, so a stopped rotor is no special case. A
stopped rotor whose drive torque does not overcome the Coulomb friction stays stopped
(stiction), without chattering.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from propeller_sim import compiled_plant
from wind_vector_estimator.core.compiled.coefficients import new_hints
from wind_vector_estimator.core.propeller.characteristic import CoefficientMap
from wind_vector_estimator.core.rotor.observer import MotorParameters

TWO_PI = 2.0 * math.pi


#: Beyond the low-J end of a table (air from behind) the coefficient is continued with
#: the mean slope over this width of J above it [-].
REVERSE_SECANT = 0.3


def extended(cmap: CoefficientMap, J: float, rpm: float) -> float:
    """The coefficient at (J, rpm), continued linearly beyond the table's J range: below
    it (air from behind the propeller, J < 0) with the mean slope of the first
    ``REVERSE_SECANT`` of the curve, so torque and thrust rise as on a real propeller;
    above it (windmilling) with the slope at the end. A plant that clamped J to the table
    would present the estimator with in-range values for out-of-range inflows."""
    lo, hi = cmap.domain(rpm)
    if J < lo:
        ref = min(lo + REVERSE_SECANT, hi)
        c_lo, c_ref = cmap.evaluate_scalar(lo, rpm)[0], cmap.evaluate_scalar(ref, rpm)[0]
        return c_lo + min((c_ref - c_lo) / (ref - lo), 0.0) * (J - lo)
    if J > hi:
        c_hi, s_hi = cmap.evaluate_scalar(hi, rpm)
        return c_hi + min(s_hi, 0.0) * (J - hi)
    return cmap.evaluate_scalar(J, rpm)[0]


@dataclass(frozen=True)
class PropellerModel:
    """Propeller of the plant: diameter D [m], air density rho [kg/m^3], C_Q and C_F maps."""

    diameter: float
    air_density: float
    torque_coefficient: CoefficientMap
    thrust_coefficient: CoefficientMap | None = None

    def torque(self, omega: float, inflow_velocity: float) -> float:
        """Aerodynamic counter-torque Q [N m] (eq. 3), coefficient continued beyond the
        table (:func:`extended`)."""
        n = omega / TWO_PI
        if n == 0.0:
            return 0.0
        J = inflow_velocity / (abs(n) * self.diameter)
        return extended(self.torque_coefficient, J, 60.0 * abs(n)) * self.air_density * n \
            * abs(n) * self.diameter ** 5

    def loads(self, omega: float, inflow_velocity: float) -> tuple[float, float, float]:
        """(Q [N m], F [N], J [-]) at rotor speed omega [rad/s] and inflow V_p [m/s]."""
        n = omega / TWO_PI
        D = self.diameter
        if n == 0.0:
            return 0.0, 0.0, 0.0
        rpm = 60.0 * abs(n)
        J = inflow_velocity / (abs(n) * D)
        dyn = self.air_density * n * abs(n)
        thrust = 0.0
        if self.thrust_coefficient is not None:
            thrust = extended(self.thrust_coefficient, J, rpm) * dyn * D ** 4
        return extended(self.torque_coefficient, J, rpm) * dyn * D ** 5, thrust, J


class RotorPlant:
    """State (angle theta [rad], speed omega [rad/s]) of one rotor, advanced by :meth:`step`."""

    def __init__(self, motor: MotorParameters, propeller: PropellerModel, omega0: float = 0.0,
                 substeps: int = 4):
        if substeps < 1:
            raise ValueError("substeps must be >= 1")
        self.motor = motor
        self.propeller = propeller
        self.omega = omega0
        self.angle = 0.0
        self.substeps = substeps
        # the compiled step's constants and scratch: for a map with packed curves (a
        # CoefficientMap, or one shifted by a constant offset); any other map object
        # steps in Python (_step_python, the same arithmetic)
        cq = propeller.torque_coefficient
        self._map = getattr(cq, "packed", None)
        if self._map is not None:
            self._hints = new_hints(len(self._map.levels))
            self._motor = np.array([motor.inertia, motor.viscous_friction,
                                    motor.coulomb_friction, motor.torque_constant])
            self._propeller = np.array([propeller.diameter, propeller.air_density,
                                        propeller.diameter ** 5,
                                        float(getattr(cq, "offset", 0.0))])
        self._inflow = np.empty(3 * substeps)

    def acceleration(self, omega: float, current: float, inflow_velocity: float) -> float:
        """d(omega)/dt of eq. 1 [rad/s^2] (with stiction at omega = 0)."""
        m = self.motor
        q = self.propeller.torque(omega, inflow_velocity)
        drive = m.torque_constant * current - q - m.viscous_friction * omega
        if omega == 0.0:
            if abs(drive) <= m.coulomb_friction:
                return 0.0
            return (drive - math.copysign(m.coulomb_friction, drive)) / m.inertia
        return (drive - math.copysign(m.coulomb_friction, omega)) / m.inertia

    def step(self, current: float, inflow, period: float) -> None:
        """Advance one sample period with the current held; ``inflow(s)`` gives V_p [m/s]
        at ``s`` seconds into the period. Classical RK4 over ``substeps`` sub-steps of
        :meth:`acceleration`, compiled (:mod:`propeller_sim.compiled_plant`, the same
        arithmetic); the inflow at each sub-step's start, middle and end from ``inflow``."""
        h = period / self.substeps
        for k in range(self.substeps):
            s = k * h
            self._inflow[3 * k] = inflow(s)
            self._inflow[3 * k + 1] = inflow(s + 0.5 * h)
            self._inflow[3 * k + 2] = inflow(s + h)
        m = self._map
        if m is None:
            self._step_python(current, period)
            return
        self.omega, self.angle = compiled_plant.step(
            self.omega, self.angle, float(current), self._inflow, period, self.substeps,
            self._motor, self._propeller, m.levels, m.cubic, m.cubic_off, m.own, m.pair,
            self._hints)

    def _step_python(self, current: float, period: float) -> None:
        """:meth:`step` in Python (the inflow already in ``_inflow``): the reference of
        :func:`propeller_sim.compiled_plant.step`."""
        h = period / self.substeps
        w, th = self.omega, self.angle
        f = self.acceleration
        for k in range(self.substeps):
            v0, vm, v1 = (float(x) for x in self._inflow[3 * k:3 * k + 3])
            k1 = f(w, current, v0)
            k2 = f(w + 0.5 * h * k1, current, vm)
            k3 = f(w + 0.5 * h * k2, current, vm)
            k4 = f(w + h * k3, current, v1)
            w_new = w + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0
            th += h * (w + h * (k1 + k2 + k3) / 6.0)
            if w != 0.0 and w_new * w < 0.0:  # stopping: Coulomb friction holds it at rest
                w_new = 0.0
            w = w_new
        self.omega, self.angle = w, th
