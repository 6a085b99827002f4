"""Sensor models of a motor driver: incremental encoder and current measurement."""

from __future__ import annotations

import math

import numpy as np


class IncrementalEncoder:
    """Quadrature encoder with ``counts_per_revolution`` (e.g. 1024 lines x 4 = 4096).

    The count is floor(theta / q), q = 2 pi / counts; the driver reports the
    accumulated angle counts * q [rad] and the speed as the count difference over one
    sample period, (counts[k] - counts[k-1]) q / T [rad/s] (quantised in steps of q/T).
    """

    def __init__(self, counts_per_revolution: int, period: float):
        if counts_per_revolution < 1:
            raise ValueError("counts_per_revolution must be >= 1")
        self.resolution = 2.0 * math.pi / counts_per_revolution
        self.period = period
        self.count: int | None = None

    def read(self, angle: float) -> tuple[float, float]:
        """(angle [rad], angular velocity [rad/s]) as the driver reports them."""
        count = math.floor(angle / self.resolution)
        previous = count if self.count is None else self.count
        self.count = count
        return count * self.resolution, (count - previous) * self.resolution / self.period


class CurrentSensor:
    """Current measurement with white Gaussian noise of standard deviation ``noise_std`` [A]."""

    def __init__(self, noise_std: float, rng: np.random.Generator):
        self.noise_std = noise_std
        self.rng = rng

    def read(self, current: float) -> float:
        if self.noise_std == 0.0:
            return current
        return current + float(self.rng.normal(0.0, self.noise_std))
