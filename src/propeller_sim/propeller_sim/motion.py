"""Vehicle motion mode: a vehicle moving through a wind given over the ground.

With a :class:`VehicleMotion`, the scenario's wind schedules (speed, azimuth, elevation
of the direction the wind comes *from*, and the gust on its speed) describe the wind
over the ground in the world (odom) frame, REP-103 axes (z up), and the vehicle

* turns at a constant body angular velocity omega from the attitude q0 (roll, pitch,
  yaw), integrated exactly: q(t) = q0 exp(omega t / 2) (R(q): body -> world);
* moves at a constant velocity, given in the world frame (``velocity_frame: world``: a
  straight line, the body turning under it) or in the body frame (``body``: the path
  turns with the body).

The rotors see the air velocity relative to the body, body frame,
v_air = R^T (w - v_world), with w the wind over the ground and v_world the vehicle's
velocity over the ground; the estimate's w = R v_air + v_world inverts it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.frames import rotation

FRAMES = ("world", "body")


class VehicleState(NamedTuple):
    """The vehicle at a time: its truth (the odometry's and the wind's)."""

    orientation: tuple[float, float, float, float]  # q (x, y, z, w), body -> world
    position: tuple[float, float, float]            # world [m]
    velocity: tuple[float, float, float]            # over the ground, body frame [m/s]
    angular_velocity: tuple[float, float, float]    # body frame [rad/s]
    wind_world: tuple[float, float, float]          # wind over the ground, world [m/s]


@dataclass(frozen=True)
class VehicleMotion:
    """A constant-rate motion (module docstring). Angles [rad], velocities [m/s]."""

    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    velocity_frame: str = "world"
    angular_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    initial_attitude: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        v.one_of("vehicle.velocity_frame", self.velocity_frame, FRAMES)
        for name, unit, limit in (("velocity", "m/s", 100.0), ("angular_velocity", "rad/s", 50.0),
                                  ("initial_attitude", "rad", 2 * math.pi)):
            value = v.vector(f"vehicle.{name}", getattr(self, name), 3, unit)
            for i, x in enumerate(value):
                v.in_range(f"vehicle.{name}[{i}]", x, -limit, limit, unit)
            object.__setattr__(self, name, value)
        # constants of orientation(), which the simulator calls every sample
        wx, wy, wz = self.angular_velocity
        object.__setattr__(self, "_q0", tuple(rotation.from_euler(*self.initial_attitude)))
        object.__setattr__(self, "_rate", math.sqrt(wx * wx + wy * wy + wz * wz))

    def orientation(self, t: float) -> np.ndarray:
        """q(t) = q0 exp(omega t / 2)."""
        rate = self._rate
        if rate * abs(t) < 1e-12:
            return np.array(self._q0)
        half = 0.5 * rate * t
        k = math.sin(half) / rate
        wx, wy, wz = self.angular_velocity
        return rotation.multiply(self._q0, (wx * k, wy * k, wz * k, math.cos(half)))

    def world_velocity(self, R: np.ndarray) -> np.ndarray:
        vel = np.asarray(self.velocity)
        return vel if self.velocity_frame == "world" else R @ vel


class MotionIntegrator:
    """The vehicle's state over time (position integrated by the midpoint rule)."""

    def __init__(self, motion: VehicleMotion):
        self.motion = motion
        self.position = np.zeros(3)
        self.time = 0.0

    def air_velocity(self, t: float, wind_world) -> np.ndarray:
        """The air velocity relative to the body, body frame, at t [m/s]."""
        R = rotation.matrix(self.motion.orientation(t))
        return R.T @ (np.asarray(wind_world) - self.motion.world_velocity(R))

    def state(self, t: float, wind_world) -> VehicleState:
        """The state at t (t not before the last call's)."""
        m = self.motion
        if t > self.time:
            mid = rotation.matrix(m.orientation(0.5 * (t + self.time)))
            self.position = self.position + m.world_velocity(mid) * (t - self.time)
            self.time = t
        q = m.orientation(t)
        R = rotation.matrix(q)
        return VehicleState(tuple(float(x) for x in q), tuple(float(x) for x in self.position),
                            tuple(float(x) for x in R.T @ m.world_velocity(R)),
                            tuple(m.angular_velocity), tuple(float(x) for x in wind_world))
