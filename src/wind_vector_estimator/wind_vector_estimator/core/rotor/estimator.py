"""One rotor's estimator: observer (eqs. 13-15) + inflow (eqs. 16-17), driven by stamps.

Samples are placed by their time stamp t [s], never by arrival time: with sample
period T, a sample k = round((t - t_last) / T) periods after the previous one is
preceded by k - 1 open-loop predictions (missing samples). A gap longer than
``max_gap`` restarts the observer instead (an open-loop prediction over a long gap
drifts, and its correction would be fused as if valid). A sample at or before the
previous one is rejected (INVALID_INPUT, state unchanged, the last numbers held),
unless the stamps jumped back by more than ``restart_jump``: that is a new run (e.g.
a simulator restart) and restarts the observer. A sample with a non-finite or
out-of-limit value, or whose speed (or, in angle mode, angle increment per period)
differs from the observer's prediction by more than ``max_speed_jump`` (an encoder
glitch: the rotor cannot do that in one sample), is not used to correct the
observer: the estimate is the observer's prediction, flagged INVALID_INPUT. When no
usable sample came for ``max_gap`` the observer restarts with the next usable one
(so a real change of regime is accepted, flagged CONVERGING).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.rotor.inflow import InflowConfig, InflowModel
from wind_vector_estimator.core.rotor.observer import CounterTorqueObserver, ObserverConfig
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus


@dataclass(frozen=True)
class InputLimits:
    """Plausibility limits of a motor sample.

    Attributes
    ----------
    max_current : float
        |I| above this is invalid input [A]; > 0. Default 100.
    max_speed : float
        |omega| above this is invalid input [rad/s]; > 0. Default 5000.
    max_gap : float
        A gap in the stamps longer than this, or no usable sample for this long,
        restarts the observer [s]; > 0. Default 0.02.
    restart_jump : float
        Stamps jumping back by more than this start a new run [s]; > 0. Default 0.5.
    max_speed_jump : float
        A measured speed this far from the observer's prediction is invalid input
        [rad/s]; > 0. Default 100.
    """

    max_current: float = 100.0
    max_speed: float = 5000.0
    max_gap: float = 0.02
    max_speed_jump: float = 100.0
    restart_jump: float = 0.5

    def __post_init__(self):
        v.positive("max_current", self.max_current, "A")
        v.positive("max_speed", self.max_speed, "rad/s")
        v.positive("max_gap", self.max_gap, "s")
        v.positive("max_speed_jump", self.max_speed_jump, "rad/s")
        v.positive("restart_jump", self.restart_jump, "s")


class RotorEstimate(NamedTuple):
    """One sample's estimate (the fields of wind_msgs/RotorAirflow)."""

    status: int
    counter_torque: float            # Q_hat [N m]
    angular_velocity: float          # omega_hat [rad/s]
    inflow_velocity: float           # V_p_hat [m/s]
    inflow_velocity_variance: float  # [m^2/s^2]
    advance_ratio: float             # J [-]
    torque_coefficient: float        # c = Q_hat / (rho n^2 D^5) [-]
    torque_coefficient_slope: float  # dC_Q/dJ at J [-]


EMPTY_ESTIMATE = RotorEstimate(RotorStatus.INVALID_INPUT, 0.0, 0.0, 0.0, UNOBSERVED_VARIANCE,
                               0.0, 0.0, 0.0)


