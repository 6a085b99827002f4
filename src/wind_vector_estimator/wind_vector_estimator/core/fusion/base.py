"""What every fusion method shares: the wind sample it produces, and the rule for which
rotor estimates count as data.

A fusion method takes the estimates of its rotors at one stamp and returns one
:class:`WindSample`; per sample (``update``, the nodes) and over arrays
(``update_batch``, wind_replay), with the same numbers. It is reset when the stamps
start a new run, and :meth:`held` reports the last numbers with a status and
unobserved variances when no estimate can be made (a rotor missing).
"""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np

from wind_vector_estimator.core.status import UNOBSERVED_VARIANCE, WindStatus

#: Row-major 3x3 covariance of a quantity nobody observes [m^2/s^2].
UNOBSERVED_COVARIANCE = tuple((UNOBSERVED_VARIANCE * np.eye(3)).ravel().tolist())


class WindSample(NamedTuple):
    """One fused estimate (the fields of wind_msgs/WindEstimate)."""

    status: int
    speed: float                       # V [m/s]
    angle: float                       # alpha [rad]
    velocity: tuple[float, float, float]  # air velocity, body frame [m/s]
    velocity_covariance: tuple[float, ...]  # row-major 3x3 [m^2/s^2]
    speed_variance: float              # [m^2/s^2]
    angle_variance: float              # [rad^2]


#: Before the first estimate: nothing known.
EMPTY_SAMPLE = WindSample(int(WindStatus.INVALID), 0.0, 0.0, (0.0, 0.0, 0.0),
                          UNOBSERVED_COVARIANCE, UNOBSERVED_VARIANCE, UNOBSERVED_VARIANCE)


def held(last: WindSample, status: WindStatus) -> WindSample:
    """The last numbers with ``status`` and unobserved variances (not fresh)."""
    return last._replace(status=int(status), speed_variance=UNOBSERVED_VARIANCE,
                         angle_variance=UNOBSERVED_VARIANCE,
                         velocity_covariance=UNOBSERVED_COVARIANCE)


def hold_batch(out: dict[str, np.ndarray], mask: np.ndarray, status: np.ndarray,
               last: WindSample) -> None:
    """:func:`held` over arrays: where ``mask``, the numbers of the latest sample not in
    ``mask`` (``last`` before the first one), with ``status`` and unobserved variances."""
    n = len(mask)
    idx = np.maximum.accumulate(np.where(~mask, np.arange(n), -1)) if n else np.zeros(0, int)
    before = idx < 0
    src = np.maximum(idx, 0)
    for name in ("speed", "angle", "velocity"):
        values = out[name][src]
        if before.any():
            values[before] = getattr(last, name)
        out[name][mask] = values[mask]
    out["status"][mask] = status[mask]
    out["speed_variance"][mask] = UNOBSERVED_VARIANCE
    out["angle_variance"][mask] = UNOBSERVED_VARIANCE
    out["velocity_covariance"][mask] = UNOBSERVED_COVARIANCE


class FusionMethod(Protocol):
    """The interface of a fusion method (see the module docstring)."""

    last: WindSample

    def reset(self) -> None: ...

    def update(self, inflow, variance, status) -> WindSample: ...

    def update_batch(self, inflow, variance, status) -> dict[str, np.ndarray]: ...

    def velocity(self, speed: float, angle: float) -> tuple[float, float, float]: ...

    def velocity_batch(self, speed: np.ndarray, angle: np.ndarray) -> np.ndarray: ...
