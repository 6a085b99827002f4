"""Validation of configuration values at the boundary, with messages that name them.

An :class:`Interval` is the one definition of a value's allowed range: the core's
config dataclasses check their fields against their ``RANGES`` and the parameter
schema (``config.schema``) uses the very same objects, so a value the documentation
allows is never refused later by the core, and the reverse.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass


class ConfigError(ValueError):
    """An invalid configuration value; the message names it and what is allowed."""


@dataclass(frozen=True)
class Interval:
    """A range of real numbers: ``[low, high]``, either end open or unbounded (None)."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    def __contains__(self, value: float) -> bool:
        if self.low is not None and (value <= self.low if self.low_open else value < self.low):
            return False
        return self.high is None or (value < self.high if self.high_open else value <= self.high)

    def __str__(self) -> str:
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        left = "(" if self.low_open or self.low is None else "["
        right = ")" if self.high_open or self.high is None else "]"
        return f"{left}{lo}, {hi}{right}"

    def check(self, name: str, value, unit: str = "") -> float:
        """``value`` as a finite float inside the interval, else ConfigError naming it."""
        v = finite(name, value, unit)
        if v not in self:
            raise ConfigError(f"{name} = {v:g}: allowed range {self}{_unit(unit)}")
        return v


#: Frequently used ranges.
POSITIVE = Interval(0.0, None, low_open=True)
NON_NEGATIVE = Interval(0.0, None)
OPEN_UNIT = Interval(0.0, 1.0, low_open=True, high_open=True)


def check_ranges(obj, ranges: Mapping[str, tuple[Interval, str]]) -> None:
    """Check the fields of a config dataclass against ``{field: (interval, unit)}``."""
    for name, (interval, unit) in ranges.items():
        interval.check(name, getattr(obj, name), unit)


def finite(name: str, value, unit: str = "") -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} = {value!r}: must be a number{_unit(unit)}") from None
    if not math.isfinite(v):
        raise ConfigError(f"{name} = {value!r}: must be finite{_unit(unit)}")
    return v


def in_range(name: str, value, low: float | None = None, high: float | None = None,
             unit: str = "", low_open: bool = False, high_open: bool = False) -> float:
    """``value`` as float, checked against [low, high] (or open ends)."""
    return Interval(low, high, low_open, high_open).check(name, value, unit)


def positive(name: str, value, unit: str = "") -> float:
    return POSITIVE.check(name, value, unit)


def non_negative(name: str, value, unit: str = "") -> float:
    return NON_NEGATIVE.check(name, value, unit)


def one_of(name: str, value, allowed: Sequence[str]) -> str:
    if value not in allowed:
        raise ConfigError(f"{name} = {value!r}: must be one of {', '.join(map(repr, allowed))}")
    return value


def vector(name: str, value, length: int, unit: str = "") -> tuple[float, ...]:
    try:
        items = list(value)
    except TypeError:
        raise ConfigError(f"{name} = {value!r}: must be a list of {length} numbers") from None
    if len(items) != length:
        raise ConfigError(f"{name} = {items!r}: must have {length} elements, has {len(items)}")
    return tuple(finite(f"{name}[{i}]", v, unit) for i, v in enumerate(items))


def unit_vector(name: str, value) -> tuple[float, float, float]:
    """A non-zero 3-vector, normalised (e.g. a rotor axis)."""
    x, y, z = vector(name, value, 3)
    norm = math.sqrt(x * x + y * y + z * z)
    if norm < 1e-9:
        raise ConfigError(f"{name} = {[x, y, z]}: must be a non-zero vector")
    return x / norm, y / norm, z / norm


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit else ""
