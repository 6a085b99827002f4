"""Rotor inertia J_w from the speed steps of a calibration log (method eq. 1).

Around a speed step the torque balance J_w d(omega)/dt = u - Q_load holds with the
drive torque u known from the motor's samples (:mod:`wind_vector_estimator.core.rotor.
drive`) and the load Q_load (aerodynamics and friction) unknown. Over a short window
the load is close to a line in the speed, Q_load ~ a + b omega, so::

    u(t) = a + b omega(t) + J_w d(omega)/dt

and, integrated from the window's start (no differentiated speed)::

    sum_k u_k T = a (t - t_0) + b sum_k omega_k T + J_w (omega - omega_0) + c_0

is linear in (a, b, J_w, c_0): least squares per step. The load line is fitted per
window, so neither friction nor a C_Q error enters; its straightness is the method's
error (a load growing as omega^2 over a 15 % speed step biases J_w ~4 % low; a
quadratic load term instead is collinear with the line and unstable). The speed
regressor is the measured speed low-passed without phase at ``SPEED_FILTER`` Hz: the raw
telemetry jitter would be an error in a regressor, which biases J_w low. The window is
``BEFORE`` before the step to ``AFTER`` after it. A step is used when both steady
segments beside it are (see :mod:`segments`: the drive does real work on both sides),
at the same label, and the speed rises (a spin-up: the drive torque is reported; a
spin-down may be braked by the ESC, unreported), the segments at most
``MAX_SEPARATION`` apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wind_vector_estimator.core.calibration.segments import Segment, lowpass

#: Zero-phase low-pass of the speed and the voltage of the regression [Hz].
SPEED_FILTER = 20.0
#: The window starts this long before the step's first sample [s].
BEFORE = 0.25
#: ... and ends this long after the step's last sample [s].
AFTER = 0.9
#: Fewer steps than this: no estimate.
MIN_STEPS = 3
#: Two segments further apart than this are not beside one step [s].
MAX_SEPARATION = 3.0


@dataclass(frozen=True)
class StepInertia:
    """J_w [kg m^2] from one step, with its window and speeds [rad/s]."""

    time: float
    speed_before: float
    speed_after: float
    inertia: float


@dataclass(frozen=True)
class InertiaEstimate:
    """The median over the steps and their spread (``None`` if too few steps)."""

    steps: tuple[StepInertia, ...]
    inertia: float | None
    spread: float | None  # 1.4826 x the median absolute deviation [kg m^2]


def step_inertia(t, drive_torque, angular_velocity, in_step, segments: list[Segment],
                 period: float) -> InertiaEstimate:
    """J_w from every usable step between two used segments of one label.

    Parameters
    ----------
    t, drive_torque, angular_velocity : arrays
        Stamps [s], drive torque u [N m] (from the low-passed speed and voltage),
        measured speed [rad/s].
    in_step : bool array
        The speed-step mask of :func:`segments.find_segments`.
    segments : list of Segment
    period : float
        T [s].
    """
    t = np.asarray(t, dtype=float)
    u = np.asarray(drive_torque, dtype=float)
    w_f = lowpass(angular_velocity, period, SPEED_FILTER)
    before, after = int(round(BEFORE / period)), int(round(AFTER / period))
    steps = []
    for a, b in zip(segments[:-1], segments[1:], strict=True):
        same_label = abs(a.airspeed - b.airspeed) <= 1e-6 * max(abs(a.airspeed), 1.0)
        if not (a.used and b.used and same_label and b.angular_velocity > a.angular_velocity
                and b.time[0] - a.time[1] <= MAX_SEPARATION):
            continue
        between = np.flatnonzero(in_step[a.stop:b.start]) + a.stop
        if len(between) == 0:
            continue
        s, e = int(between[0]) - before, int(between[-1]) + after
        if s < a.start or e > b.stop:
            continue
        window = slice(s, e)
        tt = t[window] - t[s]
        wf = w_f[window]
        uu = u[window]
        if not (np.all(np.isfinite(uu)) and np.all(np.isfinite(wf))
                and np.allclose(np.diff(tt), period, rtol=0.01)):
            continue
        Y = np.cumsum(uu) * period
        X = np.column_stack([tt, np.cumsum(wf) * period, wf - wf[0], np.ones_like(tt)])
        coef = np.linalg.lstsq(X, Y, rcond=None)[0]
        steps.append(StepInertia(float(t[int(between[0])]), a.angular_velocity,
                                 b.angular_velocity, float(coef[2])))
    values = np.array([s.inertia for s in steps])
    median = float(np.median(values)) if len(values) else 0.0
    if len(values) < MIN_STEPS or not median > 0.0:
        return InertiaEstimate(tuple(steps), None, None)
    return InertiaEstimate(tuple(steps), median,
                           float(1.4826 * np.median(np.abs(values - median))))
