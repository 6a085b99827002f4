"""The input gate of a rotor's estimator: which samples correct the observer.

Samples are placed by their time stamp t [s], never by arrival time: with sample
period T, a sample k = round((t - t_last) / T) periods after the previous one is
preceded by k - 1 open-loop predictions (missing samples). A gap longer than
``max_gap`` starts a new run instead (an open-loop prediction over a long gap drifts,
and its correction would be fused as if valid). A sample at or before the previous
one is rejected, unless the stamps jumped back by more than ``restart_jump``: that is
a new run (e.g. a simulator restart). A sample with a non-finite or out-of-limit value
(or, for the electrical power input, an unknown bus voltage: 0 or NaN) is not
usable, and neither is one whose speed (or, in angle mode, angle increment per
time) differs from the observer's prediction by more than ``max_speed_jump`` (an
encoder glitch: the rotor cannot do that in one sample).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from wind_vector_estimator.core import validation as v

#: :meth:`InputLimits.periods`: the sample starts a new run (first sample, long gap,
#: or stamps jumped back by more than ``restart_jump``).
NEW_RUN = 0


@dataclass(frozen=True)
class InputLimits:
    """Plausibility limits of a motor sample.

    Attributes
    ----------
    max_current : float
        |I| above this is invalid input [A]; in (0, 1e4]. Default 100.
    max_speed : float
        |omega| above this is invalid input [rad/s]; in (0, 1e5]. Default 5000.
    max_gap : float
        A gap in the stamps longer than this, or no usable sample for this long,
        starts a new run of the observer [s]; in (0, 1e4]. Default 0.02.
    max_speed_jump : float
        A measured speed this far from the observer's prediction is invalid input
        [rad/s]; in (0, 1e5]. Default 100.
    restart_jump : float
        Stamps jumping back by more than this start a new run [s]; in (0, 1e4].
        Default 0.5.
    """

    max_current: float = 100.0
    max_speed: float = 5000.0
    max_gap: float = 0.02
    max_speed_jump: float = 100.0
    restart_jump: float = 0.5

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "max_current": (v.Interval(0.0, 1e4, low_open=True), "A"),
        "max_speed": (v.Interval(0.0, 1e5, low_open=True), "rad/s"),
        "max_gap": (v.Interval(0.0, 1e4, low_open=True), "s"),
        "max_speed_jump": (v.Interval(0.0, 1e5, low_open=True), "rad/s"),
        "restart_jump": (v.Interval(0.0, 1e4, low_open=True), "s"),
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)

    def usable(self, current: float, angular_velocity: float, angle: float,
               voltage: float = 1.0) -> bool:
        """Finite values within the limits, and a known (finite, > 0) voltage [V] (pass
        any positive value where the drive torque does not use it)."""
        return (math.isfinite(current) and math.isfinite(angular_velocity)
                and math.isfinite(angle) and abs(current) <= self.max_current
                and abs(angular_velocity) <= self.max_speed
                and voltage > 0.0 and math.isfinite(voltage))

    def periods(self, t: float, t_last: float | None, period: float) -> int | None:
        """Sample periods from the last sample to ``t``: :data:`NEW_RUN` (0) starts a new
        run, k >= 1 continues it, None rejects the sample (not after the last one)."""
        if not math.isfinite(t):
            return None
        if t_last is None:
            return NEW_RUN
        dt = t - t_last
        if dt < -self.restart_jump or dt > self.max_gap:
            return NEW_RUN
        steps = round(dt / period)
        return steps if steps >= 1 else None

    def jumped(self, measured_speed: float, predicted_speed: float) -> bool:
        """Is the measured speed implausibly far from the prediction? (a non-finite
        difference counts as a jump)"""
        return not abs(measured_speed - predicted_speed) <= self.max_speed_jump
