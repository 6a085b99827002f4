"""Pacing of sample publication against the wall clock (simulator and log player).

Sample k, with sample time t_k, is due ``(t_k - t_0) / rate`` seconds after the start;
a late publisher publishes everything due (in order, at most ``max_burst`` at a time),
so samples are never dropped or reordered, only delayed.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Sequence


class Pacer:
    """How many samples are due, for regular (``period``) or logged (``times``) samples."""

    def __init__(self, rate: float, period: float | None = None,
                 times: Sequence[float] | None = None, max_burst: int = 200):
        if (period is None) == (times is None):
            raise ValueError("give either period or times")
        if not rate > 0.0:
            raise ValueError("rate must be > 0")
        self.rate = rate
        self.period = period
        self.offsets = None if times is None else [t - times[0] for t in times]
        self.max_burst = max_burst

    def due(self, elapsed: float, published: int, total: int) -> int:
        """Samples to publish now, ``elapsed`` wall seconds after the start."""
        sim = elapsed * self.rate
        if self.offsets is not None:
            ready = bisect_right(self.offsets, sim)
        else:
            ready = int(sim // self.period) + 1
        return min(max(0, min(ready, total) - published), self.max_burst)
