"""One rotor's estimator: observer (eqs. 13-15) + inflow (eqs. 16-17), driven by stamps.

The input gate (:mod:`gate`) places each sample by its stamp and decides whether it
corrects the observer. Missing samples are predicted across; a rejected stamp (at or
before the previous one) gives INVALID_INPUT with the last numbers held and the state
unchanged; an unusable sample (non-finite, out of limits, or a jump against the
prediction) gives the observer's prediction, flagged INVALID_INPUT. When no usable
sample came for ``max_gap`` the observer restarts with the next usable one (so a real
change of regime is accepted, flagged CONVERGING). With the electrical power input
(:mod:`drive`) a sample also needs a known bus voltage (finite, > 0) to be usable.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from wind_vector_estimator.core.rotor.gate import NEW_RUN, InputLimits
from wind_vector_estimator.core.rotor.inflow import InflowConfig, InflowModel
from wind_vector_estimator.core.rotor.observer import CounterTorqueObserver, ObserverConfig
from wind_vector_estimator.core.rotor.recovery import RecoveryHold, default_recovery
from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, RotorStatus


class RotorEstimate(NamedTuple):
    """One sample's estimate (the fields of wind_msgs/RotorAirflow)."""

    status: int
    counter_torque: float            # Q_hat [N m]
    angular_velocity: float          # omega_hat [rad/s]
    inflow_velocity: float           # V_p_hat [m/s]
    inflow_velocity_variance: float  # noise + model [m^2/s^2]
    advance_ratio: float             # J [-]
    torque_coefficient: float        # c = Q_hat / (rho n^2 D^5) [-]
    torque_coefficient_slope: float  # dC_Q/dJ at J [-]
    inflow_velocity_noise_variance: float  # the observer noise's part [m^2/s^2]
    inflow_velocity_model_error: float     # the C_Q model's part, signed 1 sigma [m/s]
    inflow_velocity_correlation: float     # AR(1) coefficient of the noise part [-]


#: Batches of fewer samples than this go through the per-sample path (measured: 10
#: samples take 0.3 ms one by one and 1 ms vectorised; the two cost the same at about 40).
SMALL_BATCH = 32

EMPTY_ESTIMATE = RotorEstimate(RotorStatus.INVALID_INPUT, 0.0, 0.0, 0.0, UNOBSERVED_VARIANCE,
                               0.0, 0.0, 0.0, UNOBSERVED_VARIANCE, 0.0, 0.0)


