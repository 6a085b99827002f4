"""Which fused stamps are published with an output period (the fusion's ``output_period``).

Every stamp is fused; with a period P > 0 only the estimate of the first stamp at or
after each multiple of P is published (stamp time, so the choice does not depend on
scheduling, and replay and the nodes agree). Stamps that go back by more than P (a
restart) start the choice again. P = 0: every estimate.
"""

from __future__ import annotations

import numpy as np


class OutputPeriod:
    """The rule, one stamp at a time (the fusion node)."""

    def __init__(self, period_ns: int):
        self.period_ns = int(period_ns)
        self._next: int | None = None

    def due(self, ns: int) -> bool:
        """Whether the estimate of stamp ``ns`` [ns] is published."""
        period = self.period_ns
        if period <= 0:
            return True
        if self._next is not None and ns < self._next - period:
            self._next = None  # stamps went back (a restart): a new run
        if self._next is not None and ns < self._next:
            return False
        self._next = (ns // period + 1) * period
        return True


def published(stamps: np.ndarray, period_ns: int) -> np.ndarray:
    """:meth:`OutputPeriod.due` of increasing ``stamps`` [ns] at once: a boolean mask."""
    stamps = np.asarray(stamps, dtype=np.int64)
    if period_ns <= 0 or not len(stamps):
        return np.ones(len(stamps), dtype=bool)
    slot = stamps // int(period_ns)
    return np.concatenate(([True], slot[1:] != slot[:-1]))
