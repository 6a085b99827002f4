"""Wall-contact mode: the vehicle held still and level against a wall, pushing on it.

The vehicle (rotor positions r_i, unit axes a_i, spins s_i, mass m) is held still, level
(gravity along -z of the body), against a wall in the body direction ``d``. Its
controller knows only the hover model: each rotor's thrust F_i = k_i n_i^2 along a_i and
counter-torque Q_i = k_Q,i n_i^2 (n_i in rev/s; k_i = C_F(0) rho D^4 and
k_Q,i = C_Q(0) rho D^5 from the static coefficients of the rotor's table at the hover
speed), no wind term. For a push P against the wall it solves, for u_i = n_i^2, ::

    [G_F k; G_Q k_Q] u = (P d - m g, 0)                         (eq. S2)

with G of eq. W3 (:meth:`RotorGeometry.matrix`: force and torque per unit thrust and
per unit counter-torque), the minimum-norm solution when there are more than six
rotors. It then believes the contact force is C = -P d. The equilibrium of the forces
on the held vehicle gives the true contact force (the force of the wall on the vehicle;
the vehicle pushes the wall with -C)::

    C = -(F_prop + D + m g),   g = (0, 0, -9.81) m/s^2          (eq. S1)

with F_prop the rotors' propulsion force (eq. W1) and D the air's drag force on the body
(eq. D1). The weight and the drag act at the body origin (the centre of mass), so the
torque that holds the vehicle still is -tau_prop (eq. W2).

Used by the simulator node's wall mode (parameters ``wall.*``) and by the offline
separation test (:mod:`propeller_sim.separation`): one allocation, one contact force.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.vehicle.wrench import RotorGeometry

GRAVITY = np.array([0.0, 0.0, -9.81])
#: Hover constants (k [N s^2], k_Q [N m s^2]) per rotor at a speed [rpm].
HoverConstants = Callable[[float], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Wall:
    """The push ``push`` [N] the controller asks for against a wall in the body direction
    ``direction`` (normalised here)."""

    push: float = 2.0
    direction: tuple[float, float, float] = (0.0, 1.0, 0.0)

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "push": (v.Interval(0.0, 1000.0), "N"),
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)
        object.__setattr__(self, "direction", v.unit_vector("wall.direction", self.direction))

    @property
    def believed_contact(self) -> np.ndarray:
        """The hover model's contact force -P d [N]."""
        return -self.push * np.asarray(self.direction)


def contact_force(propulsion_force, drag_force, mass: float) -> np.ndarray:
    """Eq. S1: C = -(F_prop + D + m g) [N] (rows (..., 3) or one (3,))."""
    return -(np.asarray(propulsion_force, float) + np.asarray(drag_force, float)
             + mass * GRAVITY)


class HoverAllocation:
    """The hover-model controller of a vehicle: its hover speed and its wall allocation.

    ``constants(rpm)``: each rotor's (k, k_Q) at a speed (:data:`HoverConstants`).
    """

    def __init__(self, geometry: RotorGeometry, mass: float, constants: HoverConstants):
        if not mass > 0.0:
            raise v.ConfigError(f"parameter 'mass' = {mass}: the wall mode needs the "
                                "vehicle's mass (> 0 kg)")
        self.geometry = geometry
        self.mass = float(mass)
        self.constants = constants
        self.G = geometry.matrix()
        self.n = len(geometry.axes)

    def hover_rpm(self) -> float:
        """The common speed [rpm] at which the hover model carries the weight."""
        lift_axes = self.G[2, :self.n]
        rpm = 3000.0
        for _ in range(20):  # k depends (weakly) on the speed
            k, _ = self.constants(rpm)
            lift = float(lift_axes @ k)
            if not lift > 0.0:
                raise v.ConfigError("the rotors' axes give no lift (sum of k_i a_i,z <= 0): "
                                    "no hover speed")
            rpm = 60.0 * math.sqrt(self.mass * 9.81 / lift)
        return rpm

    def allocation(self, wall: Wall, rpm_ref: float | None = None) -> np.ndarray:
        """Eq. S2: the rotor speeds [rpm] for ``wall`` (hover constants at ``rpm_ref``,
        default the hover speed). ConfigError if the vehicle cannot give that wrench or
        needs a non-positive n_i^2."""
        k, kq = self.constants(self.hover_rpm() if rpm_ref is None else rpm_ref)
        A = self.G[:, :self.n] * k + self.G[:, self.n:] * kq
        target = np.concatenate([wall.push * np.asarray(wall.direction)
                                 - self.mass * GRAVITY, np.zeros(3)])
        u, *_ = np.linalg.lstsq(A, target, rcond=None)
        if np.linalg.norm(A @ u - target) > 1e-6 * max(1.0, float(np.linalg.norm(target))):
            raise v.ConfigError(f"wall.push = {wall.push} N towards {list(wall.direction)}: "
                                "the rotors cannot give that force with no torque (the "
                                "vehicle is not fully actuated)")
        if np.any(u <= 0.0):
            bad = [int(i) + 1 for i in np.flatnonzero(u <= 0.0)]
            raise v.ConfigError(f"wall.push = {wall.push} N towards {list(wall.direction)}: "
                                f"the hover model needs n^2 <= 0 for rotors {bad} "
                                f"(n^2 = {[round(float(x), 3) for x in u]})")
        return 60.0 * np.sqrt(u)


def table_constants(thrust_maps: Sequence, torque_maps: Sequence, diameters: Sequence[float],
                    air_density: float) -> HoverConstants:
    """:data:`HoverConstants` of the rotors' static (J = 0) C_F and C_Q maps."""
    def constants(rpm: float) -> tuple[np.ndarray, np.ndarray]:
        k = [cf.evaluate_scalar(0.0, rpm)[0] * air_density * D ** 4
             for cf, D in zip(thrust_maps, diameters, strict=True)]
        kq = [cq.evaluate_scalar(0.0, rpm)[0] * air_density * D ** 5
              for cq, D in zip(torque_maps, diameters, strict=True)]
        return np.array(k), np.array(kq)

    return constants
