"""Pair the rotors' samples by stamp (exact match), in stamp order, never by arrival.

The fusion node feeds every rotor estimate to :meth:`SamplePairer.add` and gets
back, in stamp order, what to publish:

* ``Paired(stamp, items)``: every rotor has a sample with this stamp;
* ``Missing(stamp, rotors)``: the newest stamp is ``stale_timeout`` ahead of these
  rotors' newest samples (a rotor stopped publishing or its samples were lost): the
  node publishes a STALE estimate at ``stamp`` instead of staying silent.

Samples that can no longer be paired (their partner never came and a later stamp
was paired or went stale) are dropped and counted per rotor in ``unpaired``;
samples at or before the last emitted stamp are dropped and counted in ``late``.
Stamps are integer nanoseconds so that equal stamps match exactly.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Paired:
    stamp: int
    items: tuple[Any, ...]


@dataclass(frozen=True)
class Missing:
    stamp: int
    rotors: tuple[str, ...]


@dataclass
class SamplePairer:
    """Exact-stamp pairing of N rotors' samples with bounded buffers."""

    rotors: tuple[str, ...]
    stale_timeout_ns: int
    max_pending: int = 1000
    pending: dict[str, OrderedDict] = field(init=False)
    newest: dict[str, int | None] = field(init=False)
    unpaired: dict[str, int] = field(init=False)
    late: dict[str, int] = field(init=False)
    paired: int = field(default=0, init=False)
    last_emitted: int | None = field(default=None, init=False)

    def __post_init__(self):
        self.pending = {r: OrderedDict() for r in self.rotors}
        self.newest = {r: None for r in self.rotors}
        self.unpaired = {r: 0 for r in self.rotors}
        self.late = {r: 0 for r in self.rotors}

    def reset(self) -> None:
        """Forget everything buffered (e.g. the clock jumped back: a new run)."""
        for r in self.rotors:
            self.pending[r].clear()
            self.newest[r] = None
        self.last_emitted = None

    def stale_rotors(self) -> tuple[str, ...]:
        known = [s for s in self.newest.values() if s is not None]
        if not known:
            return ()
        top = max(known)
        return tuple(r for r in self.rotors if self.newest[r] is None
                     or top - self.newest[r] > self.stale_timeout_ns)

    def add(self, rotor: str, stamp: int, item: Any) -> list[Paired | Missing]:
        if self.last_emitted is not None and stamp <= self.last_emitted:
            self.late[rotor] += 1
            return []
        queue = self.pending[rotor]
        if stamp in queue:  # duplicate stamp from the same rotor: keep the first
            self.late[rotor] += 1
            return []
        queue[stamp] = item
        if len(queue) > 1 and next(reversed(queue)) != stamp:  # arrived out of order
            self.pending[rotor] = OrderedDict(sorted(queue.items()))
            queue = self.pending[rotor]
        if self.newest[rotor] is None or stamp > self.newest[rotor]:
            self.newest[rotor] = stamp
        while len(queue) > self.max_pending:
            queue.popitem(last=False)
            self.unpaired[rotor] += 1
        return self._emit(rotor, stamp)

    def _emit(self, rotor: str, stamp: int) -> list[Paired | Missing]:
        events: list[Paired | Missing] = []
        # Stamps present for every rotor, oldest first.
        common = set(self.pending[self.rotors[0]])
        for r in self.rotors[1:]:
            common &= self.pending[r].keys()
        for s in sorted(common):
            self._drop_before(s)
            events.append(Paired(s, tuple(self.pending[r].pop(s) for r in self.rotors)))
            self.paired += 1
            self.last_emitted = s
        stale = self.stale_rotors()
        if stale and stamp == self.newest[rotor] and rotor not in stale:
            # The live rotors' samples older than the timeout will never be paired.
            self._drop_before(stamp - self.stale_timeout_ns)
            events.append(Missing(stamp, stale))
            self.last_emitted = stamp  # output stays in stamp order: older ones are late now
        return events

    def _drop_before(self, stamp: int) -> None:
        for r in self.rotors:
            queue = self.pending[r]
            while queue and next(iter(queue)) < stamp:
                queue.popitem(last=False)
                self.unpaired[r] += 1
