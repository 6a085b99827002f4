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

from wind_vector_estimator.core.compiled.coefficients import kernel_array
from wind_vector_estimator.core.compiled.estimator import regular_run
from wind_vector_estimator.core.propeller.characteristic import (
    EDGE_TOLERANCE,
    INVERSE_MAX_ITERATIONS,
    INVERSE_TOLERANCE,
)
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
        # the compiled run's arguments that only the measurement decides (t_init, at
        # index 7 of the settings, is set at each call)
        obs, lim, p = self.observer, self.limits, self.inflow.cq.packed
        settings = np.array([lim.max_current, lim.max_speed, lim.max_gap, lim.max_speed_jump,
                             lim.restart_jump, self.period, self.settling_time, 0.0,
                             self.hold.recovery, 1.0 if self._angle else 0.0,
                             1.0 if self.needs_voltage else 0.0])
        self._run_args = (
            settings, obs.drive.constants, obs._coupling_arr, obs._hu_arr, obs._hy_arr,
            obs._W, obs._M_arr, self.inflow._constants, p.levels, p.cubic, p.cubic_off,
            p.smooth, p.smooth_off, p.guess, p.guess_off, p.measured, p.measured_off, p.own,
            p.pair, p.own_value, p.pair_value, p.smoothed, p.data_gap, INVERSE_MAX_ITERATIONS,
            INVERSE_TOLERANCE, EDGE_TOLERANCE, self.inflow.hints, np.empty(len(obs._hu_arr)))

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

        Runs of regular samples (one period after the last one, usable, no jump) go
        through the compiled path (:func:`..compiled.estimator.regular_run`: the
        per-sample arithmetic, in its order), every other sample through :meth:`process`;
        so a batch of any size, and any split of a log into batches, gives the numbers of
        :meth:`process` (to rounding: the inflow's array arithmetic, ~1e-15).
        """
        t = kernel_array(t)
        current = kernel_array(current)
        angular_velocity = kernel_array(angular_velocity)
        n = len(t)
        angle = np.full(n, np.nan) if angle is None else kernel_array(angle)
        voltage = np.full(n, np.nan) if voltage is None else kernel_array(voltage)
        values = np.empty((len(RotorEstimate._fields) - 1, n))
        status = np.empty(n, dtype=np.uint8)
        out = {"status": status} | dict(zip(RotorEstimate._fields[1:], values, strict=True))
        k = 0
        while k < n:
            if self.t_last is not None and self.observer.initialized:
                stop = self._regular_run(k, t, current, angular_velocity, angle, voltage,
                                         values, status)
                if stop > k:
                    k = stop
                    continue
            self._store(out, k, self.process(float(t[k]), float(current[k]),
                                             float(angular_velocity[k]), float(angle[k]),
                                             float(voltage[k])))
            k += 1
        return out

    def _regular_run(self, k, t, current, angular_velocity, angle, voltage, values,
                     status) -> int:
        """The compiled run from sample k (see :meth:`process_batch`); its end index."""
        obs, hold = self.observer, self.hold
        state = np.array([self.t_last, self.t_good, obs.last_angle, obs.last_input,
                          hold.since, hold.flag], dtype=float)
        s = np.array(obs.s, dtype=float)
        self._run_args[0][7] = self.t_init
        stop = regular_run(k, t, current, angular_velocity, angle, voltage, state, s, values,
                           status, *self._run_args)
        if stop == k:
            return k
        self.t_last, self.t_good = float(state[0]), float(state[1])
        obs.s = s.tolist()
        obs.last_angle, obs.last_input = float(state[2]), float(state[3])
        hold.since = int(state[4]) if math.isfinite(state[4]) else math.inf
        hold.flag = int(state[5])
        self.last = RotorEstimate(int(status[stop - 1]), *values[:, stop - 1].tolist())
        return stop

    @staticmethod
    def _store(out: dict[str, np.ndarray], k: int, est: RotorEstimate) -> None:
        for name, value in zip(RotorEstimate._fields, est, strict=True):
            out[name][k] = value
