"""Wind and speed scenarios: schedules of time plus optional gusts.

A :class:`Schedule` is a value over time given by breakpoints (times [s], values)
held between breakpoints (``"step"``) or interpolated (``"linear"``, a ramp); before
the first breakpoint the first value holds, after the last the last. A scenario has
schedules for the airflow speed [m/s], its azimuth and elevation in the body frame
[rad] (the direction the air comes *from*: azimuth about body z from body x,
elevation towards body z), and each rotor's commanded speed [rpm], plus a gust
added to the speed:

* ``sinusoid``: amplitude [m/s] sin(2 pi f t + phase);
* ``dryden``: longitudinal Dryden turbulence of intensity sigma [m/s] and length scale
  L [m] at the mean speed V: white noise through H(s) = sigma sqrt(2 L / (pi V)) /
  (1 + (L / V) s), discretised exactly, seeded (reproducible).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.validation import ConfigError

INTERPOLATIONS = ("step", "linear")
GUSTS = ("none", "sinusoid", "dryden")


@dataclass(frozen=True)
class Schedule:
    """Piecewise-constant or piecewise-linear value over time."""

    times: tuple[float, ...]
    values: tuple[float, ...]
    interpolation: str = "step"
    name: str = "schedule"

    def __post_init__(self):
        times, values = tuple(self.times), tuple(self.values)
        if not times or len(times) != len(values):
            raise ConfigError(f"{self.name}.times ({len(times)}) and {self.name}.values "
                              f"({len(values)}) must be non-empty and of the same length")
        for i, (t, x) in enumerate(zip(times, values, strict=True)):
            v.finite(f"{self.name}.times[{i}]", t, "s")
            v.finite(f"{self.name}.values[{i}]", x)
        if any(b <= a for a, b in zip(times, times[1:], strict=False)):
            raise ConfigError(f"{self.name}.times = {list(times)}: must be strictly increasing")
        v.one_of(f"{self.name}.interpolation", self.interpolation, INTERPOLATIONS)
        object.__setattr__(self, "times", tuple(float(t) for t in times))
        object.__setattr__(self, "values", tuple(float(x) for x in values))

    def __call__(self, t: float) -> float:
        times, values = self.times, self.values
        k = bisect_right(times, t) - 1
        if k < 0:
            return values[0]
        if k >= len(times) - 1 or self.interpolation == "step":
            return values[k]
        frac = (t - times[k]) / (times[k + 1] - times[k])
        return values[k] + frac * (values[k + 1] - values[k])


@dataclass(frozen=True)
class Gust:
    """Gust added to the airflow speed (see module docstring)."""

    kind: str = "none"
    amplitude: float = 0.0      # sinusoid amplitude or Dryden sigma [m/s]
    frequency: float = 0.5      # sinusoid frequency [Hz]
    phase: float = 0.0          # sinusoid phase [rad]
    length_scale: float = 50.0  # Dryden L [m]
    seed: int = 0

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "amplitude": (v.Interval(0.0, 100.0), "m/s"),
        "frequency": (v.Interval(0.0, 500.0), "Hz"),
        "length_scale": (v.Interval(0.0, 1e5, low_open=True), "m"),
    }

    def __post_init__(self):
        v.one_of("wind.gust.type", self.kind, GUSTS)
        v.check_ranges(self, self.RANGES)


class GustProcess:
    """Realisation of a :class:`Gust`, sampled at a fixed period (stateful for Dryden)."""

    def __init__(self, gust: Gust, period: float):
        self.gust = gust
        self.period = period
        self.rng = np.random.default_rng(gust.seed)
        self.state = 0.0

    def sample(self, t: float, mean_speed: float) -> float:
        g = self.gust
        if g.kind == "sinusoid":
            return g.amplitude * math.sin(2.0 * math.pi * g.frequency * t + g.phase)
        if g.kind == "dryden" and g.amplitude > 0.0:
            V = max(mean_speed, 0.1)
            a = math.exp(-V * self.period / g.length_scale)
            # First-order Gauss-Markov with stationary standard deviation sigma.
            self.state = a * self.state + g.amplitude * math.sqrt(1.0 - a * a) * \
                float(self.rng.standard_normal())
            return self.state
        return 0.0


@dataclass(frozen=True)
class Scenario:
    """Everything that drives the test stand over time."""

    duration: float
    speed: Schedule
    azimuth: Schedule
    elevation: Schedule
    speed_command: tuple[Schedule, ...]  # per rotor [rpm]
    gust: Gust = Gust()

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "duration": (v.Interval(0.0, 1e6, low_open=True), "s"),
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)


def airflow_direction(azimuth: float, elevation: float) -> tuple[float, float, float]:
    """Unit vector the air comes from, body frame."""
    ce = math.cos(elevation)
    return (ce * math.cos(azimuth), ce * math.sin(azimuth), math.sin(elevation))
