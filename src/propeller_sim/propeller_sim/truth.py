"""The simulation's truth in the definitions of the estimate (wind_msgs/WindEstimate).

* ``velocity`` [m/s]: the air velocity relative to the body, body frame (where the air
  goes): v = -V u, with u the unit direction the air comes from;
* ``azimuth``, ``elevation`` [rad]: the direction u the air comes *from*, azimuth about
  body z from body x in [-pi, pi], elevation from the body x-y plane towards body z in
  [-pi/2, pi/2] (air along body z: azimuth 0). With no airflow, the scheduled
  direction (where the air will come from);
* ``angle`` [rad]: the paper's alpha (eq. 28), in the plane of the axes a1, a2 of the
  first two fused rotors, from their bisector to u, positive about a1 x a2, as the
  fusion's ``angle`` (both fusions: with the vector fusion, the first two rotors of its
  ``rotors``, or of ``rotor_names``); 0 when there is no airflow or no such plane
  (parallel or opposite axes, fewer than two rotors), where the estimate's angle is 0
  with the unobserved variance.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from propeller_sim.scenario import airflow_direction
from propeller_sim.simulator import Sample
from wind_vector_estimator.core.validation import ConfigError

#: Axes whose cross product or sum is shorter than this span no plane (as the vector
#: fusion decides it).
PLANE_TOLERANCE = 1e-6


class Truth(NamedTuple):
    speed: float                          # V [m/s]
    angle: float                          # alpha [rad]
    velocity: tuple[float, float, float]  # air velocity relative to the body [m/s]
    azimuth: float                        # [rad]
    elevation: float                      # [rad]


def direction_angles(u) -> tuple[float, float]:
    """(azimuth, elevation) [rad] of the direction ``u`` (body frame), as WindEstimate's."""
    ux, uy, uz = (float(x) for x in u)
    h2 = ux * ux + uy * uy
    if h2 <= 1e-12:
        return 0.0, math.copysign(0.5 * math.pi, uz) if uz else 0.0
    return math.atan2(uy, ux), math.atan2(uz, math.sqrt(h2))


class TruthDefinitions:
    """Computes :class:`Truth` of a sample for a vehicle.

    ``axes``: the rotors' unit thrust axes by name, in the order of rotor_names;
    ``angle_rotors``: the fused rotors (the angle's plane is that of the first two);
    empty: every rotor.
    """

    def __init__(self, axes: dict[str, tuple[float, float, float]], angle_rotors=()):
        names = list(axes)
        rotors = list(angle_rotors) or names
        unknown = [r for r in rotors if r not in axes]
        if unknown:
            raise ConfigError(f"parameter 'truth_angle_rotors' = {list(angle_rotors)}: "
                              f"{unknown} not in rotor_names {names}")
        self.plane = None
        if len(rotors) >= 2:
            a1, a2 = np.array(axes[rotors[0]]), np.array(axes[rotors[1]])
            nu = np.cross(a1, a2)
            if np.linalg.norm(nu) > PLANE_TOLERANCE and \
                    np.linalg.norm(a1 + a2) > PLANE_TOLERANCE:
                b = (a1 + a2) / np.linalg.norm(a1 + a2)
                nu = nu / np.linalg.norm(nu)
                self.plane = (b, np.cross(nu, b))

    def angle(self, velocity) -> float:
        """alpha of an air velocity (body frame) [rad]; 0 without airflow or plane."""
        q = -np.asarray(velocity, dtype=float)
        if self.plane is None or not np.any(q):
            return 0.0
        b, p = self.plane
        return float(math.atan2(q @ p, q @ b))

    def __call__(self, sample: Sample) -> Truth:
        az, el = direction_angles(airflow_direction(sample.wind_azimuth,
                                                    sample.wind_elevation))
        return Truth(sample.wind_speed, self.angle(sample.wind_velocity),
                     tuple(sample.wind_velocity), az, el)
