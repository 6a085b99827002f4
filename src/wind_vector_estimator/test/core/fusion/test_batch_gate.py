"""BatchGate: every rotor's batch of the same stamps fused as rows, anything else paired
per sample; the pipeline's aligned path gives the per-sample path's numbers."""

from types import SimpleNamespace

import numpy as np
import pytest

from wind_vector_estimator.core.fusion.batch_gate import BatchGate, HeldBatch
from wind_vector_estimator.core.fusion.pipeline import WindPipeline
from wind_vector_estimator.core.status import WindStatus
from wind_vector_estimator.testing.fusion_streams import (
    FIELDS,
    MS,
    as_published,
    config,
    estimate,
    rotor_streams,
)

ROTORS = ("rotor1", "rotor2")


def batch(rotor, start, size=10, step=MS, now=0.0):
    return HeldBatch(rotor, np.arange(start, start + size * step, step, dtype=np.int64),
                     None, now)


def starts(batches):
    return [(b.rotor, int(b.stamps[0]) // MS) for b in batches]


def test_sets_of_the_same_stamps_are_aligned_in_order_whatever_the_arrival_order():
    gate = BatchGate(ROTORS)
    assert gate.add(batch("rotor1", 0), idle=True) == ([], [])         # queued
    assert gate.add(batch("rotor1", 10 * MS), idle=True) == ([], [])   # a backlog: queued
    aligned, rest = gate.add(batch("rotor2", 0), idle=True)
    assert rest == [] and len(aligned) == 1
    assert starts(aligned[0].batches) == [("rotor1", 0), ("rotor2", 0)]
    np.testing.assert_array_equal(aligned[0].stamps, np.arange(10) * MS)
    aligned, rest = gate.add(batch("rotor2", 10 * MS), idle=True)
    assert starts(aligned[0].batches) == [("rotor1", 10), ("rotor2", 10)] and rest == []
    assert gate.aligned == 4 and gate.flushed == 0 and gate.flush() == []


def test_anything_else_is_flushed_in_arrival_order():
    gate = BatchGate(ROTORS)
    gate.add(batch("rotor1", 0), idle=True)
    gate.add(batch("rotor1", 10 * MS), idle=True)
    aligned, rest = gate.add(batch("rotor2", 1 * MS), idle=True)   # other stamps
    assert aligned == [] and starts(rest) == [("rotor1", 0), ("rotor1", 10), ("rotor2", 1)]
    # samples wait in the pairing; a batch whose stamps do not increase; a stranger
    gate.add(batch("rotor1", 20 * MS), idle=True)
    assert starts(gate.add(batch("rotor2", 30 * MS), idle=False)[1]) == [
        ("rotor1", 20), ("rotor2", 30)]
    assert gate.add(batch("rotor1", 40 * MS, size=0), idle=True)[1] != []
    repeated = HeldBatch("rotor1", np.full(10, 40 * MS, dtype=np.int64), None, 0.0)
    assert gate.add(repeated, idle=True)[1] != []
    assert gate.add(batch("stranger", 50 * MS), idle=True)[1][-1].rotor == "stranger"
    assert gate.flushed == 8 and gate.aligned == 0


def test_a_silent_or_far_behind_rotor_flushes_at_the_pairings_limits():
    # stale as the pairing has it: rotor 2's stamps 0.1 s behind AND silent for 0.1 s
    gate = BatchGate(ROTORS, stale_timeout=0.1, max_pending=1000)
    for k, now in enumerate((0.0, 0.05, 0.09)):   # far behind, but not silent for long
        assert gate.add(batch("rotor1", 100 * k * MS, now=now), idle=True) == ([], [])
    gate = BatchGate(ROTORS, stale_timeout=0.1, max_pending=1000)
    assert gate.add(batch("rotor1", 0, now=0.0), idle=True) == ([], [])
    assert gate.add(batch("rotor1", 10 * MS, now=0.2), idle=True) == ([], [])  # 19 ms
    assert len(gate.add(batch("rotor1", 110 * MS, now=0.2), idle=True)[1]) == 3
    # a rotor that has queued more than max_pending samples
    gate = BatchGate(ROTORS, stale_timeout=10.0, max_pending=35)
    for k in range(3):
        assert gate.add(batch("rotor1", 10 * k * MS), idle=True) == ([], [])
    got = gate.add(batch("rotor1", 30 * MS), idle=True)   # 40 samples: > 35
    assert got[0] == [] and len(got[1]) == 4


def run_batches(pipeline, stamps, streams, size, stop=None, backlog=1):
    """The node's way: each rotor's batches to the pipeline, in turn (``backlog``
    batches of a rotor, then as many of the next: an executor draining one subscription
    after the other); the fused sets as rows, the rest per sample. ``stop``: rotor 2
    sends nothing from that row on (its partner's batches keep coming, 0.02 s apart);
    the gate is flushed at the end (the node's next input would). Returns
    {(row, stamp): sample}."""
    out = {}
    index = {int(s): k for k, s in enumerate(stamps.tolist())}
    arrivals = []
    firsts = list(range(0, len(stamps), size))
    for group in range(0, len(firsts), backlog):
        for name, stream in zip(ROTORS, streams, strict=True):
            for start in firsts[group:group + backlog]:
                if stop is not None and name == "rotor2" and start >= stop:
                    continue
                rows = slice(start, start + size)
                estimates = {k: v[rows] for k, v in stream.items()}
                arrivals.append(HeldBatch(name, stamps[rows], SimpleNamespace(
                    estimates=estimates), start * 2e-3))
    for held in arrivals + [None]:
        if held is None:
            fused, rest = [], pipeline.gate.flush()
        else:
            fused, rest = pipeline.on_batch(held)
        for aligned, wind in fused:
            for k, s in enumerate(aligned.stamps.tolist()):
                out[(index[s], s)] = {f: wind[f][k] for f in FIELDS}
        for b in rest:
            for k, s in enumerate(b.stamps.tolist()):
                for t, sample in pipeline.on_estimate(b.rotor, s,
                                                      estimate(b.item.estimates, k), b.now):
                    out[(index[t], t)] = sample._asdict()
    return out, pipeline.gate


def assert_same(want, got):
    assert list(want) == list(got)
    for (key, a), b in zip(want.items(), got.values(), strict=True):
        a = a._asdict() if hasattr(a, "_asdict") else a
        assert a["status"] == b["status"], key
        for f in FIELDS[1:]:
            np.testing.assert_allclose(np.asarray(b[f], dtype=float),
                                       np.asarray(a[f], dtype=float), rtol=1e-11, atol=1e-12,
                                       err_msg=f"{key} {f}")


@pytest.mark.parametrize("backlog", [1, 7])
def test_aligned_batches_give_the_per_sample_numbers(backlog):
    streams = rotor_streams(3000)
    stamps = np.arange(3000, dtype=np.int64) * MS
    want = as_published(WindPipeline(config(False, "vector")), stamps, streams)
    got, gate = run_batches(WindPipeline(config(False, "vector")), stamps, streams, 10,
                            backlog=backlog)
    assert gate.aligned == 600 and gate.flushed == 0   # every batch fused as rows
    assert_same(want, got)


def test_a_rotor_that_stops_gives_stale_estimates_as_per_sample():
    """Rotor 2 stops at row 1000: rotor 1's next batches are paired per sample, and the
    pairing's STALE rule reports the stamps rotor 2 misses (stale_timeout 0.1 s of
    arrival time), as when every sample comes alone."""
    streams = rotor_streams(2000)
    stamps = np.arange(2000, dtype=np.int64) * MS
    pipeline = WindPipeline(config(False, "vector"))
    got, gate = run_batches(pipeline, stamps, streams, 10, stop=1000)
    status = np.array([v["status"] for v in got.values()])
    assert gate.flushed > 0 and gate.aligned == 200
    assert (status[:1000] != WindStatus.STALE).all()
    stale = [k for (k, _), v in got.items() if v["status"] == WindStatus.STALE]
    assert stale and min(stale) >= 1000     # the missed stamps, none before
    # the per-sample path given the same arrivals reports the same stamps
    ref = WindPipeline(config(False, "vector"))
    want = {}
    for start in range(0, 2000, 10):
        for name, stream in zip(ROTORS, streams, strict=True):
            if name == "rotor2" and start >= 1000:
                continue
            for k in range(start, start + 10):
                for t, sample in ref.on_estimate(name, int(stamps[k]), estimate(stream, k),
                                                 start * 2e-3):
                    want[(t // MS, t)] = sample
    assert_same(want, got)
