"""The motor's drive torque: the input u of the counter-torque observer (method eq. 1).

Two ways to get it from what the motor driver reports:

* ``"current"`` (the paper): the motor (phase) current I, u = K I.
* ``"electrical_power"`` (beyond the paper, for ESC telemetry): the ESC's battery-side
  voltage U and current I, whose product is the electrical input power P = U I. A
  DC-equivalent motor behind an ESC of efficiency eta_e (duty d, phase current
  I_m = I / d in a lossless converter) obeys d U = K_e omega + R I_m; its energy balance
  eta_e U I = K_e omega I_m + R I_m^2 gives the electromagnetic torque Q_em = K_e I_m
  without the duty::

      Q_em omega + r Q_em^2 = P_m,     r = R / K_e^2 [W/(N m)^2],   P_m = eta_e U I

      Q_em = 2 P_m / (omega + sqrt(omega^2 + 4 r P_m))

  (the root of the quadratic that is continuous at r = 0, where it is P_m / omega, the
  constant-efficiency torque). The copper loss R I_m^2 = r Q_em^2 grows with the
  torque, so the share of the power reaching the shaft falls with load, as it does for a
  real motor; a constant efficiency misses that. The speed in the formula is floored at
  ``DriveConfig.min_speed`` (so that P / omega stays bounded while the rotor is stopped
  or reversed, where the estimate is STALLED anyway; with r > 0 the torque would tend to
  the stall torque sqrt(P_m / r)). A negative power (regeneration) passes the
  converter the other way, P_m = U I / eta_e, and the root is taken with the
  discriminant floored at 0 (its largest regenerative torque).

In both modes the Coulomb friction is a known input: u = Q_em - T_c sign(omega). The
speed in the power formula is the measured one, so the input of each sample is known
before the observer runs and the batch path stays vectorised.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wind_vector_estimator.core import validation as v

TORQUE_INPUTS = ("current", "electrical_power")


@dataclass(frozen=True)
class DriveConfig:
    """How the drive torque is computed from the motor driver's samples.

    Attributes
    ----------
    torque_input : str
        ``"current"`` (u = K I, I the phase current; the default) or
        ``"electrical_power"`` (I the battery-side current, U the bus voltage).
    efficiency : float
        eta_e, the share of the electrical input power reaching the motor (the ESC's
        efficiency; with ``winding_resistance = 0`` the whole drive's) [-]; in (0, 1].
        Default 1.
    winding_resistance : float
        R, the resistance in series with the motor after the voltage measurement
        (windings, ESC switches, wiring) [Ohm]; with the torque constant K_e it sets the
        copper loss, r = R / K_e^2; in [0, 100]. Default 0 (constant efficiency).
    min_speed : float
        Floor of the speed in the power formula [rad/s]; in (0, 1e4]. Default 30.
    """

    torque_input: str = "current"
    efficiency: float = 1.0
    winding_resistance: float = 0.0
    min_speed: float = 30.0

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "efficiency": (v.Interval(0.0, 1.0, low_open=True), ""),
        "winding_resistance": (v.Interval(0.0, 100.0), "Ohm"),
        "min_speed": (v.Interval(0.0, 1e4, low_open=True), "rad/s"),
    }

    def __post_init__(self):
        v.one_of("torque_input", self.torque_input, TORQUE_INPUTS)
        v.check_ranges(self, self.RANGES)

    @property
    def needs_voltage(self) -> bool:
        return self.torque_input == "electrical_power"


CURRENT_DRIVE = DriveConfig()


class DriveTorque:
    """u(I, U, omega) per sample (:meth:`torque`) and over arrays (:meth:`torque_batch`),
    with the same floating-point operations, so both give the same numbers bit for bit.

    Parameters
    ----------
    config : DriveConfig
    torque_constant : float
        K (current input) or K_e (electrical power input) [N m/A], > 0.
    coulomb_friction : float
        T_c [N m], >= 0.
    """

    def __init__(self, config: DriveConfig, torque_constant: float, coulomb_friction: float):
        self.config = config
        self.needs_voltage = config.needs_voltage
        self._K = torque_constant
        self._Tc = coulomb_friction
        self._eta = config.efficiency
        self._r = config.winding_resistance / torque_constant ** 2
        self._w_min = config.min_speed
        #: The same numbers for the compiled path (:func:`..compiled.observer.drive_torque`).
        self.constants = np.array([1.0 if self.needs_voltage else 0.0, self._K, self._Tc,
                                   self._eta, self._r, self._w_min])

    @property
    def loss_coefficient(self) -> float:
        """r = R / K_e^2 [W/(N m)^2] (0 for the current input)."""
        return self._r if self.needs_voltage else 0.0

    def torque(self, current: float, angular_velocity: float,
               voltage: float = math.nan) -> float:
        """u [N m] of one sample (current [A], omega [rad/s], bus voltage [V])."""
        w = angular_velocity
        sign = 1.0 if w > 0.0 else (-1.0 if w < 0.0 else 0.0)
        if not self.needs_voltage:
            return self._K * current - self._Tc * sign
        p = voltage * current
        p = p * self._eta if p >= 0.0 else p / self._eta
        w = w if w > self._w_min else self._w_min
        disc = w * w + 4.0 * self._r * p
        disc = disc if disc > 0.0 else 0.0
        return 2.0 * p / (w + math.sqrt(disc)) - self._Tc * sign

    def torque_batch(self, current: np.ndarray, angular_velocity: np.ndarray,
                     voltage: np.ndarray | None = None) -> np.ndarray:
        """:meth:`torque` over arrays."""
        current = np.asarray(current, dtype=float)
        w = np.asarray(angular_velocity, dtype=float)
        sign = np.sign(w)
        if not self.needs_voltage:
            return self._K * current - self._Tc * sign
        voltage = np.full_like(current, np.nan) if voltage is None else \
            np.asarray(voltage, dtype=float)
        with np.errstate(invalid="ignore"):
            p = voltage * current
            p = np.where(p >= 0.0, p * self._eta, p / self._eta)
            w = np.where(w > self._w_min, w, self._w_min)
            disc = w * w + 4.0 * self._r * p
            disc = np.where(disc > 0.0, disc, 0.0)
            return 2.0 * p / (w + np.sqrt(disc)) - self._Tc * sign
