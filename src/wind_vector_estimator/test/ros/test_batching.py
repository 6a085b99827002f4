"""MotorBatcher: N consecutive samples per rotor in one MotorStateBatch."""

import pytest

from wind_vector_estimator.ros.batching import MotorBatcher
from wind_vector_estimator.ros.conversions import batch_samples


def rotor(k: int, i: int):
    return (0.1 * k + i, 900.0 + k, 0.9 * k)


def test_batches_carry_each_sample_with_its_stamp_and_sequence():
    b = MotorBatcher(["rotor1", "rotor2"], 4)
    full = [b.add(5_000_000 + k * 1_000_000, 5 + k, [rotor(k, 0), rotor(k, 1)])
            for k in range(4)]
    assert full == [False, False, False, True]
    msgs = b.flush()
    assert set(msgs) == {"rotor1", "rotor2"} and len(b) == 0 and b.flush() == {}
    m = msgs["rotor2"]
    assert m.header.frame_id == "rotor2" and m.sequence == 5
    samples = batch_samples(m)
    assert [s[0] for s in samples] == [5_000_000 + k * 1_000_000 for k in range(4)]
    assert [s[2] for s in samples] == [0.1 * k + 1 for k in range(4)]
    # a short last batch
    b.add(9_000_000, 9, [rotor(9, 0), rotor(9, 1)])
    assert len(b.flush()["rotor1"].stamp_offset) == 1


def test_a_batch_size_below_one_is_refused():
    with pytest.raises(ValueError, match="batch_size must be >= 1"):
        MotorBatcher(["rotor1"], 0)


def test_voltages_go_with_their_samples():
    b = MotorBatcher(["rotor1"], 2, voltage=True)
    b.add(0, 0, [(1.0, 900.0, 0.0, 15.5)])
    b.add(1_000_000, 1, [(1.1, 901.0, 0.9, 0.0)])
    samples = batch_samples(b.flush()["rotor1"])
    assert samples[0][5] == 15.5 and samples[1][5] != samples[1][5]  # 0: unknown, NaN
