"""Validation of configuration values at the boundary, with messages that name them."""

from __future__ import annotations

import math
from collections.abc import Sequence


class ConfigError(ValueError):
    """An invalid configuration value; the message names it and what is allowed."""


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
    v = finite(name, value, unit)
    bad_low = low is not None and (v <= low if low_open else v < low)
    bad_high = high is not None and (v >= high if high_open else v > high)
    if bad_low or bad_high:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        interval = f"{'(' if low_open or low is None else '['}{lo}, {hi}" \
                   f"{')' if high_open or high is None else ']'}"
        raise ConfigError(f"{name} = {v:g}: allowed range {interval}{_unit(unit)}")
    return v


def positive(name: str, value, unit: str = "") -> float:
    return in_range(name, value, 0.0, None, unit, low_open=True)


def non_negative(name: str, value, unit: str = "") -> float:
    return in_range(name, value, 0.0, None, unit)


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


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit else ""
