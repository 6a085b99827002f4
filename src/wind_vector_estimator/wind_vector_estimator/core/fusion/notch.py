"""Band-stop filter that follows the rotors' rotation frequency (optional, on V).

In the wind tunnel the paper passed the speed estimate through a band-stop filter
at the propeller's rotation harmonic. This is a cascade of second-order notches,
one per rotor and per harmonic h (1 = rotation, 2 = blade passage of a two-blade
propeller), each centred at f0 = h n with n the rotor's estimated speed [rev/s]::

    H(z) = g (1 - 2 cos(w0) z^-1 + z^-2) / (1 - 2 r cos(w0) z^-1 + r^2 z^-2)

with w0 = 2 pi f0 T, pole radius r = exp(-pi B T) for a -3 dB width of about B Hz,
and g giving unit gain at DC. Coefficients follow n every sample (direct form I, so
changing them keeps the filter well behaved). A notch whose centre is below B or
above 0.45 / T passes its input through.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from wind_vector_estimator.core import validation as v


@dataclass(frozen=True)
class NotchConfig:
    """Attributes
    ----------
    sample_period : float
        T [s]; > 0.
    harmonics : tuple of float
        Multiples of the rotation frequency to remove [-]; each > 0. Default (1, 2).
    bandwidth : float
        B, -3 dB width of each notch [Hz]; in (0, 1000]. Default 4.
    """

    sample_period: float
    harmonics: tuple[float, ...] = (1.0, 2.0)
    bandwidth: float = 4.0

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "sample_period": (v.POSITIVE, "s"),
        "bandwidth": (v.Interval(0.0, 1e3, low_open=True), "Hz"),
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)
        if not self.harmonics:
            raise v.ConfigError("notch_harmonics = []: give at least one harmonic")
        for i, h in enumerate(self.harmonics):
            v.positive(f"notch_harmonics[{i}]", h)
        object.__setattr__(self, "harmonics", tuple(float(h) for h in self.harmonics))


class TrackingNotch:
    """Notch cascade for ``sources`` rotors, :meth:`step` per sample (its coefficients
    follow the rotation frequency every sample, so there is no vectorised twin)."""

    def __init__(self, config: NotchConfig, sources: int):
        self.config = config
        self.sections = sources * len(config.harmonics)
        self._r = math.exp(-math.pi * config.bandwidth * config.sample_period)
        self._f_max = 0.45 / config.sample_period
        self.reset()

    def reset(self) -> None:
        self._state = [[0.0, 0.0, 0.0, 0.0] for _ in range(self.sections)]  # x1 x2 y1 y2
        self._primed = False

    def step(self, x: float, rotation_frequencies) -> float:
        """Filter one sample; ``rotation_frequencies`` [rev/s], one per source rotor."""
        if not self._primed:  # start from rest at the first value (no start-up transient)
            self._state = [[x, x, x, x] for _ in range(self.sections)]
            self._primed = True
        r, T, B = self._r, self.config.sample_period, self.config.bandwidth
        k = 0
        for n in rotation_frequencies:
            for h in self.config.harmonics:
                f0 = h * n
                s = self._state[k]
                if B < f0 < self._f_max:
                    c = math.cos(2.0 * math.pi * f0 * T)
                    g = (1.0 - 2.0 * r * c + r * r) / (2.0 - 2.0 * c)
                    y = g * (x - 2.0 * c * s[0] + s[1]) + 2.0 * r * c * s[2] - r * r * s[3]
                else:
                    y = x
                s[1], s[0], s[3], s[2] = s[0], x, s[2], y
                x = y
                k += 1
        return x
