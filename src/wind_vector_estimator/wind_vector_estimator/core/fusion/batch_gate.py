"""Batches of the same stamps from every rotor, fused at once.

A vehicle's motor drivers (or its simulator) sample every rotor at the same instants, so
in the usual case each fused rotor sends batches with the same stamps. The fusion node
then fuses those rows together through the vectorised core (``WindPipeline
.fuse_aligned``, the arithmetic wind_replay runs) instead of pairing and fusing one
sample at a time. :class:`BatchGate` queues each rotor's batches, in arrival order:

* when every fused rotor's oldest queued batch has the same stamps, those batches are
  *aligned*: fused as rows (if the pipeline can take them so: see
  ``WindPipeline.can_fuse_aligned``), and the next ones are tried;
* anything else flushes every queued batch, in arrival order, to the per-sample pairing
  (:mod:`pairing`), whose rules (gaps, STALE rotors, full buffers, late samples,
  restarts) decide: oldest batches with different stamps (a lost batch, or drivers
  that batch differently), a pipeline with samples waiting for a partner, a batch whose
  stamps do not increase, a rotor that has queued more than ``max_pending`` samples, or
  a rotor with nothing queued whose newest stamp lags the newest queued one by more than
  ``stale_timeout`` and that has been silent for as long (arrival time): the pairing's
  own limits, so that a rotor that stops is reported STALE when the pairing would.

Both ways give the same estimates at the same stamps (to rounding: the vectorised and
the per-sample recursions); the gate only chooses the faster one.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class HeldBatch:
    """One rotor's batch: stamps [ns] (int64, increasing), its payload, arrival [s]."""

    rotor: str
    stamps: np.ndarray
    item: Any
    now: float


@dataclass(frozen=True)
class Aligned:
    """Every fused rotor's batch at the same ``stamps``: the batches in rotor order."""

    stamps: np.ndarray
    batches: tuple[HeldBatch, ...]


class BatchGate:
    """Queue each rotor's batches until every rotor's oldest one has the same stamps.

    ``stale_timeout`` [s] and ``max_pending`` [samples] are the pairing's (the same
    parameters)."""

    def __init__(self, rotors: tuple[str, ...], stale_timeout: float = 1.0,
                 max_pending: int = 2000):
        self.rotors = tuple(rotors)
        self.stale_timeout = stale_timeout
        self.max_pending = max_pending
        self._queues: dict[str, deque[HeldBatch]] = {r: deque() for r in self.rotors}
        self._queued = dict.fromkeys(self.rotors, 0)   # samples queued per rotor
        self._order: list[HeldBatch] = []        # every queued batch, in arrival order
        # per rotor, (arrival [s], newest stamp [ns]) of its last batch; and of the first
        self._seen: dict[str, tuple[float, int]] = {}
        self._first: tuple[float, int] | None = None
        self.aligned = 0   # batches fused as rows
        self.flushed = 0   # batches sent to the per-sample pairing

    def flush(self) -> list[HeldBatch]:
        """Everything queued, in arrival order (for the per-sample pairing)."""
        if not self._order:  # the usual case of per-sample input: nothing to do
            return []
        out = self._order
        self._order = []
        for q in self._queues.values():
            q.clear()
        self._queued = dict.fromkeys(self.rotors, 0)
        self.flushed += len(out)
        return out

    def add(self, batch: HeldBatch, idle: bool) -> tuple[list[Aligned], list[HeldBatch]]:
        """Take ``batch``; ``idle``: the per-sample pairing has no sample waiting (only
        then may rows be fused at once). Returns (the aligned sets now complete, oldest
        first; then the batches to give the per-sample pairing, in arrival order). The
        caller fuses each aligned set only while ``WindPipeline.can_fuse_aligned``, and
        pairs the rest of them per sample before the flushed batches."""
        stamps = batch.stamps
        ordered = len(stamps) > 0 and bool(np.all(stamps[1:] > stamps[:-1]))
        if self._first is None and ordered:
            self._first = (batch.now, int(stamps[0]))
        if ordered:
            self._seen[batch.rotor] = (batch.now, int(stamps[-1]))
        if batch.rotor not in self._queues or not idle or not ordered:
            return [], self._flush_with(batch)
        self._queues[batch.rotor].append(batch)
        self._queued[batch.rotor] += len(stamps)
        self._order.append(batch)
        aligned = []
        while all(self._queues.values()):
            heads = [self._queues[r][0] for r in self.rotors]
            if not all(np.array_equal(heads[0].stamps, h.stamps) for h in heads[1:]):
                return aligned, self.flush()
            for r in self.rotors:
                self._queues[r].popleft()
                self._queued[r] -= len(heads[0].stamps)
            self._order = [b for b in self._order if all(b is not h for h in heads)]
            self.aligned += len(heads)
            aligned.append(Aligned(heads[0].stamps, tuple(heads)))
        if self._overdue(batch.now, int(stamps[-1])):
            return aligned, self.flush()
        return aligned, []

    def _flush_with(self, batch: HeldBatch) -> list[HeldBatch]:
        out = self.flush() + [batch]
        self.flushed += 1
        return out

    def _overdue(self, now: float, newest: int) -> bool:
        """Has a rotor queued more than max_pending samples, or is one with nothing
        queued stale as the pairing has it (its newest stamp behind ``newest`` by more
        than stale_timeout, and silent for as long)?"""
        timeout_ns = self.stale_timeout * 1e9
        for r, queued in self._queued.items():
            if queued > self.max_pending:
                return True
            if not queued:
                arrived, stamp = self._seen.get(r, self._first)
                if now - arrived > self.stale_timeout and newest - stamp > timeout_ns:
                    return True
        return False
