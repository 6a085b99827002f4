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

The paper's scenario (method.md Fig. 7): 5 m/s from t = 2 s, angle 10 deg, 15 deg
from t = 6 s, 2500 rpm.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass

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

    def __post_init__(self):
        v.one_of("wind.gust.type", self.kind, GUSTS)
        v.non_negative("wind.gust.amplitude", self.amplitude, "m/s")
        v.non_negative("wind.gust.frequency", self.frequency, "Hz")
        v.positive("wind.gust.length_scale", self.length_scale, "m")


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

    def __post_init__(self):
        v.in_range("duration", self.duration, 0.0, 1e6, "s", low_open=True)


def paper_scenario(n_rotors: int = 2) -> Scenario:
    """The paper's Fig. 7: 5 m/s from 2 s; 10 deg, then 15 deg from 6 s; 2500 rpm; 10 s."""
    return Scenario(
        10.0, Schedule((0.0, 2.0), (0.0, 5.0), name="wind.speed"),
        Schedule((0.0, 6.0), (math.radians(10.0), math.radians(15.0)), name="wind.angle"),
        Schedule((0.0,), (0.0,), name="wind.elevation"),
        tuple(Schedule((0.0,), (2500.0,), name="speed_command") for _ in range(n_rotors)))


def airflow_direction(azimuth: float, elevation: float) -> tuple[float, float, float]:
    """Unit vector the air comes from, body frame."""
    ce = math.cos(elevation)
    return (ce * math.cos(azimuth), ce * math.sin(azimuth), math.sin(elevation))