class RotorEstimator:
    """Per-sample :meth:`process` and batch :meth:`process_batch` giving the same numbers."""

    def __init__(self, observer: ObserverConfig, inflow: InflowConfig,
                 limits: InputLimits | None = None):
        self.observer = CounterTorqueObserver(observer)
        self.inflow = InflowModel(inflow)
        self.limits = limits or InputLimits()
        self.period = observer.sample_period
        self.settling_time = observer.settling_time
        self.t_last: float | None = None
        self.t_init = 0.0
        self.t_good = 0.0  # stamp of the last sample that corrected the observer
        self._angle = observer.measurement == "angle"
        self.last = EMPTY_ESTIMATE

    def reset(self) -> None:
        self.observer.reset()
        self.t_last = None
        self.last = EMPTY_ESTIMATE

    def _usable(self, current: float, angular_velocity: float, angle: float) -> bool:
        lim = self.limits
        return (math.isfinite(current) and math.isfinite(angular_velocity)
                and math.isfinite(angle) and abs(current) <= lim.max_current
                and abs(angular_velocity) <= lim.max_speed)

    def _place(self, t: float) -> int | None:
        """Periods since the last sample (0 = first of a run); None = reject."""
        if not math.isfinite(t):
            return None
        if self.t_last is None:
            return 0
        dt = t - self.t_last
        if dt < -self.limits.restart_jump or dt > self.limits.max_gap:
            self.reset()
            return 0
        steps = round(dt / self.period)
        return steps if steps >= 1 else None

    def _finish(self, t: float, omega: float, q: float, invalid: bool) -> RotorEstimate:
        status, vp, var, J, c, slope = self.inflow.inflow(omega, q)
        if invalid:
            status = RotorStatus.INVALID_INPUT
        elif status != RotorStatus.STALLED and t - self.t_init < self.settling_time:
            status = RotorStatus.CONVERGING
        self.t_last = t
        self.last = RotorEstimate(int(status), q, omega, vp, var, J, c, slope)
        return self.last

    def _jump(self, t: float, measured_speed: float, angle: float) -> bool:
        """Is the sample implausibly far from the observer's prediction?

        In angle mode the measured speed is the angle increment since the last sample
        that corrected the observer, over the time since then."""
        if self._angle:
            measured_speed = (angle - self.observer.last_angle) / (t - self.t_good)
        return not abs(measured_speed - self.observer.prior_speed()) <= self.limits.max_speed_jump

    def process(self, t: float, current: float, angular_velocity: float,
                angle: float = 0.0) -> RotorEstimate:
        """Estimate for the sample stamped ``t`` [s] (current [A], omega [rad/s], angle [rad])."""
        steps = self._place(t)
        if steps is None:
            return self.last._replace(status=int(RotorStatus.INVALID_INPUT))
        usable = self._usable(current, angular_velocity, angle)
        if steps == 0:
            if not usable:
                return EMPTY_ESTIMATE
            self.t_init = t
        for _ in range(steps - 1):
            self.observer.predict()
        if usable and steps > 0 and self._jump(t, angular_velocity, angle):
            usable = False
        if usable:
            omega, q = self.observer.update(current, angular_velocity, angle)
            self.t_good = t
        else:
            omega, q = self.observer.predict()
            if t - self.t_good > self.limits.max_gap:  # bad for too long: start over
                self.reset()
                return EMPTY_ESTIMATE
        return self._finish(t, omega, q, not usable)

    def process_batch(self, t, current, angular_velocity, angle=None) -> dict[str, np.ndarray]:
        """:meth:`process` over arrays; a dict of arrays named as :class:`RotorEstimate`.

        Runs of regular samples (usable, one period apart) go through the vectorised
        observer and inversion; every other sample through :meth:`process`.
        """
        t = np.asarray(t, dtype=float)
        current = np.asarray(current, dtype=float)
        angular_velocity = np.asarray(angular_velocity, dtype=float)
        angle = np.zeros_like(t) if angle is None else np.asarray(angle, dtype=float)
        n = len(t)
        out = {name: np.empty(n) for name in RotorEstimate._fields}
        out["status"] = np.empty(n, dtype=np.uint8)
        lim = self.limits
        with np.errstate(invalid="ignore"):
            usable = (np.isfinite(t) & np.isfinite(current) & np.isfinite(angular_velocity)
                      & np.isfinite(angle) & (np.abs(current) <= lim.max_current)
                      & (np.abs(angular_velocity) <= lim.max_speed))
            steps = np.rint(np.diff(t) / self.period)
        regular = np.zeros(n, dtype=bool)
        regular[1:] = usable[1:] & usable[:-1] & (steps == 1) & (np.diff(t) <= lim.max_gap)
        k = 0
        while k < n:
            # A run starts with one sample through process() and continues while regular.
            self._store(out, k, self.process(float(t[k]), float(current[k]),
                                             float(angular_velocity[k]), float(angle[k])))
            k += 1
            if not (k < n and regular[k] and self.observer.initialized and usable[k - 1]
                    and self.t_last == t[k - 1]):
                continue
            rest = regular[k:]
            stop = n if rest.all() else k + int(np.argmin(rest))
            seg = slice(k, stop)
            saved = self.observer.snapshot()
            with np.errstate(over="ignore", invalid="ignore"):  # inf is a jump too
                if self._angle:  # as _jump(): increments since the last corrected sample
                    measured = np.diff(angle[seg], prepend=self.observer.last_angle) / \
                        np.diff(t[seg], prepend=self.t_good)
                else:
                    measured = angular_velocity[seg]
            # Speculative: a glitch later in the run may overflow; those results are
            # dropped at the rewind, and the causal filters leave earlier samples intact.
            with np.errstate(over="ignore", invalid="ignore"):
                omega, q, prior = self.observer.run_batch_with_priors(
                    current[seg], angular_velocity[seg], angle[seg])
                jumps = ~(np.abs(measured - prior) <= self.limits.max_speed_jump)
            if jumps.any():  # rewind; the samples up to the jump, then the jump per sample
                stop = k + int(np.argmax(jumps))
                self.observer.restore(saved)
                if stop == k:
                    continue
                seg = slice(k, stop)
                omega, q = self.observer.run_batch(current[seg], angular_velocity[seg],
                                                   angle[seg])
            status, vp, var, J, c, slope = self.inflow.inflow_batch(omega, q)
            converging = (status != RotorStatus.STALLED) & (t[seg] - self.t_init
                                                              < self.settling_time)
            status = np.where(converging, RotorStatus.CONVERGING, status)
            for name, values in zip(RotorEstimate._fields, (status, q, omega, vp, var, J, c,
                                                            slope), strict=True):
                out[name][seg] = values
            self.t_last = self.t_good = float(t[stop - 1])
            self._store_last(out, stop - 1)
            k = stop
        return out

    @staticmethod
    def _store(out: dict[str, np.ndarray], k: int, est: RotorEstimate) -> None:
        for name, value in zip(RotorEstimate._fields, est, strict=True):
            out[name][k] = value

    def _store_last(self, out: dict[str, np.ndarray], k: int) -> None:
        self.last = RotorEstimate(int(out["status"][k]),
                                  *(float(out[name][k]) for name in RotorEstimate._fields[1:]))
