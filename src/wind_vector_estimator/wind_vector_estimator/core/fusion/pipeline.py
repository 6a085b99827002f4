"""The fusion pipeline: rotor estimates in, wind samples out, in stamp order.

Pairs the fused rotors' estimates by stamp (:mod:`pairing`), restarts when the stamps
jump back by more than ``restart_jump`` (a new run, e.g. a simulator restart), reports
a silent rotor as STALE, runs the fusion method and the optional speed notch. The
fusion node calls :meth:`WindPipeline.on_estimate` per rotor estimate, or
:meth:`WindPipeline.fuse_aligned` on every rotor's batch of the same stamps
(:mod:`batch_gate`); wind_replay calls :meth:`WindPipeline.run_batch` on a log's aligned
rows. All are the same rules and give the same numbers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from wind_vector_estimator.core import validation as v
from wind_vector_estimator.core.fusion.base import (
    WindSample,
    checked,
    checked_batch,
    checked_batches,
    hold_batch,
)
from wind_vector_estimator.core.fusion.batch_gate import Aligned, BatchGate, HeldBatch
from wind_vector_estimator.core.fusion.notch import NotchConfig, TrackingNotch
from wind_vector_estimator.core.fusion.pairing import Missing, Paired, SamplePairer
from wind_vector_estimator.core.fusion.paper_rls import PaperRlsConfig, PaperRlsFusion
from wind_vector_estimator.core.fusion.vector import VectorConfig, VectorFusion
from wind_vector_estimator.core.rotor.estimator import RotorEstimate
from wind_vector_estimator.core.rotor.gate import InputLimits
from wind_vector_estimator.core.status import WindStatus

TWO_PI = 2.0 * math.pi
NS_PER_S = 1_000_000_000
#: Wind statuses whose numbers are the last ones, held (not filtered again).
HELD = frozenset({WindStatus.INVALID, WindStatus.DEGRADED, WindStatus.STALE})


@dataclass(frozen=True)
class PipelineConfig:
    """Settings of the fusion pipeline.

    Attributes
    ----------
    rotors : tuple of str
        The fused rotors, in the order the method expects them.
    method : VectorConfig or PaperRlsConfig
        The fusion method (the N-rotor vector fusion, or the paper's two-rotor RLS) and
        its settings.
    notch : NotchConfig or None
        Band-stop of the speed at the rotation harmonics; None: off (default).
    stale_timeout : float
        A rotor behind the newest stamp by more than this and silent for as long
        (arrival time) is reported missing [s]; in (0, 1000]. Default 1.
    max_pending : int
        Unpaired samples buffered per rotor [-]; >= 1. Default 2000.
    restart_jump : float
        Stamps jumping back by more than this start a new run [s]; in (0, 1e4].
        Default 0.5.
    """

    rotors: tuple[str, ...]
    method: VectorConfig | PaperRlsConfig
    notch: NotchConfig | None = None
    stale_timeout: float = 1.0
    max_pending: int = 2000
    restart_jump: float = 0.5

    RANGES: ClassVar[dict[str, tuple[v.Interval, str]]] = {
        "stale_timeout": (v.Interval(0.0, 1e3, low_open=True), "s"),
        "max_pending": (v.Interval(1, 1e6), ""),
        "restart_jump": InputLimits.RANGES["restart_jump"],
    }

    def __post_init__(self):
        v.check_ranges(self, self.RANGES)
        if isinstance(self.method, PaperRlsConfig) and len(self.rotors) != 2:
            raise v.ConfigError(f"rotors = {list(self.rotors)}: the two-rotor RLS fuses "
                                "exactly two rotors")
        if not self.rotors:
            raise v.ConfigError("rotors = []: fuse one or more rotors")


class WindPipeline:
    """Pairing, restarts, STALE, fusion method and notch (see the module docstring)."""

    def __init__(self, config: PipelineConfig):
        self.config = config
        self.method = PaperRlsFusion(config.method) if isinstance(
            config.method, PaperRlsConfig) else VectorFusion(config.method)
        self.notch = TrackingNotch(config.notch, sources=len(config.rotors)) \
            if config.notch else None
        self.pairer = SamplePairer(config.rotors, int(round(config.stale_timeout * NS_PER_S)),
                                   config.max_pending)
        self.restart_jump_ns = int(round(config.restart_jump * NS_PER_S))
        self.gate = BatchGate(config.rotors, config.stale_timeout, config.max_pending)
        self.last_error = "none"
        self.restarts = 0

    @property
    def last(self) -> WindSample:
        return self.method.last

    def reset(self) -> None:
        """Start a new run: forget the pairing buffers, the fusion and the notch."""
        self.pairer.reset()
        self.method.reset()
        if self.notch:
            self.notch.reset()

    # ------------------------------------------------------------------ one stamp
    def fuse(self, estimates: Sequence[RotorEstimate]) -> WindSample:
        """The wind sample of the fused rotors' estimates at one stamp."""
        estimates = tuple(checked(e) for e in estimates)
        out = self.method.update(estimates)
        if self.notch is None or out.status in HELD:
            return out
        speed = self.notch.step(out.speed, tuple(e.angular_velocity / TWO_PI
                                                 for e in estimates))
        scale = speed / out.speed if out.speed > 0.0 else 1.0
        out = out._replace(speed=speed, velocity=tuple(x * scale for x in out.velocity))
        self.method.last = out
        return out

    def held(self, status: WindStatus) -> WindSample:
        """The last numbers, flagged (e.g. STALE when a rotor's samples are missing)."""
        out = self.method.held(status)
        self.method.last = out
        return out

    def _restart_if_jumped_back(self, stamp: int, rotor: str | None = None) -> bool:
        """Restart when ``stamp`` is more than ``restart_jump`` before the rotor's own
        newest stamp (or, without a rotor, the last emitted one): a rotor that merely lags
        the others (its samples late) is not a new run."""
        last = self.pairer.last_emitted if rotor is None else self.pairer.newest[rotor]
        if last is not None and last - stamp > self.restart_jump_ns:
            self.last_error = f"stamps jumped back by {(last - stamp) * 1e-9:.3f} s (restart)"
            self.restarts += 1
            self.reset()
            return True
        return False

    def on_estimate(self, rotor: str, stamp: int, estimate: RotorEstimate, now: float
                    ) -> list[tuple[int, WindSample]]:
        """One rotor estimate (stamp [ns], arrival ``now`` [s] of any monotonic clock) in;
        what to publish out, in stamp order: [(stamp [ns], WindSample)]."""
        self._restart_if_jumped_back(stamp, rotor)
        out = []
        for event in self.pairer.add(rotor, stamp, estimate, now):
            if isinstance(event, Paired):
                out.append((event.stamp, self.fuse(event.items)))
            elif isinstance(event, Missing):
                rotors = ", ".join(event.rotors)
                self.last_error = {
                    "gap": f"samples of {rotors} missing (a later stamp came)",
                    "full": f"buffer full: {rotors} more than {self.pairer.max_pending} "
                            "samples behind",
                    "stale": f"no samples from {rotors} for more than "
                             f"{self.config.stale_timeout:g} s"}[event.reason]
                out.append((event.stamp, self.held(WindStatus.STALE)))
        return out

    # ------------------------------------------------------------ aligned batches
    def on_batch(self, batch: HeldBatch
                 ) -> tuple[list[tuple[Aligned, dict[str, np.ndarray]]], list[HeldBatch]]:
        """One rotor's batch in (``batch.item``: an object whose ``estimates`` are the dict
        of arrays named as :class:`RotorEstimate`). Returns (the sets of every rotor's
        batches of the same stamps fused as rows: [(set, wind arrays)], oldest first;
        then the batches to take sample by sample with :meth:`on_estimate`, in order)
        (:mod:`batch_gate`)."""
        aligned, rest = self.gate.add(batch, self.idle())
        fused = []
        for k, a in enumerate(aligned):
            if not self.can_fuse_aligned(a.stamps):
                rest = [b for later in aligned[k:] for b in later.batches] + rest
                break
            fused.append((a, self.fuse_aligned(a.stamps, [b.item.estimates for b in a.batches],
                                               [b.now for b in a.batches])))
        return fused, rest

    def idle(self) -> bool:
        """No rotor's sample waits for a partner in the pairing."""
        return not any(self.pairer.pending.values())

    def can_fuse_aligned(self, stamps: np.ndarray) -> bool:
        """Can every rotor's estimates at ``stamps`` [ns] (increasing) be fused as rows
        (:meth:`fuse_aligned`), giving what :meth:`on_estimate` would give sample by sample?
        Yes when no sample waits for a partner, the stamps come after the last emitted
        one, and no rotor's stamps jump back (which the per-sample rules handle)."""
        p = self.pairer
        if not len(stamps) or not self.idle():
            return False
        first = int(stamps[0])
        if p.last_emitted is not None and first <= p.last_emitted:
            return False
        return all(n is None or n - first <= self.restart_jump_ns for n in p.newest.values())

    def fuse_aligned(self, stamps: np.ndarray, estimates: Sequence[dict[str, np.ndarray]],
                     arrivals: Sequence[float]) -> dict[str, np.ndarray]:
        """The wind at ``stamps`` [ns] of every fused rotor's estimates there (one dict of
        arrays per rotor, in the configured order, arrived at ``arrivals`` [s]), through
        :meth:`run_batch`; the pairing then stands as if each sample had been added (only
        when :meth:`can_fuse_aligned`)."""
        out = self.run_batch(stamps, estimates)
        p = self.pairer
        if p.first_stamp is None:
            p.first_stamp, p.first_arrival = int(stamps[0]), min(arrivals)
        for rotor, now in zip(self.config.rotors, arrivals, strict=True):
            p.arrived[rotor] = now
            p.newest[rotor] = int(stamps[-1])
        p.paired += len(stamps)
        return out

    # ---------------------------------------------------------------------- batch
    def run_batch(self, stamps: np.ndarray, estimates: Sequence[dict[str, np.ndarray]]
                  ) -> dict[str, np.ndarray]:
        """The wind of aligned rows: row k holds every fused rotor's estimate at
        ``stamps[k]`` [ns] (``estimates``: one dict of arrays per fused rotor, named as
        :class:`RotorEstimate`). As :meth:`on_estimate` would publish them, with one
        output row per input row: a row at or before an already fused stamp (which the
        node drops as late) gets the last numbers, held, INVALID; a jump back by more
        than ``restart_jump`` starts a new run."""
        stamps = np.asarray(stamps, dtype=np.int64)
        n = len(stamps)
        out = None
        start = 0
        while start < n:
            self._restart_if_jumped_back(int(stamps[start]))
            last = self.pairer.last_emitted
            first = int(stamps[start]) - 1 if last is None else last
            # The newest stamp before each row (the node's last emitted one).
            before = np.maximum.accumulate(np.concatenate(([first], stamps[start:n - 1])))
            jumps = np.flatnonzero(before - stamps[start:] > self.restart_jump_ns)
            stop = start + int(jumps[0]) if len(jumps) else n
            late = stamps[start:stop] <= before[:stop - start]
            seg = self._run_segment(slice(start, stop), late, estimates)
            fresh = stamps[start:stop][~late]
            if len(fresh):
                self.pairer.last_emitted = int(fresh.max())
            if start == 0 and stop == n:  # one run over every row (the usual case)
                return seg
            if out is None:
                out = {k: np.empty((n,) + a.shape[1:], dtype=a.dtype) for k, a in seg.items()}
            for k, a in seg.items():
                out[k][start:stop] = a
            start = stop
        if out is None:
            out = self._run_segment(slice(0, 0), np.zeros(0, bool), estimates)
        return out

    def _run_segment(self, seg: slice, late: np.ndarray, estimates) -> dict[str, np.ndarray]:
        before = self.method.last
        if not late.any() and seg.start == 0 and seg.stop == len(late) == len(
                estimates[0]["status"]):  # the whole arrays: no copies, no new dicts
            rows = checked_batches(estimates)
        else:  # the estimate's fields (not the loads the arrays may carry too)
            keep = slice(None) if not late.any() else ~late
            rows = [checked_batch({k: e[k][seg][keep] for k in RotorEstimate._fields})
                    for e in estimates]
        fused = self.method.update_batch(rows)
        if self.notch is not None:
            self._notch_batch(fused, rows)
        if not late.any():
            return fused
        out = {k: np.empty((len(late),) + a.shape[1:], dtype=a.dtype) for k, a in fused.items()}
        for k, a in fused.items():
            out[k][~late] = a
        hold_batch(out, late, np.full(len(late), WindStatus.INVALID, dtype=np.uint8), before)
        return out

    def _notch_batch(self, fused: dict[str, np.ndarray], rows) -> None:
        status = fused["status"]
        fresh = ~np.isin(status, [int(s) for s in HELD])
        freqs = np.column_stack([r["angular_velocity"] for r in rows]) / TWO_PI
        speed = fused["speed"].copy()
        speed[fresh] = [self.notch.step(x, f) for x, f in
                        zip(speed[fresh].tolist(), freqs[fresh].tolist(), strict=True)]
        # Held samples keep the last (filtered) numbers, as the per-sample path does.
        idx = np.maximum.accumulate(np.where(fresh, np.arange(len(speed)), -1))
        held = ~fresh & (idx >= 0)
        speed[held] = speed[idx[held]]
        raw = fused["speed"]
        scale = np.where(fresh & (raw > 0.0), speed / np.where(raw > 0.0, raw, 1.0), 1.0)
        vel = fused["velocity"] * scale[:, None]
        vel[held] = vel[idx[held]]
        keep = fresh | held
        fused["velocity"] = np.where(keep[:, None], vel, fused["velocity"])
        fused["speed"] = np.where(keep, speed, fused["speed"])
        if len(speed):
            self.method.last = self.method.last._replace(
                speed=float(fused["speed"][-1]), velocity=tuple(fused["velocity"][-1].tolist()))
