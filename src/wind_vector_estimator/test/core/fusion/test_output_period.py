"""The output period's rule: one stamp at a time and over arrays, the same choice."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wind_vector_estimator.core.fusion.output_period import OutputPeriod, published


@given(st.lists(st.integers(0, 50), min_size=0, max_size=200), st.integers(0, 25))
@settings(max_examples=200, deadline=None)
def test_the_mask_is_the_per_stamp_rule_on_increasing_stamps(steps, period):
    stamps = np.cumsum(np.asarray(steps, dtype=np.int64) + 1)  # strictly increasing
    rule = OutputPeriod(period)
    assert published(stamps, period).tolist() == [rule.due(int(s)) for s in stamps]


def test_the_first_stamp_at_or_after_each_multiple_and_a_restart_starts_again():
    rule = OutputPeriod(10)
    assert [rule.due(s) for s in (3, 9, 10, 25, 29, 30, 0, 4, 10)] == \
        [True, False, True, True, False, True, True, False, True]
    assert all(OutputPeriod(0).due(s) for s in (5, 5, 1))
