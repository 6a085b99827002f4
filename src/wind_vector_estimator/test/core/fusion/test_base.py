"""The fusion's input check over every rotor's arrays at once (core.fusion.base)."""

import math

import numpy as np

from wind_vector_estimator.core.fusion.base import checked_batch, checked_batches
from wind_vector_estimator.core.status import RotorStatus
from wind_vector_estimator.testing.fusion_streams import rotor_streams


def test_usable_numbers_pass_unchanged_as_the_same_arrays():
    streams = rotor_streams(50)
    out = checked_batches(streams)
    assert all(o is s for o, s in zip(out, streams, strict=True))


def test_one_bad_number_gives_each_rotor_its_own_check():
    streams = rotor_streams(50)
    streams[1]["inflow_velocity_variance"][7] = math.nan
    streams[0]["inflow_velocity_correlation"][3] = 1.0
    out = checked_batches(streams)
    expected = [checked_batch(s) for s in streams]
    for o, e in zip(out, expected, strict=True):
        assert o.keys() == e.keys()
        for k in o:
            np.testing.assert_array_equal(o[k], e[k])
    assert out[1]["status"][7] == RotorStatus.INVALID_INPUT
    assert out[0]["status"][3] == RotorStatus.INVALID_INPUT
    assert out[1]["status"][6] == streams[1]["status"][6]


def test_arrays_of_different_lengths_are_checked_one_by_one():
    a, b = rotor_streams(50)[:2]
    b = {k: v[:40] for k, v in b.items()}
    b["inflow_velocity_variance"][5] = -1.0
    out = checked_batches([a, b])
    assert out[0] is a
    assert out[1]["status"][5] == RotorStatus.INVALID_INPUT
