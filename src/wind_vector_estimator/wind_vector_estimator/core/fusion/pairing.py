"""Pair the rotors' samples by stamp (exact match), in stamp order, never by arrival.

The fusion node feeds every rotor estimate to :meth:`SamplePairer.add` and gets
back, in stamp order, what to publish: one event per stamp that any rotor sent, never
a stamp silently dropped (unless it comes at or before a stamp already emitted):

* ``Paired(stamp, items)``: every rotor has a sample with this stamp;
* ``Missing(stamp, rotors, reason)``: the stamp cannot be fused, ``rotors`` lack it;
  the node publishes a STALE estimate (the last numbers, held) at ``stamp``:

  - ``"gap"``: a later stamp was paired, so these rotors' samples at ``stamp`` will
    not come (each rotor's samples arrive in stamp order): a lost sample or a gap;
  - ``"stale"``: these rotors are stale: their newest sample lags the newest stamp by
    more than ``stale_timeout`` *and* nothing arrived from them for ``stale_timeout`` of
    arrival time (a rotor that stopped publishing, not one that is merely late because
    its process is busy). Every stamp the live rotors have buffered up to their newest
    is emitted then. A rotor that never published counts from the first sample of any
    rotor;
  - ``"full"``: a rotor's buffer is full (``max_pending`` samples ahead of a partner
    that lags but still publishes): its oldest stamp is emitted.

Samples fused into no estimate (their partner never came) are counted per rotor in
``unpaired``; samples at or before the last emitted stamp are dropped and counted in
``late``. Stamps are integer nanoseconds so that equal stamps match exactly; arrival
times are float seconds of any monotonic clock (the node passes its steady clock).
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
    reason: str = "stale"  # "gap", "stale" or "full" (see the module docstring)


@dataclass
class SamplePairer:
    """Exact-stamp pairing of N rotors' samples with bounded buffers."""

    rotors: tuple[str, ...]
    stale_timeout_ns: int
    max_pending: int = 1000
    pending: dict[str, OrderedDict] = field(init=False)
    newest: dict[str, int | None] = field(init=False)
    arrived: dict[str, float | None] = field(init=False)
    unpaired: dict[str, int] = field(init=False)
    late: dict[str, int] = field(init=False)
    paired: int = field(default=0, init=False)
    last_emitted: int | None = field(default=None, init=False)

    def __post_init__(self):
        self.pending = {r: OrderedDict() for r in self.rotors}
        self.newest = {r: None for r in self.rotors}
        self.arrived = {r: None for r in self.rotors}
        self.first_stamp: int | None = None
        self.first_arrival: float | None = None
        self.unpaired = {r: 0 for r in self.rotors}
        self.late = {r: 0 for r in self.rotors}

    def reset(self) -> None:
        """Forget everything buffered (e.g. the clock jumped back: a new run)."""
        for r in self.rotors:
            self.pending[r].clear()
            self.newest[r] = None
            self.arrived[r] = None
        self.first_stamp = self.first_arrival = None
        self.last_emitted = None

    def stale_rotors(self, now: float) -> tuple[str, ...]:
        """Rotors behind by more than the timeout in stamps and silent for it (at ``now``)."""
        if self.first_stamp is None:
            return ()
        stamps = [self.first_stamp if s is None else s for s in self.newest.values()]
        top = max(stamps)
        if top - min(stamps) <= self.stale_timeout_ns:  # nobody behind: the usual case
            return ()
        timeout_s = self.stale_timeout_ns * 1e-9
        stale = []
        for r in self.rotors:
            newest = self.newest[r] if self.newest[r] is not None else self.first_stamp
            arrived = self.arrived[r] if self.arrived[r] is not None else self.first_arrival
            if top - newest > self.stale_timeout_ns and now - arrived > timeout_s:
                stale.append(r)
        return tuple(stale)

    def add(self, rotor: str, stamp: int, item: Any, now: float) -> list[Paired | Missing]:
        """Buffer one sample stamped ``stamp`` [ns] that arrived at ``now`` [s]."""
        self.arrived[rotor] = now
        if self.first_stamp is None:
            self.first_stamp, self.first_arrival = stamp, now
        if self.last_emitted is not None and stamp <= self.last_emitted:
            self.late[rotor] += 1
            return []
        queue = self.pending[rotor]
        if stamp in queue:  # duplicate stamp from the same rotor: keep the first
            self.late[rotor] += 1
            return []
        out_of_order = bool(queue) and stamp < next(reversed(queue))
        queue[stamp] = item
        if out_of_order:  # keep the buffer in stamp order: a full buffer emits its oldest
            queue = self.pending[rotor] = OrderedDict(sorted(queue.items()))
        if self.newest[rotor] is None or stamp > self.newest[rotor]:
            self.newest[rotor] = stamp
        events: list[Paired | Missing] = []
        while len(queue) > self.max_pending:
            oldest = next(iter(queue))
            events += self._missing_until(oldest, "gap")
            events += self._missing_until(oldest + 1, "full")
        return events + self._emit(rotor, stamp, now)

    def _emit(self, rotor: str, stamp: int, now: float) -> list[Paired | Missing]:
        events: list[Paired | Missing] = []
        # Only the new sample's stamp can have become complete.
        if all(stamp in self.pending[r] for r in self.rotors):
            events += self._missing_until(stamp, "gap")  # their partners will not come
            events.append(self._paired(stamp))
        stale = self.stale_rotors(now)
        if stale and stamp == self.newest[rotor] and rotor not in stale:
            # Every stamp buffered up to this one goes out now (the stale rotors' samples
            # will come too late, if at all): paired where complete, else missing.
            for s in self._buffered_until(stamp + 1):
                complete = all(s in self.pending[r] for r in self.rotors)
                events.append(self._paired(s) if complete else self._missing(s, "stale", stale))
            self.last_emitted = stamp  # output stays in stamp order: older ones are late now
        return events

    def _buffered_until(self, stamp: int) -> list[int]:
        """The buffered stamps before ``stamp`` (each queue is in stamp order), sorted."""
        older = set()
        for queue in self.pending.values():
            for s in queue:
                if s >= stamp:
                    break
                older.add(s)
        return sorted(older)

    def _paired(self, stamp: int) -> Paired:
        """Take the complete ``stamp`` out of the buffers as a Paired event."""
        self.paired += 1
        self.last_emitted = stamp
        return Paired(stamp, tuple(self.pending[r].pop(stamp) for r in self.rotors))

    def _missing(self, stamp: int, reason: str, rotors: tuple[str, ...] | None = None
                 ) -> Missing:
        """Take ``stamp`` out of the buffers (its samples unpaired) as a Missing event."""
        lacking = tuple(r for r in self.rotors if stamp not in self.pending[r])
        for r in self.rotors:
            if self.pending[r].pop(stamp, None) is not None:
                self.unpaired[r] += 1
        self.last_emitted = stamp
        return Missing(stamp, lacking if rotors is None else rotors, reason)

    def _missing_until(self, stamp: int, reason: str) -> list[Missing]:
        """Every buffered stamp before ``stamp``, in order, as Missing events."""
        return [self._missing(s, reason) for s in self._buffered_until(stamp)]
