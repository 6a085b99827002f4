"""Simulate a scenario and estimate it with the stack's core, in one process.

For accuracy tables and Monte Carlo checks of the reported variances: a params file
(rig + ``/**/propeller_sim`` scenario) and overrides in, the truth and the estimates
out, as wind_replay would compute them on the simulator's log (same
:func:`rotor_setup` / :func:`pipeline_config`, batch paths, stamps in ns).

``torque_coefficient_offsets`` shifts each rotor's *plant* C_Q by a constant: a real
propeller differs from its table, and that error is what ``torque_coefficient_std``
claims to cover.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from propeller_sim.params import sim_config
from propeller_sim.simulator import Simulator
from wind_vector_estimator.config.build import fused_rotors, pipeline_config, rotor_setup
from wind_vector_estimator.config.loading import load_params_file
from wind_vector_estimator.core.fusion.paper_rls import TwoRotorGeometry
from wind_vector_estimator.core.fusion.pipeline import WindPipeline
from wind_vector_estimator.core.rotor.thrust import ThrustModel
from wind_vector_estimator.core.timebase import NS_PER_S


class OffsetMap:
    """A coefficient map shifted by a constant (what :func:`plant.extended` reads)."""

    def __init__(self, base, offset: float):
        self.base = base
        self.offset = float(offset)
        #: the base map's packed curves: the plant's compiled step adds ``offset``
        self.packed = getattr(base, "packed", None)

    def domain(self, rpm: float):
        return self.base.domain(rpm)

    def evaluate_scalar(self, J: float, rpm: float):
        c, slope = self.base.evaluate_scalar(J, rpm)
        return c + self.offset, slope


@dataclass
class Run:
    """Truth and estimates of one simulated run (arrays over samples)."""

    time: np.ndarray                 # [s]
    true_inflow: np.ndarray          # (N, rotors) V_p [m/s]
    true_velocity: np.ndarray        # (N, 3) air velocity, body frame [m/s]
    true_angle: np.ndarray           # alpha in the plane of the first two fused rotors [rad]
    rotors: dict[str, dict[str, np.ndarray]]  # per rotor: RotorEstimate and RotorLoads fields
    wind: dict[str, np.ndarray]      # WindSample fields
    true_thrust: np.ndarray          # (N, rotors) [N]
    true_torque: np.ndarray          # (N, rotors) counter-torque [N m]

    @property
    def true_speed(self) -> np.ndarray:
        return np.linalg.norm(self.true_velocity, axis=1)


def simulate_and_estimate(params_files: Sequence, sim_overrides: Mapping[str, Any] | None = None,
                          estimator_overrides: Mapping[str, Any] | None = None,
                          torque_coefficient_offsets: Sequence[float] | None = None) -> Run:
    """Simulate the scenario of ``params_files`` (with ``sim_overrides`` on the
    simulator's parameter values) and estimate it (``estimator_overrides`` on the
    observers' and the fusion's values)."""
    files = list(params_files)
    config, _ = sim_config({**load_params_file(files, "/propeller_sim"),
                            **(sim_overrides or {})})
    if torque_coefficient_offsets is not None:
        rotors = tuple(replace(r, propeller=replace(r.propeller, torque_coefficient=OffsetMap(
            r.propeller.torque_coefficient, off)))
            for r, off in zip(config.rotors, torque_coefficient_offsets, strict=True))
        config = replace(config, rotors=rotors)
    samples = Simulator(config).run()
    t = np.array([s.time for s in samples])
    names = [r.name for r in config.rotors]
    extra = dict(estimator_overrides or {})
    rotor_out = {}
    for i, name in enumerate(names):
        setup = rotor_setup({**load_params_file(files, f"/{name}/observer"), **extra}, name)
        cols = np.array([(s.rotors[i].current, s.rotors[i].angular_velocity, s.rotors[i].angle)
                         for s in samples])
        out = setup.estimator().process_batch(t, cols[:, 0], cols[:, 1], cols[:, 2])
        out.update(ThrustModel(setup.thrust).loads_batch(
            out["angular_velocity"], out["advance_ratio"], out["inflow_velocity_variance"],
            out["status"]))
        rotor_out[name] = out
    fusion_values = {**load_params_file(files, "/fusion"), **extra}
    pipeline = WindPipeline(pipeline_config(fusion_values))
    stamps = np.rint(t * NS_PER_S).astype(np.int64)
    wind = pipeline.run_batch(stamps, [rotor_out[r] for r in pipeline.config.rotors])
    velocity = np.array([s.wind_velocity for s in samples])
    fused = fused_rotors(fusion_values)
    axes = {r.name: r.axis for r in config.rotors}
    if len(fused) >= 2:
        plane = TwoRotorGeometry(axes[fused[0]], axes[fused[1]])
        angle = np.array([plane.angle_of(v) for v in velocity])
    else:
        angle = np.zeros(len(t))
    return Run(t, np.array([[r.true_inflow for r in s.rotors] for s in samples]), velocity,
               angle, rotor_out, wind, np.array([[r.true_thrust for r in s.rotors]
                                                 for s in samples]),
               np.array([[r.true_torque for r in s.rotors] for s in samples]))


def two_sigma_coverage(error: np.ndarray, variance: np.ndarray) -> tuple[float, float, float]:
    """(share of |error| <= 2 sigma, median 2 sigma, RMS error) of paired samples."""
    error = np.asarray(error, dtype=float)
    sigma = np.sqrt(np.asarray(variance, dtype=float))
    return (float(np.mean(np.abs(error) <= 2.0 * sigma)), float(np.median(2.0 * sigma)),
            float(math.sqrt(np.mean(error * error))))
