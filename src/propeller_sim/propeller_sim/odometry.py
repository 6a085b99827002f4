"""The simulated odometry: the vehicle's state with noise, as nav_msgs/Odometry carries it.

Each reading adds white Gaussian noise (seeded) to the true state: ``position_noise_std``
[m] per axis, ``velocity_noise_std`` [m/s] per body axis, and ``attitude_noise_std``
[rad]: a small rotation about the world axes, q_meas = exp(delta) q. The reported
covariances are those variances (pose: position and attitude about the world axes;
twist: the body velocity, the angular velocity exact with 0).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np

from propeller_sim.motion import VehicleState
from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.frames import rotation


@dataclass(frozen=True)
class OdometryNoise:
    """Noise standard deviations and seed of the simulated odometry."""

    position_noise_std: float = 0.01
    velocity_noise_std: float = 0.02
    attitude_noise_std: float = 0.002
    seed: int = 1

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "position_noise_std": (v.Interval(0.0, 100.0), "m"),
        "velocity_noise_std": (v.Interval(0.0, 10.0), "m/s"),
        "attitude_noise_std": (v.Interval(0.0, 1.0), "rad"),
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)


class OdometryReading(NamedTuple):
    """What the odometry publishes (REP-105: pose in the world/odom frame, twist in the
    body frame)."""

    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    velocity: tuple[float, float, float]
    angular_velocity: tuple[float, float, float]
    position_variance: float
    attitude_variance: float
    velocity_variance: float


class OdometrySensor:
    def __init__(self, noise: OdometryNoise):
        self.noise = noise
        self.rng = np.random.default_rng(noise.seed)

    def read(self, state: VehicleState) -> OdometryReading:
        n = self.noise
        p = np.asarray(state.position) + n.position_noise_std * self.rng.standard_normal(3)
        dv = n.velocity_noise_std * self.rng.standard_normal(3)
        delta = n.attitude_noise_std * self.rng.standard_normal(3)
        q = rotation.normalized(rotation.multiply(rotation.from_rotation_vector(delta),
                                                  state.orientation))
        return OdometryReading(tuple(float(x) for x in p), tuple(float(x) for x in q),
                               tuple(float(x) for x in np.asarray(state.velocity) + dv),
                               tuple(state.angular_velocity), n.position_noise_std ** 2,
                               n.attitude_noise_std ** 2, n.velocity_noise_std ** 2)


class OdometrySchedule:
    """When the odometry publishes: every ``every`` samples (index multiple of it), up to
    ``end_time`` [s] (negative: always)."""

    def __init__(self, sensor: OdometrySensor, every: int, end_time: float = -1.0):
        self.sensor = sensor
        self.every = max(1, int(every))
        self.end_time = end_time

    def reading(self, index: int, time: float, state: VehicleState | None
                ) -> OdometryReading | None:
        if state is None or index % self.every or (0.0 <= self.end_time < time):
            return None
        return self.sensor.read(state)
