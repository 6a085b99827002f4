"""BatchGate: every rotor's batch of the same stamps fused as rows, anything else paired
per sample; the pipeline's aligned path gives the per-sample path's numbers."""

import numpy as np

from wind_vector_estimator.core.fusion.batch_gate import Aligned, BatchGate, HeldBatch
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


def batch(rotor, start, size=10, step=MS):
    return HeldBatch(rotor, np.arange(start, start + size * step, step, dtype=np.int64),
                     None, 0.0)


def test_the_set_is_complete_when_every_rotor_sent_the_same_stamps():
    gate = BatchGate(ROTORS)
    assert gate.add(batch("rotor1", 0), idle=True) == []      # held
    got = gate.add(batch("rotor2", 0), idle=True)
    assert isinstance(got, Aligned) and [b.rotor for b in got.batches] == list(ROTORS)
    np.testing.assert_array_equal(got.stamps, np.arange(10) * MS)
    assert gate.aligned == 2 and gate.flushed == 0


def test_anything_else_is_flushed_in_arrival_order():
    gate = BatchGate(ROTORS)
    gate.add(batch("rotor1", 0), idle=True)
    # the same rotor again before its partner: both to the per-sample pairing
    got = gate.add(batch("rotor1", 10 * MS), idle=True)
    assert [int(b.stamps[0]) for b in got] == [0, 10 * MS] and gate.flushed == 2
    gate.add(batch("rotor1", 20 * MS), idle=True)
    got = gate.add(batch("rotor2", 21 * MS), idle=True)          # other stamps
    assert [b.rotor for b in got] == ["rotor1", "rotor2"]
    assert gate.add(batch("rotor2", 30 * MS), idle=False) != []  # samples wait: per sample
    assert gate.add(batch("rotor1", 40 * MS, size=0), idle=True) != []  # empty
    assert gate.add(batch("stranger", 50 * MS), idle=True)[-1].rotor == "stranger"
    assert gate.flush() == [] and gate.aligned == 0


def run_batches(pipeline, stamps, streams, size, skip=None, stop=None):
    """The node's way: each rotor's batches through the gate, in turn; aligned sets fused
    as rows, the rest per sample. ``stop``: rotor 2 sends nothing from that row on (its
    partner's batches then come ``now`` 0.02 s apart); the gate is flushed at the end (the
    node's next input would). Returns {(row, stamp): sample}."""
    gate, out = BatchGate(ROTORS), {}
    index = {int(s): k for k, s in enumerate(stamps.tolist())}
    arrivals = []
    for start in range(0, len(stamps), size):
        for name, stream in zip(ROTORS, streams, strict=True):
            if stop is None or name != "rotor2" or start < stop:
                rows = slice(start, start + size)
                arrivals.append(HeldBatch(name, stamps[rows],
                                          {k: v[rows] for k, v in stream.items()},
                                          start * 2e-3))
    for held in arrivals + [None]:
        got = gate.flush() if held is None else gate.add(held, pipeline.idle())
        if isinstance(got, Aligned):
            if pipeline.can_fuse_aligned(got.stamps):
                wind = pipeline.fuse_aligned(got.stamps, [b.item for b in got.batches],
                                             [b.now for b in got.batches])
                for k, s in enumerate(got.stamps.tolist()):
                    out[(index[s], s)] = {f: wind[f][k] for f in FIELDS}
                continue
            got = list(got.batches)
        for b in got:
            sub = {int(s): k for k, s in enumerate(b.stamps.tolist())}
            for s in b.stamps.tolist():
                for t, sample in pipeline.on_estimate(b.rotor, s, estimate(b.item, sub[s]),
                                                      b.now):
                    out[(index[t], t)] = sample._asdict()
    return out, gate


def assert_same(want, got):
    assert list(want) == list(got)
    for (key, a), b in zip(want.items(), got.values(), strict=True):
        a = a._asdict() if hasattr(a, "_asdict") else a
        assert a["status"] == b["status"], key
        for f in FIELDS[1:]:
            np.testing.assert_allclose(np.asarray(b[f], dtype=float),
                                       np.asarray(a[f], dtype=float), rtol=1e-11, atol=1e-12,
                                       err_msg=f"{key} {f}")


def test_aligned_batches_give_the_per_sample_numbers():
    streams = rotor_streams(3000)
    stamps = np.arange(3000, dtype=np.int64) * MS
    want = as_published(WindPipeline(config(False, "vector")), stamps, streams)
    got, gate = run_batches(WindPipeline(config(False, "vector")), stamps, streams, 10)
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
