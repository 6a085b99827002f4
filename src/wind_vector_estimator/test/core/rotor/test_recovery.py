import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wind_vector_estimator.core.rotor.recovery import RecoveryHold, default_recovery
from wind_vector_estimator.core.status import RotorStatus

OK, SAT, REV = int(RotorStatus.OK), int(RotorStatus.SATURATED), int(RotorStatus.REVERSE_FLOW)
CONV = int(RotorStatus.CONVERGING)


def test_short_ok_runs_after_a_flag_keep_the_flag_and_a_long_one_recovers():
    hold = RecoveryHold(3)
    seq = [OK, SAT, OK, OK, SAT, OK, OK, OK, OK, OK, REV, CONV, OK]
    assert [hold.apply(s) for s in seq] == \
        [OK, SAT, SAT, SAT, SAT, SAT, SAT, SAT, OK, OK, REV, CONV, REV]


def test_the_default_is_three_correlation_times():
    assert default_recovery(0.0) == 3
    assert default_recovery(0.9594) == 74
    assert default_recovery(1.0) == 3000  # capped, never infinite


@given(st.lists(st.sampled_from([OK, OK, OK, SAT, REV, CONV]), max_size=300),
       st.integers(0, 20), st.lists(st.integers(0, 300), max_size=4))
@settings(max_examples=200, deadline=None)
def test_batch_equals_per_sample_over_any_split(seq, recovery, cuts):
    one = RecoveryHold(recovery)
    ref = [one.apply(s) for s in seq]
    batch = RecoveryHold(recovery)
    bounds = sorted({0, len(seq), *(c for c in cuts if c < len(seq))})
    out = np.concatenate([batch.apply_batch(np.array(seq[a:b], dtype=np.uint8))
                          for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
                         ) if seq else np.zeros(0)
    assert out.tolist() == ref
    assert (batch.since, batch.flag) == (one.since, one.flag) or not seq
