"""The separation test: the contact force of a vehicle pressing on a wall in wind.

The vehicle (a vehicle params file: rotor positions, axes, spins, ``mass``,
``drag_areas``) is held still, level (gravity along -z of the body), against a wall in
direction ``d`` (body frame). Equilibrium of the forces on it::

    F_prop + D + m g + C = 0,   C = -(F_prop + D + m g)        (eq. S1)

with F_prop the rotors' propulsion force, D the air's drag force, g = (0, 0, -9.81) m/s^2
and C the force of the wall on the vehicle (the vehicle pushes the wall with -C).

A controller that knows only the hover model (each rotor F_i = k n_i^2 along a_i, k from
the static C_F, Q_i = k_Q n_i^2, no wind term) asks for a push P against the wall: it
solves the six equations "propulsion force = P d - m g, propulsion torque = 0" for the
n_i^2 (the hexarotor is fully actuated; eq. S2 of :mod:`propeller_sim.wall`, the
simulator's wall mode, which :func:`run_point` runs) and believes C = -P d. In wind the rotors give
other thrusts (C_F falls with J) and the air pushes the body, so the true C differs.
windvec estimates C from eq. S1 with its propulsion wrench (each rotor's C_F(J) thrust)
and wind force (the drag model at the fused air velocity). Both are compared with the
simulator's truth (its plant's thrusts, the drag model at the true air velocity).

The drag model is the same for truth and estimate (its own error is not simulated).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from propeller_sim.evaluation import simulate_and_estimate
from propeller_sim.params import hover_allocation
from propeller_sim.wall import Wall, contact_force
from wind_vector_estimator.config.build import drag_config, rig_values, rotor_geometry
from wind_vector_estimator.config.loading import load_params_file
from wind_vector_estimator.core.status import WindStatus
from wind_vector_estimator.core.validation import ConfigError
from wind_vector_estimator.core.vehicle.outputs import VehicleOutputs
from wind_vector_estimator.core.vehicle.wrench import WrenchStatus


@dataclass(frozen=True)
class OperatingPoint:
    """Wind (speed [m/s]; azimuth, elevation [rad] of the direction the air comes from,
    body frame), the push P [N] the controller asks for against the wall in direction
    ``wall`` (body frame, unit)."""

    wind_speed: float
    wind_azimuth: float
    wind_elevation: float
    push: float = 3.0
    wall: tuple[float, float, float] = (1.0, 0.0, 0.0)


@dataclass
class Result:
    """Time means over the window of one operating point."""

    point: OperatingPoint
    rpm: np.ndarray             # commanded rotor speeds [rpm]
    true_contact: np.ndarray    # C of the truth [N]
    windvec_contact: np.ndarray  # C from windvec's wrench and wind force [N]
    naive_contact: np.ndarray   # -P d [N]
    true_thrust: np.ndarray     # per rotor [N]
    windvec_thrust: np.ndarray  # per rotor [N]
    naive_thrust: np.ndarray    # k n^2 per rotor [N]
    true_drag: np.ndarray       # [N]
    windvec_drag: np.ndarray    # [N]
    wrench_ok: float            # share of window samples with the wrench OK
    wind_ok: float              # share of window samples with the wind OK
    contact_sigma: np.ndarray   # median standard deviation of windvec's C per axis [N]

    @property
    def windvec_error(self) -> float:
        return float(np.linalg.norm(self.windvec_contact - self.true_contact))

    @property
    def naive_error(self) -> float:
        return float(np.linalg.norm(self.naive_contact - self.true_contact))


class Vehicle:
    """The vehicle of params files: geometry, mass, drag, and its hover-model controller
    (:class:`propeller_sim.wall.HoverAllocation`, the simulator's wall mode's)."""

    def __init__(self, files: Sequence):
        self.files = list(files)
        values = load_params_file(self.files, "/fusion")
        self.names = rig_values(values)["rotor_names"]
        self.geometry = rotor_geometry(values, self.names)
        self.drag = drag_config(values)
        self.mass = float(values.get("mass", 0.0))
        if self.geometry is None or self.drag is None or not self.mass > 0.0:
            raise ConfigError("the separation test needs every rotor's position and spin, "
                              "drag_areas and mass in the vehicle file")
        self.controller = hover_allocation(load_params_file(self.files, "/propeller_sim"))

    def hover_constants(self, rpm: float) -> tuple[np.ndarray, np.ndarray]:
        """(k [N s^2], k_Q [N m s^2]) per rotor of the hover model at ``rpm``."""
        return self.controller.constants(rpm)

    def hover_rpm(self) -> float:
        """The common speed at which the hover model carries the weight [rpm]."""
        return self.controller.hover_rpm()

    def allocation(self, point: OperatingPoint) -> np.ndarray:
        """The naive controller's rotor speeds [rpm] for push P against the wall."""
        return self.controller.allocation(wall(point))


def wall(point: OperatingPoint) -> Wall:
    return Wall(point.push, point.wall)


def run_point(vehicle: Vehicle, point: OperatingPoint, duration: float = 3.0,
              window: tuple[float, float] = (1.5, 3.0)) -> Result:
    """Simulate the vehicle at ``point`` with the naive controller's speeds and estimate."""
    files = vehicle.files
    rpm_ref = vehicle.hover_rpm()
    rpm = vehicle.allocation(point)
    # the simulator's wall mode: the same allocation, the body's drag the fusion's
    overrides = {"duration": duration, "wall.enabled": True, "wall.push": float(point.push),
                 "wall.direction": [float(x) for x in point.wall],
                 "plant.drag_areas": [float(x) for x in vehicle.drag.drag_areas],
                 "wind.speed.times": [0.0], "wind.speed.values": [point.wind_speed],
                 "wind.angle.times": [0.0], "wind.angle.values": [point.wind_azimuth],
                 "wind.elevation.times": [0.0], "wind.elevation.values": [point.wind_elevation]}
    run = simulate_and_estimate(files, overrides)
    t, wind = run.time, run.wind
    outputs = VehicleOutputs(vehicle.geometry, vehicle.drag)
    w_status, w, w_cov = outputs.wrench_of_rotors(run.rotors)
    _, drag, d_cov = outputs.force_batch(wind)
    true_thrust, true_torque = run.true_thrust, run.true_torque
    true_w, _ = outputs.wrench.compute(
        true_thrust, np.zeros_like(true_thrust), true_torque, np.zeros_like(true_torque))
    true_drag, _ = outputs.drag.force(run.true_velocity, np.zeros((len(t), 9)))
    sel = (t >= window[0]) & (t < window[1])
    true_c = contact_force(true_w[sel, :3], true_drag[sel], vehicle.mass)
    wv_c = contact_force(w[sel, :3], drag[sel], vehicle.mass)
    sigma = np.sqrt(np.diagonal(w_cov[sel, :3, :3] + d_cov[sel], axis1=1, axis2=2))
    k, _ = vehicle.hover_constants(rpm_ref)
    return Result(point, rpm, true_c.mean(axis=0), wv_c.mean(axis=0),
                  wall(point).believed_contact, true_thrust[sel].mean(axis=0),
                  np.column_stack([run.rotors[r]["thrust"] for r in vehicle.names])[sel]
                  .mean(axis=0), k * (rpm / 60.0) ** 2,
                  true_drag[sel].mean(axis=0), drag[sel].mean(axis=0),
                  float(np.mean(w_status[sel] == WrenchStatus.OK)),
                  float(np.mean(wind["status"][sel] == WindStatus.OK)),
                  np.median(sigma, axis=0))

