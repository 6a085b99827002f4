"""The fused wind estimate of two rotors: RLS fusion plus the optional speed notch.

This is what the fusion node runs per sample and ``wind_replay`` runs in batch; both
give the same numbers.
"""

from __future__ import annotations

import math

import numpy as np

from wind_vector_estimator.core.fusion.paper_rls import TwoRotorFusion, WindSample
from wind_vector_estimator.core.fusion.notch import TrackingNotch
from wind_vector_estimator.core.fusion.pairing import Missing, Paired, SamplePairer
from wind_vector_estimator.config.schema import FusionSetup
from wind_vector_estimator.core.rotor.estimator import RotorEstimate
from wind_vector_estimator.core.status import WindStatus

TWO_PI = 2.0 * math.pi


class WindEstimator:
    """Fuses two rotors' :class:`RotorEstimate` streams (paired by stamp) into wind."""

    def __init__(self, setup: FusionSetup):
        self.setup = setup
        self.fusion = TwoRotorFusion(setup.config)
        self.notch = TrackingNotch(setup.notch, sources=2) if setup.notch else None

    def reset(self) -> None:
        self.fusion.reset()
        if self.notch:
            self.notch.reset()

    def update(self, first: RotorEstimate, second: RotorEstimate) -> WindSample:
        out = self.fusion.update((first.inflow_velocity, second.inflow_velocity),
                                 (first.inflow_velocity_variance,
                                  second.inflow_velocity_variance),
                                 (first.status, second.status))
        if self.notch is None or out.status == WindStatus.INVALID:
            return out
        speed = self.notch.step(out.speed, (first.angular_velocity / TWO_PI,
                                            second.angular_velocity / TWO_PI))
        out = out._replace(speed=speed, velocity=self.fusion.velocity(speed, out.angle))
        self.fusion.last = out
        return out

    def held(self, status: WindStatus) -> WindSample:
        """The last estimate, flagged (e.g. STALE when a rotor's samples are missing)."""
        out = self.fusion.held(status)
        self.fusion.last = out
        return out

    def update_batch(self, first: dict[str, np.ndarray], second: dict[str, np.ndarray]
                     ) -> dict[str, np.ndarray]:
        out = self.fusion.update_batch(
            first["inflow_velocity"], second["inflow_velocity"],
            first["inflow_velocity_variance"], second["inflow_velocity_variance"],
            first["status"], second["status"])
        if self.notch is not None:
            fresh = out["status"] != WindStatus.INVALID
            freqs = np.column_stack((first["angular_velocity"], second["angular_velocity"]))
            speed = out["speed"].copy()
            speed[fresh] = self.notch.run(speed[fresh], freqs[fresh] / TWO_PI)
            # INVALID samples hold the last (filtered) numbers, as the per-sample path does.
            idx = np.maximum.accumulate(np.where(fresh, np.arange(len(speed)), -1))
            held = idx >= 0
            speed[~fresh & held] = speed[idx[~fresh & held]]
            vel = self.fusion.velocity_batch(speed, out["angle"])
            out["velocity"] = np.where(fresh[:, None] | held[:, None], vel, out["velocity"])
            out["speed"] = np.where(fresh | held, speed, out["speed"])
            if len(speed):
                last = self.fusion.last
                self.fusion.last = last._replace(speed=float(out["speed"][-1]),
                                                 velocity=tuple(out["velocity"][-1].tolist()))
        return out


class FusionCore:
    """The fusion node's callback logic, pure: pairing, restarts, STALE, fusion.

    :meth:`on_airflow` takes one rotor estimate (stamp [ns], arrival time [s] of any
    monotonic clock) and returns what to publish, in stamp order: a list of
    (stamp [ns], WindSample). A jump of the stamps back by more than ``restart_jump``
    [s] (a simulator restart) restarts the pairing and the fusion.
    """

    def __init__(self, setup: FusionSetup, restart_jump: float):
        self.setup = setup
        self.wind = WindEstimator(setup)
        self.pairer = SamplePairer(setup.rotors, int(setup.stale_timeout * 1e9),
                                   setup.max_pending)
        self.restart_jump_ns = int(restart_jump * 1e9)
        self.last_error = "none"
        self.restarts = 0

    def on_airflow(self, rotor: str, stamp: int, estimate: RotorEstimate, now: float
                   ) -> list[tuple[int, WindSample]]:
        last = self.pairer.last_emitted
        if last is not None and last - stamp > self.restart_jump_ns:
            self.last_error = f"stamps jumped back by {(last - stamp) * 1e-9:.3f} s (restart)"
            self.restarts += 1
            self.pairer.reset()
            self.wind.reset()
        out = []
        for event in self.pairer.add(rotor, stamp, estimate, now):
            if isinstance(event, Paired):
                out.append((event.stamp, self.wind.update(*event.items)))
            elif isinstance(event, Missing):
                self.last_error = f"no samples from {', '.join(event.rotors)} for more than " \
                                  f"{self.setup.stale_timeout:g} s"
                out.append((event.stamp, self.wind.held(WindStatus.STALE)))
        return out