class RotorEstimator:
    """Per-sample :meth:`process` and batch :meth:`process_batch` giving the same numbers.

    ``observer`` and ``inflow`` are the models of one measurement; with ``alternative``
    (the other measurement's (ObserverConfig, InflowConfig)) the measurement is chosen
    at the start of every run from its first sample: the encoder angle when the sample
    carries one (finite), else the speed ("auto").
    """

    def __init__(self, observer: ObserverConfig, inflow: InflowConfig,
                 limits: InputLimits | None = None,
                 alternative: tuple[ObserverConfig, InflowConfig] | None = None):
        self._models = {observer.measurement: (CounterTorqueObserver(observer),
                                               InflowModel(inflow), observer)}
        if alternative is not None:
            other = alternative[0]
            if other.measurement == observer.measurement or \
                    other.sample_period != observer.sample_period or \
                    other.drive != observer.drive:
                raise ValueError("the alternative must be the other measurement, same period "
                                 "and drive")
            self._models[other.measurement] = (CounterTorqueObserver(other),
                                               InflowModel(alternative[1]), other)
        self.auto = alternative is not None
        self.needs_voltage = observer.drive.needs_voltage
        self.limits = limits or InputLimits()
        self.period = observer.sample_period
        self.t_last: float | None = None
        self.t_init = 0.0
        self.t_good = 0.0  # stamp of the last sample that corrected the observer
        self._use(observer.measurement)
        self.last = EMPTY_ESTIMATE

    def _use(self, measurement: str) -> None:
        self.observer, self.inflow, config = self._models[measurement]
        self.measurement = measurement
        self.settling_time = config.settling_time
        self._angle = measurement == "angle"
        given = self.inflow.config.recovery_time
        self.hold = RecoveryHold(default_recovery(self.inflow.correlation) if given < 0.0
                                 else int(round(given / self.period)))

    def reset(self) -> None:
        self.observer.reset()
        self.hold.reset()
        self.t_last = None
        self.last = EMPTY_ESTIMATE

    def _finish(self, t: float, omega: float, q: float, invalid: bool) -> RotorEstimate:
        f = self.inflow.inflow(omega, q)
        status = f.status
        if invalid:
            status = RotorStatus.INVALID_INPUT
        elif status != RotorStatus.STALLED and t - self.t_init < self.settling_time:
            status = RotorStatus.CONVERGING
        status = self.hold.apply(int(status))
        self.t_last = t
        self.last = RotorEstimate(int(status), q, omega, f.inflow_velocity, f.variance,
                                  f.advance_ratio, f.torque_coefficient, f.slope,
                                  f.noise_variance, f.model_error, f.correlation)
        return self.last

    def _jump(self, t: float, measured_speed: float, angle: float) -> bool:
        """Is the sample implausibly far from the observer's prediction?

        In angle mode the measured speed is the angle increment since the last sample
        that corrected the observer, over the time since then."""
        if self._angle:
            measured_speed = (angle - self.observer.last_angle) / (t - self.t_good)
        return self.limits.jumped(measured_speed, self.observer.prior_speed())

    def process(self, t: float, current: float, angular_velocity: float,
                angle: float = math.nan, voltage: float = math.nan) -> RotorEstimate:
        """Estimate for the sample stamped ``t`` [s] (current [A], omega [rad/s], encoder
        angle [rad], NaN if the sample has none; bus voltage [V], 0 or NaN if unknown,
        used by the electrical power input only)."""
        steps = self.limits.periods(t, self.t_last, self.period)
        if steps is None:
            return self.last._replace(status=int(RotorStatus.INVALID_INPUT))
        if steps == NEW_RUN:
            self.reset()
            if self.auto:
                self._use("angle" if math.isfinite(angle) else "speed")
        usable = self.limits.usable(current, angular_velocity, angle if self._angle else 0.0,
                                    voltage if self.needs_voltage else 1.0)
        if steps == NEW_RUN:
            if not usable:
                return EMPTY_ESTIMATE
            self.t_init = t
        for _ in range(steps - 1):
            self.observer.predict()
        if usable and steps > 0 and self._jump(t, angular_velocity, angle):
            usable = False
        if usable:
            omega, q = self.observer.update(current, angular_velocity, angle, voltage)
            self.t_good = t
        else:
            omega, q = self.observer.predict()
            if t - self.t_good > self.limits.max_gap:  # bad for too long: start over
                self.reset()
                return EMPTY_ESTIMATE
        return self._finish(t, omega, q, not usable)

    def process_batch(self, t, current, angular_velocity, angle=None,
                      voltage=None) -> dict[str, np.ndarray]:
        """:meth:`process` over arrays; a dict of arrays named as :class:`RotorEstimate`.

        Runs of regular samples (usable, one period apart) go through the vectorised
        observer and inversion; every other sample through :meth:`process`. A batch of
        fewer than :data:`SMALL_BATCH` samples goes through :meth:`process` whole (the
        vectorised path's set-up costs more than it saves there).
        """
        t = np.asarray(t, dtype=float)
        current = np.asarray(current, dtype=float)
        angular_velocity = np.asarray(angular_velocity, dtype=float)
        angle = np.full_like(t, np.nan) if angle is None else np.asarray(angle, dtype=float)
        voltage = np.full_like(t, np.nan) if voltage is None else \
            np.asarray(voltage, dtype=float)
        n = len(t)
        if 0 < n < SMALL_BATCH:
            rows = [self.process(*sample) for sample in zip(
                t.tolist(), current.tolist(), angular_velocity.tolist(), angle.tolist(),
                voltage.tolist(), strict=True)]
            out = {name: np.array(column, dtype=float)
                   for name, column in zip(RotorEstimate._fields, zip(*rows, strict=True),
                                           strict=True)}
            out["status"] = out["status"].astype(np.uint8)
            return out
        out = {name: np.empty(n) for name in RotorEstimate._fields}
        out["status"] = np.empty(n, dtype=np.uint8)
        volts = voltage if self.needs_voltage else np.ones_like(voltage)
        usable_by = {m: np.isfinite(t) & self.limits.usable_batch(
            current, angular_velocity, angle if m == "angle" else np.zeros_like(angle), volts)
            for m in self._models}
        regular = self.limits.regular_batch(t, self.period)
        k = 0
        while k < n:
            # A run starts with one sample through process() and continues while regular.
            self._store(out, k, self.process(float(t[k]), float(current[k]),
                                             float(angular_velocity[k]), float(angle[k]),
                                             float(voltage[k])))
            k += 1
            usable = usable_by[self.measurement]  # the measurement of this run
            if not (k < n and regular[k] and usable[k] and self.observer.initialized
                    and usable[k - 1] and self.t_last == t[k - 1]):
                continue
            rest = regular[k:] & usable[k:]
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
                    current[seg], angular_velocity[seg], angle[seg], voltage[seg])
                jumps = self.limits.jumped(measured, prior)
            if jumps.any():  # rewind; the samples up to the jump, then the jump per sample
                stop = k + int(np.argmax(jumps))
                self.observer.restore(saved)
                if stop == k:
                    continue
                seg = slice(k, stop)
                omega, q = self.observer.run_batch(current[seg], angular_velocity[seg],
                                                   angle[seg], voltage[seg])
            f = self.inflow.inflow_batch(omega, q)
            converging = (f.status != RotorStatus.STALLED) & (t[seg] - self.t_init
                                                                < self.settling_time)
            status = self.hold.apply_batch(np.where(converging, RotorStatus.CONVERGING,
                                                    f.status))
            for name, values in zip(RotorEstimate._fields, (
                    status, q, omega, f.inflow_velocity, f.variance, f.advance_ratio,
                    f.torque_coefficient, f.slope, f.noise_variance, f.model_error,
                    f.correlation), strict=True):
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
