"""Batches of the same stamps from every rotor, fused at once.

A vehicle's motor drivers (or its simulator) sample every rotor at the same instants, so
in the usual case each fused rotor sends a batch with the same stamps. The fusion node
then fuses those rows together through the vectorised core (``WindPipeline
.fuse_aligned``, the arithmetic wind_replay runs) instead of pairing and fusing one
sample at a time. :class:`BatchGate` holds at most one batch per rotor until every rotor
has sent one:

* every fused rotor's batch has arrived, all with the same stamps: they are *aligned*,
  fused as rows (if the pipeline can take them so: see ``WindPipeline.can_fuse_aligned``);
* anything else (a rotor sends a second batch before the others sent theirs, stamps that
  differ, a pipeline with samples waiting for a partner, a per-sample message): the held
  batches are *flushed*, in the order they arrived, to the per-sample pairing
  (:mod:`pairing`), whose rules (gaps, STALE rotors, late samples, restarts) decide.

Both ways give the same estimates at the same stamps (to rounding: the vectorised and
the per-sample recursions); the gate only chooses the faster one. A held batch waits for
at most one batch period of another rotor: a rotor that stops publishing makes the
others' next batches flush, and the pairing's STALE rule takes over.
"""

from __future__ import annotations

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
    """Hold one batch per rotor until all rotors' batches have the same stamps."""

    def __init__(self, rotors: tuple[str, ...]):
        self.rotors = tuple(rotors)
        self._held: dict[str, HeldBatch] = {}  # in arrival order
        self.aligned = 0   # batches of all rotors fused as rows
        self.flushed = 0   # batches sent to the per-sample pairing

    def flush(self) -> list[HeldBatch]:
        """Everything held, in arrival order (for the per-sample pairing)."""
        out = list(self._held.values())
        self._held.clear()
        self.flushed += len(out)
        return out

    def add(self, batch: HeldBatch, idle: bool) -> Aligned | list[HeldBatch]:
        """Take ``batch``; ``idle``: the per-sample pairing has no sample waiting (only
        then may rows be fused at once). Returns the aligned batches when the set is
        complete, else the batches to give the per-sample pairing now (often none: the
        batch is held)."""
        stamps = batch.stamps
        if batch.rotor not in self.rotors:
            return self.flush() + [batch]
        ordered = len(stamps) > 0 and bool(np.all(stamps[1:] > stamps[:-1]))
        reference = next(iter(self._held.values())).stamps if self._held else None
        if not idle or not ordered or batch.rotor in self._held or (
                reference is not None and not np.array_equal(reference, stamps)):
            out = self.flush()
            self.flushed += 1
            return out + [batch]
        self._held[batch.rotor] = batch
        if len(self._held) < len(self.rotors):
            return []
        batches = tuple(self._held[r] for r in self.rotors)
        self._held.clear()
        self.aligned += len(batches)
        return Aligned(stamps, batches)
