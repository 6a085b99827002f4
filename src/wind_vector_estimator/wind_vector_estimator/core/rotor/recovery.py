"""A rotor's V_p counts as a measurement again only after it has stayed OK for a while.

Where C_Q is flat (below the knee) the inflow is SATURATED; noise in the counter-torque
estimate now and then pushes the inversion onto the steep part for a few samples, and
those samples are OK by the slope rule but biased (only the excursions that leave the
flat part are reported): on the APC 9x7.5E at J = 0.34 they came out 0.73 m/s high
with a reported sigma of 0.39 m/s, in runs of 1 to 9 samples. So after a sample that
is no measurement (SATURATED, OUT_OF_RANGE, REVERSE_FLOW) the next ``recovery``
samples keep that status, with their numbers, unless a sample is flagged again; a
rotor that is back on the steep part is OK after ``recovery`` samples. The default
is three correlation times of the V_p noise, 3 / (1 - rho) samples (rho: the AR(1)
coefficient of the observer's error, :meth:`ErrorStatistics.correlation`): a noise
excursion outlasts that rarely.
"""

from __future__ import annotations

import math

from wind_vector_estimator.core.status import RotorStatus

#: Statuses whose V_p is no measurement but a flag (the fusion leaves them out).
NO_MEASUREMENT = (int(RotorStatus.SATURATED), int(RotorStatus.OUT_OF_RANGE),
                  int(RotorStatus.REVERSE_FLOW))
_OK = int(RotorStatus.OK)


def default_recovery(correlation: float) -> int:
    """Three correlation times of AR(1) noise with coefficient ``correlation`` [samples]."""
    rho = min(max(correlation, 0.0), 0.999)
    return int(math.ceil(3.0 / (1.0 - rho)))


class RecoveryHold:
    """Holds the last no-measurement status over the ``recovery`` samples after it."""

    def __init__(self, recovery: int):
        self.recovery = int(recovery)
        self.reset()

    def reset(self) -> None:
        self.since = math.inf  # samples since the last flagged one
        self.flag = _OK

    def apply(self, status: int) -> int:
        """The status to report for the next sample."""
        if status in NO_MEASUREMENT:
            self.since, self.flag = 0, status
            return status
        self.since += 1
        if status == _OK and self.since <= self.recovery:
            return self.flag
        return status
